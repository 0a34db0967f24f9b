"""``auto``: pick the high-level planner that fits the task, from a cheap estimate of its grounding.

A grounding planner (Fast Downward) instantiates every reachable ground action before it searches;
its translator needs ~0.2 ms per ground action (4,620 on a Mini Minecraft Mining task: 0.9 s; a
Crafting task has ~450,000 and takes ~500 s and ~15 GB, ``docs/planner.md``). ada's lifted planner
never builds ground actions, so it is the one that fits when that number is large; when it is small
Fast Downward's C++ search is the robust choice.

The estimate (:func:`estimate_ground_actions`) is the lifted planner's own relaxed reachability by
precondition components, without relevance pruning (a grounding planner instantiates every
reachable action): per operator, the product of its components' reachable bindings and its free
variables' domains. It is counted work (the grounding budget), deterministic, and costs a fraction
of one lifted planner call. ``AutoPlanner`` uses Fast Downward when the estimate is at most
``max_ground_actions`` (default :data:`DEFAULT_MAX_GROUND_ACTIONS`), else the lifted planner;
``PlanResult.planner`` names the planner that answered (``auto>lifted-gbfs-h012[...]``,
``auto>fast-downward:lama-first``) and the message says why.

An explicit planner choice is never changed: ``make_planner("fd")`` / ``make_planner("lifted")``
are what they say; only ``make_planner("auto")`` decides.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

from ada.core.domain import Domain
from ada.core.problem import Problem
from ada.errors import AdaError
from ada.planning.base import PlanResult, PlanStatus
from ada.planning.budget import PlanningBudget, SafetyNetReached, WorkLimitReached, WorkMeter

DEFAULT_MAX_GROUND_ACTIONS = 20_000
"""Fast Downward when at most this many ground actions are reachable: its translator then needs a few
seconds at most (~0.2 ms per action measured, ``benchmarks/planners.py``)."""


def estimate_ground_actions(domain: Domain, problem: Problem, budget: PlanningBudget = PlanningBudget(),
                            deadline: float | None = None) -> int:
    """Reachable ground actions a grounding planner would instantiate (an upper bound: negative
    preconditions and inequalities are ignored). Raises ``WorkLimitReached`` past the grounding
    budget, ``SafetyNetReached`` past ``deadline``, and ``AdaError`` for unsupported PDDL."""
    from ada.planning.lifted.grounding import reachable_action_count
    from ada.planning.lifted.normalize import normalize
    from ada.planning.lifted.pigeonhole import prune_never_applicable

    meter = WorkMeter("grounding estimate", budget.max_grounding, float("inf") if deadline is None else deadline)
    task = prune_never_applicable(normalize(domain, problem))
    return reachable_action_count(task, task.operators, meter)


@dataclass(frozen=True, slots=True)
class AutoPlanner:
    """Fast Downward for small groundings, the lifted planner for large ones (module docstring)."""

    budget: PlanningBudget = field(default_factory=PlanningBudget)
    max_ground_actions: int = DEFAULT_MAX_GROUND_ACTIONS

    @property
    def name(self) -> str:
        return f"auto[fd<={self.max_ground_actions},{self.budget.key}]"

    def choose(self, domain: Domain, problem: Problem, deadline: float | None = None) -> tuple[str, str]:
        """``("fd" | "lifted", reason)``."""
        try:
            n = estimate_ground_actions(domain, problem, self.budget, deadline)
        except WorkLimitReached:
            return "lifted", "grounding estimate exceeded the grounding budget"
        except AdaError as e:  # outside the lifted planner's language: Fast Downward may still read it
            return "fd", f"no grounding estimate ({type(e).__name__})"
        if n <= self.max_ground_actions:
            return "fd", f"~{n:,} reachable ground actions <= {self.max_ground_actions:,}"
        return "lifted", f"~{n:,} reachable ground actions > {self.max_ground_actions:,}"

    def plan(self, domain: Domain, problem: Problem, timeout: float | None = None) -> PlanResult:
        start = time.perf_counter()
        net = self.budget.safety_seconds if timeout is None else timeout
        try:
            which, why = self.choose(domain, problem, start + net)
        except SafetyNetReached:
            return PlanResult(PlanStatus.TIMEOUT, self.name,
                              message=f"safety net: no answer within {net:g} s (non-reproducible)",
                              timings=(("choose", time.perf_counter() - start),))
        chose = time.perf_counter() - start
        if which == "fd":
            from ada.planning.fast_downward import FastDownwardPlanner

            inner = FastDownwardPlanner()
        else:
            from ada.planning.lifted import LiftedPlanner

            inner = LiftedPlanner(budget=self.budget)
        r = inner.plan(domain, problem, max(0.0, net - chose))
        msg = f"auto chose {inner.name}: {why}" + (f"; {r.message}" if r.message else "")
        return replace(r, planner=f"auto>{r.planner}", message=msg, timings=(("choose", chose), *r.timings))


__all__ = ["DEFAULT_MAX_GROUND_ACTIONS", "AutoPlanner", "estimate_ground_actions"]
