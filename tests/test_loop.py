"""The learning loop on small generated Mini Minecraft tasks with the simulated model (a test double)."""

from __future__ import annotations

import json

import pytest

from ada.envs.minecraft.learning import minecraft_oracle
from ada.envs.registry import environment_for, load_tasks
from ada.runs.learning import learn_benchmark
from ada.llm import LLM, SimulatedBackend
from ada.llm.simulated.rates import ErrorRates
from ada.learner.config import AdaConfig
from ada.learner.loop import learn, run_iteration
from ada.learner.state import base_name, initial_state
from _files import file_tree


@pytest.fixture(scope="module")
def small():
    tasks = load_tasks("mining", source="generated")[:8]
    return tasks, environment_for("mining")


def test_base_name():
    assert base_name("mine-wood_2") == "mine-wood"
    assert base_name("mine-wood") == "mine-wood"
    assert base_name("craft_x_10") == "craft_x"


def test_iteration_learns_operators_and_records_reasons(small):
    tasks, env = small
    llm = LLM(SimulatedBackend(minecraft_oracle(tasks), seed=3))
    state, report = run_iteration(initial_state(env), tasks, env, llm, AdaConfig(iterations=1))
    assert state.iteration == 1
    assert report.summary.solved_after == len(state.solved) > 0
    assert set(state.library.names()) >= set(env.initial_library.names())
    accepted = [c for c in report.candidates if c.status == "accepted"]
    assert accepted and all(c.b > 0 and c.s / c.b > 0.5 for c in accepted)
    for c in report.candidates:
        assert c.status in ("accepted", "rejected") and c.reason
    # every solved task really reaches its hidden goal: the records say which attempt did
    for r in report.tasks:
        assert r.solved == any(a.success for a in r.attempts)


def test_corrupted_proposals_are_rejected_with_reasons(small):
    tasks, env = small
    rates = ErrorRates(invented_predicate=0.6, truncated=0.4, wrong_arg_types=0.5)
    llm = LLM(SimulatedBackend(minecraft_oracle(tasks), seed=5, rates=rates))
    _, report = run_iteration(initial_state(env), tasks, env, llm, AdaConfig(iterations=1))
    reasons = {c.reason.split(":")[0] for c in report.candidates if c.status == "rejected"}
    repaired = [c for c in report.candidates if c.repairs]
    assert reasons & {"parse-error", "repair", "unused", "failing"}
    assert repaired, "invented predicates should be dropped by repair and recorded"


def test_learn_stops_when_everything_is_solved(small):
    tasks, env = small
    llm = LLM(SimulatedBackend(minecraft_oracle(tasks), seed=0, rates=ErrorRates.none()))
    state = learn(tasks, env, llm, AdaConfig(iterations=3))
    assert len(state.solved) == len(tasks)
    assert state.iteration <= 3


def test_same_seed_gives_identical_run_directories(tmp_path):
    kw = dict(llm="simulated:1", source="generated", seed=1, iterations=2, limit=6)
    learn_benchmark("mining", tmp_path / "a", **kw)
    learn_benchmark("mining", tmp_path / "b", **kw)
    a, b = file_tree(tmp_path / "a"), file_tree(tmp_path / "b")
    assert a.keys() == b.keys()
    differing = [k for k in a if a[k] != b[k]]
    assert differing == []


def test_resume_after_a_crash_asks_nothing_again(tmp_path):
    kw = dict(llm="simulated:2", source="generated", seed=2, iterations=2, limit=6)
    full, _ = learn_benchmark("mining", tmp_path / "full", **kw)

    class Crash(Exception):
        pass

    seen = {"n": 0}

    def crash_after_decomposing(kind, iteration, done, total, **_):
        # after the decomposition + goal batch, before the operators are asked: some answers cached,
        # others never asked
        if iteration == 0 and kind == "decompose":
            seen["n"] += 1
            raise Crash()

    with pytest.raises(Crash):
        learn_benchmark("mining", tmp_path / "cut", on_event=crash_after_decomposing, **kw)
    assert not (tmp_path / "cut/iterations/0/state.json").exists()

    from ada.llm import SqliteCache

    n_before = len(SqliteCache(tmp_path / "cut/llm-cache.sqlite"))
    resumed, _ = learn_benchmark("mining", tmp_path / "cut", resume=True)
    assert [h.solved_after for h in resumed.history] == [h.solved_after for h in full.history]
    assert resumed.library == full.library
    # resuming re-asked nothing: everything cached before the crash was served from the cache,
    # so the cache grew by exactly the calls the crashed run never made
    n_after = len(SqliteCache(tmp_path / "cut/llm-cache.sqlite"))
    n_full = len(SqliteCache(tmp_path / "full/llm-cache.sqlite"))
    assert n_after == n_full and n_before < n_full
    # resumed as if never stopped: every file byte-identical, the token counts and the cache included
    assert file_tree(tmp_path / "cut") == file_tree(tmp_path / "full")


def test_run_directory_contents(tmp_path):
    state, setup = learn_benchmark("mining", tmp_path / "r", llm="simulated", source="generated", iterations=1, limit=4)
    cfg = json.loads((tmp_path / "r/config.json").read_text())
    assert cfg["simulated"] is True and "test double" in cfg["llm"]
    summary = json.loads((tmp_path / "r/summary.json").read_text())
    assert summary["llm"]["simulated"] is True
    cands = json.loads((tmp_path / "r/iterations/0/candidates.json").read_text())
    assert all({"name", "status", "reason", "b", "s", "source", "pddl"} <= set(c) for c in cands)
    assert (tmp_path / "r/library.pddl").read_text().startswith("(define (domain")


def _toolless_mine_wood():
    # the ground-truth mine-wood without its tool: the definition a simulated or real LLM writes
    # when it leaves out a precondition
    from ada.envs.minecraft import ground_truth_library
    from ada.pddl import parse_operator

    text = ground_truth_library(True).get("mine-wood").to_pddl()
    text = text.replace("?toolinv - inventory ", "").replace("?tool - object ", "")
    text = text.replace(" (inventory-holding ?toolinv ?tool) (object-of-type ?tool Axe)", "")
    return parse_operator(text).renamed("mine-wood_0")


def test_learning_executes_minecraft_steps_directly():
    # Mini Minecraft learns by direct execution: the 1000-node search would fetch the axe and so
    # credit a definition that leaves the axe out; scoring must not
    from ada.steps import attempt_goal

    env = environment_for("mining")
    assert env.learning_execution == "direct" and env.direct_action is not None and env.low_level_budget == 1000
    assert AdaConfig().learning_execution is None and AdaConfig().operator_retries == 6
    task = next(t for t in load_tasks("mining", source="generated") if "Wood" in t.problem.goal.to_pddl())
    library = env.initial_library.with_operators([_toolless_mine_wood()])
    planner = env.planner()
    policy = initial_state(env).policy
    searched, _, _ = attempt_goal(task, task.problem.goal, library, env, planner, policy, AdaConfig())
    direct, _, tried = attempt_goal(task, task.problem.goal, library, env, planner, policy, AdaConfig(),
                                    direct=env.direct_action)
    assert searched.success
    assert not direct.success
    assert ("mine-wood_0", False) in [o for a in tried for o in a.outcomes]


def test_direct_execution_runs_the_action_the_step_names():
    # a plank recipe named as the stick recipe: its effects are a plank's, so the one primitive that
    # crafts a plank reaches them and a 1-node search credits the step; the action the step names
    # (crafting a stick from wood) does not apply, so direct execution does not
    from ada.envs.minecraft import ground_truth_library
    from ada.steps import attempt_goal

    env = environment_for("crafting")
    task = next(t for t in load_tasks("crafting", source="generated") if "WoodPlank" in t.problem.goal.to_pddl())
    misnamed = ground_truth_library(True).get("craft-wood-plank").renamed("craft-stick_7")
    library = env.initial_library.without(["craft-wood-plank"]).with_operators([misnamed])
    planner, policy = env.planner(), initial_state(env).policy
    one_node, _, _ = attempt_goal(task, task.problem.goal, library, env, planner, policy, AdaConfig(), budget=1)
    direct, _, tried = attempt_goal(task, task.problem.goal, library, env, planner, policy, AdaConfig(),
                                    direct=env.direct_action)
    assert one_node.success and not direct.success
    assert ("craft-stick_7", False) in [o for a in tried for o in a.outcomes]
    first = tried[0]
    assert first.failure == "subgoal-failed" and "craft-stick_7" in first.message
    assert "action-invalid" in first.message or "effects-not-achieved" in first.message


def test_learning_budget_option_reaches_the_config():
    from ada.errors import ConfigError
    from ada.runs.learning import resolve_setup

    assert resolve_setup("mining", llm="simulated", limit=2).config.learning_budget is None
    assert resolve_setup("mining", llm="simulated", limit=2, learning_budget=1000).config.learning_budget == 1000
    with pytest.raises(ConfigError, match="at least 1"):
        resolve_setup("mining", llm="simulated", limit=2, learning_budget=0)


def test_iterations_not_given_keep_the_configs_own():
    from ada.api import learn as api_learn
    from ada.runs.learning import resolve_setup
    import inspect

    assert resolve_setup("mining", llm="simulated", limit=2).config.iterations == AdaConfig().iterations
    assert resolve_setup("mining", llm="simulated", limit=2, config=AdaConfig(iterations=3)).config.iterations == 3
    assert resolve_setup("mining", llm="simulated", limit=2, config=AdaConfig(iterations=3),
                         iterations=1).config.iterations == 1
    # the entry points leave the default to AdaConfig instead of writing it again
    from ada.baselines.measure import measure_published, measure_simulated
    from ada.runs.cassettes import record_cassette

    for f in (api_learn, resolve_setup, record_cassette, measure_published, measure_simulated):
        assert inspect.signature(f).parameters["iterations"].default is None, f.__qualname__
