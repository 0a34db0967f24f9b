"""A simple, correct reference solver: the crafting tree as a recursion over the rules.

To hold an item: take a held one, else pick one up from the map, else make one — mine it (getting
the tool first) or craft it (gathering each ingredient recursively, most expensive first, then going
to the station). Recipes are tried cheapest first (a static estimate over the map), falling back to
the others. Slots are bookkept on the simulator state itself: when none is free, a held object not
needed by the recipes in progress is placed down (it stays on the map and can be picked up again).

Goals naming a slot and object (``(inventory-holding i3 o17) (object-of-type o17 Wood)``) are met
by planning with any free slot and hypothetical object, then swapping those names with the goal's
throughout the plan: initially empty slots, and initially hypothetical objects, are
interchangeable, so the renamed plan is valid too. Every plan is replayed in the simulator before
it is returned.
"""

from __future__ import annotations

from dataclasses import dataclass

from ada.core import Atom, Exists, Formula, PlanStep, conjuncts, is_variable
from ada.core.env import Task
from ada.envs.minecraft.reference_plans import execute_reference_plan, step_to_primitive
from ada.envs.minecraft.rules import (
    CRAFTING_STATIONS,
    HYPOTHETICAL,
    CraftingRule,
    MiningRule,
    crafting_rules_for,
    mining_rules_for,
)
from ada.envs.minecraft.simulator import MinecraftSimulator
from ada.envs.minecraft.state import CraftingState, natural_key
from ada.errors import AdaError


class UnsolvableTask(AdaError):
    """The rule solver found no plan (names the task and why)."""


class _Fail(Exception):
    pass


@dataclass(frozen=True, slots=True)
class GoalTarget:
    """What a Mini Minecraft goal asks for: an item type, optionally in a given slot as a given object."""

    item: str
    slot: str | None = None
    obj: str | None = None


def goal_target(goal: Formula) -> GoalTarget:
    """Read ``(and (inventory-holding S O) (object-of-type O X))`` (constants or ``exists`` variables)."""
    body = goal
    while isinstance(body, Exists):
        body = body.body
    atoms = [c for c in conjuncts(body) if isinstance(c, Atom)]
    if len(atoms) != len(conjuncts(body)):
        raise UnsolvableTask(f"unsupported goal shape: {goal.to_pddl()}")
    types = [a for a in atoms if a.predicate == "object-of-type" and len(a.args) == 2]
    holding = [a for a in atoms if a.predicate == "inventory-holding" and len(a.args) == 2]
    if len(types) != 1 or len(holding) != 1 or holding[0].args[1] != types[0].args[0]:
        raise UnsolvableTask(f"unsupported goal shape: {goal.to_pddl()}")
    slot, obj = holding[0].args
    return GoalTarget(
        types[0].args[1],
        None if is_variable(slot) else slot,
        None if is_variable(obj) else obj,
    )


class _RulePlanner:
    def __init__(self, sim: MinecraftSimulator, state: CraftingState):
        self.sim = sim
        self.state = state
        self.steps: list[PlanStep] = []
        self.initial_hyps = frozenset(state.objects_of_type(HYPOTHETICAL))
        self._cost: dict[str, float] = {}
        self._map_types = frozenset(state.type_of(o) for o, _ in state.locations)

    # ----------------------------------------------------------------- bookkeeping

    def apply(self, step: PlanStep) -> None:
        out = self.sim.step(self.state, step_to_primitive(step))
        if not out.ok:
            raise _Fail(out.reason)
        self.state = out.state
        self.steps.append(step)

    def snapshot(self) -> tuple[CraftingState, int]:
        return self.state, len(self.steps)

    def restore(self, snap: tuple[CraftingState, int]) -> None:
        self.state, n = snap
        del self.steps[n:]

    def goto(self, tile: str) -> None:
        if self.state.agent != tile:
            self.apply(PlanStep("move-to", (self.state.agent, tile)))

    def free_slot(self, protected: frozenset[str]) -> str:
        empty = self.state.empty_slots()
        if empty:
            return empty[0]
        for s, o in self.state.held_objects():
            if o not in protected:
                self.apply(PlanStep("place-down", (s, o, self.state.agent)))
                return s
        raise _Fail("no inventory slot can be freed")

    def hypothetical(self, final: bool) -> str:
        hyps = self.state.hypotheticals()
        if not hyps:
            raise _Fail("no hypothetical object left")
        initial = [h for h in hyps if h in self.initial_hyps]
        other = [h for h in hyps if h not in self.initial_hyps]
        order = initial + other if final else other + initial
        if final and not initial:
            raise _Fail("no initially hypothetical object left for the product")
        return order[0]

    def nearest(self, objs) -> str:
        here = self.state.agent
        return min(objs, key=lambda o: (self.state.tile_of(o) != here, natural_key(o)))

    def on_map(self, type_name: str) -> list[str]:
        return [o for o, _ in self.state.locations if self.state.type_of(o) == type_name]

    # ----------------------------------------------------------------- cost estimate

    def cost(self, item: str, depth: int = 0) -> float:
        if item in self._cost:
            return self._cost[item]
        if depth > 12:
            return float("inf")
        best = 2.0 if item in self._map_types else float("inf")
        for r in mining_rules_for(item):
            if r.location in self._map_types:
                best = min(best, 2.0 + (self.cost(r.tool, depth + 1) if r.tool else 0.0))
        for c in crafting_rules_for(item):
            if self._station_types(c):
                best = min(best, 2.0 + sum(self.cost(i, depth + 1) for i in c.ingredients))
        self._cost[item] = best
        return best

    def _station_types(self, rule: CraftingRule) -> bool:
        if rule.station in self._map_types:
            return True
        return not self.sim.check_station and bool(self._map_types & set(CRAFTING_STATIONS))

    # ----------------------------------------------------------------- the recursion

    def obtain(self, item: str, protected: frozenset[str], *, create: bool = False, final: bool = False,
               as_tool: bool = False) -> str:
        """Make the agent hold an object of type ``item`` not in ``protected``; returns the object."""
        if not create:
            for _, o in self.state.held_objects():
                if self.state.type_of(o) == item and (as_tool or o not in protected):
                    return o
            found = self.on_map(item)
            if found:
                o = self.nearest(found)
                t = self.state.tile_of(o)
                assert t is not None
                self.goto(t)
                s = self.free_slot(protected)
                self.apply(PlanStep("pick-up", (s, o, t)))
                return o
        rules: list[MiningRule | CraftingRule] = [*mining_rules_for(item), *crafting_rules_for(item)]
        rules.sort(key=lambda r: self._rule_cost(r))
        reasons = []
        for rule in rules:
            snap = self.snapshot()
            try:
                if isinstance(rule, MiningRule):
                    return self._mine(rule, protected, final)
                return self._craft(rule, protected, final)
            except _Fail as e:
                reasons.append(f"{rule.name}: {e}")
                self.restore(snap)
        raise _Fail(f"cannot obtain {item} ({'; '.join(reasons) or 'no rule makes it'})")

    def _rule_cost(self, rule: MiningRule | CraftingRule) -> float:
        if isinstance(rule, MiningRule):
            return 2.0 + (self.cost(rule.tool) if rule.tool else 0.0)
        return 2.0 + sum(self.cost(i) for i in rule.ingredients)

    def _mine(self, rule: MiningRule, protected: frozenset[str], final: bool) -> str:
        sites = self.on_map(rule.location)
        if not sites:
            raise _Fail(f"no {rule.location} on the map")
        prot = protected
        tool = None
        if rule.tool is not None:
            tool = self.obtain(rule.tool, protected, as_tool=True)
            prot = protected | {tool}
        site = self.nearest(sites)
        tile = self.state.tile_of(site)
        assert tile is not None
        self.goto(tile)
        slot = self.free_slot(prot)
        target = self.hypothetical(final)
        if tool is None:
            self.apply(PlanStep(rule.name, (slot, site, target, tile)))
        else:
            tool_slot = self.state.slot_of(tool)
            assert tool_slot is not None
            self.apply(PlanStep(rule.name, (tool_slot, slot, site, tool, target, tile)))
        return target

    def _craft(self, rule: CraftingRule, protected: frozenset[str], final: bool) -> str:
        stations = self.on_map(rule.station)
        if not stations and not self.sim.check_station:
            stations = [o for o, _ in self.state.locations if self.state.type_of(o) in CRAFTING_STATIONS]
        if not stations:
            raise _Fail(f"no {rule.station} on the map")
        order = sorted(range(len(rule.ingredients)), key=lambda k: (-self.cost(rule.ingredients[k]), k))
        got: dict[int, str] = {}
        prot = set(protected)
        for k in order:
            o = self.obtain(rule.ingredients[k], frozenset(prot))
            got[k] = o
            prot.add(o)
        station = self.nearest(stations)
        tile = self.state.tile_of(station)
        assert tile is not None
        self.goto(tile)
        for k in range(len(rule.ingredients)):  # an ingredient may have been dropped meanwhile
            if self.state.slot_of(got[k]) is None:
                raise _Fail(f"lost ingredient {got[k]}")
        slot = self.free_slot(frozenset(prot))
        target = self.hypothetical(final)
        invs = tuple(self.state.slot_of(got[k]) or "" for k in range(len(rule.ingredients)))
        ings = tuple(got[k] for k in range(len(rule.ingredients)))
        self.apply(PlanStep(rule.name, invs + (slot, station) + ings + (target, tile)))
        return target


def _rename(steps: list[PlanStep], mapping: dict[str, str]) -> list[PlanStep]:
    return [PlanStep(s.action, tuple(mapping.get(a, a) for a in s.args)) for s in steps]


def solve_with_rules(task: Task, *, check_station: bool = True) -> list[PlanStep]:
    """A ground-truth high-level plan (steps of the 29 reference operators) reaching ``task``'s goal.

    Raises ``UnsolvableTask`` (naming the task and the reason) when the rules cannot reach it.
    """
    sim = MinecraftSimulator(task.problem, check_station=check_station)
    return solve_problem(sim, task_id=task.id)


def solve_problem(sim: MinecraftSimulator, task_id: str = "") -> list[PlanStep]:
    state0 = sim.initial_state()
    target = goal_target(sim.problem.goal)
    planner = _RulePlanner(sim, state0)
    specific = target.obj is not None
    if specific:
        t0 = state0.type_of(target.obj)  # type: ignore[arg-type]
        if t0 != HYPOTHETICAL and not (t0 == target.item and state0.tile_of(target.obj or "") is not None):
            raise UnsolvableTask(f"{task_id}: goal object {target.obj} is a {t0}, not a hypothetical {target.item}")
    try:
        if specific and state0.type_of(target.obj or "") == target.item:
            o = target.obj or ""
            t = state0.tile_of(o) or ""
            planner.goto(t)
            s = planner.free_slot(frozenset())
            planner.apply(PlanStep("pick-up", (s, o, t)))
            obj = o
        else:
            obj = planner.obtain(target.item, frozenset(), create=specific, final=specific)
    except _Fail as e:
        raise UnsolvableTask(f"{task_id}: {e}") from None
    steps = planner.steps
    final_slot = planner.state.slot_of(obj)
    mapping: dict[str, str] = {}
    if target.slot is not None and final_slot is not None and final_slot != target.slot:
        if target.slot not in state0.empty_slots() or final_slot not in state0.empty_slots():
            raise UnsolvableTask(f"{task_id}: goal slot {target.slot} is not interchangeable with {final_slot}")
        mapping.update({final_slot: target.slot, target.slot: final_slot})
    if target.obj is not None and obj != target.obj:
        mapping.update({obj: target.obj, target.obj: obj})
    if mapping:
        steps = _rename(steps, mapping)
    result = execute_reference_plan(sim, steps)
    if not (result.ok and result.goal_reached):
        raise UnsolvableTask(f"{task_id}: rule plan does not reach the goal ({result.reason or 'goal not met'})")
    return list(steps)
