"""High-level planners behind one interface, a content-addressed plan cache and plan validation.

``plan(domain, problem, timeout, planner=...)`` is the entry point. Planner names:

- ``fd`` / ``fast-downward`` — Fast Downward (``lama-first``) on ada's canonical PDDL (default for
  small groundings, e.g. ALFRED after pruning);
- ``up`` / ``up:ENGINE`` — any unified-planning oneshot engine, through a unified-planning Problem;
- ``lifted`` — ada's lifted planner for domains that defeat grounding (Mini Minecraft), when installed.
"""

from __future__ import annotations

from ada.core.domain import Domain
from ada.core.problem import Problem
from ada.errors import ConfigError
from ada.planning.base import Planner, PlanResult, PlanStatus
from ada.planning.budget import PlanningBudget
from ada.planning.cache import CachedPlanner, PlanCache
from ada.planning.fast_downward import FastDownwardPlanner
from ada.planning.validate import ValidationReport, validate_plan


def make_planner(name: str = "fd", budget: PlanningBudget | None = None) -> Planner:
    """A planner by name (see the module docstring). ``budget``: the lifted planner's work budget
    (default ``PlanningBudget()``); Fast Downward and unified-planning engines have none (only the
    safety net given to ``plan``)."""
    if name in ("fd", "fast-downward", "fast-downward:lama-first"):
        return FastDownwardPlanner()
    if name.startswith("fast-downward:"):
        return FastDownwardPlanner(alias=name.split(":", 1)[1])
    if name == "up" or name.startswith("up:"):
        from ada.planning.up_planner import UnifiedPlanningPlanner

        return UnifiedPlanningPlanner(name.split(":", 1)[1] if ":" in name else "fast-downward")
    if name.startswith("lifted"):
        try:
            from ada.planning.lifted import LiftedPlanner
        except ImportError as e:  # pragma: no cover
            raise ConfigError(f"lifted planner unavailable: {e}") from e
        return LiftedPlanner(budget=budget if budget is not None else PlanningBudget())
    raise ConfigError(f"unknown planner {name!r} (known: fd, fast-downward:ALIAS, up[:ENGINE], lifted)")


def plan(domain: Domain, problem: Problem, timeout: float | None = None, planner: Planner | str = "fd") -> PlanResult:
    p = make_planner(planner) if isinstance(planner, str) else planner
    return p.plan(domain, problem, timeout)


__all__ = [
    "CachedPlanner", "FastDownwardPlanner", "PlanCache", "PlanResult", "PlanStatus", "Planner", "PlanningBudget",
    "ValidationReport", "make_planner", "plan", "validate_plan",
]
