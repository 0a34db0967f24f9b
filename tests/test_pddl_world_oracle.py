"""The PDDL worlds' oracle (the simulated model's ground truth, a TEST DOUBLE): its plans are kept in
the run directory, so a resumed or interrupted run does not search for them again, and preparing it
reports progress."""

from __future__ import annotations

import json

import pytest

import ada.envs.pddl.oracle as oracle
from ada.envs.pddl import builtin_world
from ada.errors import ConfigError, FileFormatError
from ada.learning import LLMOptions, learn_benchmark
from ada.runs import ORACLE


@pytest.fixture()
def counted_plans(monkeypatch):
    """Count the planner calls the oracle makes (its in-process cache cleared, so each counts)."""
    calls: list[str] = []
    real = oracle._plan.__wrapped__

    def plan(domain, problem, distinct, budget):
        calls.append(problem.name)
        return real(domain, problem, distinct, budget)

    monkeypatch.setattr(oracle, "_plan", plan)
    return calls


def test_plans_are_kept_in_the_store_and_read_back_without_planning(tmp_path, counted_plans):
    world = builtin_world("blocksworld")
    tasks = world.tasks(seed=0)[:4]
    store = tmp_path / ORACLE
    progress: list[tuple[int, int]] = []
    first = oracle.ground_truth_plans(world, tasks, store=store, on_progress=lambda d, t: progress.append((d, t)))
    assert len(counted_plans) == 4 and progress == [(1, 4), (2, 4), (3, 4), (4, 4)]
    assert all(p for p in first.values())  # the ground truth solves these
    again = oracle.ground_truth_plans(world, tasks, store=store)
    assert again == first and len(counted_plans) == 4  # read back, nothing planned again
    # another question (other parameter semantics) is not answered from the store
    oracle.ground_truth_plans(world, tasks[:1], store=store, distinct_parameters=False)
    assert len(counted_plans) == 5


def test_a_damaged_store_is_refused_naming_the_file(tmp_path):
    store = tmp_path / ORACLE
    world = builtin_world("blocksworld")
    tasks = world.tasks(seed=0)[:1]
    for text in ("{", json.dumps({"format": 99, "plans": {}}), json.dumps({"format": 1, "plans": {"k": ["Lift x"]}})):
        store.write_text(text)
        with pytest.raises(FileFormatError, match=ORACLE):
            oracle.ground_truth_plans(world, tasks, store=store)


def test_a_run_interrupted_while_the_oracle_is_prepared_resumes_without_planning_again(tmp_path, counted_plans):
    run = tmp_path / "run"
    options = dict(llm="simulated:0", source="generated", limit=5)

    def stop_at_third(kind, iteration, done, total, **_):
        if kind.startswith("simulated model") and done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        learn_benchmark("pddl:blocksworld", run, on_event=stop_at_third, **options)
    assert (run / ORACLE).exists() and (run / "config.json").exists()  # the preparation's work is kept
    assert len(json.loads((run / ORACLE).read_text())["plans"]) == 3
    planned = len(counted_plans)
    state, setup = learn_benchmark("pddl:blocksworld", run, resume=True)
    assert len(counted_plans) - planned == len(setup.tasks) - 3  # only the tasks not yet planned
    assert state.iteration >= 1
    # a third start reads every plan back
    planned = len(counted_plans)
    learn_benchmark("pddl:blocksworld", run, resume=True, iterations=state.iteration)
    assert len(counted_plans) == planned


def test_a_start_refused_before_any_answer_leaves_no_oracle_behind(tmp_path, counted_plans):
    """Refused after the oracle was prepared (another model as the endpoint): the same command can
    be retried, so nothing is left, the oracle's file included."""
    run = tmp_path / "run"
    with pytest.raises(ConfigError, match="is not the run's model"):
        learn_benchmark("pddl:blocksworld", run, llm="simulated:0", source="generated", limit=2,
                        llm_options=LLMOptions(endpoint="openai:x@http://127.0.0.1:1/v1"))
    assert counted_plans and not run.exists()


def test_a_damaged_store_stops_a_resume_with_what_to_do(tmp_path):
    from typer.testing import CliRunner

    from ada.cli import app

    run = tmp_path / "run"
    r = CliRunner().invoke(app, ["learn", "pddl:blocksworld", "--llm", "simulated:0", "--limit", "2", "--iterations",
                                 "1", "--out", str(run)])
    assert r.exit_code == 0, r.output
    (run / ORACLE).write_text("{")
    r = CliRunner().invoke(app, ["learn", "--resume", str(run), "--iterations", "2"])
    text = " ".join(r.output.split())
    assert r.exit_code == 2 and ORACLE in text and "delete it" in text, text
