"""Step 5 of Algorithm 1, **execute**: run a plan's primitive actions in the environment; the
hidden goal decides success (the agent never sees it).

``execute`` replays the actions from the task's initial state in a fresh simulator and checks the
task's hidden goal on Φ of the final state. Bi-level planning (``ada.steps.plan``) refines steps on
the agent's model of the same deterministic simulator, so the verdict always equals the one planning
saw; a disagreement is a bug in a simulator and raises ``SimulatorError``.
"""

from __future__ import annotations

from dataclasses import dataclass

from ada.core.env import Task
from ada.core.evaluate import holds
from ada.errors import SimulatorError
from ada.lowlevel.guided import simulate
from ada.steps.plan import GoalPlan


@dataclass(frozen=True, slots=True)
class Execution:
    """The outcome of running a plan: did every action apply, does the hidden goal hold?"""

    task_id: str
    success: bool
    actions_run: int
    valid: bool


def execute(task: Task, goal_plan: GoalPlan, env) -> Execution:
    sim = env.simulator(task)
    ok, final, n = simulate(sim, sim.initial_state(), goal_plan.actions)
    success = ok and holds(task.problem.goal, sim.abstract(final), sim.objects(final), env.vocabulary.is_subtype)
    if success != goal_plan.result.success:
        raise SimulatorError(f"{task.id}: executing the plan's {len(goal_plan.actions)} actions gives success={success}, "
                             f"bi-level planning saw {goal_plan.result.success} (a non-deterministic simulator?)")
    return Execution(task.id, success, n, ok)


__all__ = ["Execution", "execute"]
