"""Goal proposal exactly as Ada does it (prompt, parser, repair), for the Low-level Planning Only
baseline: the request is kind ``goal`` keyed by the task id, so published goal proposals replay
for the baseline as they do for Ada.

- prompt: ``ada.prompts.build_goal_messages`` with the supervised goal examples plus, from round 1,
  goals of tasks the baseline solved (``n_goal_examples`` in all, sampled with
  ``rng_for(seed, round, "goal-examples")`` as Ada does);
- parse: ``ada.prompts.parse_goal_completion`` per completion (up to ``n_goals`` goals each);
- repair: ``ada.repair.repair_goal`` over the task's objects; distinct goals (``formula_key``) in
  order, at most ``n_goals``; what is dropped is recorded (``no-proposal``, ``parse-error``,
  ``repair: <reason>``).
"""

from __future__ import annotations

from typing import Sequence

from ada.core import Formula
from ada.core.env import Task
from ada.environments import LearningEnvironment
from ada.loop import rng_for, supervised_tasks
from ada.prompts import GoalExample, build_goal_messages, formula_key, parse_goal_completion
from ada.repair import repair_goal


def goal_examples(tasks: Sequence[Task], solved: Sequence[GoalExample], config, iteration: int) -> tuple[GoalExample, ...]:
    """The goal prompt's examples: the supervised tasks' true goals, then solved ones (sampled)."""
    supervised = [GoalExample(t.language, t.problem.goal) for t in supervised_tasks(tasks, config)]
    rng = rng_for(config.seed, iteration, "goal-examples")
    extra = max(0, config.n_goal_examples - len(supervised))
    picked = rng.sample(list(solved), min(extra, len(solved))) if solved else []
    return tuple(supervised) + tuple(picked)


def goal_messages(task: Task, env: LearningEnvironment, examples: Sequence[GoalExample], n_goals: int):
    return build_goal_messages(task.language, task.problem, env.vocabulary, examples, n_goals=n_goals,
                               spec=env.state_spec)


def repaired_goals(texts: Sequence[str], task: Task, env: LearningEnvironment, n_goals: int
                   ) -> tuple[tuple[Formula, ...], tuple[str, ...]]:
    """(distinct repaired goals, rejection reasons) from the completions' texts."""
    seen: dict[str, Formula] = {}
    rejections: list[str] = []
    objects = {o.name: o.type for o in task.problem.objects}
    for text in texts:
        if not text.strip():
            rejections.append("no-proposal: empty completion")
            continue
        gp = parse_goal_completion(text, max_goals=n_goals)
        if not gp.goals:
            rejections.append("parse-error: no goal formula in the completion")
        for g in gp.goals:
            r = repair_goal(g, env.vocabulary, objects)
            if r.goal is None:
                rejections.append(f"repair: {r.rejected_reason} {r.rejected_detail}".strip())
                continue
            seen.setdefault(formula_key(r.goal), r.goal)
    return tuple(seen.values())[:n_goals], tuple(rejections)


__all__ = ["goal_examples", "goal_messages", "repaired_goals"]
