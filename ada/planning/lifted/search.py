"""Greedy best-first search with lazy evaluation and preferred successors (complete).

Children are generated and de-duplicated at expansion time but evaluated only when popped (with
their parent's value as priority until then). Two open lists, as in Fast Downward's lazy greedy
search: every child goes to the regular list, children that achieve a helpful atom of the relaxed
plan also go to the preferred list, which gets a boost whenever the best heuristic value improves.

Completeness: every generated state enters the regular list, states are expanded at most once and
only dead ends (``h = inf``, relaxed-unreachable goal) are dropped, so in the finite state space the
search either finds a plan or exhausts every reachable state — then the task is unsolvable.
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass

from ada.planning.lifted.grounding import Deadline
from ada.planning.lifted.heuristic import INF, FFHeuristic
from ada.planning.lifted.successors import Action, SuccessorGenerator

BOOST = 1000


@dataclass(frozen=True, slots=True)
class SearchOutcome:
    actions: tuple[Action, ...] | None  # None: proven unsolvable
    expanded: int
    evaluated: int
    generated: int


def greedy_search(
    init: int,
    goal_bit: int,
    successors: SuccessorGenerator,
    heuristic: FFHeuristic,
    deadline: float,
    canonical=None,
) -> SearchOutcome:
    """Search from ``init`` for a state containing atom ``goal_bit``. Raises ``Deadline`` on timeout.

    ``canonical`` (optional) maps a state to a representative of its symmetry class; states are
    de-duplicated by representative, while the stored states and actions stay the real ones.
    """
    goal_mask = 1 << goal_bit
    canon = canonical or (lambda s: s)
    states: list[int] = [init]
    parent: list[int] = [-1]
    via: list[Action | None] = [None]
    seen: dict[int, int] = {canon(init): 0}
    expanded_flags = bytearray(1)
    regular: list[tuple[float, int, int]] = [(0, 0, 0)]
    preferred: list[tuple[float, int, int]] = []
    prio = [0, 0]  # regular, preferred
    counter = 1
    best_h = INF
    expanded = evaluated = generated = 0
    push, pop = heapq.heappush, heapq.heappop

    def path(i: int) -> tuple[Action, ...]:
        out = []
        while parent[i] >= 0:
            out.append(via[i])
            i = parent[i]
        return tuple(reversed(out))  # type: ignore[arg-type]

    while regular or preferred:
        if (evaluated & 31) == 0 and time.perf_counter() > deadline:
            raise Deadline()
        if preferred and (not regular or prio[1] <= prio[0]):
            _, _, ni = pop(preferred)
            prio[1] += 1
        else:
            _, _, ni = pop(regular)
            prio[0] += 1
        if expanded_flags[ni]:
            continue
        expanded_flags[ni] = 1
        state = states[ni]
        h, helpful = heuristic.evaluate(state)
        evaluated += 1
        if h == INF:
            continue
        if h < best_h:
            best_h = h
            prio[1] -= BOOST
        expanded += 1
        for action in successors.applicable(state):
            _, _, am, dm = action
            child = (state & ~dm) | am
            if child == state:
                continue
            key = canon(child)
            if key in seen:
                continue
            generated += 1
            ci = len(states)
            seen[key] = ci
            states.append(child)
            parent.append(ni)
            via.append(action)
            expanded_flags.append(0)
            if child & goal_mask:
                return SearchOutcome(path(ci), expanded, evaluated, generated)
            push(regular, (h, counter, ci))
            if am & helpful:
                push(preferred, (h, counter, ci))
            counter += 1
    return SearchOutcome(None, expanded, evaluated, generated)
