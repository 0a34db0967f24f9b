"""A lifted planner for domains that defeat naive grounding (Mini Minecraft): Python, with its
heuristic's cost propagation compiled by numba (``propagation.py``).

``LiftedPlanner().plan(domain, problem, timeout)`` — see docs/planner.md for the design and its
soundness and completeness guarantees. ``LiftedPlanner`` is imported on first use, so that the
grounding-size estimate of ``ada plan``'s ``auto`` (``lifted.grounding``) does not load the
compiled loops (about a second) for a task it gives to Fast Downward.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ada.planning.lifted.planner import LiftedPlanner

__all__ = ["LiftedPlanner"]


def __getattr__(name: str):
    if name == "LiftedPlanner":
        from ada.planning.lifted.planner import LiftedPlanner

        return LiftedPlanner
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
