"""The simulated model's ground truth for a PDDL world (``ada.envs.base.TaskOracle``).

The simulated model is a TEST DOUBLE: it answers from this oracle, corrupted at seeded error
rates (``ada.llm.simulated``), and its numbers are never an LLM's. Per task: the hidden goal, a plan
sketch — a plan for the hidden goal over the **ground-truth** library, found by the world's own
high-level planner (lifted, injective parameters, the default work budget) from the task's initial
state — and per action name its ground-truth definition. A task the planner does not solve within
its budget gets an empty sketch (the model "answers" with no steps) rather than an error, so one
hard problem cannot stop a learning run.
"""

from __future__ import annotations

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


@lru_cache(maxsize=4096)
def _plan(domain: Domain, problem: Problem, distinct: bool, budget: PlanningBudget) -> tuple[PlanStep, ...] | None:
    """One ground-truth plan (cached: the simulated model's oracle and the baselines' oracle plan the
    same tasks; the planner is deterministic, so a cached plan is the plan)."""
    from ada.envs.pddl.world import make_world_planner

    r = make_world_planner("lifted", distinct, budget).plan(domain, problem, None)
    return tuple(r.plan.steps) if r.solved and r.plan is not None else None


def pddl_oracle(world, tasks: Sequence[Task]) -> TaskOracle:
    """The ``TaskOracle`` of ``tasks`` in ``world`` (module docstring)."""
    plans = ground_truth_plans(world, tasks)
    return TaskOracle(
        goals={t.id: t.problem.goal.to_pddl() for t in tasks},
        plans={k: tuple((s.action, s.args) for s in v) if v is not None else () for k, v in plans.items()},
        operators={o.name: o.to_pddl(indent="") for o in world.ground_truth},
        vocabulary=world.vocabulary,
    )


__all__ = ["ground_truth_plans", "pddl_oracle"]
