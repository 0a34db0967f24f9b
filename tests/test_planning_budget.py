"""Work budgets decide planner outcomes; the wall clock is only a safety net (ada.planning.budget)."""

from __future__ import annotations

import time

import pytest

from ada.core.work import NON_REPRODUCIBLE, Work
from ada.errors import ConfigError
from ada.planning.base import PlanStatus
from ada.planning.budget import PlanningBudget, WorkLimitReached, WorkMeter
from ada.planning.cache import CachedPlanner, PlanCache
from ada.planning.lifted import LiftedPlanner


def _task():
    from ada.envs.minecraft import generate_benchmark, ground_truth_library, vocabulary
    from ada.core.domain import Domain

    task = generate_benchmark("crafting", seed=3)[0]
    return Domain(vocabulary(), ground_truth_library()), task.problem


def test_budget_validates_and_keys_only_result_deciding_limits():
    assert PlanningBudget().key == PlanningBudget(safety_seconds=1.0).key  # the net decides nothing
    assert PlanningBudget(max_evaluations=5).key != PlanningBudget().key
    for bad in (dict(max_evaluations=0), dict(max_grounding=-1), dict(safety_seconds=0)):
        with pytest.raises(ConfigError):
            PlanningBudget(**bad)


def test_meter_counts_and_stops_at_its_limit():
    m = WorkMeter("grounding", 10, float("inf"))
    m.charge(4)
    m.charge(6)
    assert m.used == 10
    with pytest.raises(WorkLimitReached, match="grounding budget of 10"):
        m.charge()


def test_solved_call_reports_its_work_deterministically():
    domain, problem = _task()
    a = LiftedPlanner().plan(domain, problem)
    b = LiftedPlanner().plan(domain, problem)
    assert a.status is PlanStatus.SOLVED and not a.non_reproducible
    assert a.evaluated and a.evaluated > 0 and a.grounding and a.grounding > 0
    assert (a.plan, a.work) == (b.plan, b.work)
    assert a.work == Work(expansions=a.expanded, evaluations=a.evaluated, generated=a.generated,
                          grounding=a.grounding, planner_calls=1)


def test_evaluation_budget_ends_the_search_deterministically_and_is_cached():
    domain, problem = _task()
    need = LiftedPlanner().plan(domain, problem).evaluated
    small = LiftedPlanner(budget=PlanningBudget(max_evaluations=max(1, need // 2)))
    r = small.plan(domain, problem)
    assert r.status is PlanStatus.LIMIT and r.evaluated == max(1, need // 2) and not r.non_reproducible
    assert "evaluations exhausted" in r.message
    cache = PlanCache()
    cp = CachedPlanner(small, cache)
    cp.plan(domain, problem)
    hit = cp.plan(domain, problem)
    assert hit.cached and hit.status is PlanStatus.LIMIT and hit.work == r.work  # work of the original call
    # another budget is another planner name, so another cache entry
    assert CachedPlanner(LiftedPlanner(), cache).plan(domain, problem).status is PlanStatus.SOLVED


def test_grounding_budget_ends_the_call_deterministically():
    domain, problem = _task()
    r1 = LiftedPlanner(budget=PlanningBudget(max_grounding=50)).plan(domain, problem)
    r2 = LiftedPlanner(budget=PlanningBudget(max_grounding=50)).plan(domain, problem)
    assert r1.status is PlanStatus.LIMIT and "grounding budget" in r1.message
    assert r1.grounding == r2.grounding and r1.grounding > 50


def test_safety_net_hit_is_non_reproducible_and_never_cached():
    domain, problem = _task()
    cache = PlanCache()
    r = CachedPlanner(LiftedPlanner(), cache).plan(domain, problem, timeout=1e-9)
    assert r.status is PlanStatus.TIMEOUT and r.non_reproducible and "non-reproducible" in r.message
    assert not cache._memory  # nothing stored: the next call plans again


def _evaluate(**kw):
    from ada.envs.minecraft import ground_truth_library
    from ada.runs.learning import evaluate_library

    return evaluate_library(ground_truth_library(), "crafting", source="generated", limit=4, **kw)


def test_evaluation_is_identical_when_the_clock_runs_ten_times_fast(monkeypatch):
    normal = _evaluate()
    real = time.perf_counter
    origin = real()
    monkeypatch.setattr(time, "perf_counter", lambda: origin + 10.0 * (real() - origin))
    fast = _evaluate()
    assert normal.tasks == fast.tasks  # solved ids, failures and work counts
    assert normal.work.evaluations > 0 and normal.work.lowlevel_nodes > 0
    assert not normal.non_reproducible and not fast.non_reproducible


def test_evaluation_reports_safety_net_hits_as_non_reproducible_not_unsolved():
    from ada.learner.config import AdaConfig

    res = _evaluate(config=AdaConfig(operator_retries=6, planning=PlanningBudget(safety_seconds=1e-9)))
    assert set(res.non_reproducible) == {t.task_id for t in res.tasks} and not res.solved
    assert all(t.failure.startswith(NON_REPRODUCIBLE) for t in res.tasks)


def test_evaluation_of_chosen_task_ids():
    from ada.envs.minecraft import generate_benchmark

    ids = [t.id for t in generate_benchmark("crafting", seed=0)[:4]]
    res = _evaluate(task_ids=[ids[2], ids[0]])
    assert [t.task_id for t in res.tasks] == [ids[0], ids[2]]  # the benchmark's order
    with pytest.raises(ConfigError, match="unknown task id"):
        _evaluate(task_ids=["no-such-task"])


def test_each_benchmark_has_its_default_budget_and_a_set_budget_wins():
    from ada.envs.alfred.learning import ALFRED_MAX_EVALUATIONS
    from ada.envs.registry import default_budget
    from ada.experiments.cells import expand_cells
    from ada.experiments.config import parse_config_text
    from ada.planning.budget import DEFAULT_MAX_EVALUATIONS

    assert default_budget("mining") == PlanningBudget()
    assert default_budget("alfred").max_evaluations == ALFRED_MAX_EVALUATIONS < DEFAULT_MAX_EVALUATIONS
    assert default_budget("alfred").max_grounding == PlanningBudget().max_grounding
    text = '[experiment]\nname = "b"\nsystems = ["ada"]\nbenchmarks = ["mining", "alfred"]\n'
    cells = {c.benchmark: c for c in expand_cells(parse_config_text(text))}
    assert cells["mining"].max_evaluations == DEFAULT_MAX_EVALUATIONS
    assert cells["alfred"].max_evaluations == ALFRED_MAX_EVALUATIONS
    set_ = {c.benchmark: c for c in expand_cells(parse_config_text(text + "max_evaluations = 777\n"))}
    assert set_["mining"].max_evaluations == set_["alfred"].max_evaluations == 777
    assert set_["alfred"].max_grounding == PlanningBudget().max_grounding
    from ada.experiments.cells import cell_key

    assert cell_key(cells["alfred"]) != cell_key(set_["alfred"])  # the budget is part of the cell's key


def test_search_stopped_by_the_safety_net_reports_the_work_it_did(monkeypatch):
    from types import SimpleNamespace

    from ada.core.domain import Domain
    from ada.envs.minecraft import generate_benchmark, ground_truth_library, vocabulary
    import ada.planning.lifted.search as search

    domain = Domain(vocabulary(), ground_truth_library())
    # a task whose search needs more than one clock check (the search looks every 32 evaluations)
    problem, need = next((t.problem, r.evaluated) for t in generate_benchmark("compositional", seed=0)
                         if (r := LiftedPlanner().plan(domain, t.problem)).evaluated > 40)
    ticks = iter([0.0])  # the first look at the clock is before the deadline, every later one after it
    monkeypatch.setattr(search, "time", SimpleNamespace(perf_counter=lambda: next(ticks, float("inf"))))
    r = LiftedPlanner().plan(domain, problem)
    assert r.status is PlanStatus.TIMEOUT and r.non_reproducible
    assert r.evaluated == 32 < need and r.expanded > 0 and r.generated > 0
