"""The high-level planner interface: ``plan(domain, problem, timeout) -> PlanResult``.

Every planner returns a typed outcome (solved / unsolvable / budget-exhausted / timeout / error)
with its plan, the work it spent and its timings; none raises for an unsolvable or timed-out
problem. ``PlannerError`` is for planners that cannot run at all.

Results are decided by work, never by the clock: a planner's work budgets are part of its settings
(and so of its ``name``, which plan caches key on); ``timeout`` is only the wall-clock *safety net*
of the call (None: ``ada.planning.budget.DEFAULT_SAFETY_SECONDS``), whose hit is reported as
non-reproducible (``PlanStatus.TIMEOUT``).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Protocol

from ada.core.domain import Domain
from ada.core.problem import Plan, Problem
from ada.core.work import Work


class PlanStatus(str, Enum):
    """``LIMIT``: a work budget was used up (deterministic: counts as "no plan", cacheable);
    ``TIMEOUT``: the wall-clock *safety net* was reached — the outcome depends on the machine, so it
    is reported as non-reproducible, never as unsolved, and never cached (``ada.planning.budget``)."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    LIMIT = "budget-exhausted"
    TIMEOUT = "timeout"
    ERROR = "error"


@dataclass(frozen=True, slots=True)
class PlanResult:
    status: PlanStatus
    planner: str
    plan: Plan | None = None
    message: str = ""
    timings: tuple[tuple[str, float], ...] = ()
    expanded: int | None = None
    cached: bool = False
    evaluated: int | None = None
    """States evaluated by the heuristic (lifted planner); None when the planner does not say."""
    generated: int | None = None
    grounding: int | None = None
    """Grounding steps (lifted planner)."""

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED

    @property
    def non_reproducible(self) -> bool:
        """True when the wall-clock safety net ended the call (its outcome depends on the machine)."""
        return self.status is PlanStatus.TIMEOUT

    @property
    def work(self) -> Work:
        return Work(expansions=self.expanded or 0, evaluations=self.evaluated or 0,
                    generated=self.generated or 0, grounding=self.grounding or 0, planner_calls=1)

    @property
    def total_time(self) -> float:
        return sum(t for _, t in self.timings)

    def timing(self, phase: str) -> float:
        return sum(t for p, t in self.timings if p == phase)


class Planner(Protocol):
    """A high-level planner. ``name`` identifies it (and its settings) in caches and reports."""

    name: str

    def plan(self, domain: Domain, problem: Problem, timeout: float | None = None) -> PlanResult: ...
