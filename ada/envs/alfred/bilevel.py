"""Bi-level planning on ALFRED tasks: high-level steps refined by low-level search in the simulator.

The mapping is ``ada.steps.bilevel``'s: each high-level step's grounded effects are the subgoal, reached
by the learned policy or a breadth-first search of at most ``ALFRED_BUDGET`` = 50 expansions (the
paper's ALFRED budget) over ``AlfredSimulator``'s primitive actions; the hidden goal is checked on Φ
of the final state. The default planner is Fast Downward on the relevance-pruned problem.
"""

from __future__ import annotations

import os

from ada.core.domain import Library
from ada.core.env import Task
from ada.core.formula import Formula
from ada.envs.alfred.operators import alfred_domain, ground_truth_library
from ada.envs.alfred.pruning import PrunedPlanner
from ada.envs.alfred.tasks import simulator_for
from ada.planning.base import Planner

ALFRED_BUDGET = 50


def default_planner() -> Planner:
    """The lifted planner (work-budgeted) on the relevance-pruned problem (``ada.envs.alfred.learning.DEFAULT_PLANNER``)."""
    from ada.planning.lifted import LiftedPlanner

    return PrunedPlanner(LiftedPlanner())


def solve(
    task: Task,
    library: Library | None = None,
    planner: Planner | None = None,
    *,
    goal: Formula | None = None,
    budget: int = ALFRED_BUDGET,
    policy=None,
    timeout: float | None = None,
    data_root: str | os.PathLike | None = None,
    macros: bool = False,
    **kwargs,
):
    """``ada.steps.bilevel.solve_task`` on an ALFRED task with its scene's simulator; returns (result, policy).

    ``library`` defaults to the ground-truth library, ``goal`` to the hidden goal (the oracle
    setting), ``planner`` to ``default_planner()``; ``macros`` adds the simulator's heat/cool/clean
    macro actions.
    """
    from ada.steps.bilevel import solve_task

    domain = alfred_domain(library if library is not None else ground_truth_library())
    sim = simulator_for(task, data_root, macros=macros)
    return solve_task(task, domain, sim, planner if planner is not None else default_planner(), goal,
                      budget, policy, timeout, **kwargs)
