"""Evaluate a formula on a set of true atoms (closed world), with typed quantifiers."""

from __future__ import annotations

from typing import Mapping

from ada.core.formula import And, Atom, Exists, Forall, Formula, Not, Or, free_variables


def holds(
    formula: Formula,
    atoms: frozenset[Atom] | set[Atom],
    objects: Mapping[str, str] | None = None,
    is_subtype=None,
) -> bool:
    """True if ``formula`` holds in the closed-world state ``atoms``.

    ``objects`` maps object names to types; quantified variables range over objects whose type is
    the variable's type (or a subtype, when ``is_subtype(sub, sup)`` is given). ``(= a b)`` is equality.

    An existential over a conjunction checks each conjunct as soon as its variables are bound (a
    branch stops at the first false one), and the objects of each type are listed once per call:
    the same truth value as binding every variable first, without trying every combination of a
    large scene's objects.
    """
    objects = objects or {}
    sub = is_subtype or (lambda a, b: a == b or b == "object" and False)
    typed: dict[str, list[str]] = {}
    schedules: dict[int, tuple[list[Formula], list[list[Formula]]]] = {}

    def of_type(t: str) -> list[str]:
        out = typed.get(t)
        if out is None:
            out = typed[t] = [o for o, ot in objects.items() if ot == t or sub(ot, t)]
        return out

    def schedule(f: Exists) -> tuple[list[Formula], list[list[Formula]]]:
        """The body's conjuncts by the index of the last of ``f``'s variables each one reads (the
        ones that read none first)."""
        s = schedules.get(id(f))
        if s is None:
            names = [v.name for v in f.variables]
            first: list[Formula] = []
            levels: list[list[Formula]] = [[] for _ in names]
            for c in f.body.args:
                fv = free_variables(c)
                last = max((j for j, n in enumerate(names) if n in fv), default=-1)
                (first if last < 0 else levels[last]).append(c)
            s = schedules[id(f)] = (first, levels)
        return s

    def exists_and(f: Exists, binding: dict[str, str]) -> bool:
        first, levels = schedule(f)
        if not all(ev(c, binding) for c in first):
            return False

        def bind(i: int, b: dict[str, str]) -> bool:
            if i == len(f.variables):
                return True
            v = f.variables[i]
            for o in of_type(v.type):
                nb = {**b, v.name: o}
                if all(ev(c, nb) for c in levels[i]) and bind(i + 1, nb):
                    return True
            return False

        return bind(0, binding)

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
        if isinstance(f, Exists) and isinstance(f.body, And):
            return exists_and(f, binding)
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
