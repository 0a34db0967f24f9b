"""The authors' compositional check file: parsing, problem reconstruction, replay of all 23 plans."""

from __future__ import annotations

import pytest

from ada.core import And, Atom, Exists, Param
from ada.envs.minecraft import ALL_OUTCOMES, MinecraftSimulator, execute_reference_plan, solve_with_rules
from ada.envs.minecraft.paths import has_reference_data, shared_data_root
from ada.envs.minecraft.solutions import (
    load_reference_solutions,
    parse_goal_notation,
    parse_solutions,
    parse_step,
    replay_reference_solutions,
    solution_task,
)
from ada.errors import ParseError

needs_data = pytest.mark.skipif(not has_reference_data(), reason=f"shared data not found at {shared_data_root()}")

SAMPLE = """composition_solution.txt

-----------------  ------------------------------------------------------------------
goal               exists(?i: inventory: exists(?o: object: and(inventory-holding(V::?i, V::?o), object-of-type(V::?o, OBJ::Wood))))
plan_length        4
plan               action::move-to(?t1=t1, ?t2=t5)
                   action::pick-up(?i=i1, ?x=o12, ?t=t5)
                   action::move-to(?t1=t5, ?t2=t9)
                   action::mine-wood_2(?t=t9, ?x=o4, ?toolinv=i1, ?tool=o12, ?targetinv=i2, ?target=o14)
-----------------  ------------------------------------------------------------------
Success rate: 1 / 1 = 1.0
"""


def test_parse_goal_notation():
    g = parse_goal_notation("exists(?i: inventory: exists(?o: object: and(inventory-holding(V::?i, V::?o), "
                            "object-of-type(V::?o, OBJ::WoodPlank))))")
    assert g == Exists((Param("?i", "inventory"),), Exists((Param("?o", "object"),), And((
        Atom("inventory-holding", ("?i", "?o")), Atom("object-of-type", ("?o", "WoodPlank"))))))
    with pytest.raises(ParseError):
        parse_goal_notation("exists(?i: inventory: and(")
    with pytest.raises(ParseError):
        parse_goal_notation("agent-at(V::t1) extra")


def test_parse_sample_and_replay_it():
    (sol,) = parse_solutions(SAMPLE)
    assert sol.goal_item == "Wood" and sol.plan_length == 4
    assert parse_step("action::pick-up(?i=i1, ?x=o12, ?t=t5)").binding() == {"?i": "i1", "?x": "o12", "?t": "t5"}
    task = solution_task(sol)
    init = task.problem.init
    assert Atom("object-at", ("o12", "t5")) in init and Atom("object-at", ("o4", "t9")) in init
    assert Atom("object-of-type", ("o12", "Axe")) in init and Atom("object-of-type", ("o4", "Tree")) in init
    res = execute_reference_plan(MinecraftSimulator(task.problem, check_station=False), sol.steps)
    assert res.ok and res.goal_reached


def test_malformed_files_raise():
    with pytest.raises(ParseError):
        parse_solutions(SAMPLE.replace("plan_length        4", "plan_length        5"))
    with pytest.raises(ParseError):
        parse_solutions("plan_length 3\n")
    with pytest.raises(ParseError):
        parse_step("action::move-to(t1, t2)")


@needs_data
def test_all_authors_plans_execute_and_reach_their_goal():
    sols = load_reference_solutions()
    assert len(sols) == 23
    assert sorted(s.goal_item for s in sols) == sorted(ALL_OUTCOMES)
    results = replay_reference_solutions()
    failures = [(s.goal_item, r.failed_step, r.reason) for s, _, r in results if not (r.ok and r.goal_reached)]
    assert failures == []
    # the rebuilt problems only have one (Work)Station: the rule solver needs check_station=False too
    for _, task, _ in results:
        assert solve_with_rules(task, check_station=False)
