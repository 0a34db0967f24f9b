"""Work budgets of the high-level planners, and the wall-clock safety net (each default defined once).

A budget counts work, so the outcome of a planner call is fixed by its inputs and settings, never by
how busy the machine is:

- ``max_evaluations`` — states the lifted planner's search evaluates with its heuristic (one per
  popped state); reaching it ends the call with ``PlanStatus.LIMIT`` ("work budget exhausted"), a
  deterministic outcome that counts as "no plan" and is cached like "unsolvable";
- ``max_grounding`` — steps of the lifted planner's grounding (component joins, effect instances,
  relevance steps); reaching it ends the call with ``PlanStatus.LIMIT`` too;
- ``safety_seconds`` — a wall-clock limit per planner call that only guards against runaway calls.
  A call that hits it ends with ``PlanStatus.TIMEOUT``: its outcome depends on the machine, so it is
  never cached, never counted as "unsolved", and is reported as *non-reproducible*
  (``ada.core.work.NON_REPRODUCIBLE``).

Fast Downward has no deterministic search limit (its search options offer only a cost ``bound`` and
``max_time``; `docs/planner.md`, "Budgets"): when it is chosen, the safety net is its only limit and a
hit is reported as non-reproducible like any other.

How the defaults were chosen (``benchmarks/planner_budgets.py`` prints the measurements): the
largest number of evaluations any *solved* call needed over every shipped benchmark (reference
tasks with the ground-truth libraries, the published replays, the published-run union, the
simulated runs, ALFRED), times a margin of at least 10; the safety net so that an idle run never
reaches it (the slowest call of those runs took a small fraction of it).
"""

from __future__ import annotations

import time

from pydantic import Field

from ada.core.settings import Settings

DEFAULT_MAX_EVALUATIONS = 20_000
"""Lifted search: heuristic evaluations per planner call (see the module docstring)."""

DEFAULT_MAX_GROUNDING = 20_000_000
"""Lifted grounding: join / instance / relevance steps per planner call."""

DEFAULT_SAFETY_SECONDS = 600.0
"""Wall-clock safety net per planner call (a hit is non-reproducible, never "unsolved")."""


class PlanningBudget(Settings):
    """The work limits of one planner call (and the safety net, which is not part of any key)."""

    max_evaluations: int = Field(DEFAULT_MAX_EVALUATIONS, ge=1)
    max_grounding: int = Field(DEFAULT_MAX_GROUNDING, ge=1)
    safety_seconds: float = Field(DEFAULT_SAFETY_SECONDS, gt=0)

    @property
    def key(self) -> str:
        """The result-deciding part, for planner names and cache keys (the safety net is not in it:
        a call that hits it is never cached)."""
        return f"e{self.max_evaluations},g{self.max_grounding}"

    def with_limits(self, **limits) -> "PlanningBudget":
        """This budget with the limits a user set (``max_evaluations=``, ``max_grounding=``,
        ``safety_seconds=``); a ``None`` is "not set", so that limit stays as it is."""
        return self.updated(**{k: v for k, v in limits.items() if v is not None})


class WorkLimitReached(Exception):
    """Raised inside a planner when a work budget is used up (turned into ``PlanStatus.LIMIT``)."""

    def __init__(self, what: str, limit: int):
        self.what = what
        self.limit = limit
        super().__init__(f"{what} budget of {limit:,} exhausted")


class SafetyNetReached(Exception):
    """Raised inside a planner when the wall-clock safety net is reached (``PlanStatus.TIMEOUT``).
    ``progress`` (optional): the work done until then (a search raises it with its counts so far,
    so a stopped call still reports how far it got)."""

    def __init__(self, *args, progress=None) -> None:
        super().__init__(*args)
        self.progress = progress


class WorkMeter:
    """Counts one kind of work against its limit, and looks at the clock (the safety net) every
    ``clock_every`` units. ``charge`` raises :class:`WorkLimitReached` past the limit."""

    __slots__ = ("what", "limit", "used", "deadline", "_next_clock", "clock_every")

    def __init__(self, what: str, limit: int, deadline: float, clock_every: int = 4096):
        self.what = what
        self.limit = limit
        self.used = 0
        self.deadline = deadline
        self.clock_every = clock_every
        self._next_clock = clock_every

    def charge(self, n: int = 1) -> None:
        used = self.used + n
        self.used = used
        if used > self.limit:
            raise WorkLimitReached(self.what, self.limit)
        if used >= self._next_clock:
            self._next_clock = used + self.clock_every
            if time.perf_counter() > self.deadline:
                raise SafetyNetReached()

    def check_clock(self) -> None:
        if time.perf_counter() > self.deadline:
            raise SafetyNetReached()


__all__ = [
    "DEFAULT_MAX_EVALUATIONS", "DEFAULT_MAX_GROUNDING", "DEFAULT_SAFETY_SECONDS", "PlanningBudget",
    "SafetyNetReached", "WorkLimitReached", "WorkMeter",
]
