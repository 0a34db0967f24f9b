"""High-level planners by name: ``register_planner(name, factory)``; ``make_planner("name[:arg]", budget)``.

A factory takes ``(arg, budget)`` — ``arg`` the text after the first ``:`` (``fast-downward:lama``
-> ``lama``; None without one), ``budget`` the work budget (``ada.planning.budget.PlanningBudget``;
planners without a deterministic limit ignore it) — and returns a ``Planner``.
"""

from __future__ import annotations

from typing import Callable

from ada.errors import ConfigError
from ada.planning.base import Planner
from ada.planning.budget import PlanningBudget

Factory = Callable[[str | None, PlanningBudget], Planner]

_PLANNERS: dict[str, Factory] = {}
_HELP: dict[str, str] = {}


def register_planner(name: str, factory: Factory, *, aliases: tuple[str, ...] = (), help: str = "") -> None:
    for n in (name, *aliases):
        _PLANNERS[n] = factory
    _HELP[name] = help


def planner_names() -> tuple[str, ...]:
    """The registered names (aliases included), for help texts and error messages."""
    return tuple(_PLANNERS)


def make_planner(name: str = "fd", budget: PlanningBudget | None = None) -> Planner:
    """The planner called ``name`` (``NAME`` or ``NAME:ARG``) with work budget ``budget``."""
    head, sep, arg = name.partition(":")
    factory = _PLANNERS.get(name) or _PLANNERS.get(head)
    if factory is None:
        known = ", ".join(f"{n}{'[:ARG]' if n in ('fast-downward', 'up') else ''}" for n in _HELP)
        raise ConfigError(f"unknown planner {name!r} (known: {known})")
    arg_ = None if name in _PLANNERS and not sep else (arg or None)
    return factory(arg_, budget if budget is not None else PlanningBudget())


def _fast_downward(arg, budget):
    from ada.planning.fast_downward import FastDownwardPlanner

    return FastDownwardPlanner() if arg in (None, "lama-first") else FastDownwardPlanner(alias=arg)


def _unified_planning(arg, budget):
    from ada.planning.up_planner import UnifiedPlanningPlanner

    return UnifiedPlanningPlanner(arg or "fast-downward")


def _lifted(arg, budget):
    """``lifted``, or ``lifted:OPTION[:OPTION]`` for experiments (``docs/planner.md``): ``hLEVELS``
    (e.g. ``lifted:h02``) the relaxed plans the search alternates (0 h_FF, 1 h_1, 2 h_cc; default
    h012); ``fifo`` the FIFO search alone, ``flN`` FIFO alone for N evaluations and then interleaved
    with LIFO (default fl128)."""
    from ada.planning.lifted import LiftedPlanner

    options: dict = {}  # only what the spec names: LiftedPlanner's defaults hold otherwise
    for part in (arg.split(":") if arg else ()):
        if len(part) >= 2 and part[0] == "h" and all(c in "012" for c in part[1:]):
            options["portfolio"] = tuple(int(c) for c in part[1:])
        elif part == "fifo":
            options["first_slice"] = 0
        elif part.startswith("fl") and part[2:].isdigit() and int(part[2:]) > 0:
            options["first_slice"] = int(part[2:])
        else:
            raise ConfigError(f"lifted:{arg}: the lifted planner takes hLEVELS (e.g. lifted:h02: h_FF and h_cc "
                              f"only; levels 0 h_FF, 1 h_1, 2 h_cc), fifo (the FIFO search alone) or flN (FIFO "
                              f"alone for N evaluations, then interleaved with LIFO), joined by ':'")
    return LiftedPlanner(budget=budget, **options)


register_planner("fast-downward", _fast_downward, aliases=("fd",),
                 help="Fast Downward (lama-first, or ALIAS) on ada's canonical PDDL; its only limit is the safety net")
register_planner("up", _unified_planning, help="a unified-planning oneshot engine (ENGINE, default fast-downward)")
register_planner("lifted", _lifted, aliases=("lifted-distinct",),
                 help="ada's lifted planner (work-budgeted), for domains that defeat grounding")

__all__ = ["make_planner", "planner_names", "register_planner"]
