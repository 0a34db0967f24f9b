"""The configuration tree (ada.learner.config, ada.core.settings): validated, keyed errors, defaults defined once,
and Ada and the baselines given the same sampling settings (like-for-like cells)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ada.baselines import BaselineConfig
from ada.learner.config import SHARED_FIELDS, AdaConfig, SamplingConfig
from ada.errors import ConfigError
from ada.lowlevel.policy import PolicyConfig
from ada.planning.budget import PlanningBudget


def test_shared_settings_have_one_definition_and_equal_defaults():
    assert set(SHARED_FIELDS) <= set(AdaConfig.model_fields) & set(BaselineConfig.model_fields)
    for f in SHARED_FIELDS:
        assert getattr(AdaConfig(), f) == getattr(BaselineConfig(), f), f
        # the field object is inherited, not redeclared
        assert AdaConfig.model_fields[f].default == SamplingConfig.model_fields[f].default
    assert AdaConfig().goal_completions == BaselineConfig().goal_completions == 4  # the paper's 4 goal samples


@pytest.mark.parametrize("cls, bad, key", [
    (AdaConfig, dict(iterations=0), "iterations"),
    (AdaConfig, dict(planning={"max_evaluations": 0}), "planning.max_evaluations"),
    (AdaConfig, dict(scoring={"tau_r": 2}), "scoring.tau_r"),
    (AdaConfig, dict(balance="sideways"), "balance"),
    (AdaConfig, dict(n_goal=3), "n_goal"),
    (BaselineConfig, dict(limits={"max_steps": 0}), "limits.max_steps"),
    (BaselineConfig, dict(keep_rule="maybe"), "keep_rule"),
    (PolicyConfig, dict(max_bindings=0), "max_bindings"),
    (PlanningBudget, dict(safety_seconds=-1), "safety_seconds"),
])
def test_invalid_settings_are_config_errors_naming_the_key(cls, bad, key):
    with pytest.raises(ConfigError) as e:
        cls(**bad)
    assert e.value.key == key and str(e.value).startswith(key + ":")


def test_updated_validates_and_keeps_the_rest():
    c = AdaConfig(seed=3).updated(iterations=5)
    assert (c.iterations, c.seed) == (5, 3)
    with pytest.raises(ConfigError, match="iterations"):
        c.updated(iterations=-1)


@settings(max_examples=40, deadline=None)
@given(it=st.integers(1, 9), seed=st.integers(0, 10**6), evals=st.integers(1, 10**7),
       ids=st.none() | st.lists(st.text(min_size=1, max_size=5), max_size=3).map(tuple))
def test_to_dict_from_dict_round_trip(it, seed, evals, ids):
    c = AdaConfig(iterations=it, seed=seed, planning=PlanningBudget(max_evaluations=evals), supervised_ids=ids)
    assert AdaConfig.from_dict(c.to_dict()) == c


def test_a_stored_config_from_before_work_budgets_still_reads():
    d = AdaConfig().to_dict()
    d.pop("planning")
    d["planner_timeout"] = 30.0
    assert AdaConfig.from_dict(d) == AdaConfig()


def test_a_baseline_takes_every_shared_setting_from_adas_config():
    """``BaselineConfig.from_ada`` (what a baseline cell and the published replay use) carries each
    shared setting of the given Ada config, not the defaults: every one is set off its default here."""
    changed = {}
    for f, info in SamplingConfig.model_fields.items():
        d = info.default
        changed[f] = (not d) if isinstance(d, bool) else (d + 1 if isinstance(d, int) else
                                                          round(d / 2, 3) if isinstance(d, float) else d)
    changed["supervised_ids"] = ("train_1", "train_2")  # its default is None
    assert all(changed[f] != SamplingConfig.model_fields[f].default for f in SHARED_FIELDS), changed
    ada = AdaConfig(**changed)
    b = BaselineConfig.from_ada(ada)
    assert {f: getattr(b, f) for f in SHARED_FIELDS} == {f: getattr(ada, f) for f in SHARED_FIELDS}


@pytest.mark.parametrize("name", ["table1-offline.toml", "table1-published.toml", "pddl-worlds.toml"])
def test_every_baseline_cell_is_like_for_like_with_adas_cell_of_the_same_benchmark(name):
    """Ada's cell and each baseline's cell of the same benchmark, LLM source and seed share their task
    set, iterations, budget and station check (``like_for_like_mismatches``)."""
    from ada.experiments.cells import expand_cells, like_for_like_mismatches
    from ada.experiments.config import load_config
    from ada.io.paths import PROJECT_ROOT

    path = PROJECT_ROOT / "experiments" / name
    assert path.exists(), f"{name} is shipped"
    assert like_for_like_mismatches(expand_cells(load_config(path))) == []


def test_a_mismatched_baseline_cell_is_reported():
    from ada.experiments.cells import expand_cells, like_for_like_mismatches
    from ada.experiments.config import parse_config_text

    text = """
[experiment]
name = "mismatch"
systems = ["ada", "lowlevel"]
benchmarks = ["mining"]
seeds = [0]
iterations = 2
llm = "simulated"
source = "generated"

[[cell]]
system = "lowlevel"
benchmark = "mining"
iterations = 3
"""
    found = like_for_like_mismatches(expand_cells(parse_config_text(text)))
    assert found == ["lowlevel-mining-simulated-s0: iterations = 3, but ada-mining-simulated-s0 has 2"], found
