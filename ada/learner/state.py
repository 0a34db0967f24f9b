"""The learner's frozen values: the state an iteration maps to the next, and what it records.

``LearnerState`` (library, every candidate ever proposed with its verdict, the low-level policy,
the solved tasks, the iteration summaries) is what ``ada.learner.loop.run_iteration`` maps to the next
state; ``Candidate``, ``Attempt``, ``TaskRecord``, ``IterationSummary`` and ``IterationReport`` are
what each step records (and what ``ada.runs.directory`` writes to a run directory). All are immutable, with
tuples inside, so states can be hashed, cached and compared.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ada.core.domain import Library, Operator
from ada.core.formula import Formula
from ada.core.problem import PlanStep
from ada.core.work import NON_REPRODUCIBLE, Work, total_work
from ada.lowlevel.policy import Policy


@dataclass(frozen=True, slots=True)
class Candidate:
    """One proposed operator definition (or a proposal that repair rejected: ``operator=None``)."""

    name: str
    base: str
    iteration: int
    operator: Operator | None
    status: str  # "accepted" | "rejected"
    reason: str
    b: int = 0
    s: int = 0
    repairs: tuple[str, ...] = ()
    source: str = ""


@dataclass(frozen=True, slots=True)
class SolvedTask:
    task_id: str
    iteration: int
    language: str
    goal: Formula
    plan: tuple[PlanStep, ...]


@dataclass(frozen=True, slots=True)
class Attempt:
    goal: str
    success: bool
    failure: str
    message: str
    plan: tuple[str, ...]
    failed_step: int | None
    nodes_expanded: int
    excluded: tuple[str, ...] = ()
    """Operators left out of this attempt because they failed in an earlier one."""
    outcomes: tuple[tuple[str, bool], ...] = ()
    """(operator, subgoal achieved?) for every step tried: the scoring's b and s."""
    work: Work = Work()
    """Planner and low-level work of this attempt (deterministic counts)."""

    @property
    def non_reproducible(self) -> bool:
        """A call of this attempt (planner, sandbox) hit a wall-clock safety net."""
        return self.failure.startswith(NON_REPRODUCIBLE)


@dataclass(frozen=True, slots=True)
class TaskRecord:
    task_id: str
    iteration: int
    solved: bool
    goals: tuple[str, ...]
    goal_rejections: tuple[str, ...]
    sketches: tuple[tuple[str, ...], ...]
    attempts: tuple[Attempt, ...]

    @property
    def non_reproducible(self) -> bool:
        """Some attempt hit a wall-clock safety net (the record may differ on another machine)."""
        return any(a.non_reproducible for a in self.attempts)

    @property
    def work(self) -> Work:
        return total_work(a.work for a in self.attempts)


@dataclass(frozen=True, slots=True)
class IterationSummary:
    iteration: int
    n_tasks: int
    solved_before: int
    solved_after: int
    names_proposed: tuple[str, ...]
    n_candidates: int
    accepted: tuple[str, ...]
    rejected_by_reason: tuple[tuple[str, int], ...]
    goals_rejected_by_reason: tuple[tuple[str, int], ...]
    llm_calls: int
    prompt_tokens: int
    completion_tokens: int
    library_size: int
    non_reproducible: tuple[str, ...] = ()
    """Tasks with an attempt that hit a wall-clock safety net (never counted as unsolved: their
    outcome depends on the machine). Empty on any idle run of the shipped benchmarks."""
    work: Work = Work()
    """Planner and low-level work of the iteration's attempts."""


@dataclass(frozen=True, slots=True)
class LearnerState:
    iteration: int
    library: Library
    candidates: tuple[Candidate, ...] = ()
    policy: Policy = field(default_factory=Policy.empty)
    solved: tuple[SolvedTask, ...] = ()
    history: tuple[IterationSummary, ...] = ()

    @property
    def solved_ids(self) -> frozenset[str]:
        return frozenset(s.task_id for s in self.solved)


@dataclass(frozen=True, slots=True)
class IterationReport:
    summary: IterationSummary
    candidates: tuple[Candidate, ...]
    tasks: tuple[TaskRecord, ...]


def initial_state(env) -> LearnerState:
    """Iteration 0: the environment's initial library, an empty policy (over its constants)."""
    return LearnerState(0, env.initial_library, policy=Policy.empty(c.name for c in env.vocabulary.constants))


def base_name(name: str) -> str:
    """``mine-wood_2`` -> ``mine-wood``."""
    head, sep, tail = name.rpartition("_")
    return head if sep and tail.isdigit() and head else name


__all__ = [
    "Attempt", "Candidate", "IterationReport", "IterationSummary", "LearnerState", "SolvedTask", "TaskRecord",
    "base_name", "initial_state",
]
