"""Step 4 of Algorithm 1, **plan**: bi-level planning of one task for one candidate goal.

A high-level plan over the library (the learned operators plus this iteration's candidates) for the
goal, then per step the operator's grounded effects as a subgoal for the low-level search on the
agent's model of the environment (``ada.steps.bilevel.solve_task``: the learned policy first, then BFS
within the node budget) — or, while learning Mini Minecraft and the PDDL worlds, by *direct
execution*: only the one primitive action the step names, bound as the step binds it. When a step
of a learned or candidate operator misses its subgoal, the goal is planned again without that
operator, at most ``operator_retries`` times (the authors' planner likewise tried subsets of the
operators). A failed step of a *given* operator (the environment's initial library) keeps the
operator but forbids that ground step (``ada.planning.forbidden``), within the same retries: the
operator is right in general and its precondition missed the case the simulator refused (ALFRED's
``PutObjectInReceptacle`` asks for no opened receptacle); with ``plan_around_given=False`` (the
replays of the authors' published runs) such a failure ends the goal, as in the authors' loop. Every
attempt is recorded
(``Attempt.excluded``: the operators left out, and the ground steps forbidden as ``(op args…)``);
its (operator, achieved?) outcomes are what scoring counts.

Outcomes are decided by counted work (the planner's budget, the node budget, the retries); a planner
call that hits the wall-clock safety net ends the goal as non-reproducible (``ada.core.work``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from ada.steps.bilevel import TaskFailure, TaskResult, solve_task
from ada.core.domain import Library
from ada.core.env import Task
from ada.core.formula import Formula
from ada.core.problem import PlanStep
from ada.core.work import Work, total_work
from ada.lowlevel.policy import Policy
from ada.learner.state import Attempt

if TYPE_CHECKING:  # annotations only (no import cycle at run time)
    from ada.learner.config import AdaConfig
    from ada.envs.base import DirectAction, LearningEnvironment
    from ada.planning.base import Planner


@dataclass(frozen=True, slots=True)
class GoalPlan:
    """The bi-level plan for one candidate goal: every attempt, and the last attempt's result."""

    goal: Formula
    attempts: tuple[Attempt, ...]
    result: TaskResult

    @property
    def actions(self) -> tuple[PlanStep, ...]:
        """The primitive actions of the last attempt (what ``execute`` runs)."""
        return self.result.actions

    @property
    def steps(self) -> tuple[PlanStep, ...]:
        """The high-level plan of the last attempt (the plan a solved task is remembered by)."""
        return self.result.plan.steps if self.result.plan else ()

    @property
    def outcomes(self) -> tuple[tuple[str, bool], ...]:
        return tuple(o for a in self.attempts for o in a.outcomes)

    @property
    def work(self) -> Work:
        return total_work(a.work for a in self.attempts)


def plan(task: Task, goal: Formula, library: Library, env: LearningEnvironment, planner: Planner, policy: Policy,
         config: AdaConfig,
         budget: int | None = None, direct: DirectAction | None = None) -> tuple[GoalPlan, Policy]:
    """Bi-level planning for ``goal`` with operator retries. ``budget``: low-level nodes per step
    (None: ``env.low_level_budget``); ``direct``: execute each step directly instead (the action it
    names, ``env.direct_action``). Returns the plan and the updated low-level policy."""
    budget = env.low_level_budget if budget is None else budget
    excluded: list[str] = []
    attempts: list[Attempt] = []
    lib = library
    forbidden: list[PlanStep] = []  # given operators' ground steps that failed
    for _ in range(config.operator_retries + 1):
        result, policy = solve_task(task, lib, env.simulator(task), planner, goal=goal, budget=budget, policy=policy,
                                    timeout=config.planning.safety_seconds, vocabulary=env.vocabulary, direct=direct,
                                    forbidden=tuple(forbidden))
        attempts.append(attempt_record(result, tuple(excluded)))
        if result.success or result.failed_step is None or not result.steps:
            break
        if result.failure is not TaskFailure.SUBGOAL_FAILED:
            break
        step = result.steps[-1]
        if step.operator in env.initial_library:
            if not config.plan_around_given:
                break
            forbidden.append(PlanStep(step.operator, step.args))
            excluded.append(forbidden[-1].to_pddl())
        else:
            excluded.append(step.operator)
            lib = lib.without([step.operator])
    return GoalPlan(goal, tuple(attempts), result), policy


def attempt_record(r: TaskResult, excluded: tuple[str, ...] = ()) -> Attempt:
    """What a run directory keeps of one bi-level attempt."""
    return Attempt(
        goal=r.goal.to_pddl(),
        success=r.success,
        failure="" if r.failure is None else r.failure.value,
        message=r.message,
        plan=tuple(s.to_pddl() for s in r.plan.steps) if r.plan is not None else (),
        failed_step=r.failed_step,
        nodes_expanded=r.nodes_expanded,
        excluded=excluded,
        outcomes=tuple((o.operator, o.achieved) for o in r.operator_outcomes if o.attempted),
        work=r.work,
    )


def attempt_goal(task: Task, goal: Formula, library: Library, env: LearningEnvironment, planner: Planner,
                 policy: Policy, config: AdaConfig,
                 budget: int | None = None, direct: DirectAction | None = None) -> tuple[TaskResult, Policy,
                 list[Attempt]]:
    """:func:`plan` as (last result, policy, attempts) — the shape evaluation and the tests use."""
    gp, policy = plan(task, goal, library, env, planner, policy, config, budget, direct)
    return gp.result, policy, list(gp.attempts)


__all__ = ["GoalPlan", "attempt_goal", "attempt_record", "plan"]
