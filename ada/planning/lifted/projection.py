"""Unsolvability proofs by projection onto one object: the goal is unreachable in an abstraction.

The *projection of a task onto an object* ``o`` keeps only the ground atoms that name ``o`` (``o``
held in a slot, ``o`` at a tile, ``o`` of some type, ...): its states are the real states with every
other atom forgotten, and its actions are the real actions with every other atom dropped from their
preconditions and effects. Every real plan projects onto a path of the projection (each action's
projected precondition holds in the projected state, and its projected effects give the next one),
so **if no reachable state of the projection satisfies the goal's atoms about ``o``, no plan
exists** — a sound proof, for any STRIPS domain with negative preconditions and inequalities.

The projection is small whenever an object's own atoms are: an item of Mini Minecraft is one type,
in one place (a tile, a slot, or not yet existing as ``Hypothetical``), so its projection has at
most types x places states, where the delete relaxation (what the planner's heuristic and its
``h = inf`` test use) forgets every delete. It proves what relaxed reachability cannot: "hold o17
while o17 is still Hypothetical" is relaxed-reachable (both atoms are reachable, each on its own),
but no action makes o17 held without deleting ``(object-of-type o17 Hypothetical)``, and none makes
it Hypothetical again while keeping it held, so the pair never holds together.

How a goal operator (one disjunct of the goal, its variables existential) is refuted: by one of its
*terms* — an object it names, or one of its variables — such that for every object ``o`` the term
can denote, no projected instance of the goal operator with that term bound to ``o`` is applicable
in a reachable state of ``o``'s projection. The goal is proved unsolvable when every goal operator
is refuted.

Which real actions touch ``o``'s atoms: an operator instance whose parameters bound to ``o`` are the
set ``S`` (every nonempty set of type-compatible parameters that no inequality forbids to coincide,
and the empty set when the operator names ``o`` as a constant). Its other parameters that occur in
``o``-atoms are enumerated over their typed objects other than ``o``; atoms without ``o`` are
dropped. Nothing here depends on the clock: the work is counted (projected action instances built
plus projected states expanded) and bounded per object (``MAX_STATES``) and per call
(``MAX_WORK``); a projection that exceeds its bound proves nothing.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

from ada.core.formula import is_variable
from ada.planning.lifted.normalize import NormalOperator, NormalTask, Tup

MAX_STATES = 1024
"""States one object's projection may reach before it is given up (proves nothing)."""
MAX_WORK = 50_000
"""Work (projected schemas built, states expanded, bindings tried) of one call's proof attempt, in all:
about the cost of 50-100 evaluations of the search it may end (the Hypothetical proof of a
Compositional task takes 7,133)."""
MAX_SUBSETS = 512
"""Parameter sets ``S`` per operator considered before the projection is given up (2^9)."""


@dataclass(frozen=True, slots=True)
class Refutation:
    """Why the goal is unsolvable: per goal disjunct, the term whose projection refutes it."""

    terms: tuple[str, ...]
    objects: tuple[str, ...]  # the objects whose projections were used
    work: int

    def message(self) -> str:
        shown = ", ".join(self.objects[:4]) + (f" and {len(self.objects) - 4} more" if len(self.objects) > 4 else "")
        return f"goal is unreachable in the projection onto {shown} (proof work {self.work:,})"


class _GiveUp(Exception):
    pass


class _Unsure(Exception):
    pass


FEASIBILITY_STEPS = 2_000
"""Search steps one schema's feasibility check may take before it is taken as feasible."""


@dataclass(frozen=True, slots=True)
class _Schema:
    """One operator with the parameters ``S`` bound to the projected object ``o``, restricted to the
    atoms that name ``o``. Its other variables stay free: those in ``pos`` are bound by matching the
    (small) projected state, those only in effects are enumerated, the rest are forgotten."""

    pos: tuple[Tup, ...]
    neg: tuple[Tup, ...]
    add: tuple[Tup, ...]
    delete: tuple[Tup, ...]
    enumerate: tuple[tuple[str, tuple[str, ...]], ...]  # effect-only variables and their domains
    neq: tuple[tuple[str, str], ...]


class _Prover:
    def __init__(self, task: NormalTask, ops: tuple[NormalOperator, ...], max_work: int,
                 reachable: frozenset | None = None) -> None:
        self.task = task
        self.universe_by_pred: dict[tuple[str, int], list[Tup]] | None = None  # None: no feasibility check
        if reachable is not None:
            self.universe_by_pred = {}
            for a in sorted(reachable):
                self.universe_by_pred.setdefault((a[0], len(a)), []).append(a)
        self._by_arg: dict[tuple[str, int, int, str], list[Tup]] = {}
        self.ops = [op for op in ops if not op.is_goal]
        self.goal_ops = [op for op in ops if op.is_goal]
        self.declared = dict(task.objects)
        self.work = 0
        self.max_work = max_work
        self.reached: dict[str, tuple[tuple[frozenset, dict], ...] | None] = {}

    def _spend(self, n: int = 1) -> None:
        self.work += n
        if self.work > self.max_work:
            raise _GiveUp

    def _fits(self, op: NormalOperator, var: str, obj: str) -> bool:
        types = op.var_types[op.variables.index(var)]
        return obj in self.task.objects_of_types(types)

    # ------------------------------------------------------------------ projected schemas
    def schemas(self, op: NormalOperator, o: str, must: str | None = None) -> list[_Schema]:
        """``op`` projected onto ``o``, one schema per parameter set ``S`` bound to ``o`` (with
        variable ``must`` in ``S``, if given); the schemas that touch no ``o``-atom are left out
        (they are no-ops of the projection), except for goal operators."""
        compatible = [v for v in op.variables if self._fits(op, v, o)]
        neq = {frozenset(p) for p in op.neq if is_variable(p[0]) and is_variable(p[1])}
        neq_const = {(a if is_variable(a) else b): (b if is_variable(a) else a)
                     for a, b in op.neq if is_variable(a) != is_variable(b)}
        names_o = any(o in atom[1:] for atom in (*op.pos, *op.neg, *op.add, *op.delete))
        subsets: list[tuple[str, ...]] = [()] if (names_o and must is None) else []
        n = 0
        for k in range(1, len(compatible) + 1):
            for sub in itertools.combinations(compatible, k):
                n += 1
                if n > MAX_SUBSETS:
                    raise _GiveUp
                if must is not None and must not in sub:
                    continue
                if any(frozenset(p) in neq for p in itertools.combinations(sub, 2)):
                    continue
                if any(neq_const.get(v) == o for v in sub):
                    continue
                subsets.append(sub)
        out: list[_Schema] = []
        for sub in subsets:
            self._spend()
            sch = self._schema(op, o, frozenset(sub))
            if sch is not None:
                out.append(sch)
        return out

    def _schema(self, op: NormalOperator, o: str, s: frozenset) -> _Schema | None:
        def bound(atom: Tup) -> Tup:
            return (atom[0], *(o if t in s else t for t in atom[1:]))

        pos, neg, add, delete = ([b for b in map(bound, atoms) if o in b[1:]]
                                 for atoms in (op.pos, op.neg, op.add, op.delete))
        if not add and not delete and not op.is_goal:
            return None
        in_pos = {t for a in pos for t in a[1:] if is_variable(t)}
        effect_only = sorted({t for a in (*add, *delete) for t in a[1:] if is_variable(t)} - in_pos,
                             key=op.variables.index)
        domains = tuple((v, tuple(x for x in self.task.objects_of_types(op.var_types[op.variables.index(v)])
                                  if x != o)) for v in effect_only)
        if any(not d for _, d in domains):
            return None  # an effect variable with no object to take: no real instance
        neq = tuple((o if a in s else a, o if b in s else b) for a, b in op.neq)
        if self.universe_by_pred is not None and not self._feasible(op, o, s, neq):
            return None
        return _Schema(tuple(pos), tuple(neg), tuple(add), tuple(delete), domains, neq)

    def _feasible(self, op: NormalOperator, o: str, s: frozenset, neq: tuple[tuple[str, str], ...]) -> bool:
        """Whether some binding of all of ``op``'s variables (those in ``s`` to ``o``, the others to
        other objects of their types) makes every positive precondition a relaxed-reachable atom and
        respects the inequalities — a real instance needs both. Unsure (over its work bound): True."""
        pos = [(a[0], *(o if t in s else t for t in a[1:])) for a in op.pos]
        # most constrained first: the atoms with the fewest free variables
        pos.sort(key=lambda a: sum(1 for t in a[1:] if is_variable(t)))
        allowed = {v: set(self.task.objects_of_types(ts)) - {o}
                   for v, ts in zip(op.variables, op.var_types) if v not in s}
        steps = [0]

        def search(i: int, b: dict[str, str]) -> bool:
            steps[0] += 1
            if steps[0] > FEASIBILITY_STEPS:
                raise _Unsure
            if i == len(pos):
                return True
            atom = pos[i]
            for cand in self._candidates(atom, b):
                e = _unify(atom, cand, b)
                if e is None or any(v in allowed and x not in allowed[v] for v, x in e.items() if v not in b):
                    continue
                if any(_bound_pair(x, y, e) for x, y in neq):
                    continue
                if search(i + 1, e):
                    return True
            return False

        try:
            ok = search(0, {})
        except _Unsure:
            ok = True
        self._spend(steps[0])
        return ok

    def _candidates(self, atom: Tup, b: dict[str, str]) -> list[Tup]:
        """The reachable atoms ``atom`` may unify with under ``b``: those agreeing on its first known
        argument (an index, kept in the universe's order — the same candidates that unify, in the
        same order, as scanning all of them)."""
        key = (atom[0], len(atom))
        for j, t in enumerate(atom[1:], 1):
            value = b.get(t) if is_variable(t) else t
            if value is None:
                continue
            hit = self._by_arg.get((*key, j, value))
            if hit is None:
                index: dict[str, list[Tup]] = {}
                for a in self.universe_by_pred.get(key, ()):
                    index.setdefault(a[j], []).append(a)
                for v, atoms in index.items():
                    self._by_arg[(*key, j, v)] = atoms
                hit = self._by_arg.setdefault((*key, j, value), [])
            return hit
        return self.universe_by_pred.get(key, [])

    def matches(self, sch: _Schema, state: frozenset, by_pred: dict) -> list[dict[str, str]]:
        """Bindings of the schema's free variables under which it applies in ``state``:
        ``pos`` matched against the state's atoms, effect-only variables enumerated. Negative
        atoms and inequalities are checked where their variables are bound (elsewhere the check is
        skipped: more transitions, still an over-approximation, so still sound)."""
        bindings: list[dict[str, str]] = [{}]
        for atom in sch.pos:
            nxt = []
            for b in bindings:
                for cand in by_pred.get((atom[0], len(atom)), ()):
                    e = _unify(atom, cand, b)
                    if e is not None:
                        nxt.append(e)
            bindings = nxt
            if not bindings:
                return []
        for v, dom in sch.enumerate:
            bindings = [{**b, v: x} for b in bindings for x in dom]
        out = []
        # the inequalities as (term, is it a variable) pairs: ``_bound_pair`` inlined per binding
        neq = [(a, a[:1] == "?", c, c[:1] == "?") for a, c in sch.neq]
        for b in bindings:
            self._spend()
            violated = False
            for a, av, c, cv in neq:
                x = b.get(a) if av else a
                if x is not None and x == (b.get(c) if cv else c):
                    violated = True
                    break
            if violated:
                continue
            if any((g := _ground(atom, b)) is not None and g in state for atom in sch.neg):
                continue
            out.append(b)
        return out

    # ------------------------------------------------------------------ one object's projection
    def reachable(self, o: str) -> tuple[tuple[frozenset, dict], ...] | None:
        """The reachable states of the projection onto ``o``, each with its atoms by predicate
        (None: over ``MAX_STATES``)."""
        if o in self.reached:
            return self.reached[o]
        schemas: list[_Schema] = []
        try:
            for op in self.ops:
                schemas.extend(self.schemas(op, o))
        except _GiveUp:
            if self.work > self.max_work:
                raise
            self.reached[o] = None
            return None
        schemas = list(dict.fromkeys(schemas))
        # index: a schema with a ground positive atom needs that atom in the state; one whose
        # positive atoms all have free variables needs an atom of the first one's predicate
        by_atom: dict[Tup, list[int]] = {}
        by_predicate: dict[tuple[str, int], list[int]] = {}
        always: list[int] = []
        for i, sch in enumerate(schemas):
            ground = [a for a in sch.pos if not any(is_variable(t) for t in a[1:])]
            if ground:
                by_atom.setdefault(min(ground), []).append(i)
            elif sch.pos:
                by_predicate.setdefault((sch.pos[0][0], len(sch.pos[0])), []).append(i)
            else:
                always.append(i)
        init = frozenset(a for a in self.task.init if o in a[1:])
        seen = {init: None}  # insertion-ordered: the order of discovery is deterministic
        frontier = [init]
        result: tuple[tuple[frozenset, dict], ...] | None
        try:
            while frontier:
                state = frontier.pop()
                self._spend()
                by_pred = _by_pred(state)
                cands = set(always)
                for a in state:
                    cands.update(by_atom.get(a, ()))
                for key in by_pred:
                    cands.update(by_predicate.get(key, ()))
                for ci in sorted(cands):
                    sch = schemas[ci]
                    for b in self.matches(sch, state, by_pred):
                        delete = {_ground(a, b) for a in sch.delete}
                        nxt = (state - delete) | {_ground(a, b) for a in sch.add}
                        if nxt not in seen:
                            if len(seen) >= MAX_STATES:
                                raise _GiveUp
                            seen[nxt] = None
                            frontier.append(nxt)
            result = tuple((state, _by_pred(state)) for state in seen)
        except _GiveUp:
            if self.work > self.max_work:
                raise
            result = None
        self.reached[o] = result
        return result

    # ------------------------------------------------------------------ the goal
    def refutes(self, goal: NormalOperator, o: str, must: str | None) -> bool:
        states = self.reachable(o)
        if states is None:
            return False
        for sch in self.schemas(goal, o, must):
            if not sch.pos and not sch.neg:
                return False  # the goal says nothing about o under this binding
            for state, by_pred in states:
                if self.matches(sch, state, by_pred):
                    return False
        return True

    def terms(self, goal: NormalOperator) -> list[tuple[str, str | None]]:
        """(term, variable or None) in a deterministic order: named problem objects first (their
        projections are the small ones), then variables, then named domain constants."""
        named = list(dict.fromkeys(t for a in (*goal.pos, *goal.neg) for t in a[1:] if not is_variable(t)))
        n_problem = len(self.task.objects)
        order = {name: i for i, (name, _) in enumerate(self.task.objects)}
        named.sort(key=lambda t: order.get(t, n_problem))
        return [(t, None) for t in named] + [(v, v) for v in goal.variables]

    def refute_goal_op(self, goal: NormalOperator) -> tuple[str, tuple[str, ...]] | None:
        for term, var in self.terms(goal):
            if var is None:
                if term in self.declared and self.refutes(goal, term, None):
                    return term, (term,)
                continue
            objs = self.task.objects_of_types(goal.var_types[goal.variables.index(var)])
            if objs and all(self.refutes(goal, o, var) for o in objs):
                return var, tuple(objs)
        return None


def _by_pred(state: frozenset) -> dict[tuple[str, int], list[Tup]]:
    out: dict[tuple[str, int], list[Tup]] = {}
    for a in sorted(state):
        out.setdefault((a[0], len(a)), []).append(a)  # sorted: bindings come in a fixed order
    return out


def _unify(pattern: Tup, atom: Tup, binding: dict[str, str]) -> dict[str, str] | None:
    out = binding
    for p, x in zip(pattern[1:], atom[1:]):
        if p[:1] == "?":  # is_variable(p), inlined
            v = out.get(p)
            if v is None:
                if out is binding:
                    out = dict(binding)
                out[p] = x
            elif v != x:
                return None
        elif p != x:
            return None
    return out


def _ground(atom: Tup, b: dict[str, str]) -> Tup | None:
    out = [atom[0]]
    for t in atom[1:]:
        if is_variable(t):
            v = b.get(t)
            if v is None:
                return None
            out.append(v)
        else:
            out.append(t)
    return tuple(out)


def _bound_pair(a: str, c: str, b: dict[str, str]) -> bool:
    """Whether the inequality ``a != c`` is bound under ``b`` and violated."""
    x = b.get(a, None) if is_variable(a) else a
    y = b.get(c, None) if is_variable(c) else c
    return x is not None and y is not None and x == y


def refute(task: NormalTask, ops: tuple[NormalOperator, ...], max_work: int = MAX_WORK,
           reachable: frozenset | None = None) -> tuple[Refutation | None, int]:
    """Try to prove the goal of ``(task, ops)`` unreachable by single-object projections.

    ``ops``: the task's (relevant) operators with its goal operators; ``reachable`` (optional): the
    relaxed-reachable atoms (fluent and static) of the grounded relevant task — then a projected
    operator is kept only if some binding of all its variables makes its whole positive
    precondition reachable and respects its inequalities (two different iron ingots for a recipe
    whose only reachable iron ingot is one object: no instance). Returns the refutation (None: no
    proof found within the work bound) and the work spent."""
    prover = _Prover(task, ops, max_work, reachable)
    terms: list[str] = []
    objects: list[str] = []
    try:
        for goal in prover.goal_ops:
            r = prover.refute_goal_op(goal)
            if r is None:
                return None, prover.work
            terms.append(r[0])
            objects.extend(x for x in r[1] if x not in objects)
    except _GiveUp:
        return None, prover.work
    if not prover.goal_ops:
        return None, prover.work
    return Refutation(tuple(terms), tuple(objects), prover.work), prover.work


__all__ = ["MAX_STATES", "MAX_WORK", "Refutation", "refute"]
