"""Negative preconditions as positive *complement atoms*, so the relaxation can see them.

The delete relaxation behind grounding and the heuristic (``grounding.py``, ``heuristic.py``)
ignores negative literals: it cannot see that ``(not (holdsAny ?a))`` — an ALFRED pick-up's empty
hand — must be *achieved*, by putting the held object down. After heating or slicing first, the
search then sits on a plateau where every state looks one step from the goal, and exhausts its
budget on goals Fast Downward solves at once (docs/planner.md, "Weak spots").

The compilation is the one Fast Downward's translator makes. For each fluent predicate ``P`` that
occurs negated in a precondition or the goal, a fresh predicate ``__not__P`` stands for "``P`` is
false":

* a negative literal ``(not (P t..))`` becomes the positive literal ``(__not__P t..)``;
* an effect adding ``(P t..)`` also deletes ``(__not__P t..)``; one deleting it also adds it;
* the initial state gets ``(__not__P c..)`` for every ground instance that a rewritten literal can
  match (its variables' typed objects) and that is false initially.

The task is equivalent: the state's complement atoms are exactly the false ``P`` atoms (for the
instances a precondition can ask about), so the same plans apply. The one subtlety is an action
that both adds and deletes the same atom: the planner's delete-then-add semantics keeps the atom
true, so its complement must end *false* — for complement atoms a delete wins over an add.
``SuccessorGenerator`` applies that rule through ``complement_mask``; the relaxation, which ignores
deletes, only over-approximates (an extra reachable complement atom), which keeps every
unreachability claim sound.

Static predicates (no effect changes them) keep their negative literals: grounding folds them
exactly. A predicate whose complement would need more than ``MAX_COMPLEMENT_ATOMS`` initial atoms
keeps its negative literals too (the relaxation is then weaker, never wrong).
"""

from __future__ import annotations

import itertools
from dataclasses import replace

from ada.core.formula import is_variable
from ada.planning.lifted.normalize import NormalOperator, NormalTask, Tup

PREFIX = "__not__"
"""Complement predicates are ``__not__`` + the predicate (``__``-names are the planner's own, like
``normalize.GOAL_PREDICATE``; a PDDL name cannot start with ``_``)."""

MAX_COMPLEMENT_ATOMS = 200_000
"""Per predicate: more initial complement atoms than this and the predicate stays negated (a bound
on the compilation's memory; ALFRED's ``holdsAny`` needs one per agent)."""


def is_complement(predicate: str) -> bool:
    return predicate.startswith(PREFIX)


def _domains(lit: Tup, op: NormalOperator, task: NormalTask) -> list:
    """Per argument of ``lit`` (a literal of ``op``), the objects it may name: its variable's typed
    objects, or the constant itself."""
    types = dict(zip(op.variables, op.var_types))
    return [task.objects_of_types(types.get(t, ())) if is_variable(t) else (t,) for t in lit[1:]]


def _instances(lit: Tup, op: NormalOperator, task: NormalTask) -> itertools.product:
    return itertools.product(*_domains(lit, op, task))


def _count(lit: Tup, op: NormalOperator, task: NormalTask) -> int:
    n = 1
    for d in _domains(lit, op, task):
        n *= len(d)
    return n


def compile_negative_preconditions(task: NormalTask) -> NormalTask:
    """The equivalent task whose fluent negative literals are positive complement atoms."""
    fluent = {e[0] for o in task.operators for e in (*o.add, *o.delete)}
    negated: dict[str, list[tuple[Tup, NormalOperator]]] = {}
    for o in task.operators:
        for lit in o.neg:
            if lit[0] in fluent:
                negated.setdefault(lit[0], []).append((lit, o))
    if not negated:
        return task
    chosen: set[str] = set()
    init = set(task.init)
    for pred in sorted(negated):
        if sum(_count(lit, o, task) for lit, o in negated[pred]) > MAX_COMPLEMENT_ATOMS:
            continue
        chosen.add(pred)
        for lit, o in negated[pred]:
            for args in _instances(lit, o, task):
                atom = (pred, *args)
                if atom not in task.init:
                    init.add((PREFIX + pred, *args))
    if not chosen:
        return task

    def rewrite(o: NormalOperator) -> NormalOperator:
        moved = tuple((PREFIX + lit[0], *lit[1:]) for lit in o.neg if lit[0] in chosen)
        if not moved and not any(e[0] in chosen for e in (*o.add, *o.delete)):
            return o
        add = o.add + tuple((PREFIX + e[0], *e[1:]) for e in o.delete if e[0] in chosen)
        delete = o.delete + tuple((PREFIX + e[0], *e[1:]) for e in o.add if e[0] in chosen)
        return replace(o, pos=tuple(dict.fromkeys(o.pos + moved)),
                       neg=tuple(lit for lit in o.neg if lit[0] not in chosen),
                       add=tuple(dict.fromkeys(add)), delete=tuple(dict.fromkeys(delete)))

    return NormalTask(tuple(rewrite(o) for o in task.operators), task.objects, frozenset(init),
                      task.is_subtype)
