"""The simulated model's ground truth for a PDDL world (``ada.envs.base.TaskOracle``).

The simulated model is a TEST DOUBLE: it answers from this oracle, corrupted at seeded error
rates (``ada.llm.simulated``), and its numbers are never an LLM's. Per task: the hidden goal, a plan
sketch — a plan for the hidden goal over the **ground-truth** library, found by the world's own
high-level planner (lifted, the world's parameter semantics, the default work budget) from the task's initial
state — and per action name its ground-truth definition. A task the planner does not solve within
its budget gets an empty sketch (the model "answers" with no steps) rather than an error, so one
hard problem cannot stop a learning run; a warning names those tasks.
"""

from __future__ import annotations

import logging
from functools import lru_cache
from typing import Sequence

from ada.core.domain import Domain
from ada.core.env import Task
from ada.core.problem import PlanStep, Problem
from ada.envs.base import TaskOracle
from ada.planning.budget import PlanningBudget


def ground_truth_plans(world, tasks: Sequence[Task], *, budget: PlanningBudget | None = None,
                       distinct_parameters: bool = True) -> dict[str, tuple[PlanStep, ...] | None]:
    """Task id -> a plan over the world's ground-truth library for the hidden goal (None: the
    planner found none within ``budget``)."""
    b = budget if budget is not None else PlanningBudget()
    domain = Domain(world.vocabulary, world.ground_truth)
    return {t.id: _plan(domain, t.problem, distinct_parameters, b) for t in tasks}


def plan_with_ground_truth(domain: Domain, problem: Problem, *, distinct: bool,
                           budget: PlanningBudget | None = None) -> tuple[PlanStep, ...] | None:
    """One plan for ``problem`` over ``domain``'s own actions (None: none within ``budget``, default
    ``PlanningBudget()``); the same cache as the oracle's."""
    return _plan(Domain(domain.vocabulary, domain.library), problem, distinct,
                 budget if budget is not None else PlanningBudget())


@lru_cache(maxsize=4096)
def _plan(domain: Domain, problem: Problem, distinct: bool, budget: PlanningBudget) -> tuple[PlanStep, ...] | None:
    """One ground-truth plan (cached: the simulated model's oracle and the baselines' oracle plan the
    same tasks; the planner is deterministic, so a cached plan is the plan)."""
    from ada.envs.pddl.world import make_world_planner

    r = make_world_planner("lifted", distinct, budget).plan(domain, problem, None)
    return tuple(r.plan.steps) if r.solved and r.plan is not None else None


def pddl_oracle(world, tasks: Sequence[Task]) -> TaskOracle:
    """The ``TaskOracle`` of ``tasks`` in ``world`` (module docstring)."""
    plans = ground_truth_plans(world, tasks, distinct_parameters=world.distinct_parameters)
    unsolved = [t for t, plan in plans.items() if plan is None]
    if unsolved:
        shown = ", ".join(unsolved[:10]) + (f" and {len(unsolved) - 10} more" if len(unsolved) > 10 else "")
        logging.getLogger("ada").warning(
            "warning: the simulated model (a test double) has no plan sketch for %d of %d task(s) of %s: the "
            "ground-truth actions found no plan within the default work budget (%s); it answers them with "
            "empty sketches", len(unsolved), len(plans), world.name, shown)
    return TaskOracle(
        goals={t.id: t.problem.goal.to_pddl() for t in tasks},
        plans={k: tuple((s.action, s.args) for s in v) if v is not None else () for k, v in plans.items()},
        operators={o.name: o.to_pddl(indent="") for o in world.ground_truth},
        vocabulary=world.vocabulary,
    )


__all__ = ["ground_truth_plans", "pddl_oracle", "plan_with_ground_truth"]
