"""The PDDL worlds' oracle (the simulated model's ground truth, a TEST DOUBLE): its plans are kept in
the run directory, so a resumed or interrupted run does not search for them again, and preparing it
reports progress."""

from __future__ import annotations

import json

import pytest

import ada.envs.pddl.oracle as oracle
from ada.envs.pddl import builtin_world
from ada.errors import ConfigError, FileFormatError
from ada.runs.learning import LLMOptions, learn_benchmark
from ada.runs.directory import ORACLE
from test_pddl_names import ROVERS  # the rovers repro: plans that name a waypoint twice


@pytest.fixture()
def counted_plans(monkeypatch):
    """Count the planner calls the oracle makes (its in-process cache cleared, so each counts)."""
    calls: list[str] = []
    real = oracle._plan.__wrapped__

    def plan(domain, problem, distinct, budget, planner):
        calls.append(problem.name)
        return real(domain, problem, distinct, budget, planner)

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




@pytest.fixture()
def rovers_files(tmp_path):
    """A user's world whose own plans need coinciding parameters (every problem: ``communicate`` names a
    waypoint twice)."""
    (tmp_path / "rovers.pddl").write_text(ROVERS)
    probs = tmp_path / "problems"
    probs.mkdir()
    for i, (start, sampled) in enumerate((("w0", "w0"), ("w0", "w0"), ("w1", "w0")), 1):
        (probs / f"p{i}.pddl").write_text(
            f"(define (problem p{i}) (:domain rovers-mini) (:objects r - rover w0 w1 - waypoint)"
            f" (:init (at r {start}) (visible w0 w1) (visible w1 w0) (sample {sampled})) (:goal (sent {sampled})))")
    return dict(domain=str(tmp_path / "rovers.pddl"), problems=str(probs), given=["navigate"])


def test_a_user_worlds_parameter_semantics_are_decided_in_the_run_with_progress_and_kept(
        tmp_path, rovers_files, counted_plans):
    """The decision plans every problem with the domain's own actions: that happens once the run
    directory exists (progress shown, plans kept in its oracle store), and a resume plans nothing."""
    run = tmp_path / "run"
    seen: list[tuple[str, int, int, bool]] = []

    def watch(kind, iteration, done=0, total=0, **_):
        if "ground-truth plans" in kind:
            seen.append((kind, done, total, (run / "config.json").exists()))

    state, setup = learn_benchmark(None, run, llm="simulated:0", iterations=1, on_event=watch, **rovers_files)
    decided = [s for s in seen if s[0].startswith("parameter semantics")]
    assert decided and all(in_run for *_, in_run in decided)  # decided inside the run directory
    assert ("parameter semantics: ground-truth plans, injective parameters", 3, 3, True) in decided
    assert any("plain parameters" in k for k, *_ in decided)
    assert any("plain PDDL parameter semantics" in n for n in setup.env.notes)
    assert len(state.solved) == 3
    stored = json.loads((run / ORACLE).read_text())["plans"]
    # each problem planned twice (injective for the decision, plain for it and the oracle), once each ...
    assert len(stored) == len(counted_plans) == 6
    planned = len(counted_plans)
    _, again = learn_benchmark(None, run, resume=True, iterations=1)
    assert len(counted_plans) == planned  # ... and a resume plans none of them again
    assert any("plain PDDL parameter semantics" in n for n in again.env.notes)


def test_an_interrupted_decision_keeps_its_plans_and_resumes(tmp_path, rovers_files, counted_plans):
    run = tmp_path / "run"

    def stop_at_second(kind, iteration, done=0, total=0, **_):
        if kind.startswith("parameter semantics") and done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        learn_benchmark(None, run, llm="simulated:0", iterations=1, on_event=stop_at_second, **rovers_files)
    assert (run / "config.json").exists() and len(json.loads((run / ORACLE).read_text())["plans"]) == 2
    planned = len(counted_plans)
    state, _ = learn_benchmark(None, run, resume=True)
    assert len(state.solved) == 3
    assert len(counted_plans) - planned == 1 + 3  # p3 injective, then each plain (the decision; the oracle reuses them)


def test_the_oracle_plans_with_the_runs_planner(tmp_path, counted_plans, monkeypatch):
    """``--planner`` reaches the simulated model's oracle: its sketches are what the run's own planner
    finds, and they are kept under another key than the default planner's."""
    used: list[str] = []
    real = oracle._plan

    def plan(domain, problem, distinct, budget, planner):
        used.append(planner)
        return real(domain, problem, distinct, budget, planner)

    monkeypatch.setattr(oracle, "_plan", plan)
    world = builtin_world("blocksworld")
    tasks = world.tasks(seed=0)[:1]
    store = tmp_path / ORACLE
    oracle.pddl_oracle(world, tasks, store=store)
    oracle.pddl_oracle(world, tasks, planner="fd", store=store)
    assert used == ["lifted", "fd"] and len(json.loads(store.read_text())["plans"]) == 2


def test_stored_plans_read_back_through_the_plan_parser(tmp_path):
    from ada.core.problem import PlanStep

    store = tmp_path / ORACLE
    plans = {"a": (PlanStep("Pick-Up", ("b1",)), PlanStep("stack", ("b1", "B2"))), "b": None}
    oracle.write_plan_store(store, plans)
    assert oracle.read_plan_store(store) == plans


def test_a_safety_net_hit_is_no_plan_for_now_but_never_stored(tmp_path, monkeypatch, caplog):
    """A ground-truth call that ends on the wall-clock safety net (or an error) is not decided by counted
    work: the task gets no sketch this time, a warning says why, and nothing is stored, so a resume
    (here: the next call) plans it again."""
    import ada.envs.pddl.world as world_mod
    from ada.planning.base import PlanResult, PlanStatus

    class SafetyNet:
        def plan(self, domain, problem, timeout):
            return PlanResult(PlanStatus.TIMEOUT, "fake", message="the 120 s safety net")

    monkeypatch.setattr(world_mod, "make_world_planner", lambda name, distinct, budget: SafetyNet())
    oracle._plan.cache_clear()
    world = builtin_world("blocksworld")
    tasks = world.tasks(seed=0)[:2]
    store = tmp_path / ORACLE
    with caplog.at_level("WARNING", logger="ada"):
        plans = oracle.ground_truth_plans(world, tasks, store=store)
    assert plans == {t.id: None for t in tasks} and not store.exists()
    assert "safety net" in caplog.text and tasks[0].id in caplog.text
    monkeypatch.undo()
    assert all(oracle.ground_truth_plans(world, tasks, store=store).values())  # planned again, now solved
