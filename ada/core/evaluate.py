"""Evaluate a formula on a set of true atoms (closed world), with typed quantifiers."""

from __future__ import annotations

from typing import Mapping

from ada.core.formula import And, Atom, Exists, Forall, Formula, Not, Or


def holds(
    formula: Formula,
    atoms: frozenset[Atom] | set[Atom],
    objects: Mapping[str, str] | None = None,
    is_subtype=None,
) -> bool:
    """True if ``formula`` holds in the closed-world state ``atoms``.

    ``objects`` maps object names to types; quantified variables range over objects whose type is
    the variable's type (or a subtype, when ``is_subtype(sub, sup)`` is given). ``(= a b)`` is equality.
    """
    objects = objects or {}
    sub = is_subtype or (lambda a, b: a == b or b == "object" and False)

    def of_type(t: str) -> list[str]:
        return [o for o, ot in objects.items() if ot == t or sub(ot, t)]

    def ev(f: Formula, binding: dict[str, str]) -> bool:
        if isinstance(f, Atom):
            g = f.substitute(binding) if binding else f
            if g.predicate == "=" and len(g.args) == 2:
                return g.args[0] == g.args[1]
            return g in atoms
        if isinstance(f, Not):
            return not ev(f.arg, binding)
        if isinstance(f, And):
            return all(ev(a, binding) for a in f.args)
        if isinstance(f, Or):
            return any(ev(a, binding) for a in f.args)
        if isinstance(f, (Exists, Forall)):
            return quant(f, 0, binding)
        raise TypeError(f"not a formula: {f!r}")

    def quant(f: Exists | Forall, i: int, binding: dict[str, str]) -> bool:
        if i == len(f.variables):
            return ev(f.body, binding)
        v = f.variables[i]
        results = (quant(f, i + 1, {**binding, v.name: o}) for o in of_type(v.type))
        return any(results) if isinstance(f, Exists) else all(results)

    return ev(formula, {})
