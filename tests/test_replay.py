"""Replaying the authors' published GPT-3.5 runs through ada's loop (needs ../shared/data)."""

from __future__ import annotations

import pytest

from ada.runs.learning import evaluate_library, learn_benchmark, load_runs
from ada.runs.replay import PUBLISHED_COUNTS, published_supervised_ids


def test_supervised_tasks_are_the_ones_never_asked(shared_data):
    from ada.envs.registry import load_tasks

    assert published_supervised_ids("mining", load_tasks("mining")) == ("train_0", "train_1", "train_2")


@pytest.fixture(scope="module")
def mining_run(shared_data, tmp_path_factory):
    out = tmp_path_factory.mktemp("mining")
    state, setup = learn_benchmark("mining", out, llm="published", iterations=2)
    return out, state, setup


@pytest.fixture(scope="module")
def crafting_run(shared_data, tmp_path_factory):
    out = tmp_path_factory.mktemp("crafting")
    state, setup = learn_benchmark("crafting", out, llm="published", iterations=3)
    return out, state, setup


def test_mining_replay_solves_every_training_task(mining_run):
    _, state, setup = mining_run
    assert len(setup.tasks) == 100 and not setup.simulated
    assert len(state.solved) == 100
    assert state.iteration <= len(PUBLISHED_COUNTS["mining"])


def test_crafting_replay_solves_every_training_task(crafting_run):
    _, state, setup = crafting_run
    assert setup.benchmark == "crafting-exists" and setup.check_station is False
    assert len(state.solved) == 100
    assert state.iteration <= len(PUBLISHED_COUNTS["crafting"])


def test_union_of_learned_libraries_on_compositional_23(mining_run, crafting_run):
    lib, policy = load_runs([mining_run[0], crafting_run[0]])
    res = evaluate_library(lib, "compositional-23", source="generated", check_station=False, policy=policy)
    assert res.n_tasks == 23
    assert res.rate >= 0.95, res.failures


def test_every_published_command_resolves_the_task_set_by_one_function():
    from ada.runs.replay import published_task_set

    assert published_task_set("crafting") == "crafting-exists"
    assert [published_task_set(b) for b in ("mining", "crafting-exists", "alfred")] == ["mining", "crafting-exists", "alfred"]


def test_a_published_replay_keeps_the_authors_retry_rule_and_its_evaluation_follows_it(mining_run, tmp_path):
    from ada.runs.directory import RunDirectory
    from ada.runs.learning import runs_plan_around_given

    out, _, _ = mining_run
    assert RunDirectory(out).ada_config().plan_around_given is False
    assert runs_plan_around_given([out]) is False
    learn_benchmark("mining", tmp_path / "sim", llm="simulated", iterations=1, limit=3)
    assert RunDirectory(tmp_path / "sim").ada_config().plan_around_given is True
    # a merge of runs learned under both rules plans around (the default), as does a library alone
    assert runs_plan_around_given([out, tmp_path / "sim"]) is True and runs_plan_around_given([]) is True
