"""Relevance pruning keeps what the goal can need and drops the rest."""

from __future__ import annotations

from ada.envs.alfred import toy
from ada.envs.alfred.goals import hidden_goal
from ada.envs.alfred.operators import alfred_domain, ground_truth_library
from ada.envs.alfred.problem import scene_problem
from ada.envs.alfred.pruning import PrunedPlanner, prune_problem, relevant_types
from ada.envs.alfred.simulator import AlfredSimulator
from ada.envs.alfred.toy import toy_scene
from ada.envs.alfred.traj import PddlParams
from ada.planning.base import PlanResult, PlanStatus


def toy_problem(task_type, params):
    sim = AlfredSimulator(toy_scene())
    return scene_problem(sim, hidden_goal(task_type, params), "toy")


def test_relevant_types_follow_the_library():
    dom = alfred_domain(ground_truth_library())
    place = relevant_types(dom, hidden_goal("pick_and_place_simple", PddlParams("Mug", "DiningTable")))
    heat = relevant_types(dom, hidden_goal("pick_heat_then_place_in_recep", PddlParams("Mug", "DiningTable", object_sliced=True)))
    assert {"MugType", "DiningTableType"} <= place and "MicrowaveType" not in place and "KnifeType" not in place
    assert {"MicrowaveType", "KnifeType", "ButterKnifeType"} <= heat


def test_prune_keeps_containers_and_locations():
    dom = alfred_domain(ground_truth_library())
    p = toy_problem("pick_clean_then_place_in_recep", PddlParams("Fork", "DiningTable"))
    small = prune_problem(dom, p)
    names = {o.name for o in small.objects}
    assert {toy.FORK, toy.MUG, toy.CAB, toy.TABLE, toy.SINK, toy.L_COUNTER, toy.L_TABLE, toy.L_SINK, toy.L_START} <= names
    assert toy.BOOK not in names and toy.MW not in names and toy.L_MW not in names and toy.APPLE not in names
    kinds = {o.name for o in p.objects}
    assert all(x in names or x not in kinds for a in small.init for x in a.args)
    assert small.goal == p.goal and len(small.init) < len(p.init)


class Scripted:
    """A fake planner: unsolvable on problems smaller than ``n`` objects."""

    name = "scripted"

    def __init__(self, n):
        self.n, self.calls = n, []

    def plan(self, domain, problem, timeout=60.0):
        self.calls.append(len(problem.objects))
        if len(problem.objects) < self.n:
            return PlanResult(PlanStatus.UNSOLVABLE, self.name)
        return PlanResult(PlanStatus.SOLVED, self.name, timings=(("search", 0.0),))


def test_pruned_planner_falls_back_to_the_full_problem():
    dom = alfred_domain(ground_truth_library())
    p = toy_problem("pick_and_place_simple", PddlParams("Mug", "DiningTable"))
    inner = Scripted(len(p.objects))
    res = PrunedPlanner(inner).plan(dom, p)
    assert res.solved and inner.calls[0] < inner.calls[1] == len(p.objects) and "full" in res.message
    inner2 = Scripted(len(p.objects))
    assert not PrunedPlanner(inner2, fallback=False).plan(dom, p).solved and len(inner2.calls) == 1
