"""What several steps share: seeded randomness, the pending tasks, the goal-supervised tasks, the
stop sequence of every request."""

from __future__ import annotations

import hashlib
import random
from typing import TYPE_CHECKING, Sequence

from ada.core.env import Task
from ada.prompts import supervised_goal_examples
from ada.prompts.text import END_MARKER
from ada.learner.state import LearnerState

if TYPE_CHECKING:  # annotations only (no import cycle at run time)
    from ada.learner.config import AdaConfig

STOP: tuple[str, ...] = (END_MARKER,)
"""Every LLM step's stop sequence: the prompts end each few-shot answer with ``<END>``, so a model
that follows them stops there (the server then omits the marker; the parsers need none)."""

CUT_NOTE = " (the completion was cut at its max_tokens: finish_reason=length)"
"""Added to the rejection reason of what could not be read in a completion cut at its limit."""


def rng_for(seed: int, *parts: object) -> random.Random:
    """A ``random.Random`` seeded by sha256 of (seed, *parts): independent of Python's hash seed."""
    h = hashlib.sha256(repr((seed, *parts)).encode()).digest()
    return random.Random(int.from_bytes(h[:8], "big"))


def unsolved(state: LearnerState, tasks: Sequence[Task]) -> tuple[Task, ...]:
    """The tasks of the pool not solved yet, in the pool's order."""
    done = state.solved_ids
    return tuple(t for t in tasks if t.id not in done)


def supervised_tasks(tasks: Sequence[Task], config: AdaConfig) -> tuple[Task, ...]:
    """The goal-supervised tasks: ``config.supervised_ids``, else a seeded ``goal_supervision``
    fraction of ``tasks`` (their true goals are prompt examples and their planning goal)."""
    if config.supervised_ids is not None:
        wanted = set(config.supervised_ids)
        return tuple(t for t in tasks if t.id in wanted)
    examples = supervised_goal_examples(list(tasks), config.goal_supervision, rng_for(config.seed, "supervision"))
    chosen: list[Task] = []
    for ex in examples:
        t = next(t for t in sorted(tasks, key=lambda t: t.id) if t.language == ex.language and t.problem.goal == ex.goal
                 and t not in chosen)
        chosen.append(t)
    return tuple(sorted(chosen, key=lambda t: t.id))


__all__ = ["rng_for", "supervised_tasks", "unsolved"]
