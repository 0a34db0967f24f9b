"""``run_baseline(name, tasks, env, llm, config)``: one entry point for the three baselines."""

from __future__ import annotations

from typing import Callable, Sequence

from ada.baselines.code_policy import run_code_policy
from ada.baselines.config import BaselineConfig
from ada.baselines.lowlevel_only import run_lowlevel_only
from ada.baselines.results import BaselineResult
from ada.baselines.subgoals import run_subgoal_prediction
from ada.core.env import Task
from ada.envs.base import LearningEnvironment
from ada.errors import ConfigError
from ada.llm import LLM
from ada.baselines.systems import ALIASES as SYSTEM_ALIASES
from ada.baselines.systems import BASELINE_NAMES, baseline_id

BASELINES: dict[str, Callable[..., BaselineResult]] = {
    "lowlevel-only": run_lowlevel_only,
    "subgoals": run_subgoal_prediction,
    "code-policy": run_code_policy,
}

ALIASES = {alias: BASELINE_NAMES[sid] for alias, sid in SYSTEM_ALIASES.items()} | {
    sid: name for sid, name in BASELINE_NAMES.items()}
"""Every spelling of a baseline (from the one table, ``ada.baselines.systems``) -> its name here."""

PAPER_RESULTS = {
    # the paper's Table 1 (percent of tasks solved): Mining, Crafting, Compositional, ALFRED
    "lowlevel-only": {"mining": 31, "crafting": 9, "compositional": 9, "alfred": 21},
    "subgoals": {"mining": 33, "crafting": 36, "compositional": 6, "alfred": 2},
    "code-policy": {"mining": 15, "crafting": 39, "compositional": 10, "alfred": 2},
}


def baseline_name(name: str) -> str:
    """``lowlevel``, ``lowlevel-only``, ``llm+p``, ``codepolicy``, ``voyager``, ... -> the baseline's name."""
    try:
        return baseline_id(name)
    except ValueError:
        raise ConfigError(f"unknown baseline {name!r} (known: {', '.join(BASELINES)}; aliases: "
                          f"{', '.join(sorted(set(ALIASES) - set(BASELINES)))})") from None


def run_baseline(
    name: str,
    tasks: Sequence[Task],
    env: LearningEnvironment,
    llm: LLM,
    config=None,
    on_event: Callable[..., None] | None = None,
) -> BaselineResult:
    """Run baseline ``name`` on ``tasks``. ``config``: a ``BaselineConfig``, an ``ada.learner.loop.AdaConfig``
    (its shared settings are taken, e.g. from ``ada.runs.replay.replay_setting``) or None (defaults)."""
    if config is None:
        config = BaselineConfig()
    elif not isinstance(config, BaselineConfig):
        config = BaselineConfig.from_ada(config)
    return BASELINES[baseline_name(name)](tuple(tasks), env, llm, config, on_event)


__all__ = ["ALIASES", "BASELINES", "PAPER_RESULTS", "baseline_name", "run_baseline"]
