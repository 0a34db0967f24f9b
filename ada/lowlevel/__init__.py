"""Low-level planning: BFS over primitive actions for subgoals (:mod:`.search`), and the learned lifted
policy (:mod:`.policy`: the value, how a search uses it, how it learns), over canonical lifting and
unification (:mod:`.lifting`)."""

from ada.lowlevel.lifting import Lifter, LiftedSubgoal, bind_context, ground_actions, match_subgoal
from ada.lowlevel.policy import (
    DEFAULT_CONFIG,
    LiftedTrajectory,
    Policy,
    PolicyConfig,
    PolicyRecord,
    hindsight_records,
    lift_record,
    search_subgoal,
    simulate,
)
from ada.lowlevel.search import (
    DEFAULT_BUDGET,
    BFSRun,
    FailureReason,
    GoalTest,
    Observation,
    SearchMethod,
    SearchResult,
    bfs,
    bfs_subgoal,
    bfs_until,
)
from ada.lowlevel.subgoal import Subgoal, as_subgoal, literal_holds, pending_literals, subgoal_holds, subgoal_to_pddl

__all__ = [
    "DEFAULT_BUDGET", "DEFAULT_CONFIG", "BFSRun", "FailureReason", "GoalTest", "Lifter", "LiftedSubgoal",
    "LiftedTrajectory", "Observation", "Policy", "PolicyConfig", "PolicyRecord", "SearchMethod",
    "SearchResult", "Subgoal", "as_subgoal", "bfs", "bfs_subgoal", "bfs_until", "bind_context", "ground_actions",
    "hindsight_records", "lift_record", "literal_holds", "match_subgoal", "pending_literals",
    "search_subgoal", "simulate", "subgoal_holds", "subgoal_to_pddl",
]
