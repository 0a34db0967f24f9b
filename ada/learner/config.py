"""ada's configuration tree (pydantic, frozen; each default defined once, on its field).

::

    AdaConfig                      the learning loop (Algorithm 1)
      ├─ SamplingConfig fields     shared with the baselines: iterations, temperature, seed, goal samples
      ├─ scoring: ScoringConfig    the acceptance rule (ada.learner.acceptance)
      ├─ planning: PlanningBudget  the planner's work budget and safety net (ada.planning.budget)
      └─ completion: CompletionLimits  max_tokens per LLM step (bounded completions)
    BaselineConfig                 the three baselines (ada.baselines.config): SamplingConfig fields,
      └─ limits: SandboxLimits     the code-policy sandbox
    ExperimentConfig               an experiment TOML (ada.experiments.config)
      └─ planning: PlanningBudget
    PolicyConfig                   the low-level policy's limits (ada.lowlevel.policy)

Values are validated when built (``AdaConfig(iterations=0)`` is a ``ConfigError`` naming
``iterations``); ``updated(**changes)`` returns a validated copy; ``to_dict`` / ``from_dict`` are the
JSON forms written to and read from run directories.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from pydantic import Field, ValidationError

from ada.errors import ConfigError
from ada.planning.budget import PlanningBudget
from ada.learner.acceptance import ScoringConfig
from ada.core.settings import Settings, settings_error


class SamplingConfig(Settings):
    """What Ada and the baselines share, with the same meaning and defaults (the paper's settings:
    gpt-3.5-turbo-16k at temperature 1.0, 4 goal samples per task, 2 iterations, best-of)."""

    iterations: int = Field(2, ge=1)
    """Learning iterations (Ada) / rounds over the still-unsolved tasks (baselines)."""
    temperature: float = Field(1.0, ge=0.0, le=2.0)
    seed: int = Field(0, ge=0)
    n_goals: int = Field(4, ge=1)
    """At most this many distinct candidate goals per task (best-of over them)."""
    goal_completions: int = Field(4, ge=1)
    """Completions asked per goal request — the paper's 4 goal samples; each may hold up to
    ``n_goals`` goals, and the first ``n_goals`` distinct ones are kept."""
    goal_supervision: float = Field(0.1, ge=0.0, le=1.0)
    """Fraction of the tasks whose true goal is given (prompt examples and their planning goal)."""
    supervised_ids: tuple[str, ...] | None = None
    """The goal-supervised tasks (their true goals are prompt examples and their planning goal).
    None: a ``goal_supervision`` fraction drawn with the seed."""
    n_goal_examples: int = Field(10, ge=0)


class CompletionLimits(Settings):
    """``max_tokens`` per LLM step, counted per item the request asks for (a goal request asks for
    up to ``n_goals`` goals, an operator request for up to ``n_definitions`` definitions, a
    decomposition request for one plan): the request's ``max_tokens`` is the item's figure times
    the items asked. None: unbounded (runs started before completions were bounded).

    The defaults are sized from the authors' published GPT-3.5 completions
    (``benchmarks/completion_lengths.py``): the longest of each step (goal 1,016 characters, an
    ALFRED goal with its reasoning; decomposition 817; one operator definition 3,153) at a cautious 2
    characters per token (GPT tokenizers give about 3-4 on PDDL, SmolLM2's about 1.9), times 1.5,
    rounded up to a multiple of 128. A small model that writes long chatter may need more; a
    completion cut at its limit is recorded as cut (``finish_reason="length"``) and its unreadable
    rest is rejected by parsing, like any malformed answer."""

    goal: int | None = Field(768, ge=1)
    decompose: int | None = Field(640, ge=1)
    operator: int | None = Field(2432, ge=1)

    STEPS: ClassVar[tuple[str, ...]] = ("goal", "decompose", "operator")

    def max_tokens(self, step: str, items: int = 1) -> int | None:
        """The ``max_tokens`` of a ``step`` request asking for ``items`` items (None: unbounded)."""
        per = getattr(self, step)
        return None if per is None else per * max(1, items)

    @classmethod
    def unbounded(cls) -> "CompletionLimits":
        return cls(goal=None, decompose=None, operator=None)

    @classmethod
    def from_spec(cls, spec: str) -> "CompletionLimits":
        """``goal=N,decompose=N,operator=N`` (any subset; the others keep their defaults; ``none`` as a
        value: unbounded), or ``none`` for every step unbounded (the command line's ``--max-tokens``)."""
        text = spec.strip()
        if text.lower() == "none":
            return cls.unbounded()
        values: dict[str, int | None] = {}
        for part in filter(None, (x.strip() for x in text.split(","))):
            step, sep, value = part.partition("=")
            step = step.strip()
            if not sep or step not in cls.STEPS:
                raise ConfigError(f"--max-tokens {spec!r}: expected STEP=N for steps {', '.join(cls.STEPS)} "
                                  f"(comma-separated), or none")
            v = value.strip()
            if v.lower() == "none":
                values[step] = None
            elif v.isdigit() and int(v) >= 1:
                values[step] = int(v)
            else:
                raise ConfigError(f"--max-tokens {spec!r}: {step} needs a whole number of tokens >= 1 or none, got {v!r}")
        if not values:
            raise ConfigError(f"--max-tokens {spec!r}: give STEP=N (steps {', '.join(cls.STEPS)}) or none")
        return cls().updated(**values)

    def to_spec(self) -> str:
        return ",".join(f"{k}={'none' if getattr(self, k) is None else getattr(self, k)}" for k in self.STEPS)


SHARED_FIELDS = tuple(SamplingConfig.model_fields)
"""The settings Ada and the baselines share (a test asserts equal defaults and equal values per cell)."""


class AdaConfig(SamplingConfig):
    """Loop settings. Defaults follow the paper (gpt-3.5-turbo-16k, temperature 1.0, 4 goal
    samples, 4 decompositions, 3 definitions per name, 2 iterations, best-of)."""

    n_plan_samples: int = Field(4, ge=1)
    n_definitions: int = Field(3, ge=1)
    operator_completions: int = Field(3, ge=1)
    """Completions per operator request — the paper's 3 definitions per name; each completion may
    hold up to ``n_definitions`` definitions, and the first ``n_definitions`` distinct ones (after
    repair) become candidates."""
    n_solved_examples: int = Field(5, ge=0)
    n_constructed_examples: int = Field(3, ge=0)
    max_usages: int = Field(10, ge=1)
    scoring: ScoringConfig = ScoringConfig()
    planning: PlanningBudget = PlanningBudget()
    """The high-level planner's work budget (evaluations, grounding steps) — what ends a hopeless
    search — and its wall-clock safety net (a hit is recorded as non-reproducible, never as
    unsolved; ``ada.planning.budget``)."""
    completion: CompletionLimits = CompletionLimits()
    """``max_tokens`` per LLM step (``CompletionLimits``); every request also stops at ``<END>``."""
    balance: Literal["drop", "reject", "off"] = "drop"
    """How repair treats a delete effect the precondition does not require (``ada.learner.repair``):
    ``drop`` it (default: deleting a false atom changes nothing in STRIPS), ``reject`` the operator,
    or ``off``."""
    operator_retries: int = Field(6, ge=0)
    """After a step whose (learned or candidate) operator missed its subgoal, plan the same goal
    again without that operator, at most this many times per goal (the authors' planner likewise
    made several attempts over subsets of the operators; ``ada evaluate`` uses the same 6). Every
    attempt counts towards scoring. With direct execution several wrong definitions of one name
    (a coal-less recipe, then one at the wrong station) may have to fail before the right one is
    tried: with 2 retries the published Crafting replay never used its coal-ful iron-ingot
    definition and stopped at 95 solved tasks, with 6 it does (docs/reproduction.md)."""
    plan_around_given: bool = True
    """After a step of a *given* operator (the environment's initial library) missed its subgoal,
    plan the same goal again with that ground step forbidden, within ``operator_retries``
    (``ada.steps.goal_planning``). False: such a failure ends the goal's attempts — the authors'
    rule, which the replays of their published runs keep (``PUBLISHED_REPLAY``) so that those
    cells reproduce the authors' runs."""
    learning_execution: Literal["direct", "search"] | None = None
    """How steps are executed while learning (the executions that score candidates); None: the
    environment's (``LearningEnvironment.learning_execution``: Mini Minecraft and the PDDL worlds
    ``direct``, ALFRED ``search``). ``direct``: a step counts as achieved only if the one primitive
    action it names, bound as the step binds it, achieves its effects — the authors' published runs;
    ``search``: the low-level search (learned policy, then BFS within ``learning_budget`` nodes) may
    reach them, which can repair a definition that leaves out a precondition."""
    learning_budget: int | None = Field(None, ge=1)
    """Low-level node budget per step while learning (the executions that score candidates);
    None: the environment's ``learning_budget`` (Mini Minecraft: 1), else its ``low_level_budget``,
    which evaluation and the baselines use. 1 is direct execution: a step counts as achieved only
    if the one primitive action it names achieves its effects — the authors' published Mini
    Minecraft runs (their motion-plan records show no sampled low-level trajectory for any step). A
    larger budget lets the search repair a definition that leaves out a precondition (a recipe
    without its coal), which then gets accepted."""

    @staticmethod
    def from_dict(d: dict, *, source: str = "") -> "AdaConfig":
        """The configuration a run directory stored (``to_dict``); older runs' keys are mapped."""
        d = dict(d)
        d.pop("planner_timeout", None)  # runs before work budgets: a wall-clock limit, now a safety net
        d.setdefault("completion", CompletionLimits.unbounded().to_dict())  # runs before bounded completions
        try:
            return AdaConfig.model_validate(d)
        except ValidationError as e:
            raise settings_error(e, prefix="ada", source=source) from None


PUBLISHED_REPLAY = dict(goal_completions=4, operator_completions=3, n_plan_samples=5, plan_around_given=False)
# (operator_completions: the published files hold one definition per completion, 3 per name)
"""Overrides for replaying the authors' published runs (their files hold 4 goal completions,
up to 5 decompositions and 3 operator completions per key, one proposal each), and the authors'
retry rule: a given operator's failed step ends the goal's attempts (``plan_around_given``)."""


__all__ = ["AdaConfig", "CompletionLimits", "PUBLISHED_REPLAY", "SHARED_FIELDS", "SamplingConfig"]
