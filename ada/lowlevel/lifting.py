"""Lifting ground subgoals and trajectories to variables, and grounding them again by unification.

Lifting replaces every *object* (a name in the simulator's object table that is not a vocabulary
constant) by a variable ``?v0, ?v1, ...``; constants (``Wood``) and non-object terms stay. The
variable order of a lifted subgoal is canonical — independent of the objects' names — so two
subgoals that differ only by a renaming of objects lift to the same value:

1. objects are coloured by colour refinement (type, then the predicates, polarities, argument
   positions and neighbours' colours of the literals they occur in, iterated to a fixpoint);
2. objects are ordered by colour; among objects of equal colour every ordering is tried (up to
   ``MAX_TIE_ORDERINGS``) and the one giving the smallest sorted literal tuple wins, so the result is
   exactly canonical for the small subgoals seen in practice; beyond that cap ties fall back to
   object names (deterministic, possibly not canonical: an isomorphic duplicate, never a wrong key).

A trajectory is lifted *with* its subgoal: the subgoal's objects keep their variables, further
objects get the next variables in order of first appearance in the actions.

Grounding goes the other way: ``match_subgoal`` unifies a lifted subgoal with (a subset of) its
literals against a ground subgoal; ``bind_context`` binds the remaining variables by a conjunctive
query of lifted context atoms against the current abstract state. Bindings are injective (distinct
variables denote distinct objects, as they did when lifted) and respect the variables' types.
"""

from __future__ import annotations

import itertools
import math
from collections import defaultdict
from dataclasses import dataclass
from typing import Iterable, Iterator, Mapping, Sequence

from ada.core.formula import Atom, Literal
from ada.core.problem import PlanStep

MAX_TIE_ORDERINGS = 120


def var_name(i: int) -> str:
    return f"?v{i}"


def var_index(name: str) -> int:
    return int(name[2:])


@dataclass(frozen=True, slots=True, order=True)
class LiftedSubgoal:
    """A canonical lifted conjunction of literals; ``types[i]`` is the type of ``?v{i}``."""

    literals: tuple[Literal, ...]
    types: tuple[str, ...] = ()

    @property
    def arity(self) -> int:
        return len(self.types)

    def signature(self) -> tuple[tuple[str, bool], ...]:
        """The sorted (predicate, polarity) multiset: name-independent, used to index keys."""
        return tuple(sorted((lit.atom.predicate, lit.positive) for lit in self.literals))

    def to_pddl(self) -> str:
        return " ".join(lit.to_pddl() for lit in self.literals)

    def ground(self, binding: Mapping[str, str]) -> tuple[Literal, ...]:
        return tuple(sorted(lit.substitute(binding) for lit in self.literals))


class Lifter:
    """Decides which terms are objects (liftable) and what their types are."""

    __slots__ = ("objects", "constants")

    def __init__(self, objects: Mapping[str, str], constants: Iterable[str] = ()):
        self.objects = objects
        self.constants = frozenset(constants)

    def is_object(self, term: str) -> bool:
        return term in self.objects and term not in self.constants

    def type_of(self, term: str) -> str:
        return self.objects[term]

    # -- subgoals ---------------------------------------------------------------------------------

    def lift_subgoal(self, literals: Sequence[Literal]) -> tuple[LiftedSubgoal, dict[str, str]]:
        """The canonical lifted subgoal and the mapping object -> variable that produced it."""
        lits = tuple(sorted(set(literals)))
        order = self._canonical_objects(lits)
        mapping = {o: var_name(i) for i, o in enumerate(order)}
        lifted = tuple(sorted(lit.substitute(mapping) for lit in lits))
        return LiftedSubgoal(lifted, tuple(self.type_of(o) for o in order)), mapping

    def _canonical_objects(self, lits: tuple[Literal, ...]) -> list[str]:
        objs = sorted({t for lit in lits for t in lit.atom.args if self.is_object(t)})
        if not objs:
            return []
        colours = _refine_colours(lits, objs, self)
        groups: dict[int, list[str]] = defaultdict(list)
        for o in objs:
            groups[colours[o]].append(o)
        ordered_groups = [groups[c] for c in sorted(groups)]
        n_orderings = math.prod(math.factorial(len(g)) for g in ordered_groups)
        if n_orderings == 1:
            return [g[0] for g in ordered_groups]
        if n_orderings > MAX_TIE_ORDERINGS:
            return [o for g in ordered_groups for o in g]
        best: tuple | None = None
        best_order: list[str] = []
        for perms in itertools.product(*(itertools.permutations(g) for g in ordered_groups)):
            order = [o for p in perms for o in p]
            mapping = {o: var_name(i) for i, o in enumerate(order)}
            key = tuple(sorted(lit.substitute(mapping) for lit in lits))
            if best is None or key < best:
                best, best_order = key, order
        return best_order

    # -- trajectories -----------------------------------------------------------------------------

    def extend_mapping(self, mapping: Mapping[str, str], actions: Sequence[PlanStep]) -> tuple[dict[str, str], tuple[str, ...]]:
        """``mapping`` extended to the objects of ``actions`` (order of first appearance).

        Returns the extended mapping and the types of the new variables, in order.
        """
        out = dict(mapping)
        extra: list[str] = []
        n = len(out)
        for step in actions:
            for t in step.args:
                if t not in out and self.is_object(t):
                    out[t] = var_name(n)
                    n += 1
                    extra.append(self.type_of(t))
        return out, tuple(extra)

    def lift_context(self, mapping: Mapping[str, str], atoms: Iterable[Atom], limit: int | None) -> tuple[Atom, ...]:
        """Atoms of a state that speak only about mapped objects (and constants), lifted and sorted.

        Atoms mentioning an unmapped object are left out; the first ``limit`` atoms in sorted order
        are kept (all when ``limit`` is None).
        """
        out = []
        for a in atoms:
            has_obj = False
            ok = True
            for t in a.args:
                if t in mapping:
                    has_obj = True
                elif self.is_object(t):
                    ok = False
                    break
            if ok and has_obj:
                out.append(a.substitute(mapping))
        out.sort()
        return tuple(out if limit is None else out[:limit])


def _refine_colours(lits: tuple[Literal, ...], objs: list[str], lifter: Lifter) -> dict[str, int]:
    """Colour refinement (1-WL) of the objects of ``lits``: name-independent colours as ranks."""
    occurrences: dict[str, list[tuple[Literal, int]]] = defaultdict(list)
    for lit in lits:
        for i, t in enumerate(lit.atom.args):
            if t in occurrences or lifter.is_object(t):
                occurrences[t].append((lit, i))
    colour = {o: 0 for o in objs}
    n_colours = 1
    initial = True
    while True:
        sigs = {}
        for o in objs:
            occ = []
            for lit, i in occurrences[o]:
                occ.append((
                    lit.positive,
                    lit.atom.predicate,
                    i,
                    tuple((1, str(colour[a])) if a in colour else (0, a) for a in lit.atom.args),
                ))
            occ.sort()
            sigs[o] = (lifter.type_of(o) if initial else "", colour[o], tuple(occ))
        ranks = {s: r for r, s in enumerate(sorted(set(sigs.values())))}
        new = {o: ranks[sigs[o]] for o in objs}
        initial = False
        if len(ranks) == n_colours:
            return new
        colour, n_colours = new, len(ranks)


# -- grounding ----------------------------------------------------------------------------------------


def match_subgoal(
    key: LiftedSubgoal,
    target: Sequence[Literal],
    objects: Mapping[str, str],
    limit: int,
) -> Iterator[dict[str, str]]:
    """Injective, type-respecting bindings under which every literal of ``target`` is a literal of ``key``.

    ``key`` may have more literals than ``target`` (its extra literals are side effects of the
    trajectory). Yields at most ``limit`` bindings, in a deterministic order.
    """
    by_sig: dict[tuple[str, bool, int], list[Literal]] = defaultdict(list)
    for lit in key.literals:
        by_sig[(lit.atom.predicate, lit.positive, len(lit.atom.args))].append(lit)
    targets = sorted(target, key=lambda l: (len(by_sig.get((l.atom.predicate, l.positive, len(l.atom.args)), ())), l))
    for lit in targets:
        if not by_sig.get((lit.atom.predicate, lit.positive, len(lit.atom.args))):
            return
    types = key.types
    count = 0
    used: set[Literal] = set()
    binding: dict[str, str] = {}
    inverse: dict[str, str] = {}

    def unify(pattern: Atom, ground: Atom) -> list[str] | None:
        added: list[str] = []
        for p, g in zip(pattern.args, ground.args):
            if p.startswith("?v"):
                bound = binding.get(p)
                if bound is None:
                    if g in inverse or objects.get(g) != types[var_index(p)]:
                        _undo(added)
                        return None
                    binding[p] = g
                    inverse[g] = p
                    added.append(p)
                elif bound != g:
                    _undo(added)
                    return None
            elif p != g:
                _undo(added)
                return None
        return added

    def _undo(added: list[str]) -> None:
        for v in added:
            del inverse[binding.pop(v)]

    def rec(i: int) -> Iterator[dict[str, str]]:
        nonlocal count
        if i == len(targets):
            count += 1
            yield dict(binding)
            return
        lit = targets[i]
        for cand in by_sig[(lit.atom.predicate, lit.positive, len(lit.atom.args))]:
            if cand in used:
                continue
            added = unify(cand.atom, lit.atom)
            if added is None:
                continue
            used.add(cand)
            yield from rec(i + 1)
            used.discard(cand)
            _undo(added)
            if count >= limit:
                return

    yield from rec(0)


def index_atoms(atoms: Iterable[Atom]) -> dict[str, list[Atom]]:
    """Atoms grouped by predicate, each group sorted (for deterministic joins)."""
    out: dict[str, list[Atom]] = defaultdict(list)
    for a in atoms:
        out[a.predicate].append(a)
    for v in out.values():
        v.sort()
    return out


def bind_context(
    context: Sequence[Atom],
    binding: Mapping[str, str],
    variables: Sequence[str],
    types: Sequence[str],
    state_index: Mapping[str, list[Atom]],
    objects: Mapping[str, str],
    limit: int,
    checks: bool = True,
    max_steps: int | None = None,
) -> Iterator[dict[str, str]]:
    """Extensions of ``binding`` to all ``variables`` such that every context atom holds.

    ``types[var_index(v)]`` is the type of variable ``v``. Context atoms are joined against the
    state (most-bound atom first); variables the context does not constrain range over the objects
    of their type in sorted order. Injective; at most ``limit`` results.

    ``checks=False`` is the *tree relaxation*: an atom is used only while it binds a new variable;
    atoms whose variables are all bound by the time they come up (the ones closing a cycle, such as
    "the two tiles are adjacent" between two objects' tiles, or facts about already-bound variables)
    are not checked. The result is a superset of the exact bindings; simulation decides.

    ``max_steps`` bounds the work: at most that many candidate facts are tried in all (the join is
    exponential in the worst case, e.g. many context atoms over independent variables with no
    joint match — ALFRED states have hundreds of facts); None: unbounded.
    """
    by_type: dict[str, list[str]] = defaultdict(list)
    for o in sorted(objects):
        by_type[objects[o]].append(o)
    b = dict(binding)
    inv = {o: v for v, o in b.items()}
    remaining = list(context)
    free = [v for v in variables if v not in b]
    count = 0
    steps = 0

    def unbound(a: Atom) -> int:
        return sum(1 for t in a.args if t.startswith("?v") and t not in b)

    def rec(atoms_left: list[Atom]) -> Iterator[dict[str, str]]:
        nonlocal count
        if not atoms_left:
            yield from rec_free([v for v in free if v not in b])
            return
        # most constrained first; ties by position (context is sorted)
        j = min(range(len(atoms_left)), key=lambda k: (unbound(atoms_left[k]), k))
        pattern = atoms_left[j]
        rest = atoms_left[:j] + atoms_left[j + 1 :]
        if unbound(pattern) == 0:
            if not checks or pattern.substitute(b) in _state_set(pattern.predicate):
                yield from rec(rest)
            return
        for cand in state_index.get(pattern.predicate, ()):
            nonlocal_steps()
            if count >= limit:
                return
            if len(cand.args) != len(pattern.args):
                continue
            added: list[str] = []
            ok = True
            for p, g in zip(pattern.args, cand.args):
                if p.startswith("?v"):
                    bound = b.get(p)
                    if bound is None:
                        if g in inv or objects.get(g) != types[var_index(p)]:
                            ok = False
                            break
                        b[p] = g
                        inv[g] = p
                        added.append(p)
                    elif bound != g:
                        ok = False
                        break
                elif p != g:
                    ok = False
                    break
            if ok:
                yield from rec(rest)
            for v in added:
                del inv[b.pop(v)]
            if count >= limit:
                return

    def nonlocal_steps() -> None:
        nonlocal steps, count
        steps += 1
        if max_steps is not None and steps > max_steps:
            count = limit  # out of budget: stop as if the limit were reached

    sets: dict[str, frozenset[Atom]] = {}

    def _state_set(pred: str) -> frozenset[Atom]:
        s = sets.get(pred)
        if s is None:
            s = sets[pred] = frozenset(state_index.get(pred, ()))
        return s

    def rec_free(vs: list[str]) -> Iterator[dict[str, str]]:
        nonlocal count
        if not vs:
            count += 1
            yield dict(b)
            return
        v = vs[0]
        for o in by_type.get(types[var_index(v)], ()):
            if o in inv:
                continue
            b[v] = o
            inv[o] = v
            yield from rec_free(vs[1:])
            del inv[b.pop(v)]
            if count >= limit:
                return

    yield from rec(remaining)


def ground_actions(actions: Sequence[PlanStep], binding: Mapping[str, str]) -> tuple[PlanStep, ...]:
    return tuple(PlanStep(s.action, tuple(binding.get(a, a) for a in s.args)) for s in actions)
