"""The Mini Minecraft low-level simulator: teleporting moves, pick-up/place-down, mine, craft.

Primitive actions (``PlanStep``; argument order documented in docs/minecraft.md):

- ``(move-to ?from ?to)`` — teleport; the agent must be at ``?from``.
- ``(pick-up ?i ?x ?t)`` — take object ``?x`` lying on the agent's tile ``?t`` into empty slot ``?i``.
- ``(place-down ?i ?x ?t)`` — put the object ``?x`` held in slot ``?i`` onto the agent's tile.
- ``(mine ?t ?x ?targetinv ?target [?toolinv ?tool])`` — at resource ``?x`` on the agent's tile,
  optionally holding ``?tool`` in ``?toolinv``, turn hypothetical ``?target`` into the rule's product
  held in empty slot ``?targetinv``. A held tool is allowed for rules that need none.
- ``(craft ?t ?station ?product ?targetinv ?target ?inv1 ?ing1 [?inv2 ?ing2])`` — at ``?station`` on the
  agent's tile, consume the held ingredients (their objects become ``Hypothetical`` again) and turn
  hypothetical ``?target`` into ``?product`` held in empty slot ``?targetinv``. Ingredients may be
  given in any order. With ``check_station=False`` any object on the agent's tile serves as station.

Invalid actions return ``StepOutcome(ok=False, reason=...)`` with the state unchanged; on success
``reason`` names the rule a mine or craft applied (``mine-wool1``), and is empty otherwise. The
semantics follow the reference domain's 29 operators, so a ground-truth plan maps step by step
to primitive actions (see ``ada.envs.minecraft.reference_plans``).
"""

from __future__ import annotations

from itertools import product as cartesian
from typing import Iterable, Mapping, Sequence

from ada.core import Atom, Formula, PlanStep, Problem
from ada.core.env import StepOutcome, Task
from ada.core.evaluate import holds
from ada.envs.minecraft.rules import (
    CRAFTING_RULES,
    CRAFTING_STATIONS,
    HYPOTHETICAL,
    CraftingRule,
    mining_rules_at,
)
from ada.envs.minecraft.state import (
    CraftingState,
    initial_state_from_problem,
    natural_key,
    state_atoms,
    static_atoms,
)
from ada.envs.minecraft.vocabulary import vocabulary

PRIMITIVE_ACTIONS = ("move-to", "pick-up", "place-down", "mine", "craft")


def move_to(src: str, dst: str) -> PlanStep:
    return PlanStep("move-to", (src, dst))


def pick_up(slot: str, obj: str, tile: str) -> PlanStep:
    return PlanStep("pick-up", (slot, obj, tile))


def place_down(slot: str, obj: str, tile: str) -> PlanStep:
    return PlanStep("place-down", (slot, obj, tile))


def mine(tile: str, resource: str, target_slot: str, target: str,
         tool_slot: str | None = None, tool: str | None = None) -> PlanStep:
    args = (tile, resource, target_slot, target)
    if tool_slot is not None and tool is not None:
        args += (tool_slot, tool)
    return PlanStep("mine", args)


def craft(tile: str, station: str, product: str, target_slot: str, target: str,
          ingredients: Sequence[tuple[str, str]]) -> PlanStep:
    """``ingredients``: (slot, object) pairs."""
    flat: tuple[str, ...] = ()
    for slot, obj in ingredients:
        flat += (slot, obj)
    return PlanStep("craft", (tile, station, product, target_slot, target) + flat)


class MinecraftSimulator:
    """A deterministic simulator for one Mini Minecraft problem (pure: states are values)."""

    def __init__(self, problem: Problem, *, check_station: bool = True):
        self.problem = problem
        self.check_station = check_station
        self._initial = initial_state_from_problem(problem)
        self._static = static_atoms(problem)
        self._object_kinds = {o.name: o.type for o in problem.objects}
        tiles = [o.name for o in problem.objects if o.type == "tile"]
        tiles += sorted({a.args[0] for a in self._static} | {a.args[1] for a in self._static} - set(tiles),
                        key=natural_key)
        for _, t in self._initial.locations:
            if t not in tiles:
                tiles.append(t)
        if self._initial.agent not in tiles:
            tiles.append(self._initial.agent)
        self.tiles: tuple[str, ...] = tuple(dict.fromkeys(sorted(tiles, key=natural_key)))
        self._tile_set = frozenset(self.tiles)
        self._vocabulary = vocabulary()

    @classmethod
    def from_task(cls, task: Task, *, check_station: bool = True) -> "MinecraftSimulator":
        return cls(task.problem, check_station=check_station)

    # ----------------------------------------------------------------- protocol

    def initial_state(self) -> CraftingState:
        return self._initial

    def abstract(self, state: CraftingState) -> frozenset[Atom]:
        """Φ: the atoms over the reference vocabulary that hold in ``state`` (static map facts included)."""
        return self._static | state_atoms(state)

    def objects(self, state: CraftingState | None = None) -> Mapping[str, str]:
        """Object name -> PDDL type (``object``, ``inventory``, ``tile``) for quantifier evaluation."""
        return self._object_kinds

    def goal_satisfied(self, state: CraftingState, goal: Formula | None = None) -> bool:
        """The hidden goal check: ``goal`` (default: the problem's goal) evaluated on Φ(state)."""
        g = self.problem.goal if goal is None else goal
        return holds(g, self.abstract(state), self._object_kinds, self._vocabulary.is_subtype)

    def step(self, state: CraftingState, action: PlanStep) -> StepOutcome[CraftingState]:
        handler = _HANDLERS.get(action.action)
        if handler is None:
            return StepOutcome(False, state, f"unknown action {action.action!r}")
        try:
            reason, new = handler(self, state, action.args)
        except _Invalid as e:
            return StepOutcome(False, state, f"{action.to_pddl()}: {e}")
        return StepOutcome(True, new, reason)

    def run(self, state: CraftingState, actions: Iterable[PlanStep]) -> tuple[StepOutcome[CraftingState], int]:
        """Apply ``actions`` in order; stops at the first invalid one. Returns (last outcome, steps done)."""
        out: StepOutcome[CraftingState] = StepOutcome(True, state, "")
        done = 0
        for a in actions:
            out = self.step(out.state, a)
            if not out.ok:
                return out, done
            done += 1
        return out, done

    def actions(self, state: CraftingState) -> tuple[PlanStep, ...]:
        """The valid primitive actions in ``state``, in a deterministic order.

        Variants with an outcome identical to a listed action are left out: mining a tool-free
        resource is listed without a tool, and with ``check_station=False`` crafting is listed at the
        first object of the tile only.
        """
        here = state.agent
        out: list[PlanStep] = [move_to(here, t) for t in self.tiles if t != here]
        at_here = state.objects_at(here)
        empty = state.empty_slots()
        held = state.held_objects()
        for x in at_here:
            for s in empty:
                out.append(pick_up(s, x, here))
        for s, x in held:
            out.append(place_down(s, x, here))
        if not empty:
            return tuple(out)
        hyps = state.hypotheticals()
        if not hyps:
            return tuple(out)
        for x in at_here:
            rules = mining_rules_at(state.type_of(x) or "")
            tool_options: list[tuple[str | None, str | None]] = []
            if any(r.tool is None for r in rules):
                tool_options.append((None, None))
            needed = {r.tool for r in rules if r.tool is not None}
            tool_options.extend((s, o) for s, o in held if state.type_of(o) in needed)
            for ts, to in tool_options:
                for s in empty:
                    for h in hyps:
                        out.append(mine(here, x, s, h, ts, to))
        stations: list[tuple[str, tuple[CraftingRule, ...]]] = []
        if self.check_station:
            for x in at_here:
                t = state.type_of(x)
                if t in CRAFTING_STATIONS:
                    stations.append((x, tuple(r for r in CRAFTING_RULES if r.station == t)))
        elif at_here:
            stations.append((at_here[0], CRAFTING_RULES))
        held_by_type: dict[str, list[tuple[str, str]]] = {}
        for s, o in held:
            held_by_type.setdefault(state.type_of(o) or "", []).append((s, o))
        for station, rules in stations:
            for rule in rules:
                choices = [held_by_type.get(i, []) for i in rule.ingredients]
                for combo in cartesian(*choices):
                    if len({s for s, _ in combo}) != len(combo):
                        continue
                    free = [s for s in empty]
                    for s in free:
                        for h in hyps:
                            out.append(craft(here, station, rule.product, s, h, combo))
        return tuple(out)

    # ----------------------------------------------------------------- helpers for handlers

    def _tile(self, t: str) -> None:
        if t not in self._tile_set:
            raise _Invalid(f"{t} is not a tile")

    def _at_agent(self, state: CraftingState, t: str) -> None:
        self._tile(t)
        if state.agent != t:
            raise _Invalid(f"agent is at {state.agent}, not {t}")

    @staticmethod
    def _empty_slot(state: CraftingState, s: str) -> None:
        if not state.has_slot(s):
            raise _Invalid(f"{s} is not an inventory slot")
        if state.held(s) is not None:
            raise _Invalid(f"slot {s} is not empty")

    @staticmethod
    def _hypothetical(state: CraftingState, obj: str) -> None:
        if state.type_of(obj) != HYPOTHETICAL:
            raise _Invalid(f"{obj} is not a hypothetical object")
        if state.is_placed(obj):
            raise _Invalid(f"hypothetical {obj} is placed")

    @staticmethod
    def _holds(state: CraftingState, s: str, obj: str) -> None:
        if not state.has_slot(s):
            raise _Invalid(f"{s} is not an inventory slot")
        if state.held(s) != obj:
            raise _Invalid(f"slot {s} does not hold {obj}")


class _Invalid(Exception):
    pass


def _arity(args: tuple[str, ...], *allowed: int) -> None:
    if len(args) not in allowed:
        raise _Invalid(f"takes {' or '.join(map(str, allowed))} arguments, got {len(args)}")


def _do_move(sim: MinecraftSimulator, state: CraftingState, args):
    _arity(args, 2)
    src, dst = args
    sim._at_agent(state, src)
    sim._tile(dst)
    return "", state.with_agent(dst)


def _do_pick_up(sim: MinecraftSimulator, state: CraftingState, args):
    _arity(args, 3)
    s, x, t = args
    sim._at_agent(state, t)
    if state.tile_of(x) != t:
        raise _Invalid(f"{x} is not on {t}")
    sim._empty_slot(state, s)
    return "", state.with_location(x, None).with_slot(s, x)


def _do_place_down(sim: MinecraftSimulator, state: CraftingState, args):
    _arity(args, 3)
    s, x, t = args
    sim._at_agent(state, t)
    sim._holds(state, s, x)
    return "", state.with_slot(s, None).with_location(x, t)


def _do_mine(sim: MinecraftSimulator, state: CraftingState, args):
    _arity(args, 4, 6)
    t, x, s, target = args[:4]
    sim._at_agent(state, t)
    if state.tile_of(x) != t:
        raise _Invalid(f"{x} is not on {t}")
    rules = mining_rules_at(state.type_of(x) or "")
    if not rules:
        raise _Invalid(f"nothing can be mined from {x} ({state.type_of(x)})")
    sim._empty_slot(state, s)
    sim._hypothetical(state, target)
    tool_type = None
    if len(args) == 6:
        ts, tool = args[4:]
        sim._holds(state, ts, tool)
        tool_type = state.type_of(tool)
    matching = [r for r in rules if r.tool is None or r.tool == tool_type]
    if not matching:
        need = " or ".join(sorted({r.tool for r in rules if r.tool}))
        raise _Invalid(f"mining {state.type_of(x)} needs a held {need}")
    return matching[0].name, state.with_type(target, matching[0].product).with_slot(s, target)


def _do_craft(sim: MinecraftSimulator, state: CraftingState, args):
    if len(args) < 7 or (len(args) - 5) % 2:
        raise _Invalid("takes ?t ?station ?product ?targetinv ?target then (?inv ?ingredient) pairs")
    t, station, product, s, target = args[:5]
    pairs = [(args[k], args[k + 1]) for k in range(5, len(args), 2)]
    sim._at_agent(state, t)
    if state.tile_of(station) != t:
        raise _Invalid(f"station {station} is not on {t}")
    sim._empty_slot(state, s)
    sim._hypothetical(state, target)
    slots = [p[0] for p in pairs]
    if len(set(slots)) != len(slots):
        raise _Invalid("an ingredient slot is given twice")
    for slot, obj in pairs:
        sim._holds(state, slot, obj)
    held_types = sorted(state.type_of(o) or "" for _, o in pairs)
    station_type = state.type_of(station)
    candidates = [r for r in CRAFTING_RULES if r.product == product]
    if not candidates:
        raise _Invalid(f"{product} cannot be crafted")
    by_recipe = [r for r in candidates if sorted(r.ingredients) == held_types]
    if not by_recipe:
        raise _Invalid(f"no recipe for {product} from {held_types}")
    if sim.check_station:
        by_recipe = [r for r in by_recipe if r.station == station_type]
        if not by_recipe:
            raise _Invalid(f"{product} from {held_types} is not crafted at a {station_type}")
    new = state
    for slot, obj in pairs:
        new = new.with_slot(slot, None).with_type(obj, HYPOTHETICAL)
    new = new.with_type(target, product).with_slot(s, target)
    return by_recipe[0].name, new


_HANDLERS = {
    "move-to": _do_move,
    "pick-up": _do_pick_up,
    "place-down": _do_place_down,
    "mine": _do_mine,
    "craft": _do_craft,
}
