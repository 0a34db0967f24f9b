"""The rule solver on every reference task: its plan, run in the simulator, meets the hidden goal."""

from __future__ import annotations

import pytest

from ada.core import Atom
from ada.envs.minecraft import (
    GoalTarget,
    MinecraftSimulator,
    UnsolvableTask,
    execute_reference_plan,
    goal_target,
    load_benchmark,
    solve_with_rules,
)
from ada.envs.minecraft.generator import exists_goal_pddl, problem_pddl
from ada.envs.minecraft.paths import has_reference_data, shared_data_root
from ada.core.env import Task
from ada.pddl import parse_formula, parse_problem

needs_data = pytest.mark.skipif(not has_reference_data(), reason=f"shared data not found at {shared_data_root()}")


@needs_data
@pytest.mark.parametrize("name", ["mining", "crafting", "crafting-exists", "compositional"])
@pytest.mark.parametrize("check_station", [True, False])
def test_every_reference_task_is_solved(name, check_station):
    tasks = load_benchmark(name)
    assert len(tasks) == 110
    for task in tasks:
        plan = solve_with_rules(task, check_station=check_station)
        sim = MinecraftSimulator(task.problem, check_station=check_station)
        res = execute_reference_plan(sim, plan)
        assert res.ok and res.goal_reached, (task.id, res.reason)
        assert not sim.goal_satisfied(sim.initial_state())


def test_goal_target():
    assert goal_target(parse_formula("(and (inventory-holding i3 o17) (object-of-type o17 Wood))")) == \
        GoalTarget("Wood", "i3", "o17")
    assert goal_target(parse_formula(exists_goal_pddl("Bed"))) == GoalTarget("Bed")
    with pytest.raises(UnsolvableTask):
        goal_target(parse_formula("(or (agent-at t1) (agent-at t2))"))


def _task(locations, items, goal, slots=3):
    return Task("t", "", parse_problem(problem_pddl("t", 8, slots, locations, items, goal)))


def test_named_slot_and_object_goal_is_met_by_renaming():
    # only i3/o9 satisfy the goal; the solver plans with the first free slot and renames
    task = _task([("Tree", 3), ("WorkStation", 5)], [("Axe", 2)],
                 "(and (inventory-holding i2 o5) (object-of-type o5 WoodPlank))")
    plan = solve_with_rules(task)
    assert plan[-1].action == "craft-wood-plank" and plan[-1].args[1] == "i2" and plan[-1].args[4] == "o5"


def test_unsolvable_task_names_the_reason():
    task = _task([("WorkStation", 5)], [("Axe", 2)], exists_goal_pddl("WoodPlank"))
    with pytest.raises(UnsolvableTask, match="Tree"):
        solve_with_rules(task)


def test_slots_are_freed_by_placing_down_unneeded_tools():
    # an arrow from scratch with 5 slots needs the axe and pickaxe put down at some point
    task = _task([("Tree", 1), ("WorkStation", 2), ("WeaponStation", 3), ("Furnace", 4), ("IronOreVein", 5),
                  ("CoalOreVein", 6), ("Chicken", 7)], [("Axe", 8), ("Pickaxe", 8)], exists_goal_pddl("Arrow"),
                 slots=4)
    plan = solve_with_rules(task)
    assert any(s.action == "place-down" for s in plan)
    sim = MinecraftSimulator(task.problem)
    res = execute_reference_plan(sim, plan)
    assert res.goal_reached
    arrows = [o for _, o in res.state.held_objects() if res.state.type_of(o) == "Arrow"]
    assert len(arrows) == 1 and Atom("object-of-type", (arrows[0], "Arrow")) in sim.abstract(res.state)
