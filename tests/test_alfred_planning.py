"""Bi-level planning + execution on ALFRED with the ground-truth library (the oracle setting)."""

from __future__ import annotations

from collections import Counter

import pytest

from ada.steps.bilevel import solve_task
from ada.core.env import Task
from ada.envs.alfred.goals import hidden_goal
from ada.envs.alfred.operators import alfred_domain, ground_truth_library, initial_library
from ada.envs.alfred.problem import scene_problem
from ada.envs.alfred.pruning import PrunedPlanner
from ada.envs.alfred.simulator import AlfredSimulator
from ada.envs.alfred.bilevel import ALFRED_BUDGET, default_planner, solve
from ada.envs.alfred.toy import toy_scene
from ada.envs.alfred.traj import PddlParams
from ada.planning.fast_downward import FastDownwardPlanner

TOY_TASKS = [
    ("pick_and_place_simple", PddlParams("Mug", "DiningTable")),
    ("pick_heat_then_place_in_recep", PddlParams("Apple", "DiningTable")),
    ("pick_cool_then_place_in_recep", PddlParams("Apple", "DiningTable")),
    ("pick_clean_then_place_in_recep", PddlParams("Mug", "DiningTable")),
    ("pick_heat_then_place_in_recep", PddlParams("Tomato", "DiningTable", object_sliced=True)),
    ("look_at_obj_in_light", PddlParams("Book", "", toggle_target="FloorLamp")),
]


@pytest.fixture(scope="module")
def planner():
    return PrunedPlanner(FastDownwardPlanner())


@pytest.mark.parametrize("task_type,params", TOY_TASKS)
def test_toy_tasks_solved_with_ground_truth_operators(planner, task_type, params):
    sim = AlfredSimulator(toy_scene())
    goal = hidden_goal(task_type, params)
    task = Task("toy", task_type, scene_problem(sim, goal, "toy"))
    res, _ = solve_task(task, alfred_domain(ground_truth_library()), sim, planner, budget=ALFRED_BUDGET)
    assert res.success, (res.failure, res.message)
    # every ground-truth step is refined by (at most) one primitive action
    assert all(len(s.actions) <= 1 for s in res.steps), [(s.operator, s.actions) for s in res.steps]


def test_initial_library_cannot_heat(planner):
    sim = AlfredSimulator(toy_scene())
    goal = hidden_goal("pick_heat_then_place_in_recep", PddlParams("Apple", "DiningTable"))
    task = Task("toy", "", scene_problem(sim, goal, "toy"))
    res, _ = solve_task(task, alfred_domain(initial_library()), sim, planner, budget=ALFRED_BUDGET)
    assert not res.success and res.failure.value == "plan-not-found"


def test_real_tasks_one_per_type(shared_data):
    from ada.envs.alfred.tasks import load_records, task_for_record

    first = {}
    for r in load_records("filtered", str(shared_data)):
        if r.split == "train":
            first.setdefault(r.goal_prefix, r)
    assert len(first) == 8
    picked = {k: task_for_record(r, r.file_name, "alfred-223", str(shared_data)) for k, r in first.items()}
    planner = default_planner()
    for t in picked.values():
        res, _ = solve(t, planner=planner, data_root=shared_data)
        assert res.success, (t.id, res.failure, res.message)
        assert res.nodes_expanded <= ALFRED_BUDGET * len(res.steps)


def sweep(name, shared_data):
    from ada.envs.alfred.tasks import load_benchmark

    planner = default_planner()
    results = Counter()
    failed = []
    for t in load_benchmark(name, shared_data):
        res, _ = solve(t, planner=planner, data_root=shared_data)
        results[res.success] += 1
        if not res.success:
            failed.append((t.id, res.failure, res.message))
    return results, failed


@pytest.mark.slow
def test_alfred_223_bilevel(shared_data):
    results, failed = sweep("alfred-223", shared_data)
    assert results[True] >= 0.95 * 223, failed


@pytest.mark.slow
def test_all_trials_bilevel(shared_data):
    results, failed = sweep("alfred-all", shared_data)
    assert results[True] >= 0.95 * sum(results.values()), failed
