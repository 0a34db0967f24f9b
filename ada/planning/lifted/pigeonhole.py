"""Pigeonhole pruning: an operator whose pairwise-different variables outnumber their objects.

PDDL problems never create objects, so an operator that needs ``k`` pairwise different objects
(``(not (= ?a ?b))`` for every pair, as injective parameter semantics compiles them) from a set of
fewer than ``k`` objects has no instance at all. The delete relaxation cannot see this — it lets
one object sit in two inventory slots at once — so without the check a goal that only such an
operator achieves is relaxed-reachable, and the search exhausts the real state space before it can
say "unsolvable". Typical case: an LLM-written ``craft-sword`` that asks for four different
inventory slots in a problem with three.

The test is sound: a clique of mutually different variables whose domains all lie inside a set
``D`` needs ``|D|`` at least the clique's size. Cliques are found greedily (a lower bound on the
largest), so the test never prunes an operator that has an instance.
"""

from __future__ import annotations

from ada.planning.lifted.normalize import NormalOperator, NormalTask


def never_applicable(op: NormalOperator, task: NormalTask) -> bool:
    """Whether ``op``'s inequalities between variables cannot all hold in ``task``'s objects."""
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
    domains = [frozenset(task.objects_of_types(ts)) for ts in op.var_types]
    constrained = sorted({i for i, _ in differ})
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
    kept = tuple(o for o in task.operators if not never_applicable(o, task))
    if len(kept) == len(task.operators):
        return task
    return NormalTask(kept, task.objects, task.init, task.is_subtype)
