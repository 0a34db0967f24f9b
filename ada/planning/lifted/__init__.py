"""A lifted, pure-Python planner for domains that defeat naive grounding (Mini Minecraft).

``LiftedPlanner().plan(domain, problem, timeout)`` — see docs/planner.md for the design and its
soundness and completeness guarantees.
"""

from ada.planning.lifted.planner import LiftedPlanner

__all__ = ["LiftedPlanner"]
