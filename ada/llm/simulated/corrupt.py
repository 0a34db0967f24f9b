"""Pure corruption functions of the simulated model.

Each takes a seeded ``random.Random`` and returns the (new) value and whether it changed something;
a mode that finds nothing to change is reported as *not applied*. Inputs are never mutated.
"""

from __future__ import annotations

import copy
import random
from typing import Callable, Iterable, Mapping, Sequence, TypeVar

from ada.llm.simulated.formats import OperatorAST
from ada.llm.simulated.oracle import GroundTruthOracle, siblings, vocabulary_types
from ada.llm.simulated.sexpr import SExpr, substitute

LOGICAL = frozenset({"and", "or", "not", "exists", "forall", "imply", "when", "="})
INVENTED_PREDICATES: tuple[str, ...] = (
    "has",
    "holding",
    "is-crafted",
    "in-inventory",
    "is-mined",
    "obtained",
    "near",
    "is-usable",
)
"""Predicate names the model "invents" (rng-chosen among those the vocabulary does not declare)."""

Steps = list[tuple[str, tuple[str, ...]]]
T = TypeVar("T")


def invented_name(rng: random.Random, oracle: GroundTruthOracle | None) -> str:
    known = set(oracle.predicates()) if oracle is not None else set()
    free = [n for n in INVENTED_PREDICATES if n not in known]
    return rng.choice(free) if free else f"invented-{rng.randrange(1000)}"


def atom_lists(expr: SExpr) -> list[list[SExpr]]:
    """Every atom list ``(pred arg ...)`` inside ``expr`` (by reference, reading order)."""
    out: list[list[SExpr]] = []

    def walk(e: SExpr) -> None:
        if not isinstance(e, list) or not e:
            return
        head = e[0]
        if isinstance(head, str) and head not in LOGICAL and not head.startswith("?") and head != "-":
            out.append(e)
            return
        for sub in e:
            walk(sub)

    walk(expr)
    return out


def and_lists(expr: SExpr) -> list[list[SExpr]]:
    out: list[list[SExpr]] = []

    def walk(e: SExpr) -> None:
        if isinstance(e, list) and e:
            if e[0] == "and":
                out.append(e)
            for sub in e:
                walk(sub)

    walk(expr)
    return out


def _rotate(args: Sequence[SExpr]) -> list[SExpr] | None:
    args = list(args)
    if len(args) < 2 or len({str(a) for a in args}) < 2:
        return None
    return args[1:] + args[:1]


def _replace_constant(expr: SExpr, rng: random.Random, oracle: GroundTruthOracle) -> tuple[SExpr, bool]:
    """Swap one constant that has siblings (all its occurrences) for a sibling."""
    consts = oracle.constants()
    present: list[str] = []
    for atom in atom_lists(expr):
        for a in atom[1:]:
            if isinstance(a, str) and a in consts and a not in present and siblings(oracle, a):
                present.append(a)
    if not present:
        return expr, False
    old = rng.choice(present)
    new = rng.choice(siblings(oracle, old))
    return substitute(expr, {old: new}), True


# -- goals ---------------------------------------------------------------------------------------


def goal_invented_predicate(formula: SExpr, rng: random.Random, oracle: GroundTruthOracle) -> tuple[SExpr, bool]:
    f = copy.deepcopy(formula)
    args = [a for atom in atom_lists(f) for a in atom[1:] if isinstance(a, str)]
    new: list[SExpr] = [invented_name(rng, oracle)] + ([rng.choice(args)] if args else [])
    ands = and_lists(f)
    if ands:
        rng.choice(ands).append(new)
        return f, True
    return ["and", f, new], True


def goal_wrong_arg_types(formula: SExpr, rng: random.Random, oracle: GroundTruthOracle) -> tuple[SExpr, bool]:
    f = copy.deepcopy(formula)
    candidates = [a for a in atom_lists(f) if _rotate(a[1:]) is not None]
    if not candidates:
        return formula, False
    atom = rng.choice(candidates)
    atom[1:] = _rotate(atom[1:]) or atom[1:]
    return f, True


def goal_redundant_variant(formula: SExpr, rng: random.Random, oracle: GroundTruthOracle) -> tuple[SExpr, bool]:
    f = copy.deepcopy(formula)
    ands = [a for a in and_lists(f) if len(a) > 1]
    if ands:
        target = rng.choice(ands)
        target.append(copy.deepcopy(rng.choice(target[1:])))
        return f, True
    return ["and", f, copy.deepcopy(f)], True


def goal_ambiguous_object(formula: SExpr, rng: random.Random, oracle: GroundTruthOracle) -> tuple[SExpr, bool]:
    return _replace_constant(formula, rng, oracle)


# -- plan sketches -------------------------------------------------------------------------------


def plan_wrong_arg_types(steps: Steps, rng: random.Random) -> tuple[Steps, bool]:
    idx = [i for i, (_, args) in enumerate(steps) if _rotate(args) is not None]
    if not idx:
        return steps, False
    i = rng.choice(idx)
    out = list(steps)
    out[i] = (steps[i][0], tuple(str(a) for a in (_rotate(steps[i][1]) or [])))
    return out, True


def plan_missing_step(steps: Steps, rng: random.Random) -> tuple[Steps, bool]:
    if len(steps) < 2:
        return steps, False
    i = rng.randrange(len(steps) - 1)  # never the final step
    return steps[:i] + steps[i + 1 :], True


def plan_redundant_step(steps: Steps, rng: random.Random) -> tuple[Steps, bool]:
    if not steps:
        return steps, False
    i = rng.randrange(len(steps))
    return steps[: i + 1] + [steps[i]] + steps[i + 1 :], True


# -- operators -----------------------------------------------------------------------------------


def _copy_op(op: OperatorAST) -> OperatorAST:
    return OperatorAST(op.name, list(op.params), copy.deepcopy(op.pre), copy.deepcopy(op.eff))


def op_invented_predicate(op: OperatorAST, rng: random.Random, oracle: GroundTruthOracle) -> tuple[OperatorAST, bool]:
    o = _copy_op(op)
    new: list[SExpr] = [invented_name(rng, oracle)]
    if o.params:
        new.append(rng.choice(o.params)[0])
    o.pre.append(new)
    return o, True


def op_wrong_arg_types(op: OperatorAST, rng: random.Random, oracle: GroundTruthOracle) -> tuple[OperatorAST, bool]:
    types = vocabulary_types(oracle)
    idx = [i for i, (_, t) in enumerate(op.params) if t is not None and any(x != t for x in types)]
    if not idx:
        return op, False
    o = _copy_op(op)
    i = rng.choice(idx)
    var, t = o.params[i]
    o.params[i] = (var, rng.choice([x for x in types if x != t]))
    return o, True


def op_missing_precondition(op: OperatorAST, rng: random.Random, oracle: GroundTruthOracle) -> tuple[OperatorAST, bool]:
    if not op.pre:
        return op, False
    o = _copy_op(op)
    del o.pre[rng.randrange(len(o.pre))]
    return o, True


def op_wrong_tool_or_station(op: OperatorAST, rng: random.Random, oracle: GroundTruthOracle) -> tuple[OperatorAST, bool]:
    body: SExpr = ["and", *op.pre, "|", *op.eff]  # "|" separates the two parts
    new, applied = _replace_constant(body, rng, oracle)
    if not applied:
        return op, False
    assert isinstance(new, list)
    sep = new.index("|")
    o = _copy_op(op)
    o.pre, o.eff = list(new[1:sep]), list(new[sep + 1 :])
    return o, True


def op_redundant_variant(op: OperatorAST, rng: random.Random, oracle: GroundTruthOracle) -> tuple[OperatorAST, bool]:
    suffix = rng.choice(("1", "2", "0"))
    mapping = {v: f"{v}{suffix}" for v, _ in op.params}
    o = OperatorAST(
        op.name,
        [(mapping[v], t) for v, t in op.params],
        [substitute(a, mapping) for a in op.pre],
        [substitute(a, mapping) for a in op.eff],
    )
    if o.pre:
        o.pre.append(copy.deepcopy(rng.choice(o.pre)))
    return o, True


def hallucinated_operator(name: str, rng: random.Random, oracle: GroundTruthOracle | None) -> OperatorAST:
    """A plausible but made-up definition for a name the ground truth does not have."""
    preds = sorted(oracle.predicates().items()) if oracle is not None else []
    op = OperatorAST(name)
    if not preds:
        return op
    chosen = rng.sample(preds, k=min(2, len(preds)))
    counter = 0

    def atom(pred: str, types: Sequence[str]) -> list[SExpr]:
        nonlocal counter
        out: list[SExpr] = [pred]
        for t in types:
            counter += 1
            var = f"?{t.replace('-', '') or 'x'}{counter}"
            op.params.append((var, t))
            out.append(var)
        return out

    op.pre.append(atom(*chosen[0]))
    op.eff.append(atom(*chosen[-1]))
    if len(chosen) > 1:
        op.eff.append(["not", copy.deepcopy(op.pre[0])])
    return op


def truncate(text: str, rng: random.Random) -> tuple[str, bool]:
    if len(text) < 4:
        return text, False
    cut = max(1, int(len(text) * rng.uniform(0.3, 0.9)))
    return text[:cut], True


def apply_modes(
    fns: Mapping[str, Callable[..., tuple[T, bool]]], value: T, wanted: Iterable[str], rng: random.Random, *args,
) -> tuple[T, list[str]]:
    """Apply, in ``wanted``'s order, each wanted mode that has a function in ``fns``:
    ``value, ok = fns[mode](value, rng, *args)``. Returns the value and the modes that changed it."""
    applied: list[str] = []
    for mode in wanted:
        if mode in fns:
            value, ok = fns[mode](value, rng, *args)
            if ok:
                applied.append(mode)
    return value, applied


def truncate_if_wanted(text: str, wanted: Iterable[str], rng: random.Random) -> tuple[str, str, tuple[str, ...]]:
    """The ``truncated`` mode, applied last: (text, finish reason, ``("truncated",)`` if it cut the
    text else ``()``). Draws from ``rng`` only when the mode is wanted."""
    if "truncated" in wanted:
        text, ok = truncate(text, rng)
        if ok:
            return text, "length", ("truncated",)
    return text, "stop", ()
