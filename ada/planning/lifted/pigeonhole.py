"""Pigeonhole pruning: an operator whose pairwise-different variables outnumber their objects.

PDDL problems never create objects, so an operator that needs ``k`` pairwise different objects
(``(not (= ?a ?b))`` for every pair, as injective parameter semantics compiles them) from a set of
fewer than ``k`` objects has no instance at all. The delete relaxation cannot see this — it lets
one object sit in two inventory slots at once — so without the check a goal that only such an
operator achieves is relaxed-reachable, and the search exhausts the real state space before it can
say "unsolvable". Typical case: an LLM-written ``craft-sword`` that asks for four different
inventory slots in a problem with three.

A variable's domain is the objects of its types, narrowed by its *static* unary preconditions: a
positive literal whose only variable it is (e.g. ``(object-of-type ?x Wood)``) and that no
operator's add effect can unify with holds exactly for the objects the initial state names — two
different woods cannot come from a problem with one wood and no way to make more.

The test is sound: a clique of mutually different variables whose domains all lie inside a set
``D`` needs ``|D|`` at least the clique's size. Cliques are found greedily (a lower bound on the
largest), so the test never prunes an operator that has an instance.
"""

from __future__ import annotations

from typing import Mapping

from ada.core.formula import is_variable
from ada.planning.lifted.normalize import NormalOperator, NormalTask, Tup
from ada.planning.lifted.relevance import may_unify

Adds = Mapping[str, tuple[Tup, ...]]  # predicate -> every operator's add effects of it


def _adds_by_predicate(task: NormalTask) -> dict[str, tuple[Tup, ...]]:
    out: dict[str, list[Tup]] = {}
    for o in task.operators:
        for e in o.add:
            out.setdefault(e[0], []).append(e)
    return {k: tuple(v) for k, v in out.items()}


def _any_constant(_const: str, _types: tuple[str, ...]) -> bool:
    return True


def _may_add(pattern: Tup, adds: Adds, memo: dict) -> bool:
    """Whether an add effect may make an instance of ``pattern`` (constants must match; types are
    not consulted). ``memo`` caches the answer by the pattern's shape (predicate and constants by
    position: all the answer depends on)."""
    shape = tuple(None if is_variable(a) else a for a in pattern)
    r = memo.get(shape)
    if r is None:
        r = memo[shape] = any(may_unify(e, {}, pattern, {}, _any_constant) for e in adds.get(pattern[0], ()))
    return r


def _domain(op: NormalOperator, i: int, task: NormalTask, adds: Adds, memo: dict) -> frozenset[str]:
    var = op.variables[i]
    dom = set(task.objects_of_types(op.var_types[i]))
    for lit in op.pos:
        args = lit[1:]
        if var not in args or any(is_variable(a) and a != var for a in args):
            continue
        if _may_add(lit, adds, memo):
            continue
        dom = {o for o in dom if (lit[0], *(o if a == var else a for a in args)) in task.init}
    return frozenset(dom)


def never_applicable(op: NormalOperator, task: NormalTask, adds: Adds | None = None, memo: dict | None = None) -> bool:
    """Whether ``op``'s inequalities between variables cannot all hold in ``task``'s objects
    (``adds``: :func:`_adds_by_predicate` of the task, ``memo``: a dict shared by calls on it)."""
    if not op.neq:
        return False
    index = {v: i for i, v in enumerate(op.variables)}
    differ: set[tuple[int, int]] = set()
    for a, b in op.neq:
        if a in index and b in index and a != b:
            i, j = index[a], index[b]
            differ.add((i, j))
            differ.add((j, i))
    if not differ:
        return False
    if adds is None:
        adds = _adds_by_predicate(task)
    if memo is None:
        memo = {}
    constrained = sorted({i for i, _ in differ})
    domains = {i: _domain(op, i, task, adds, memo) for i in constrained}
    for d in sorted({domains[i] for i in constrained}, key=lambda s: (len(s), sorted(s))):
        inside = [i for i in constrained if domains[i] <= d]
        if len(inside) <= len(d):
            continue
        clique: list[int] = []
        # greedy clique, most-constrained variables first (deterministic order)
        for i in sorted(inside, key=lambda i: (-sum((i, j) in differ for j in inside), i)):
            if all((i, j) in differ for j in clique):
                clique.append(i)
        if len(clique) > len(d):
            return True
    return False


def prune_never_applicable(task: NormalTask) -> NormalTask:
    """``task`` without the operators :func:`never_applicable` proves dead (goal operators included)."""
    adds = _adds_by_predicate(task)
    memo: dict = {}
    kept = tuple(o for o in task.operators if not never_applicable(o, task, adds, memo))
    if len(kept) == len(task.operators):
        return task
    return NormalTask(kept, task.objects, task.init, task.is_subtype, task._typed)
