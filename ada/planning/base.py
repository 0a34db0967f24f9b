"""The high-level planner interface: ``plan(domain, problem, timeout) -> PlanResult``.

Every planner returns a typed outcome (solved / unsolvable / timeout / error) with its plan and
timings; none raises for an unsolvable or timed-out problem. ``PlannerError`` is for planners that
cannot run at all.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Protocol

from ada.core.domain import Domain
from ada.core.problem import Plan, Problem


class PlanStatus(str, Enum):
    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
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

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED

    @property
    def total_time(self) -> float:
        return sum(t for _, t in self.timings)

    def timing(self, phase: str) -> float:
        return sum(t for p, t in self.timings if p == phase)


class Planner(Protocol):
    """A high-level planner. ``name`` identifies it (and its settings) in caches and reports."""

    name: str

    def plan(self, domain: Domain, problem: Problem, timeout: float = 60.0) -> PlanResult: ...
