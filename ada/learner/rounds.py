"""The one loop skeleton of Ada and the three baselines: rounds over the tasks still unsolved.

Ada's learning (:func:`ada.learner.loop.learn`, and through it ``ada learn``'s run directories) and
every baseline (:func:`ada.baselines.rounds.run_rounds`) are this loop: at most ``iterations``
rounds, each a pure step ``state -> (state, report)`` over the tasks not yet solved; the loop stops
early when none is left, and each round's report goes to ``on_round`` (where a run writes its
files). What a round does is the system's own: Ada's six steps (:mod:`ada.steps`), or a baseline's
requests, answers and tries (:class:`ada.baselines.rounds.RoundSystem`).
"""

from __future__ import annotations

from typing import Callable, TypeVar

S = TypeVar("S")
R = TypeVar("R")


def rounds(step: Callable[[S], tuple[S, R]], state: S, *, iterations: int, iteration: Callable[[S], int],
           finished: Callable[[S], bool], on_round: Callable[[S, R], None] | None = None) -> S:
    """Apply ``step`` while ``iteration(state) < iterations`` and not ``finished(state)`` (every task
    solved); ``on_round(state, report)`` after each round. A state that is already finished, or a
    resumed one past ``iterations``, runs no round."""
    while iteration(state) < iterations and not finished(state):
        state, report = step(state)
        if on_round is not None:
            on_round(state, report)
    return state


__all__ = ["rounds"]
