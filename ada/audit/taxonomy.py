"""Error kinds of a learned operator, each defined on the literal diff against its counterpart.

Given the alignment σ (learned → true parameters), per section the diff is ``missing`` = truth −
σ(learned) and ``extra`` = σ(learned) − truth. The diff is read, in this order, as:

1. ``invented-predicate`` / ``invented-constant`` — an extra literal over a predicate (a constant)
   the vocabulary does not declare. Also read from the repair notes when repair already dropped it
   (``repaired=True``);
2. ``inequality-absent`` — two true parameters that must be different objects are one learned
   parameter: every true precondition about ``b`` is in the learned operator with ``a``'s
   variable, at least one of them as a literal ``a``'s own role does not explain (e.g. one
   ``?stick`` held in two slots for a recipe of two sticks); or the ground truth states
   ``(not (= a b))`` and the learned operator, mapped, does not (unless the planner adds injective
   parameter semantics, ``injective=True``);
3. wrong constants — a missing and an extra literal of the same predicate and section that agree
   on every variable and differ in a constant: in a precondition, ``wrong-required-constant`` when
   the object is one the true operator only requires (its effects do not mention it: a station, a
   tool, a resource site), ``wrong-affected-constant`` when the true operator changes it (an
   ingredient); in an effect, ``wrong-effect-constant`` (a product) — unless it is the same
   substitution as a precondition error on the same object, which it then joins;
4. ``missing-required-argument`` / ``missing-affected-argument`` — a true parameter with no
   learned counterpart (no station, no tool; no ingredient), with its literals;
5. ``extra-argument`` — a learned parameter with no true counterpart, with its literals;
6. what is left: ``missing-precondition``, ``extra-precondition``, ``missing-effect``,
   ``extra-effect``;
7. ``wrong-argument-type`` — a mapped parameter whose declared type differs from the true one (or
   that repair retyped, ``repaired=True``).

An operator with no counterpart at all gets ``no-counterpart``. Every error carries examples (the
literals, in the true operator's names; learned variables without a counterpart as ``?~x``).
Environment-specific names ("wrong station or tool") are labels only: ``ada.audit.labels``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

from ada.audit.metrics import FRESH_PREFIX, image
from ada.audit.normal import UNKNOWN_TYPE, Item, NormalOperator, invented_constants, is_invented, type_predicate_names
from ada.core import Vocabulary, is_variable

MISSING_PRECONDITION = "missing-precondition"
EXTRA_PRECONDITION = "extra-precondition"
WRONG_REQUIRED_CONSTANT = "wrong-required-constant"
WRONG_AFFECTED_CONSTANT = "wrong-affected-constant"
WRONG_EFFECT_CONSTANT = "wrong-effect-constant"
MISSING_REQUIRED_ARGUMENT = "missing-required-argument"
MISSING_AFFECTED_ARGUMENT = "missing-affected-argument"
EXTRA_ARGUMENT = "extra-argument"
WRONG_ARGUMENT_TYPE = "wrong-argument-type"
MISSING_EFFECT = "missing-effect"
EXTRA_EFFECT = "extra-effect"
INVENTED_PREDICATE = "invented-predicate"
INVENTED_CONSTANT = "invented-constant"
INEQUALITY_ABSENT = "inequality-absent"
NO_COUNTERPART = "no-counterpart"

KINDS: dict[str, str] = {
    MISSING_PRECONDITION: "a true precondition literal the learned operator lacks",
    EXTRA_PRECONDITION: "a learned precondition literal the true operator lacks",
    WRONG_REQUIRED_CONSTANT: "a precondition names another constant for an object the true operator only requires",
    WRONG_AFFECTED_CONSTANT: "a precondition names another constant for an object the true operator changes",
    WRONG_EFFECT_CONSTANT: "an effect names another constant",
    MISSING_REQUIRED_ARGUMENT: "a true parameter the operator only requires has no learned counterpart",
    MISSING_AFFECTED_ARGUMENT: "a true parameter the operator changes has no learned counterpart",
    EXTRA_ARGUMENT: "a learned parameter with no true counterpart",
    WRONG_ARGUMENT_TYPE: "a parameter declared with another type than its counterpart",
    MISSING_EFFECT: "a true add or delete effect the learned operator lacks",
    EXTRA_EFFECT: "a learned add or delete effect the true operator lacks",
    INVENTED_PREDICATE: "a literal over a predicate the vocabulary does not declare",
    INVENTED_CONSTANT: "a literal naming a constant the vocabulary does not declare",
    INEQUALITY_ABSENT: "two true parameters that must differ are one learned parameter, or lack their inequality",
    NO_COUNTERPART: "no ground-truth operator shares an effect or the name",
}
"""Every error kind with its domain-independent definition, in report order."""

REPAIR_NOTE_KINDS: dict[str, str] = {
    "unknown-predicate": INVENTED_PREDICATE,
    "unknown-constant": INVENTED_CONSTANT,
    "parameter-retyped": WRONG_ARGUMENT_TYPE,
    "type-conflict": WRONG_ARGUMENT_TYPE,
    "ill-typed": WRONG_ARGUMENT_TYPE,
    "wrong-arity": WRONG_ARGUMENT_TYPE,
    "static-in-effect": EXTRA_EFFECT,
    "unbalanced-delete": EXTRA_EFFECT,
}
"""Repair drops and fixes (``ada.learner.repair``) that record an error the LLM made and repair removed."""


@dataclass(frozen=True, slots=True, order=True)
class OperatorError:
    """One error of one operator: its ``kind``, a one-line ``detail``, the literals involved, and
    whether repair already removed it (``repaired``; the audited operator no longer has it)."""

    kind: str
    detail: str
    examples: tuple[str, ...] = ()
    repaired: bool = False

    def to_json(self) -> dict:
        return {"kind": self.kind, "detail": self.detail, "examples": list(self.examples), "repaired": self.repaired}

    @staticmethod
    def from_json(d: Mapping) -> "OperatorError":
        return OperatorError(d["kind"], d["detail"], tuple(d.get("examples", ())), bool(d.get("repaired", False)))


def kind_order(kind: str) -> int:
    keys = list(KINDS)
    return keys.index(kind) if kind in keys else len(keys)


# --------------------------------------------------------------------------- the diff


def _truth_args(item: Item) -> str:
    return item.to_pddl()


def _pairs_as_constant_change(m: Item, e: Item) -> tuple[tuple[str, str], ...] | None:
    """(true constant, learned constant) per differing position if ``m`` and ``e`` differ only in
    constants, else None."""
    if (m.key, m.positive, m.complex, len(m.args)) != (e.key, e.positive, e.complex, len(e.args)):
        return None
    diffs = []
    for a, b in zip(m.args, e.args):
        if is_variable(a) or is_variable(b):
            if a != b:
                return None
        elif a != b:
            diffs.append((a, b))
    return tuple(diffs) or None


def classify(
    learned: NormalOperator,
    truth: NormalOperator,
    mapping: Mapping[str, str],
    vocabulary: Vocabulary,
    *,
    injective: bool = True,
) -> tuple[OperatorError, ...]:
    """The errors of ``learned`` against ``truth`` under ``mapping`` (rules in the module docstring)."""
    errors: list[OperatorError] = []
    sections = ("pre", "add", "del")
    mine = {s: {image(it, mapping): it for it in learned.section(s)} for s in sections}
    missing = {s: set(truth.section(s)) - set(mine[s]) for s in sections}
    extra = {s: set(mine[s]) - truth.section(s) for s in sections}
    all_mine = set().union(*(set(mine[s]) for s in sections))
    affected = truth.effect_variables
    inverse = {t: l for l, t in mapping.items()}

    # 1. invented predicates and constants
    for s in sections:
        for e in sorted(extra[s]):
            original = mine[s][e]
            if is_invented(original, vocabulary):
                errors.append(OperatorError(INVENTED_PREDICATE, f"{original.key} is not a predicate of the vocabulary",
                                            (original.to_pddl(),)))
                extra[s].discard(e)
            elif invented_constants(original, vocabulary):
                consts = ", ".join(invented_constants(original, vocabulary))
                errors.append(OperatorError(INVENTED_CONSTANT, f"{consts} is not a constant of the vocabulary",
                                            (original.to_pddl(),)))
                extra[s].discard(e)

    # 2. inequalities: one learned parameter for two true ones (to a fixpoint: a collapsed slot and
    #    its object may only be seen together)
    handled: set[str] = set()
    collapsed: dict[str, str] = {}
    truth_params = {p.name: p for p in truth.parameters}
    progress = True
    while progress:
        progress = False
        for b in (p.name for p in truth.parameters):
            if b in inverse or b in collapsed:
                continue
            for a in (p.name for p in truth.parameters):
                if a == b or a not in inverse or not _compatible(vocabulary, truth_params[a].type, truth_params[b].type):
                    continue
                sub = {**collapsed, b: a}
                known = lambda v: v in inverse or v in sub or not is_variable(v)  # noqa: E731
                required = [m for m in missing["pre"] if m.mentions(b) and all(known(v) for v in m.variables)]
                if not required or any(m.substitute(sub) not in all_mine for m in required):
                    continue
                # the learned operator must say something for b's role that a's role does not explain
                # (an extra literal), else ``a`` merely stands for ``a``
                if not any(m.substitute(sub) in extra["pre"] for m in required):
                    continue
                covered = [(s, m) for s in sections for m in sorted(missing[s])
                           if m.mentions(b) and m.substitute(sub) in all_mine]
                for s, m in covered:
                    missing[s].discard(m)
                    for s2 in sections:
                        extra[s2].discard(m.substitute(sub))
                collapsed[b] = a
                handled.add(b)
                progress = True
                errors.append(OperatorError(
                    INEQUALITY_ABSENT, f"{inverse[a]} plays both {a} and {b} (they must be different objects)",
                    tuple(m.to_pddl() for _, m in covered)))
                break
    if not injective:
        for a, b in sorted(truth.inequalities):
            if a in inverse and b in inverse and tuple(sorted((inverse[a], inverse[b]))) not in learned.inequalities:
                errors.append(OperatorError(INEQUALITY_ABSENT, f"no (not (= {inverse[a]} {inverse[b]}))",
                                            (f"(not (= {a} {b}))",)))

    # 3. wrong constants
    pre_changes: dict[tuple[str, str, str], int] = {}
    for s in sections:
        for m in sorted(missing[s]):
            for e in sorted(extra[s]):
                change = _pairs_as_constant_change(m, e)
                if change is None:
                    continue
                missing[s].discard(m)
                extra[s].discard(e)
                example = f"{e.to_pddl()} instead of {m.to_pddl()}"
                subs = [(v, old, new) for v in m.variables for old, new in change]
                if s == "pre":
                    kind = WRONG_AFFECTED_CONSTANT if any(v in affected for v in m.variables) else WRONG_REQUIRED_CONSTANT
                    on = " ".join(m.variables) or "a constant argument"
                    detail = f"{on}: " + ", ".join(f"{new} instead of {old}" for old, new in change)
                    errors.append(OperatorError(kind, detail, (example,)))
                    for key in subs:
                        pre_changes.setdefault(key, len(errors) - 1)
                else:
                    joined = next((pre_changes[k] for k in subs if k in pre_changes), None)
                    if joined is not None:
                        old = errors[joined]
                        errors[joined] = OperatorError(old.kind, old.detail, old.examples + (example,), old.repaired)
                    else:
                        detail = ", ".join(f"{new} instead of {old}" for old, new in change)
                        errors.append(OperatorError(WRONG_EFFECT_CONSTANT, f"{'adds' if s == 'add' else 'deletes'} {detail}",
                                                    (example,)))
                break

    # 4. true parameters without a counterpart (linked ones together: a tool and its slot)
    lost = [p.name for p in truth.parameters if p.name not in inverse and p.name not in handled]
    for group in _components(lost, [m for s in sections for m in missing[s]]):
        about = [(s, m) for s in sections for m in sorted(missing[s]) if any(m.mentions(b) for b in group)]
        if not about:
            continue
        for s, m in about:
            missing[s].discard(m)
        kind = MISSING_AFFECTED_ARGUMENT if any(b in affected for b in group) else MISSING_REQUIRED_ARGUMENT
        names = ", ".join(truth_params[b].to_pddl() for b in group)
        errors.append(OperatorError(kind, f"no counterpart of {names}", tuple(m.to_pddl() for _, m in about)))

    # 5. learned parameters without a counterpart (linked ones together)
    fresh = {FRESH_PREFIX + p.name[1:]: p.name for p in learned.parameters if p.name not in mapping}
    for group in _components(list(fresh), [e for s in sections for e in extra[s]]):
        about = [(s, e) for s in sections for e in sorted(extra[s]) if any(e.mentions(v) for v in group)]
        if not about:
            continue
        for s, e in about:
            extra[s].discard(e)
        names = ", ".join(fresh[v] for v in group)
        errors.append(OperatorError(EXTRA_ARGUMENT, f"{names} {'stands' if len(group) == 1 else 'stand'} for no true parameter",
                                    tuple(mine[s][e].to_pddl() for s, e in about)))

    # 6. the rest of the diff
    for m in sorted(missing["pre"]):
        errors.append(OperatorError(MISSING_PRECONDITION, m.to_pddl(), (m.to_pddl(),)))
    for e in sorted(extra["pre"]):
        errors.append(OperatorError(EXTRA_PRECONDITION, e.to_pddl(), (mine["pre"][e].to_pddl(),)))
    for s in ("add", "del"):
        for m in sorted(missing[s]):
            errors.append(OperatorError(MISSING_EFFECT, m.to_pddl(), (m.to_pddl(),)))
        for e in sorted(extra[s]):
            errors.append(OperatorError(EXTRA_EFFECT, e.to_pddl(), (mine[s][e].to_pddl(),)))

    # 7. parameter types
    for p in learned.parameters:
        t = mapping.get(p.name)
        if t is None:
            continue
        want = truth_params[t].type
        if p.type != UNKNOWN_TYPE and want != UNKNOWN_TYPE and p.type != want:
            errors.append(OperatorError(WRONG_ARGUMENT_TYPE, f"{p.name} - {p.type} for {t} - {want}", (p.to_pddl(),)))
    return tuple(sorted(errors, key=lambda e: (kind_order(e.kind), e.detail, e.examples)))


def _components(variables: Sequence[str], items: Iterable[Item]) -> list[list[str]]:
    """``variables`` grouped by the items that mention several of them (connected components),
    each group in the given order, groups in order of their first variable."""
    parent = {v: v for v in variables}

    def find(v: str) -> str:
        while parent[v] != v:
            parent[v] = parent[parent[v]]
            v = parent[v]
        return v

    for it in items:
        vs = [v for v in it.variables if v in parent]
        for a, b in zip(vs, vs[1:]):
            ra, rb = find(a), find(b)
            if ra != rb:
                parent[max(ra, rb, key=variables.index)] = min(ra, rb, key=variables.index)
    groups: dict[str, list[str]] = {}
    for v in variables:
        groups.setdefault(find(v), []).append(v)
    return [groups[r] for r in sorted(groups, key=variables.index)]


def _compatible(vocabulary: Vocabulary, a: str, b: str) -> bool:
    if UNKNOWN_TYPE in (a, b):
        return True
    return a == b or vocabulary.is_subtype(a, b) or vocabulary.is_subtype(b, a)


def no_counterpart(name: str) -> OperatorError:
    return OperatorError(NO_COUNTERPART, "no ground-truth operator shares an effect or the name", (name,))


def repair_errors(notes: Iterable[str], vocabulary: Vocabulary, type_predicates: Iterable[str] = ()) -> tuple[OperatorError, ...]:
    """The errors recorded in repair notes (``str(Drop)`` / ``str(Fix)``: ``reason: item (detail)``),
    as ``repaired=True`` errors; an invented unary predicate named like a type is a type fact, not an error."""
    types = type_predicate_names(vocabulary, type_predicates)
    out: list[OperatorError] = []
    for note in notes:
        reason, _, rest = str(note).partition(": ")
        kind = REPAIR_NOTE_KINDS.get(reason.strip())
        if kind is None:
            continue
        item, detail = _split_note(rest)
        if kind == INVENTED_PREDICATE and _is_type_fact(item, types):
            continue
        out.append(OperatorError(kind, f"{reason} {item}" + (f" ({detail})" if detail else ""), (item,), True))
    return tuple(out)


def _split_note(rest: str) -> tuple[str, str]:
    """``(has ?x) (precondition: ...)`` -> (``(has ?x)``, ``precondition: ...``)."""
    rest = rest.strip()
    if rest.startswith("("):
        depth = 0
        for i, ch in enumerate(rest):
            depth += ch == "("
            depth -= ch == ")"
            if depth == 0:
                item, tail = rest[: i + 1], rest[i + 1:].strip()
                return item, tail[1:-1] if tail.startswith("(") and tail.endswith(")") else tail
    head, _, tail = rest.partition(" (")
    return head, tail[:-1] if tail.endswith(")") else tail


def _is_type_fact(item: str, types: frozenset[str]) -> bool:
    inner = item.strip()
    if inner.startswith("(not "):
        return False
    parts = inner.strip("()").split()
    return len(parts) == 2 and parts[0].lower() in types


def error_kinds(errors: Sequence[OperatorError], *, repaired: bool | None = None) -> tuple[str, ...]:
    """The distinct kinds among ``errors`` (``repaired``: only those repaired / not repaired)."""
    return tuple(dict.fromkeys(e.kind for e in errors if repaired is None or e.repaired == repaired))
