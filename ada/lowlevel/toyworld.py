"""A tiny key-and-door corridor: a reference ``Simulator`` for the low-level search and its tests.

Cells ``c0 .. c{n-1}`` in a line; doors sit between neighbouring cells and block them while locked;
keys lie in cells. Primitive actions: ``(move ?from ?to)`` to a neighbouring cell, ``(pick ?k)`` a
key in the agent's cell, ``(drop ?k)`` a held key, ``(unlock ?d ?k)`` a door next to the agent's cell
with a held key that opens it. ``actions`` lists every move to a neighbour, including blocked ones
(``step`` rejects those), so searches see invalid actions too.

Φ: ``(agent-at c) (adjacent c c') (key-at k c) (holding k) (door-between d c c') (locked d)
(opens k d)``. Object types: ``cell``, ``key``, ``door``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

from ada.core.domain import Library, Predicate, TypeDecl, Vocabulary
from ada.core.env import StepOutcome
from ada.core.formula import Atom, Param
from ada.core.problem import PlanStep, Problem
from ada.errors import SimulatorError
from ada.pddl import parse_operators

HELD = "<held>"


@dataclass(frozen=True, slots=True, order=True)
class CorridorState:
    agent: str
    keys: tuple[tuple[str, str], ...]  # (key, cell or HELD), sorted by key
    locked: frozenset[str] = frozenset()

    def key_location(self, key: str) -> str | None:
        for k, loc in self.keys:
            if k == key:
                return loc
        return None


@dataclass(frozen=True, slots=True)
class Corridor:
    """The static layout; the simulator itself (all methods pure)."""

    n_cells: int
    doors: tuple[tuple[str, int], ...] = ()  # (door, i): the door between cell i and cell i+1
    opens: tuple[tuple[str, str], ...] = ()  # (key, door)
    start: CorridorState = field(default_factory=lambda: CorridorState("c0", ()))
    cell_names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.cell_names:
            object.__setattr__(self, "cell_names", tuple(f"c{i}" for i in range(self.n_cells)))
        if len(self.cell_names) != self.n_cells:
            raise SimulatorError("one name per cell")

    # -- layout -----------------------------------------------------------------------------------

    def _index(self, cell: str) -> int:
        return self.cell_names.index(cell)

    def neighbours(self, cell: str) -> tuple[str, ...]:
        i = self._index(cell)
        return tuple(self.cell_names[j] for j in (i - 1, i + 1) if 0 <= j < self.n_cells)

    def door_between(self, a: str, b: str) -> str | None:
        i, j = sorted((self._index(a), self._index(b)))
        for d, k in self.doors:
            if k == i and j == i + 1:
                return d
        return None

    def keys(self) -> tuple[str, ...]:
        return tuple(k for k, _ in self.start.keys)

    # -- Simulator --------------------------------------------------------------------------------

    def initial_state(self) -> CorridorState:
        return self.start

    def actions(self, state: CorridorState) -> Sequence[PlanStep]:
        out = [PlanStep("move", (state.agent, n)) for n in self.neighbours(state.agent)]
        for k, loc in state.keys:
            if loc == state.agent:
                out.append(PlanStep("pick", (k,)))
        for k, loc in state.keys:
            if loc == HELD:
                out.append(PlanStep("drop", (k,)))
        held = {k for k, loc in state.keys if loc == HELD}
        for n in self.neighbours(state.agent):
            d = self.door_between(state.agent, n)
            if d is not None and d in state.locked:
                for k, dd in self.opens:
                    if dd == d and k in held:
                        out.append(PlanStep("unlock", (d, k)))
        return out

    def step(self, state: CorridorState, action: PlanStep) -> StepOutcome[CorridorState]:
        a, args = action.action, action.args
        if a == "move" and len(args) == 2:
            src, dst = args
            if src != state.agent or dst not in self.cell_names or dst not in self.neighbours(src):
                return StepOutcome(False, state, "not a neighbouring cell")
            d = self.door_between(src, dst)
            if d is not None and d in state.locked:
                return StepOutcome(False, state, f"door {d} is locked")
            return StepOutcome(True, CorridorState(dst, state.keys, state.locked))
        if a == "pick" and len(args) == 1:
            if state.key_location(args[0]) != state.agent:
                return StepOutcome(False, state, "no such key here")
            return StepOutcome(True, self._with_key(state, args[0], HELD))
        if a == "drop" and len(args) == 1:
            if state.key_location(args[0]) != HELD:
                return StepOutcome(False, state, "not holding that key")
            return StepOutcome(True, self._with_key(state, args[0], state.agent))
        if a == "unlock" and len(args) == 2:
            d, k = args
            if d not in state.locked or state.key_location(k) != HELD or (k, d) not in self.opens:
                return StepOutcome(False, state, "cannot unlock")
            if not any(self.door_between(state.agent, n) == d for n in self.neighbours(state.agent)):
                return StepOutcome(False, state, "door not adjacent")
            return StepOutcome(True, CorridorState(state.agent, state.keys, state.locked - {d}))
        return StepOutcome(False, state, f"unknown action {action.to_pddl()}")

    @staticmethod
    def _with_key(state: CorridorState, key: str, loc: str) -> CorridorState:
        keys = tuple(sorted((k, loc if k == key else l) for k, l in state.keys))
        return CorridorState(state.agent, keys, state.locked)

    def abstract(self, state: CorridorState) -> frozenset[Atom]:
        atoms = {Atom("agent-at", (state.agent,))}
        for c in self.cell_names:
            for n in self.neighbours(c):
                atoms.add(Atom("adjacent", (c, n)))
        for k, loc in state.keys:
            atoms.add(Atom("holding", (k,)) if loc == HELD else Atom("key-at", (k, loc)))
        for d, i in self.doors:
            a, b = self.cell_names[i], self.cell_names[i + 1]
            atoms.add(Atom("door-between", (d, a, b)))
            atoms.add(Atom("door-between", (d, b, a)))
            if d in state.locked:
                atoms.add(Atom("locked", (d,)))
        for k, d in self.opens:
            atoms.add(Atom("opens", (k, d)))
        return frozenset(atoms)

    def objects(self, state: CorridorState | None = None) -> Mapping[str, str]:
        out = {c: "cell" for c in self.cell_names}
        out.update({k: "key" for k in self.keys()})
        out.update({d: "door" for d, _ in self.doors})
        return out

    # -- PDDL view --------------------------------------------------------------------------------

    def problem(self, goal, name: str = "corridor") -> Problem:
        objs = tuple(Param(o, t) for o, t in sorted(self.objects().items()))
        return Problem(name, VOCABULARY.name, objs, self.abstract(self.start), goal)


VOCABULARY = Vocabulary(
    name="corridor",
    types=(TypeDecl("cell"), TypeDecl("key"), TypeDecl("door")),
    predicates=(
        Predicate("agent-at", (Param("?c", "cell"),)),
        Predicate("adjacent", (Param("?a", "cell"), Param("?b", "cell"))),
        Predicate("key-at", (Param("?k", "key"), Param("?c", "cell"))),
        Predicate("holding", (Param("?k", "key"),)),
        Predicate("door-between", (Param("?d", "door"), Param("?a", "cell"), Param("?b", "cell"))),
        Predicate("locked", (Param("?d", "door"),)),
        Predicate("opens", (Param("?k", "key"), Param("?d", "door"))),
    ),
)

# A high-level library for the corridor: optimistic about doors (go-to ignores them) and about where
# a door can be unlocked from, so the low-level search has real work to do.
LIBRARY = Library(tuple(parse_operators("""
(:action go-to
  :parameters (?from - cell ?to - cell)
  :precondition (and (agent-at ?from))
  :effect (and (agent-at ?to) (not (agent-at ?from))))
(:action pick-up
  :parameters (?k - key ?c - cell)
  :precondition (and (agent-at ?c) (key-at ?k ?c))
  :effect (and (holding ?k) (not (key-at ?k ?c))))
(:action unlock
  :parameters (?d - door ?k - key)
  :precondition (and (holding ?k) (opens ?k ?d) (locked ?d))
  :effect (and (not (locked ?d))))
""", source="corridor-library")))


def corridor(
    n_cells: int,
    agent: int = 0,
    keys: Mapping[str, int] | None = None,
    doors: Mapping[str, int] | None = None,
    opens: Mapping[str, str] | None = None,
    cell_prefix: str = "c",
) -> Corridor:
    """Build a corridor: ``keys`` name -> cell index, ``doors`` name -> i (between cell i and i+1,
    locked), ``opens`` key -> door."""
    names = tuple(f"{cell_prefix}{i}" for i in range(n_cells))
    keys = dict(keys or {})
    doors = dict(doors or {})
    start = CorridorState(
        names[agent],
        tuple(sorted((k, names[i]) for k, i in keys.items())),
        frozenset(doors),
    )
    return Corridor(
        n_cells,
        tuple(sorted(doors.items())),
        tuple(sorted((opens or {}).items())),
        start,
        names,
    )
