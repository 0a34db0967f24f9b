"""From high-level operator steps (the reference encoding) to primitive simulator actions.

A step of the ground-truth library (``(mine-wood i1 i2 o4 o12 o14 t10)``, positional arguments in
the operator's parameter order) or of a learned library with named arguments
(``mine-wood_2(?t=t10, ?x=o4, ...)``, as in the authors' ``_cw_final_solutions.txt``) maps to one
primitive action: the argument roles are read from the reference parameter names (``?t``, ``?x``,
``?tool``, ``?toolinv``, ``?target``, ``?targetinv``, ``?station``, ``?ingredientK``,
``?ingredientinvK``, or unnumbered ``?ingredient``/``?ingredientinv``) and the product from the
rule the operator name stands for.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Sequence, Union

from ada.core import Library, Operator, PlanStep
from ada.envs.minecraft.ground_truth import ground_truth_library
from ada.envs.minecraft.rules import CraftingRule, MiningRule, rule_for_operator_name
from ada.envs.minecraft.simulator import MinecraftSimulator, craft, mine, move_to, pick_up, place_down
from ada.envs.minecraft.state import CraftingState
from ada.errors import SimulatorError


@dataclass(frozen=True, slots=True)
class NamedStep:
    """A high-level step with named arguments: ``name(?param=value, ...)``."""

    name: str
    bindings: tuple[tuple[str, str], ...]

    def binding(self) -> dict[str, str]:
        return {(k if k.startswith("?") else "?" + k): v for k, v in self.bindings}

    def to_plan_step(self, operator: Operator) -> PlanStep:
        b = self.binding()
        return PlanStep(self.name, tuple(b[p.name] for p in operator.parameters))

    def __str__(self) -> str:
        return f"{self.name}(" + ", ".join(f"{k}={v}" for k, v in self.bindings) + ")"


Step = Union[PlanStep, NamedStep]


def bind_step(step: PlanStep, operator: Operator) -> dict[str, str]:
    if len(step.args) != len(operator.parameters):
        raise SimulatorError(
            f"{step.to_pddl()}: {operator.name} takes {len(operator.parameters)} arguments, got {len(step.args)}")
    return {p.name: a for p, a in zip(operator.parameters, step.args)}


def primitive_for(name: str, bindings: Mapping[str, str]) -> PlanStep:
    """The primitive action for high-level operator ``name`` applied with ``bindings`` (param -> object)."""
    b = {(k if k.startswith("?") else "?" + k): v for k, v in bindings.items()}

    def need(*keys: str) -> tuple[str, ...]:
        missing = [k for k in keys if k not in b]
        if missing:
            raise SimulatorError(f"{name}: cannot map to a primitive action, missing arguments {missing}")
        return tuple(b[k] for k in keys)

    base = re.sub(r"_\d+$", "", name)
    if base == "move-to":
        return move_to(*need("?t1", "?t2"))
    if base == "pick-up":
        i, x, t = need("?i", "?x", "?t")
        return pick_up(i, x, t)
    if base == "place-down":
        i, x, t = need("?i", "?x", "?t")
        return place_down(i, x, t)
    rules = rule_for_operator_name(name)
    if not rules:
        raise SimulatorError(f"{name}: no Mini Minecraft rule has this name")
    rule = rules[0]
    if isinstance(rule, MiningRule):
        t, x, s, target = need("?t", "?x", "?targetinv", "?target")
        if "?tool" in b and "?toolinv" in b:
            return mine(t, x, s, target, b["?toolinv"], b["?tool"])
        return mine(t, x, s, target)
    assert isinstance(rule, CraftingRule)
    t, station, s, target = need("?t", "?station", "?targetinv", "?target")
    pairs: list[tuple[str, ...]] = []
    if "?ingredient" in b or "?ingredientinv" in b:  # a one-ingredient operator with unnumbered names
        pairs.append(need("?ingredientinv", "?ingredient"))
    k = 1
    while f"?ingredient{k}" in b or f"?ingredientinv{k}" in b:
        pairs.append(need(f"?ingredientinv{k}", f"?ingredient{k}"))
        k += 1
    if not pairs:
        raise SimulatorError(f"{name}: no ingredient arguments")
    # Two ingredient parameters bound to the same slot and object denote one held object (a learned
    # operator asking for "two planks" unifies both with the same plank): it is consumed once.
    pairs = list(dict.fromkeys(pairs))
    return craft(t, station, rule.product, s, target, pairs)


def step_to_primitive(step: Step, library: Library | None = None) -> PlanStep:
    """Map one high-level step (ground-truth positional, or named) to a primitive action."""
    if isinstance(step, NamedStep):
        return primitive_for(step.name, step.binding())
    lib = library if library is not None else ground_truth_library()
    op = lib.get(step.action)
    if op is None:
        raise SimulatorError(f"{step.action}: not an operator of the library (pass NamedStep for learned names)")
    return primitive_for(op.name, bind_step(step, op))


@dataclass(frozen=True, slots=True)
class PlanExecution:
    """The result of running a high-level plan in the simulator."""

    ok: bool
    state: CraftingState
    executed: int
    primitive: tuple[PlanStep, ...] = ()
    failed_step: str = ""
    reason: str = ""
    goal_reached: bool = False
    states: tuple[CraftingState, ...] = field(default=(), repr=False)


def execute_reference_plan(
    simulator: MinecraftSimulator,
    steps: Iterable[Step],
    state: CraftingState | None = None,
    library: Library | None = None,
) -> PlanExecution:
    """Run high-level steps (ground-truth or named) in the simulator; stops at the first failure.

    ``goal_reached`` tells whether the simulator's hidden goal holds in the final state.
    """
    current = simulator.initial_state() if state is None else state
    prims: list[PlanStep] = []
    states = [current]
    done = 0
    for step in steps:
        try:
            prim = step_to_primitive(step, library)
        except SimulatorError as e:
            return PlanExecution(False, current, done, tuple(prims), str(step), str(e),
                                 simulator.goal_satisfied(current), tuple(states))
        out = simulator.step(current, prim)
        if not out.ok:
            return PlanExecution(False, current, done, tuple(prims), str(step), out.reason,
                                 simulator.goal_satisfied(current), tuple(states))
        current = out.state
        prims.append(prim)
        states.append(current)
        done += 1
    return PlanExecution(True, current, done, tuple(prims), "", "", simulator.goal_satisfied(current), tuple(states))


def plan_reaches_goal(simulator: MinecraftSimulator, steps: Sequence[Step], library: Library | None = None) -> bool:
    res = execute_reference_plan(simulator, steps, library=library)
    return res.ok and res.goal_reached


def ground_step_for(state: CraftingState, primitive: PlanStep, rule_name: str = "") -> PlanStep:
    """The ground-truth operator step a valid primitive action in ``state`` performs.

    ``rule_name`` is the rule the simulator applied (``StepOutcome.reason`` of a successful mine or
    craft). A tool held while mining a resource that needs none is dropped from the step; craft
    ingredients are put in the rule's order. The inverse of ``step_to_primitive``.
    """
    from ada.envs.minecraft.rules import rule_named

    a = primitive.args
    if primitive.action in ("move-to", "pick-up", "place-down"):
        return PlanStep(primitive.action, a)
    rule = rule_named(rule_name)
    if primitive.action == "mine":
        if not isinstance(rule, MiningRule):
            raise SimulatorError(f"{primitive.to_pddl()}: {rule_name!r} is not a mining rule")
        t, x, s, target = a[:4]
        if rule.tool is None:
            return PlanStep(rule.name, (s, x, target, t))
        return PlanStep(rule.name, (a[4], s, x, a[5], target, t))
    if primitive.action == "craft":
        if not isinstance(rule, CraftingRule):
            raise SimulatorError(f"{primitive.to_pddl()}: {rule_name!r} is not a crafting rule")
        t, station, _product, s, target = a[:5]
        pairs = [(a[k], a[k + 1]) for k in range(5, len(a), 2)]
        ordered = []
        for ing in rule.ingredients:
            match = next((p for p in pairs if state.type_of(p[1]) == ing and p not in ordered), None)
            if match is None:
                raise SimulatorError(f"{primitive.to_pddl()}: no held {ing} for {rule.name}")
            ordered.append(match)
        return PlanStep(rule.name, tuple(p[0] for p in ordered) + (s, station) + tuple(p[1] for p in ordered)
                        + (target, t))
    raise SimulatorError(f"unknown primitive action {primitive.action!r}")
