"""Settings of the three baselines (one frozen dataclass; defaults follow Ada's where they overlap)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from ada.baselines.sandbox import SandboxLimits


@dataclass(frozen=True, slots=True)
class BaselineConfig:
    """Shared with ``ada.loop.AdaConfig`` (same meaning, same defaults): ``iterations``, ``n_goals``,
    ``goal_completions``, ``goal_supervision``, ``supervised_ids``, ``n_goal_examples``,
    ``temperature``, ``seed``. The rest is per baseline."""

    iterations: int = 2
    """Rounds over the still-unsolved tasks; each round asks the LLM again (tag iteration = round)."""
    temperature: float = 1.0
    seed: int = 0

    # Low-level Planning Only (goal proposals, as Ada's)
    n_goals: int = 4
    goal_completions: int = 1
    goal_supervision: float = 0.1
    supervised_ids: tuple[str, ...] | None = None
    n_goal_examples: int = 10

    # low-level search (Low-level Planning Only, Subgoal Prediction)
    budget: int | None = None
    """Node expansions per search; None: the environment's (``env.low_level_budget``, as Ada)."""
    use_policy: bool = True
    """Thread Ada's learned low-level policy through the searches (it is part of Ada's low-level
    search); False: plain BFS."""

    # Subgoal Prediction
    n_subgoal_samples: int = 4
    """Completions per task (one subgoal sequence each; best-of over them)."""
    max_subgoals: int = 40
    n_subgoal_examples: int = 3
    n_solved_examples: int = 5

    # Code Policy Prediction
    n_code_samples: int = 4
    """Completions per task (one program each; best-of over them)."""
    limits: SandboxLimits = field(default_factory=SandboxLimits)
    """The sandbox's limits — the deterministic ones (step budget, call depth, memory, actions,
    output) and the CPU / wall-clock safety nets; all are in ``to_dict()`` and so identify the run.
    Their defaults are defined once, in ``SandboxLimits``."""
    max_prompt_skills: int = 30
    """At most this many library skills are shown in a prompt (most recently verified first)."""
    keep_rule: str = "ran"
    """Which new skills join the library: ``ran`` (called, never raised, in a program whose trace
    replayed in the real simulator — Voyager's "verified by execution") or ``solved`` (only from
    programs that solved their task)."""

    def __post_init__(self) -> None:
        if self.keep_rule not in ("ran", "solved"):
            raise ValueError(f"keep_rule must be 'ran' or 'solved', got {self.keep_rule!r}")

    @staticmethod
    def from_ada(config, **overrides) -> "BaselineConfig":
        """The baseline settings matching an ``AdaConfig`` (e.g. a published-replay setting)."""
        shared = {f: getattr(config, f) for f in ("iterations", "temperature", "seed", "n_goals", "goal_completions",
                                                  "goal_supervision", "supervised_ids", "n_goal_examples")}
        return replace(BaselineConfig(**shared), **overrides)

    def to_dict(self) -> dict:
        d = {f: getattr(self, f) for f in self.__dataclass_fields__ if f != "limits"}
        d["limits"] = self.limits.as_dict()
        if d["supervised_ids"] is not None:
            d["supervised_ids"] = list(d["supervised_ids"])
        return d


__all__ = ["BaselineConfig"]
