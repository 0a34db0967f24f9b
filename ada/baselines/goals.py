"""Goal proposal exactly as Ada does it (prompt, parser, repair), for the Low-level Planning Only
baseline — the same functions as Ada's goal step (``ada.steps.goals``): the request is kind ``goal``
keyed by the task id, so published goal proposals replay for the baseline as they do for Ada.

- prompt: ``ada.prompts.build_goal_messages`` with the supervised goal examples plus, from round 1,
  goals of tasks the baseline solved (``n_goal_examples`` in all, sampled with
  ``rng_for(seed, round, "goal-examples")`` as Ada does);
- parse: ``ada.prompts.parse_goal_completion`` per completion (up to ``n_goals`` goals each);
- repair: ``ada.learner.repair.repair_goal`` over the task's objects; distinct goals (``formula_key``) in
  order, at most ``n_goals``; what is dropped is recorded (``no-proposal``, ``parse-error``,
  ``repair: <reason>``).
"""

from __future__ import annotations

from typing import Sequence

from ada.core.env import Task
from ada.prompts import GoalExample, build_goal_messages
from ada.steps.goals import goal_examples, repaired_goals


def goal_messages(task: Task, env, examples: Sequence[GoalExample], n_goals: int):
    return build_goal_messages(task.language, task.problem, env.vocabulary, examples, n_goals=n_goals,
                               spec=env.state_spec)


__all__ = ["goal_examples", "goal_messages", "repaired_goals"]
