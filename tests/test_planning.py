"""Planner interface: Fast Downward adapter, unified-planning route, cache, validation."""

from __future__ import annotations

import json

import pytest

from ada.cli import example_paths
from ada.core import Plan, PlanStep
from ada.pddl import parse_domain, parse_formula, parse_problem
from ada.planning import CachedPlanner, FastDownwardPlanner, PlanCache, PlanStatus, make_planner, validate_plan
from ada.planning.cache import plan_key
from ada.errors import ConfigError


@pytest.fixture(scope="module")
def example():
    d, p = example_paths()
    return parse_domain(d.read_text()), parse_problem(p.read_text())


def test_fast_downward_solves_example_and_plan_validates(example):
    dom, prob = example
    r = FastDownwardPlanner().plan(dom, prob, timeout=60)
    assert r.status is PlanStatus.SOLVED, r.message
    assert validate_plan(dom, prob, r.plan).valid
    assert r.plan.steps[-1].action == "assemble"
    assert dict(r.timings)["fd"] > 0


def test_unsolvable_is_a_result(example):
    dom, prob = example
    r = FastDownwardPlanner().plan(dom, prob.with_goal(parse_formula("(and (holding g1) (holding s1))")), 60)
    assert r.status is PlanStatus.UNSOLVABLE


def test_bad_problem_is_an_error_result(example):
    dom, prob = example
    r = FastDownwardPlanner().plan(dom, prob.with_goal(parse_formula("(holding no-such-object)")), 60)
    assert r.status is PlanStatus.ERROR and "exit code" in r.message


def test_validation_rejects_bad_plans(example):
    dom, prob = example
    bad = validate_plan(dom, prob, Plan((PlanStep("pick", ("g1", "store")),)))
    assert not bad.valid and bad.failing_step == 0 and "precondition" in bad.reason
    short = validate_plan(dom, prob, Plan((PlanStep("move", ("hall", "store")),)))
    assert not short.valid and short.failing_step is None and "goal" in short.reason
    typed = validate_plan(dom, prob, Plan((PlanStep("move", ("g1", "store")),)))
    assert not typed.valid and "type" in typed.reason
    arity = validate_plan(dom, prob, Plan((PlanStep("move", ("hall",)),)))
    assert not arity.valid and "arguments" in arity.reason


def test_cache_hits_in_memory_and_on_disk(example, tmp_path):
    dom, prob = example

    class Counting:
        name = "counting-fd"
        calls = 0

        def plan(self, d, p, timeout=60.0):
            Counting.calls += 1
            return FastDownwardPlanner().plan(d, p, timeout)

    cp = CachedPlanner(Counting(), PlanCache(tmp_path))
    first = cp.plan(dom, prob)
    second = cp.plan(dom, prob)
    assert Counting.calls == 1 and not first.cached and second.cached
    assert second.plan == first.plan
    fresh = CachedPlanner(Counting(), PlanCache(tmp_path))
    third = fresh.plan(dom, prob)
    assert Counting.calls == 1 and third.cached and third.plan == first.plan
    assert plan_key("x", dom, prob) != plan_key("x", dom, prob.with_goal(parse_formula("(hand-empty)")))


def test_plan_key_follows_the_planning_code(example, tmp_path, monkeypatch):
    """A cache directory shared across code versions must not return an older planner's plan: the
    key holds the hash of ada/core and ada/planning, and that hash follows their bytes alone."""
    from ada.planning import cache

    dom, prob = example
    before = plan_key("x", dom, prob)
    for sub in ("core", "planning", "envs"):
        (tmp_path / sub).mkdir()
        (tmp_path / sub / "m.py").write_text("X = 1\n")
    monkeypatch.setattr(cache, "_CODE", tmp_path)
    cache.planning_code_version.cache_clear()
    try:
        v1 = cache.planning_code_version()
        assert plan_key("x", dom, prob) != before
        cache.planning_code_version.cache_clear()
        (tmp_path / "envs" / "m.py").write_text("X = 2\n")  # outside the planning code: same key
        assert cache.planning_code_version() == v1
        cache.planning_code_version.cache_clear()
        (tmp_path / "planning" / "m.py").write_text("X = 2\n")
        v2 = cache.planning_code_version()
        assert v2 != v1 and len(v2) == 16
    finally:
        cache.planning_code_version.cache_clear()


def test_unified_planning_route_matches(example):
    dom, prob = example
    r = make_planner("up").plan(dom, prob, 60)
    assert r.status is PlanStatus.SOLVED, r.message
    assert validate_plan(dom, prob, r.plan).valid


def test_unknown_planner_name():
    with pytest.raises(ConfigError):
        make_planner("nope")


def test_reference_mining_train_0(shared_data, reference_domain_text):
    dom = parse_domain(reference_domain_text)
    data = json.loads((shared_data / "ada-reference/data/dataset/crafting_world_v20230204_mining_only/dataset.json").read_text())
    prob = parse_problem(data["train"][0]["problem_pddl"])
    r = FastDownwardPlanner().plan(dom, prob, 120)
    assert r.status is PlanStatus.SOLVED
    assert validate_plan(dom, prob, r.plan).valid
    # names come back in the model's case (Fast Downward lower-cases everything)
    assert all(s.action in dom.library for s in r.plan)
