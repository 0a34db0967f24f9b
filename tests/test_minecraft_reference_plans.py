"""Mapping high-level reference-encoded steps to primitive actions and executing plans."""

from __future__ import annotations

import pytest

from ada.core import PlanStep
from ada.envs.minecraft import (
    MinecraftSimulator,
    NamedStep,
    execute_reference_plan,
    generate_benchmark,
    ground_step_for,
    primitive_for,
    solve_with_rules,
    step_to_primitive,
)
from ada.envs.minecraft.generator import problem_pddl
from ada.errors import SimulatorError
from ada.pddl import parse_plan, parse_problem


@pytest.fixture
def sim():
    # o1 Tree@t3, o2 WorkStation@t2, o3 Axe@t1, hypotheticals o4 o5 o6, slots i1..i3
    text = problem_pddl("p", 4, 3, [("Tree", 3), ("WorkStation", 2)], [("Axe", 1)],
                        "(and (inventory-holding i3 o6) (object-of-type o6 WoodPlank))")
    return MinecraftSimulator(parse_problem(text))


PLAN_TEXT = """
(pick-up i1 o3 t1)
(move-to t1 t3)
(mine-wood i1 i2 o1 o3 o4 t3)
(move-to t3 t2)
(craft-wood-plank i2 i3 o2 o4 o6 t2)
"""


def test_a_positional_ground_truth_plan_executes(sim):
    plan = parse_plan(PLAN_TEXT)
    res = execute_reference_plan(sim, plan.steps)
    assert res.ok and res.goal_reached and res.executed == 5
    assert [p.action for p in res.primitive] == ["pick-up", "move-to", "mine", "move-to", "craft"]
    assert res.primitive[-1] == PlanStep("craft", ("t2", "o2", "WoodPlank", "i3", "o6", "i2", "o4"))


def test_a_failing_step_is_reported(sim):
    steps = list(parse_plan(PLAN_TEXT).steps)
    steps[2] = PlanStep("mine-wood", ("i1", "i2", "o1", "o3", "o4", "t2"))  # wrong tile
    res = execute_reference_plan(sim, steps)
    assert not res.ok and res.executed == 2 and "agent" in res.reason
    assert res.state == res.states[-1]
    assert not res.goal_reached


def test_named_steps_of_learned_operators(sim):
    steps = [
        NamedStep("pick-up", (("?i", "i1"), ("?x", "o3"), ("?t", "t1"))),
        NamedStep("move-to", (("?t1", "t1"), ("?t2", "t3"))),
        NamedStep("mine-wood_2", (("?t", "t3"), ("?x", "o1"), ("?toolinv", "i1"), ("?tool", "o3"),
                                  ("?targetinv", "i2"), ("?target", "o4"))),
        NamedStep("move-to", (("?t1", "t3"), ("?t2", "t2"))),
        NamedStep("craft-wood-plank_0", (("?t", "t2"), ("?station", "o2"), ("?ingredientinv", "i2"),
                                         ("?ingredient", "o4"), ("?targetinv", "i3"), ("?target", "o6"))),
    ]
    res = execute_reference_plan(sim, steps)
    assert res.ok and res.goal_reached


def test_primitive_for_names():
    b = {"?t": "t1", "?station": "o1", "?ingredientinv1": "i1", "?ingredient1": "o2",
         "?ingredientinv2": "i1", "?ingredient2": "o2", "?targetinv": "i2", "?target": "o3"}
    # craft-bowl_1 stands for bowl1/bowl2 (both Bowl); a doubly-bound ingredient is one object
    assert primitive_for("craft-bowl_1", b) == PlanStep("craft", ("t1", "o1", "Bowl", "i2", "o3", "i1", "o2"))
    assert primitive_for("mine-coal1_0", {"?t": "t1", "?x": "o1", "?targetinv": "i1", "?target": "o2"}).action == "mine"
    with pytest.raises(SimulatorError):
        primitive_for("fly", {})
    with pytest.raises(SimulatorError):
        primitive_for("mine-wood", {"?t": "t1"})
    with pytest.raises(SimulatorError):
        step_to_primitive(PlanStep("craft-stick_0", ("a",)))
    with pytest.raises(SimulatorError):
        step_to_primitive(PlanStep("move-to", ("t1",)))


def test_ground_step_for_inverts_step_to_primitive():
    for task in generate_benchmark("compositional", seed=2, n_train=8, n_valid=0):
        sim = MinecraftSimulator(task.problem)
        state = sim.initial_state()
        for step in solve_with_rules(task):
            prim = step_to_primitive(step)
            out = sim.step(state, prim)
            assert out.ok
            assert ground_step_for(state, prim, out.reason) == step
            state = out.state
