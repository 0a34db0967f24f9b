"""Settings of the three baselines. The settings Ada and the baselines share — iterations,
temperature, seed, the goal samples (``n_goals``, ``goal_completions``), the goal supervision,
``n_goal_examples`` — come from one base class (``ada.learner.config.SamplingConfig``), so their defaults
are defined once and a baseline gets Ada's sampling budget unless a cell says otherwise; the rest is
per baseline."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from ada.baselines.sandbox import SandboxLimits
from ada.learner.config import SHARED_FIELDS, SamplingConfig


class BaselineConfig(SamplingConfig):
    """The baselines' settings (``SamplingConfig`` fields shared with ``ada.learner.config.AdaConfig``)."""

    # low-level search (Low-level Planning Only, Subgoal Prediction)
    budget: int | None = Field(None, ge=0)
    """Node expansions per search; None: the environment's (``env.low_level_budget``, as Ada)."""
    use_policy: bool = True
    """Thread Ada's learned low-level policy through the searches (it is part of Ada's low-level
    search); False: plain BFS."""

    # Subgoal Prediction
    n_subgoal_samples: int = Field(4, ge=1)
    """Completions per task (one subgoal sequence each; best-of over them) — the same sampling
    budget as Ada's 4 decompositions."""
    max_subgoals: int = Field(40, ge=1)
    n_subgoal_examples: int = Field(3, ge=0)
    n_solved_examples: int = Field(5, ge=0)

    # Code Policy Prediction
    n_code_samples: int = Field(4, ge=1)
    """Completions per task (one program each; best-of over them)."""
    limits: SandboxLimits = SandboxLimits()
    """The sandbox's limits — the deterministic ones (step budget, call depth, memory, actions,
    output) and the CPU / wall-clock safety nets; all are in ``to_dict()`` and so identify the run.
    Their defaults are defined once, in ``SandboxLimits``."""
    max_prompt_skills: int = Field(30, ge=0)
    """At most this many library skills are shown in a prompt (most recently verified first)."""
    keep_rule: Literal["ran", "solved"] = "ran"
    """Which new skills join the library: ``ran`` (called, never raised, in a program whose trace
    replayed in the real simulator — Voyager's "verified by execution") or ``solved`` (only from
    programs that solved their task)."""

    @staticmethod
    def from_ada(config, **overrides) -> "BaselineConfig":
        """The baseline settings matching an ``AdaConfig`` (e.g. a published-replay setting): every
        shared setting (``ada.learner.config.SHARED_FIELDS``) is taken from it."""
        shared = {f: getattr(config, f) for f in SHARED_FIELDS}
        return BaselineConfig(**{**shared, **overrides})


__all__ = ["BaselineConfig"]
