"""Step 5 of Algorithm 1, **execute**: the plan's primitive actions run in the environment; the
hidden goal decides success (the agent never sees it).

The simulator is stepped in one place only: bi-level planning (``ada.steps.bilevel.solve_task``, called
by ``ada.steps.goal_planning.plan``) refines each high-level step into primitive actions, runs them
in the task's simulator as it goes, and judges the final state by the hidden goal. :func:`execute`
is that step's verdict as Algorithm 1 names it; it runs nothing again.

:func:`check_replay` is the invariant behind that single run, named as such: the same actions
replayed from the task's initial state in a fresh simulator give the same verdict (the simulators
are deterministic); a disagreement is a bug in a simulator and raises ``SimulatorError``. The tests
check it (``tests/test_steps.py``); the learning loop does not pay for it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from ada.steps.bilevel import TaskFailure
from ada.core.env import Task
from ada.core.evaluate import holds
from ada.errors import SimulatorError
from ada.lowlevel.policy import simulate
from ada.steps.goal_planning import GoalPlan

if TYPE_CHECKING:  # annotations only (no import cycle at run time)
    from ada.envs.base import LearningEnvironment


@dataclass(frozen=True, slots=True)
class Execution:
    """The outcome of running a plan: did every action apply, does the hidden goal hold?"""

    task_id: str
    success: bool
    actions_run: int
    valid: bool


def execute(task: Task, goal_plan: GoalPlan) -> Execution:
    """The verdict of the one run of ``goal_plan``'s actions (module docstring)."""
    r = goal_plan.result
    return Execution(task.id, r.success, len(goal_plan.actions), r.failure is not TaskFailure.EXECUTION_FAILED)


def check_replay(task: Task, goal_plan: GoalPlan, env: LearningEnvironment) -> Execution:
    """The invariant (module docstring): replay ``goal_plan``'s actions in a fresh simulator; the
    hidden goal's verdict must equal the one bi-level planning saw, else ``SimulatorError``."""
    sim = env.simulator(task)
    ok, final, n = simulate(sim, sim.initial_state(), goal_plan.actions)
    success = ok and holds(task.problem.goal, sim.abstract(final), sim.objects(final), env.vocabulary.is_subtype)
    if success != goal_plan.result.success:
        raise SimulatorError(f"{task.id}: executing the plan's {len(goal_plan.actions)} actions gives success={success}, "
                             f"bi-level planning saw {goal_plan.result.success} (a non-deterministic simulator?)")
    return Execution(task.id, success, n, ok)


__all__ = ["Execution", "check_replay", "execute"]
