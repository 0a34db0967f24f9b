"""benchmarks/planners.py's Powerlifted peer: the goal compilation (runnable without Powerlifted)
and, where benchmarks/peers/build_powerlifted.sh has built it, one call per configuration."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def planners():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import planners as mod
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    return mod


def _task(bench: str, data):
    from ada.core.domain import Domain
    from ada.envs.registry import environment_for, load_tasks

    env = environment_for(bench)
    task = next(iter(load_tasks(bench, source="reference", splits=None, data_root=data)))
    return Domain(env.vocabulary, env.ground_truth_library), task.problem


def test_exists_goal_becomes_a_goal_action(planners, shared_data, tmp_path):
    from ada.core.formula import Atom
    from ada.core.problem import Plan
    from ada.pddl.parser import parse_domain, parse_problem
    from ada.planning.lifted import LiftedPlanner
    from ada.planning.validate import validate_plan

    domain, problem = _task("crafting-exists", shared_data)
    assert "(exists" in problem.goal.to_pddl()
    d2, p2, action = planners.powerlifted_task(domain, problem)
    assert action == "reach-goal" and p2.goal == Atom("goal-reached", ())
    goal_op = d2.library.get(action)
    assert [v.name for v in goal_op.parameters] == ["?i", "?o"]  # the goal's existential variables
    assert [o.name for o in d2.library][:-1] == [o.name for o in domain.library]  # the rest unchanged
    # the PDDL written for Powerlifted has no exists left and reads back
    dp, pp = planners._write_pddl(d2, p2, tmp_path)
    assert "exists" not in dp.read_text() + pp.read_text()
    parse_problem(pp.read_text(), str(pp)), parse_domain(dp.read_text(), str(dp))
    # the compiled task is solvable, its plans end with the goal action, and without it they solve
    # the original task
    r = LiftedPlanner().plan(d2, p2, 60)
    assert r.plan is not None, r.message
    assert validate_plan(d2, p2, r.plan).valid
    assert r.plan.steps[-1].action == action
    stripped = Plan(tuple(r.plan.steps[:-1]))
    assert validate_plan(domain, problem, stripped).valid


def test_plain_goal_passes_unchanged(planners, shared_data):
    domain, problem = _task("mining", shared_data)
    d2, p2, action = planners.powerlifted_task(domain, problem)
    assert action is None and p2 == problem and tuple(d2.library) == tuple(domain.library)


def test_prenex_renames_apart_and_refuses_exists_under_or(planners):
    from ada.core.formula import And, Atom, Exists, Or, Param

    f = And((Exists((Param("?x", "t"),), Atom("p", ("?x",))), Exists((Param("?x", "t"),), Atom("q", ("?x",)))))
    variables, body = planners._prenex(f, set())
    assert [v.name for v in variables] == ["?x", "?x_"]
    assert body == And((Atom("p", ("?x",)), Atom("q", ("?x_",))))
    with pytest.raises(ValueError):
        planners._prenex(Or((Exists((Param("?x", "t"),), Atom("p", ("?x",))), Atom("q", ()))), set())


def test_missing_build_is_a_skip_with_the_build_command(planners, tmp_path, monkeypatch):
    monkeypatch.setenv("ADA_POWERLIFTED_CACHE", str(tmp_path / "none"))
    why = planners.available("powerlifted:gbfs-add")
    assert why and "build_powerlifted.sh" in why


@pytest.mark.parametrize("config", ["gbfs-add", "lazy-po-ff", "alt-bfws1-ff"])
@pytest.mark.parametrize("bench", ["mining", "crafting-exists"])
def test_powerlifted_plans_are_valid(planners, shared_data, bench, config):
    why = planners.available("powerlifted")
    if why:
        pytest.skip(why)
    from ada.planning.validate import validate_plan

    domain, problem = _task(bench, shared_data)
    status, plan, expanded, _evaluated, message = planners.run_powerlifted(domain, problem, 60, 4096, config=config)
    assert status == "solved", message
    assert validate_plan(domain, problem, plan).valid
    assert expanded is not None
