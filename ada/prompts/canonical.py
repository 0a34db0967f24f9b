"""Canonical forms: two operator definitions (or goals) equal up to variable renaming and the order
of parameters, conjuncts and effects get the same canonical form.

Operators: parameters are ordered by colour refinement (1-WL) over the literals that use them,
ties between non-interchangeable parameters are settled by trying every order of the tied
parameters (when there are at most ``MAX_TIE_ORDERS`` orders; beyond that the declared order breaks
the tie, so very symmetric operators may — rarely — get two forms). Parameters become ``?p0..``,
quantified variables ``?q0..``; conjunctions and disjunctions are flattened, sorted and
de-duplicated; effects are sorted and de-duplicated. The operator's name is kept (it is not part of
:func:`definition_key`).
"""

from __future__ import annotations

import itertools
import math
from typing import Iterator

from ada.core import And, Atom, Exists, Forall, Formula, Not, Operator, Or, Param, is_variable

MAX_TIE_ORDERS = 720


# --------------------------------------------------------------------------- formulas


def _sort_key(f: Formula) -> str:
    return f.to_pddl()


def normalize_formula(f: Formula) -> Formula:
    """Flatten nested and/or, sort and de-duplicate their arguments (bound names untouched)."""
    if isinstance(f, Atom):
        return f
    if isinstance(f, Not):
        return Not(normalize_formula(f.arg))
    if isinstance(f, (And, Or)):
        kind = type(f)
        flat: list[Formula] = []
        for a in f.args:
            a = normalize_formula(a)
            if isinstance(a, kind):
                flat.extend(a.args)
            else:
                flat.append(a)
        uniq = {_sort_key(a): a for a in flat}
        args = tuple(uniq[k] for k in sorted(uniq))
        if len(args) == 1:
            return args[0]
        return kind(args)
    if isinstance(f, (Exists, Forall)):
        return type(f)(tuple(sorted(f.variables)), normalize_formula(f.body))
    raise TypeError(f"not a formula: {f!r}")


def _rename_bound(f: Formula, binding: dict[str, str], counter: Iterator[int], prefix: str) -> Formula:
    """Rename quantified variables in order of appearance in the (already sorted) formula."""
    if isinstance(f, Atom):
        return f.substitute(binding)
    if isinstance(f, Not):
        return Not(_rename_bound(f.arg, binding, counter, prefix))
    if isinstance(f, (And, Or)):
        return type(f)(tuple(_rename_bound(a, binding, counter, prefix) for a in f.args))
    if isinstance(f, (Exists, Forall)):
        inner = dict(binding)
        new_vars = []
        for v in f.variables:
            name = f"{prefix}{next(counter)}"
            inner[v.name] = name
            new_vars.append(Param(name, v.type))
        return type(f)(tuple(new_vars), _rename_bound(f.body, inner, counter, prefix))
    raise TypeError(f"not a formula: {f!r}")


def _anonymize_bound(f: Formula) -> Formula:
    return _rename_bound(f, {}, itertools.repeat(0), "?_")


def canonical_formula(f: Formula, prefix: str = "?q") -> Formula:
    """Sorted, flattened, de-duplicated; quantified variables renamed ``?q0..`` in a name-free order."""
    # order and/or arguments by their print with every bound variable anonymised (so names do not
    # steer the order), rename bound variables in that order, then sort again with the final names
    shaped = _order_by_shape(normalize_formula(f))
    renamed = _rename_bound(shaped, {}, itertools.count(), prefix)
    return normalize_formula(renamed)


def _order_by_shape(f: Formula) -> Formula:
    """Reorder and/or arguments by their bound-name-free print, recursively."""
    if isinstance(f, Atom):
        return f
    if isinstance(f, Not):
        return Not(_order_by_shape(f.arg))
    if isinstance(f, (And, Or)):
        args = [_order_by_shape(a) for a in f.args]
        args.sort(key=lambda a: (_sort_key(_anonymize_bound(a)), _sort_key(a)))
        return type(f)(tuple(args))
    if isinstance(f, (Exists, Forall)):
        return type(f)(f.variables, _order_by_shape(f.body))
    raise TypeError(f"not a formula: {f!r}")


def formula_key(f: Formula) -> str:
    """A string equal for goals equal up to bound-variable renaming and conjunct order."""
    return canonical_formula(f).to_pddl()


# --------------------------------------------------------------------------- operators


def _atom_uses(op: Operator) -> list[tuple[str, Atom]]:
    """(section, atom) for every atom of the operator; section tags where and how it occurs."""
    out: list[tuple[str, Atom]] = []

    def walk(f: Formula, tag: str) -> None:
        if isinstance(f, Atom):
            out.append((tag, f))
        elif isinstance(f, Not):
            walk(f.arg, tag + "~")
        elif isinstance(f, And):
            for a in f.args:
                walk(a, tag)
        elif isinstance(f, Or):
            for a in f.args:
                walk(a, tag + "|")
        elif isinstance(f, (Exists, Forall)):
            walk(_anonymize_bound(f), tag + "Q")
    walk(op.precondition, "pre")
    for e in op.effects:
        out.append(("add" if e.positive else "del", e.atom))
    return out


def _parameter_order(op: Operator) -> list[str]:
    names = [p.name for p in op.parameters]
    for _, atom in _atom_uses(op):
        for a in atom.args:
            if is_variable(a) and a not in names and not a.startswith("?_"):
                names.append(a)
    types = {p.name: p.type for p in op.parameters}
    uses = _atom_uses(op)
    colour: dict[str, str] = {n: types.get(n, "") for n in names}
    for _ in range(len(names) + 1):
        new: dict[str, str] = {}
        for n in names:
            sig = []
            for tag, atom in uses:
                for pos, a in enumerate(atom.args):
                    if a == n:
                        pattern = tuple(
                            ("*" if b == n else colour[b]) if b in colour else "=" + b for b in atom.args
                        )
                        sig.append(repr((tag, atom.predicate, pos, pattern)))
            new[n] = repr((colour[n], sorted(sig)))
        # compress to small ranks so colours stay short
        ranks = {c: str(i) for i, c in enumerate(sorted(set(new.values())))}
        new = {n: ranks[new[n]] for n in names}
        if len(set(new.values())) == len(set(colour.values())) and _same_partition(new, colour):
            colour = new
            break
        colour = new
    groups: dict[str, list[str]] = {}
    for n in names:
        groups.setdefault(colour[n], []).append(n)
    ordered_groups = [groups[c] for c in sorted(groups, key=int)]
    n_orders = math.prod(math.factorial(len(g)) for g in ordered_groups)
    if n_orders == 1 or n_orders > MAX_TIE_ORDERS:
        return [n for g in ordered_groups for n in g]
    best: tuple[str, list[str]] | None = None
    for combo in itertools.product(*(itertools.permutations(g) for g in ordered_groups)):
        order = [n for g in combo for n in g]
        text = _render_with_order(op, order).to_pddl()
        if best is None or text < best[0]:
            best = (text, order)
    assert best is not None
    return best[1]


def _same_partition(a: dict[str, str], b: dict[str, str]) -> bool:
    keys = list(a)
    return all((a[x] == a[y]) == (b[x] == b[y]) for x, y in itertools.combinations(keys, 2))


def _render_with_order(op: Operator, order: list[str]) -> Operator:
    binding = {n: f"?p{i}" for i, n in enumerate(order)}
    types = {p.name: p.type for p in op.parameters}
    params = tuple(Param(binding[n], types.get(n, "object")) for n in order)
    pre = canonical_formula(op.precondition.substitute(binding))
    effects = tuple(sorted({e.substitute(binding) for e in op.effects}, key=lambda l: (l.atom, not l.positive)))
    return Operator(op.name, params, pre, effects)


def canonical_operator(op: Operator) -> Operator:
    """``op`` with parameters ``?p0..`` in canonical order, sorted conjuncts and effects (name kept)."""
    return _render_with_order(op, _parameter_order(op))


def definition_key(op: Operator) -> str:
    """Equal for definitions equal up to parameter renaming/order (the operator name is ignored)."""
    return canonical_operator(op.renamed("_")).to_pddl()


def same_definition(a: Operator, b: Operator) -> bool:
    return definition_key(a) == definition_key(b)


def distinct_definitions(ops: list[Operator] | tuple[Operator, ...]) -> tuple[Operator, ...]:
    """The first operator of each class of equal definitions, in input order."""
    seen: set[str] = set()
    out: list[Operator] = []
    for op in ops:
        k = definition_key(op)
        if k not in seen:
            seen.add(k)
            out.append(op)
    return tuple(out)
