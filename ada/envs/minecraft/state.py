"""The low-level state of Mini Minecraft as a frozen, hashable value, and how a problem's init becomes one.

A state records where the agent is, the type of every object (``Hypothetical`` for objects that do
not exist yet), which objects lie on which tile, and what each inventory slot holds. Every object is
in at most one place: on one tile, in one slot, or nowhere (hypothetical and consumed objects).
Entries are kept in natural name order (``o2`` before ``o10``), so equal worlds are equal states.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ada.core import Atom, Problem
from ada.envs.minecraft.rules import HYPOTHETICAL
from ada.envs.minecraft.vocabulary import STATIC_PREDICATES
from ada.errors import SimulatorError


def natural_key(name: str) -> tuple:
    """Sort key putting ``o2`` before ``o10`` (digit runs compare as numbers)."""
    return tuple(int(p) if p.isdigit() else p for p in re.split(r"(\d+)", name))


@dataclass(frozen=True, slots=True)
class CraftingState:
    """Agent tile, object types, object tiles (map objects only) and slot contents."""

    agent: str
    types: tuple[tuple[str, str], ...]
    locations: tuple[tuple[str, str], ...]
    inventory: tuple[tuple[str, str | None], ...]

    # ----------------------------------------------------------------- queries

    def type_of(self, obj: str) -> str | None:
        for o, t in self.types:
            if o == obj:
                return t
        return None

    def tile_of(self, obj: str) -> str | None:
        for o, t in self.locations:
            if o == obj:
                return t
        return None

    def slot_of(self, obj: str) -> str | None:
        for s, o in self.inventory:
            if o == obj:
                return s
        return None

    def held(self, slot: str) -> str | None:
        for s, o in self.inventory:
            if s == slot:
                return o
        return None

    def has_slot(self, slot: str) -> bool:
        return any(s == slot for s, _ in self.inventory)

    def slots(self) -> tuple[str, ...]:
        return tuple(s for s, _ in self.inventory)

    def empty_slots(self) -> tuple[str, ...]:
        return tuple(s for s, o in self.inventory if o is None)

    def held_objects(self) -> tuple[tuple[str, str], ...]:
        """(slot, object) for every non-empty slot, in slot order."""
        return tuple((s, o) for s, o in self.inventory if o is not None)

    def objects_at(self, tile: str) -> tuple[str, ...]:
        return tuple(o for o, t in self.locations if t == tile)

    def objects_of_type(self, type_name: str) -> tuple[str, ...]:
        return tuple(o for o, t in self.types if t == type_name)

    def hypotheticals(self) -> tuple[str, ...]:
        """Objects that do not exist yet and lie nowhere: the possible products of a mine/craft."""
        placed = {o for o, _ in self.locations} | {o for _, o in self.inventory if o is not None}
        return tuple(o for o, t in self.types if t == HYPOTHETICAL and o not in placed)

    def is_placed(self, obj: str) -> bool:
        return self.tile_of(obj) is not None or self.slot_of(obj) is not None

    # ----------------------------------------------------------------- updates (pure)

    def with_agent(self, tile: str) -> "CraftingState":
        return CraftingState(tile, self.types, self.locations, self.inventory)

    def with_type(self, obj: str, type_name: str) -> "CraftingState":
        types = tuple((o, type_name if o == obj else t) for o, t in self.types)
        return CraftingState(self.agent, types, self.locations, self.inventory)

    def with_location(self, obj: str, tile: str | None) -> "CraftingState":
        locs = [(o, t) for o, t in self.locations if o != obj]
        if tile is not None:
            locs.append((obj, tile))
            locs.sort(key=lambda p: natural_key(p[0]))
        return CraftingState(self.agent, self.types, tuple(locs), self.inventory)

    def with_slot(self, slot: str, obj: str | None) -> "CraftingState":
        inv = tuple((s, obj if s == slot else o) for s, o in self.inventory)
        return CraftingState(self.agent, self.types, self.locations, inv)

    def describe(self) -> str:
        held = ", ".join(f"{s}={o}:{self.type_of(o)}" if o else f"{s}=-" for s, o in self.inventory)
        return f"agent at {self.agent}; inventory [{held}]"


def initial_state_from_problem(problem: Problem) -> CraftingState:
    """The low-level state described by a problem's ``:init`` (raises ``SimulatorError`` if inconsistent)."""
    kinds = {o.name: o.type for o in problem.objects}
    agent = sorted(a.args[0] for a in problem.init if a.predicate == "agent-at" and len(a.args) == 1)
    if len(agent) != 1:
        raise SimulatorError(f"problem {problem.name}: expected exactly one (agent-at ?t), found {agent}")
    types: dict[str, str] = {}
    locations: dict[str, str] = {}
    holding: dict[str, str] = {}
    empty: set[str] = set()
    for a in sorted(problem.init):
        if a.predicate == "object-of-type" and len(a.args) == 2:
            if a.args[0] in types and types[a.args[0]] != a.args[1]:
                raise SimulatorError(f"problem {problem.name}: object {a.args[0]} has two types")
            types[a.args[0]] = a.args[1]
        elif a.predicate == "object-at" and len(a.args) == 2:
            if a.args[0] in locations:
                raise SimulatorError(f"problem {problem.name}: object {a.args[0]} is on two tiles")
            locations[a.args[0]] = a.args[1]
        elif a.predicate == "inventory-holding" and len(a.args) == 2:
            if a.args[0] in holding:
                raise SimulatorError(f"problem {problem.name}: slot {a.args[0]} holds two objects")
            holding[a.args[0]] = a.args[1]
        elif a.predicate == "inventory-empty" and len(a.args) == 1:
            empty.add(a.args[0])
    slots = sorted((n for n, k in kinds.items() if k == "inventory"), key=natural_key)
    slots_seen = set(slots)
    for s in sorted(set(holding) | empty):
        if s not in slots_seen:
            slots.append(s)
            slots_seen.add(s)
    slots.sort(key=natural_key)
    for s in slots:
        if (s in holding) == (s in empty):
            raise SimulatorError(f"problem {problem.name}: slot {s} must be either empty or holding one object")
    objects = sorted(set(types) | set(locations) | set(holding.values()), key=natural_key)
    for o in objects:
        if o not in types:
            raise SimulatorError(f"problem {problem.name}: object {o} has no (object-of-type ...)")
    held_objects = list(holding.values())
    for o in held_objects:
        if held_objects.count(o) > 1 or o in locations:
            raise SimulatorError(f"problem {problem.name}: object {o} is in two places")
    for o, t in types.items():
        if t == HYPOTHETICAL and (o in locations or o in held_objects):
            raise SimulatorError(f"problem {problem.name}: hypothetical object {o} is placed")
    return CraftingState(
        agent=agent[0],
        types=tuple((o, types[o]) for o in objects),
        locations=tuple((o, locations[o]) for o in objects if o in locations),
        inventory=tuple((s, holding.get(s)) for s in slots),
    )


def static_atoms(problem: Problem) -> frozenset[Atom]:
    """The map's adjacency facts (``tile-left`` etc.): true in every state."""
    return frozenset(a for a in problem.init if a.predicate in STATIC_PREDICATES)


def state_atoms(state: CraftingState) -> frozenset[Atom]:
    """The dynamic atoms of ``state`` over the reference vocabulary (Φ without the static facts)."""
    atoms = [Atom("agent-at", (state.agent,))]
    atoms.extend(Atom("object-at", (o, t)) for o, t in state.locations)
    for s, o in state.inventory:
        atoms.append(Atom("inventory-empty", (s,)) if o is None else Atom("inventory-holding", (s, o)))
    atoms.extend(Atom("object-of-type", (o, t)) for o, t in state.types)
    return frozenset(atoms)
