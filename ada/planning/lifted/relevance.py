"""Operator-level relevance: keep the operators that can contribute to the goal.

Backward fixpoint over lifted literal patterns (predicate, constants, variable types): the goal
operators are relevant; an operator is relevant when one of its add effects may unify with a
positive precondition pattern of a relevant operator, or one of its delete effects with a negative
one. Removing the other operators preserves solvability: every plan stays a plan once their steps
are deleted (they can only make needed atoms true that are needed false, or false that are needed
true). See docs/planner.md.
"""

from __future__ import annotations

from ada.core.formula import is_variable
from ada.planning.lifted.normalize import NormalOperator, NormalTask, Tup


def _types_of(op: NormalOperator) -> dict[str, tuple[str, ...]]:
    return dict(zip(op.variables, op.var_types))


def may_unify(a: Tup, a_types: dict, b: Tup, b_types: dict, const_ok) -> bool:
    """Whether two atoms (with variables) may denote the same ground atom (over-approximation)."""
    if len(a) != len(b) or a[0] != b[0]:
        return False
    for x, y in zip(a[1:], b[1:]):
        vx, vy = is_variable(x), is_variable(y)
        if not vx and not vy:
            if x != y:
                return False
        elif vx and not vy:
            if not const_ok(y, a_types.get(x, ())):
                return False
        elif vy and not vx:
            if not const_ok(x, b_types.get(y, ())):
                return False
    return True


def constant_checker(task: NormalTask):
    declared = dict(task.objects)
    sub = task.is_subtype
    cache: dict[tuple[str, tuple[str, ...]], bool] = {}

    def ok(const: str, types: tuple[str, ...]) -> bool:
        key = (const, types)
        r = cache.get(key)
        if r is None:
            t = declared.get(const)
            r = t is not None and all(t == ty or sub(t, ty) for ty in types)  # type: ignore[operator]
            cache[key] = r
        return r

    return ok


def relevant_operators(task: NormalTask) -> tuple[NormalOperator, ...]:
    """The operators (goal operators included) that can contribute to reaching the goal, in order."""
    const_ok = constant_checker(task)
    ops = task.operators
    types = [_types_of(o) for o in ops]
    relevant = [o.is_goal for o in ops]
    pos: dict[str, list[tuple[Tup, dict]]] = {}
    neg: dict[str, list[tuple[Tup, dict]]] = {}

    def add_patterns(i: int) -> None:
        for lit in ops[i].pos:
            pos.setdefault(lit[0], []).append((lit, types[i]))
        for lit in ops[i].neg:
            neg.setdefault(lit[0], []).append((lit, types[i]))

    for i, r in enumerate(relevant):
        if r:
            add_patterns(i)
    changed = True
    while changed:
        changed = False
        for i, op in enumerate(ops):
            if relevant[i]:
                continue
            hit = any(
                may_unify(e, types[i], p, pt, const_ok) for e in op.add for p, pt in pos.get(e[0], ())
            ) or any(
                may_unify(e, types[i], p, pt, const_ok) for e in op.delete for p, pt in neg.get(e[0], ())
            )
            if hit:
                relevant[i] = True
                add_patterns(i)
                changed = True
    return tuple(o for o, r in zip(ops, relevant) if r)
