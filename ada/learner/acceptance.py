"""Operator scoring: keep a candidate operator if it was used and its subgoals were achieved.

Per candidate operator, ``b`` counts the times it appeared in a high-level plan and ``s`` the times
the low-level search achieved its subgoal. The paper's rule keeps it if ``b > tau_b`` and
``s / b > tau_r``. Defaults: ``tau_b = 0`` (used at least once), ``tau_r = 0.5`` (its subgoal was
achieved in more than half of its uses). A candidate that no plan used is rejected as *unused*; one
that failed too often as *failing* — the reason is always kept.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from pydantic import Field

from ada.core.settings import Settings


class ScoringConfig(Settings):
    """The paper's acceptance rule: keep a candidate if ``b > tau_b`` and ``s / b > tau_r``."""

    tau_b: int = Field(0, ge=0)
    tau_r: float = Field(0.5, ge=0.0, le=1.0)


@dataclass(frozen=True, slots=True)
class OperatorCounts:
    name: str
    b: int = 0
    s: int = 0

    def add(self, achieved: bool) -> "OperatorCounts":
        return OperatorCounts(self.name, self.b + 1, self.s + (1 if achieved else 0))

    @property
    def ratio(self) -> float:
        return self.s / self.b if self.b else 0.0


@dataclass(frozen=True, slots=True)
class Verdict:
    name: str
    accepted: bool
    reason: str
    b: int
    s: int


def count_uses(step_outcomes: Iterable[tuple[str, bool]], names: Iterable[str]) -> dict[str, OperatorCounts]:
    """(operator name, subgoal achieved?) per planned step -> counts for ``names``."""
    counts = {n: OperatorCounts(n) for n in names}
    for name, achieved in step_outcomes:
        if name in counts:
            counts[name] = counts[name].add(achieved)
    return counts


def verdict(c: OperatorCounts, config: ScoringConfig = ScoringConfig()) -> Verdict:
    if c.b <= config.tau_b:
        why = "unused: appeared in no high-level plan" if c.b == 0 else f"used {c.b} times, needs more than {config.tau_b}"
        return Verdict(c.name, False, why, c.b, c.s)
    if c.ratio <= config.tau_r:
        return Verdict(c.name, False, f"failing: subgoal achieved {c.s} of {c.b} times (needs ratio > {config.tau_r})", c.b, c.s)
    return Verdict(c.name, True, f"accepted: subgoal achieved {c.s} of {c.b} times", c.b, c.s)
