"""Steps 4 and 5 together, **best-of**: per pending task, plan and execute its candidate goals in
order until one passes the hidden goal.

The paper scores a task solved if any goal candidate passes, so the next goal is planned only when
the previous one failed in execution: planning and execution alternate per task (planning every goal
first would spend planner work on goals that are never needed). Low-level policy updates are threaded
through the tasks in order, so the result is a pure function of its inputs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, Sequence

from ada.core.domain import Library
from ada.core.env import Task
from ada.lowlevel.policy import Policy
from ada.learner.state import SolvedTask, TaskRecord
from ada.steps.decomposition import Sketches
from ada.steps.execution import execute
from ada.steps.goals import CandidateGoals
from ada.steps.goal_planning import plan

if TYPE_CHECKING:  # annotations only (no import cycle at run time)
    from ada.learner.config import AdaConfig
    from ada.envs.base import DirectAction, LearningEnvironment
    from ada.planning.base import Planner


@dataclass(frozen=True, slots=True)
class Solving:
    """What plan + execute gave: a record per pending task, the tasks newly solved, every
    (operator, subgoal achieved?) outcome in order (scoring's b and s), the updated policy."""

    records: tuple[TaskRecord, ...]
    solved: tuple[SolvedTask, ...]
    outcomes: tuple[tuple[str, bool], ...]
    policy: Policy


def solve(pending: Sequence[Task], goals: CandidateGoals, sketches: Sketches, library: Library,
          env: LearningEnvironment, policy: Policy,
          config: AdaConfig, iteration: int, on_task: Callable[[int, int, int], None] = lambda done, total,
          solved: None,
          workers: int | None = 1) -> Solving:
    """Best-of over each pending task's candidate goals with the library (learned + candidates).

    With direct execution the low-level policy is neither read nor changed, so the tasks are
    independent: they are solved in ``workers`` processes (None: ``ada.io.workers.default_workers``)
    and merged in task order — the same result as one process. With search the policy is threaded
    through the tasks in order, so they are solved one after another here."""
    planner = env.planner(config.planning)
    budget = config.learning_budget if config.learning_budget is not None else env.learning_budget
    direct = learning_direct_action(env, config)
    records, newly, outcomes = [], [], []

    def one(i: int, policy: Policy) -> tuple[TaskSolving, Policy]:
        return solve_one(pending[i], goals, sketches, library, env, planner, policy, config, iteration, budget,
                         direct)

    if direct is not None:
        from ada.io.workers import ordered_map

        results = ordered_map(lambda i: one(i, policy)[0], len(pending), workers)
    else:
        def threaded():
            nonlocal policy
            for i in range(len(pending)):
                r, policy = one(i, policy)
                yield r

        results = threaded()
    for i, r in enumerate(results):
        records.append(r.record)
        outcomes.extend(r.outcomes)
        if r.solved is not None:
            newly.append(r.solved)
        on_task(i + 1, len(pending), len(newly))
    return Solving(tuple(records), tuple(newly), tuple(outcomes), policy)


@dataclass(frozen=True, slots=True)
class TaskSolving:
    """One task's best-of: its record, the solved task (None: no goal passed), its outcomes."""

    record: TaskRecord
    solved: SolvedTask | None
    outcomes: tuple[tuple[str, bool], ...]


def solve_one(t: Task, goals: CandidateGoals, sketches: Sketches, library: Library, env: LearningEnvironment,
              planner: Planner, policy: Policy,
              config: AdaConfig, iteration: int, budget: int | None,
              direct: DirectAction | None) -> tuple[TaskSolving, Policy]:
    """Plan and execute ``t``'s candidate goals in order until one passes the hidden goal."""
    attempts, outcomes, solved = [], [], None
    for g in goals.goals(t.id):
        gp, policy = plan(t, g, library, env, planner, policy, config, budget, direct)
        attempts.extend(gp.attempts)
        outcomes.extend(gp.outcomes)
        if execute(t, gp).success:
            solved = SolvedTask(t.id, iteration, t.language, g, gp.steps)
            break
    record = TaskRecord(
        t.id, iteration, solved is not None, tuple(g.to_pddl() for g in goals.goals(t.id)), goals.rejections(t.id),
        tuple(tuple(s.to_pddl() for s in sk.steps) for sk in sketches.of(t.id)), tuple(attempts))
    return TaskSolving(record, solved, tuple(outcomes)), policy


def learning_direct_action(env: LearningEnvironment, config: AdaConfig) -> DirectAction | None:
    """The direct-execution hook while learning, or None to learn by search (``learning_execution``)."""
    mode = config.learning_execution or env.learning_execution
    if mode != "direct":
        return None
    if env.direct_action is None:
        from ada.errors import ConfigError

        raise ConfigError(f"{env.name} cannot execute steps directly (it names no primitive action per step); "
                          f"learn with learning_execution='search'")
    return env.direct_action


__all__ = ["Solving", "TaskSolving", "learning_direct_action", "solve", "solve_one"]
