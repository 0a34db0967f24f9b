"""Any unified-planning oneshot engine (default: Fast Downward via up-fast-downward) as a Planner."""

from __future__ import annotations

import time
from dataclasses import dataclass

from ada.core.domain import Domain
from ada.core.problem import Plan, PlanStep, Problem
from ada.planning.budget import DEFAULT_SAFETY_SECONDS
from ada.planning.base import PlanResult, PlanStatus
from ada.pddl.up_convert import to_up


@dataclass(frozen=True, slots=True)
class UnifiedPlanningPlanner:
    engine: str = "fast-downward"

    @property
    def name(self) -> str:
        return f"up:{self.engine}"

    def plan(self, domain: Domain, problem: Problem, timeout: float | None = None) -> PlanResult:
        from unified_planning.engines import PlanGenerationResultStatus as S
        from unified_planning.shortcuts import OneshotPlanner, get_environment

        get_environment().credits_stream = None
        timeout = DEFAULT_SAFETY_SECONDS if timeout is None else timeout  # the safety net only
        t0 = time.perf_counter()
        upp = to_up(domain, problem)
        t1 = time.perf_counter()
        try:
            with OneshotPlanner(name=self.engine) as engine:
                res = engine.solve(upp, timeout=timeout)
        except Exception as e:  # engines raise their own exception types
            return PlanResult(PlanStatus.ERROR, self.name, message=f"{type(e).__name__}: {e}",
                              timings=(("convert", t1 - t0), ("solve", time.perf_counter() - t1)))
        timings = (("convert", t1 - t0), ("solve", time.perf_counter() - t1))
        if res.status in (S.SOLVED_SATISFICING, S.SOLVED_OPTIMALLY) and res.plan is not None:
            steps = tuple(
                PlanStep(a.action.name, tuple(str(p.object().name) for p in a.actual_parameters))
                for a in res.plan.actions
            )
            return PlanResult(PlanStatus.SOLVED, self.name, Plan(steps), timings=timings)
        if res.status in (S.UNSOLVABLE_PROVEN, S.UNSOLVABLE_INCOMPLETELY):
            return PlanResult(PlanStatus.UNSOLVABLE, self.name, message=res.status.name, timings=timings)
        if res.status == S.TIMEOUT:
            return PlanResult(PlanStatus.TIMEOUT, self.name, timings=timings,
                              message=f"safety net: no answer within {timeout:g} s (non-reproducible)")
        return PlanResult(PlanStatus.ERROR, self.name, message=res.status.name, timings=timings)
