"""High-level planners behind one interface, a content-addressed plan cache and plan validation.

``plan(domain, problem, timeout, planner=...)`` is the entry point. Planner names:

- ``fd`` / ``fast-downward`` — Fast Downward (``lama-first``) on ada's canonical PDDL (default for
  small groundings, e.g. ALFRED after pruning);
- ``up`` / ``up:ENGINE`` — any unified-planning oneshot engine, through a unified-planning Problem;
- ``lifted`` — ada's lifted planner (work-budgeted) for domains that defeat grounding (Mini
  Minecraft; ALFRED's default too);
- ``auto`` — decides per task from a cheap estimate of the grounding size: Fast Downward for small
  groundings, the lifted planner for large ones (``ada.planning.auto``); the result names the planner
  that answered.

Planners are registered by name (``ada.planning.registry.register_planner``).
"""

from __future__ import annotations

from ada.core.domain import Domain
from ada.core.problem import Problem
from ada.planning.base import Planner, PlanResult, PlanStatus
from ada.planning.budget import PlanningBudget
from ada.planning.cache import CachedPlanner, PlanCache
from ada.planning.fast_downward import FastDownwardPlanner
from ada.planning.registry import make_planner, planner_names, register_planner
from ada.planning.validate import ValidationReport, validate_plan


def _auto(arg, budget):
    from ada.planning.auto import AutoPlanner

    return AutoPlanner(budget=budget)


register_planner("auto", _auto, help="Fast Downward for small groundings, else the lifted planner (ada.planning.auto)")


def plan(domain: Domain, problem: Problem, timeout: float | None = None, planner: Planner | str = "fd") -> PlanResult:
    p = make_planner(planner) if isinstance(planner, str) else planner
    return p.plan(domain, problem, timeout)


__all__ = [
    "CachedPlanner", "FastDownwardPlanner", "PlanCache", "PlanResult", "PlanStatus", "Planner", "PlanningBudget",
    "ValidationReport", "make_planner", "plan", "planner_names", "register_planner", "validate_plan",
]
