"""Steps 4 and 5 together, **best-of**: per pending task, plan and execute its candidate goals in
order until one passes the hidden goal.

The paper scores a task solved if any goal candidate passes, so the next goal is planned only when
the previous one failed in execution: planning and execution alternate per task (planning every goal
first would spend planner work on goals that are never needed). Low-level policy updates are threaded
through the tasks in order, so the result is a pure function of its inputs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

from ada.core.domain import Library
from ada.core.env import Task
from ada.lowlevel.policy import Policy
from ada.state import SolvedTask, TaskRecord
from ada.steps.decompose import Sketches
from ada.steps.execute import execute
from ada.steps.goals import CandidateGoals
from ada.steps.plan import plan


@dataclass(frozen=True, slots=True)
class Solving:
    """What plan + execute gave: a record per pending task, the tasks newly solved, every
    (operator, subgoal achieved?) outcome in order (scoring's b and s), the updated policy."""

    records: tuple[TaskRecord, ...]
    solved: tuple[SolvedTask, ...]
    outcomes: tuple[tuple[str, bool], ...]
    policy: Policy


def solve(pending: Sequence[Task], goals: CandidateGoals, sketches: Sketches, library: Library, env, policy: Policy,
          config, iteration: int, on_task: Callable[[int, int, int], None] = lambda done, total, solved: None) -> Solving:
    """Best-of over each pending task's candidate goals with the library (learned + candidates)."""
    planner = env.planner(config.planning)
    budget = config.learning_budget if config.learning_budget is not None else env.learning_budget
    direct = learning_direct_action(env, config)
    records, newly, outcomes = [], [], []
    for i, t in enumerate(pending):
        attempts, solved = [], False
        for g in goals.goals(t.id):
            gp, policy = plan(t, g, library, env, planner, policy, config, budget, direct)
            attempts.extend(gp.attempts)
            outcomes.extend(gp.outcomes)
            if execute(t, gp, env).success:
                solved = True
                newly.append(SolvedTask(t.id, iteration, t.language, g, gp.steps))
                break
        records.append(TaskRecord(
            t.id, iteration, solved, tuple(g.to_pddl() for g in goals.goals(t.id)), goals.rejections(t.id),
            tuple(tuple(s.to_pddl() for s in sk.steps) for sk in sketches.of(t.id)), tuple(attempts)))
        on_task(i + 1, len(pending), len(newly))
    return Solving(tuple(records), tuple(newly), tuple(outcomes), policy)


def learning_direct_action(env, config):
    """The direct-execution hook while learning, or None to learn by search (``learning_execution``)."""
    mode = config.learning_execution or env.learning_execution
    if mode != "direct":
        return None
    if env.direct_action is None:
        from ada.errors import ConfigError

        raise ConfigError(f"{env.name} cannot execute steps directly (it names no primitive action per step); "
                          f"learn with learning_execution='search'")
    return env.direct_action


__all__ = ["Solving", "learning_direct_action", "solve"]
