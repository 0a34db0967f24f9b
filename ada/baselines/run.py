"""``run_baseline(name, tasks, env, llm, config)``: one entry point for the three baselines."""

from __future__ import annotations

from typing import Callable, Sequence

from ada.baselines.code_policy import run_code_policy
from ada.baselines.config import BaselineConfig
from ada.baselines.lowlevel_only import run_lowlevel_only
from ada.baselines.results import BaselineResult
from ada.baselines.subgoals import run_subgoal_prediction
from ada.core.env import Task
from ada.environments import LearningEnvironment
from ada.errors import ConfigError
from ada.llm import LLM

BASELINES: dict[str, Callable[..., BaselineResult]] = {
    "lowlevel-only": run_lowlevel_only,
    "subgoals": run_subgoal_prediction,
    "code-policy": run_code_policy,
}

ALIASES = {
    "low-level-planning-only": "lowlevel-only", "llm+p": "lowlevel-only", "llmp": "lowlevel-only",
    "subgoal-prediction": "subgoals", "saycan": "subgoals",
    "code-policy-prediction": "code-policy", "voyager": "code-policy", "code": "code-policy",
}

PAPER_RESULTS = {
    # the paper's Table 1 (percent of tasks solved): Mining, Crafting, Compositional, ALFRED
    "lowlevel-only": {"mining": 31, "crafting": 9, "compositional": 9, "alfred": 21},
    "subgoals": {"mining": 33, "crafting": 36, "compositional": 6, "alfred": 2},
    "code-policy": {"mining": 15, "crafting": 39, "compositional": 10, "alfred": 2},
}


def baseline_name(name: str) -> str:
    key = name.strip().lower().replace("_", "-").replace(" ", "-")
    key = ALIASES.get(key, key)
    if key not in BASELINES:
        raise ConfigError(f"unknown baseline {name!r} (known: {', '.join(BASELINES)}; aliases: {', '.join(sorted(ALIASES))})")
    return key


def run_baseline(
    name: str,
    tasks: Sequence[Task],
    env: LearningEnvironment,
    llm: LLM,
    config=None,
    on_event: Callable[..., None] | None = None,
) -> BaselineResult:
    """Run baseline ``name`` on ``tasks``. ``config``: a ``BaselineConfig``, an ``ada.loop.AdaConfig``
    (its shared settings are taken, e.g. from ``ada.replay.replay_setting``) or None (defaults)."""
    if config is None:
        config = BaselineConfig()
    elif not isinstance(config, BaselineConfig):
        config = BaselineConfig.from_ada(config)
    return BASELINES[baseline_name(name)](tuple(tasks), env, llm, config, on_event)


__all__ = ["ALIASES", "BASELINES", "PAPER_RESULTS", "baseline_name", "run_baseline"]
