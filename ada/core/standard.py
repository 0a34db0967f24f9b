"""Meaning-preserving rewrites that make the PDDL ada writes (``Domain.to_pddl``, ``Problem.to_pddl``)
standard, so that tarski and unified-planning read it (``docs/pddl.md``).

Only forms the strict readers reject are rewritten; everything else prints exactly as before:

* ``(or F)`` -> ``F`` and ``(or)`` -> ``(not (and))`` (tarski wants at least two disjuncts);
* a quantifier without variables -> its body (neither reader accepts ``(exists () F)``);
* a quantified variable that re-binds an enclosing one (an operator parameter or an outer
  quantifier's variable) or an earlier one of its own list, compared case-insensitively as PDDL
  names are, is renamed to a fresh ``?v_1`` (tarski rejects both); of a name listed twice, the
  earlier one becomes a fresh unused variable (the body means the later one, as ``holds`` reads it);
* ``:types`` lists the subtypes first, each after its declared parent (tarski rejects
  ``truck - vehicle`` before ``vehicle - physobj``), then the root types, untyped: a root written
  before a ``- parent`` group would read as a subtype of that parent (``a b - a`` makes ``a`` a
  subtype of itself). Vocabularies of root types only (Mini Minecraft, ALFRED) print as before.

``Operator.to_pddl`` and ``Formula.to_pddl`` are left alone: their text feeds prompts and records.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Iterable, Sequence

from ada.core.formula import And, Atom, Exists, Forall, Formula, Not, Or, Param

if TYPE_CHECKING:
    from ada.core.domain import TypeDecl


def _names(f: Formula, out: set[str]) -> None:
    """Every variable name (free or bound) in ``f``, as written."""
    if isinstance(f, Atom):
        out.update(a for a in f.args if a.startswith("?"))
    elif isinstance(f, Not):
        _names(f.arg, out)
    elif isinstance(f, (And, Or)):
        for a in f.args:
            _names(a, out)
    elif isinstance(f, (Exists, Forall)):
        out.update(v.name for v in f.variables)
        _names(f.body, out)


def _fresh(name: str, taken: set[str]) -> str:
    k = 1
    while f"{name}_{k}".lower() in taken:
        k += 1
    return f"{name}_{k}"


def standard_formula(f: Formula, bound: Iterable[str] = ()) -> Formula:
    """``f`` with the rewrites of this module; ``bound``: the variables in scope (operator parameters).
    A formula that needs none is returned as the same object."""
    return _std(f, frozenset(b.lower() for b in bound))


def _std(f: Formula, bound: frozenset[str]) -> Formula:
    if isinstance(f, Atom):
        return f
    if isinstance(f, Not):
        arg = _std(f.arg, bound)
        return f if arg is f.arg else Not(arg)
    if isinstance(f, And):
        args = tuple(_std(a, bound) for a in f.args)
        return f if all(a is b for a, b in zip(args, f.args)) else And(args)
    if isinstance(f, Or):
        args = tuple(_std(a, bound) for a in f.args)
        if not args:
            return Not(And(()))
        if len(args) == 1:
            return args[0]
        return f if all(a is b for a, b in zip(args, f.args)) else Or(args)
    if isinstance(f, (Exists, Forall)):
        if not f.variables:
            return _std(f.body, bound)
        written: set[str] = set()
        _names(f.body, written)
        taken = set(bound) | {n.lower() for n in written} | {v.name.lower() for v in f.variables}
        variables: list[Param] = []
        kept: set[str] = set()
        renames: dict[str, str] = {}
        for i, v in enumerate(f.variables):
            if any(w.name == v.name for w in f.variables[i + 1:]):
                # bound again later in the list: the body means the later one (as ada evaluates
                # quantifiers), this one only asks its type to be non-empty; keep it, unused
                new = _fresh(v.name, taken)
                taken.add(new.lower())
                kept.add(new.lower())
                variables.append(Param(new, v.type))
                continue
            low = v.name.lower()
            if low in bound or low in kept:  # core names are case-sensitive, PDDL's are not
                new = _fresh(v.name, taken)
                taken.add(new.lower())
                renames[v.name] = new
                v = Param(new, v.type)
            kept.add(v.name.lower())
            variables.append(v)
        body = f.body.substitute(renames) if renames else f.body
        inner = bound | {v.name.lower() for v in variables}
        new_body = _std(body, inner)
        if new_body is f.body and tuple(variables) == f.variables:
            return f
        return type(f)(tuple(variables), new_body)
    raise TypeError(f"not a formula: {f!r}")


def parents_first(types: Sequence[TypeDecl]) -> tuple[TypeDecl, ...]:
    """``types`` in declared order, except that a declared parent is moved before its first child
    (cycle-safe; a type declared twice stays declared twice). Already ordered: returned unchanged."""
    first = {}
    for i, t in enumerate(types):
        first.setdefault(t.name, i)
    out: list[TypeDecl] = []
    done: set[int] = set()

    def visit(i: int, path: frozenset[int]) -> None:
        if i in done or i in path:
            return
        parent = types[i].parent
        if parent is not None and parent in first:
            visit(first[parent], path | {i})
        if i not in done:
            done.add(i)
            out.append(types[i])

    for i in range(len(types)):
        visit(i, frozenset())
    return tuple(out)


def standard_types(types: Sequence[TypeDecl]) -> tuple[TypeDecl, ...]:
    """The order ``:types`` is written in: subtypes (``parents_first``), then root types (declared order)."""
    return parents_first([t for t in types if t.parent is not None]) + tuple(t for t in types if t.parent is None)
