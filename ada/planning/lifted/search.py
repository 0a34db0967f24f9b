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

from ada.planning.budget import SafetyNetReached
from ada.planning.lifted.heuristic import INF, FFHeuristic
from ada.planning.lifted.successors import Action, SuccessorGenerator

BOOST = 1000


@dataclass(frozen=True, slots=True)
class SearchOutcome:
    actions: tuple[Action, ...] | None  # None: proven unsolvable, or the budget ran out (``limited``)
    expanded: int
    evaluated: int
    generated: int
    limited: bool = False
    """True when ``max_evaluations`` ended the search (a deterministic "no plan within budget")."""


def greedy_search(
    init: int,
    goal_bit: int,
    successors: SuccessorGenerator,
    heuristic: FFHeuristic,
    deadline: float,
    canonical=None,
    max_evaluations: int | None = None,
) -> SearchOutcome:
    """Search from ``init`` for a state containing atom ``goal_bit``.

    At most ``max_evaluations`` states are evaluated (the work budget: then the outcome has
    ``limited=True``); ``deadline`` (``time.perf_counter()`` value) is only the safety net: reaching
    it raises ``SafetyNetReached``. ``canonical`` (optional) maps a state to a representative of its
    symmetry class; states are de-duplicated by representative, while the stored states and actions
    stay the real ones.
    """
    goal_mask = 1 << goal_bit
    canon = canonical or (lambda s: s)
    states: list[int] = [init]
    parent: list[int] = [-1]
    via: list[Action | None] = [None]
    seen: dict[int, int] = {canon(init): 0}
    expanded_flags = bytearray(1)
    # one regular and one preferred open list per heuristic value; queues[2k] regular, [2k+1] preferred
    queues: list[list[tuple[float, int, int]]] = [[(0, 0, 0)], []]
    prio = [0, 0]
    best_h: list[float] = []
    counter = 1
    expanded = evaluated = generated = 0
    push, pop = heapq.heappush, heapq.heappop

    def path(i: int) -> tuple[Action, ...]:
        out = []
        while parent[i] >= 0:
            out.append(via[i])
            i = parent[i]
        return tuple(reversed(out))  # type: ignore[arg-type]

    limit = max_evaluations if max_evaluations is not None else -1
    while True:
        if (evaluated & 31) == 0 and time.perf_counter() > deadline:
            raise SafetyNetReached(progress=SearchOutcome(None, expanded, evaluated, generated))
        if evaluated == limit:
            return SearchOutcome(None, expanded, evaluated, generated, limited=True)
        qi = -1
        for k, q in enumerate(queues):
            if q and (qi < 0 or prio[k] < prio[qi]):
                qi = k
        if qi < 0:
            break
        _, _, ni = pop(queues[qi])
        prio[qi] += 1
        if expanded_flags[ni]:
            continue
        expanded_flags[ni] = 1
        state = states[ni]
        h, helpful = heuristic.evaluate(state)
        evaluated += 1
        if h == INF:
            continue
        hs = h if isinstance(h, tuple) else (h,)
        if len(queues) < 2 * len(hs):
            queues.extend([] for _ in range(2 * len(hs) - len(queues)))
            prio.extend(0 for _ in range(len(queues) - len(prio)))
        if not best_h:
            best_h = [INF] * len(hs)
        progress = False
        for k, v in enumerate(hs):
            if v < best_h[k]:
                best_h[k] = v
                progress = True
        if progress:
            for k in range(1, len(queues), 2):
                prio[k] -= BOOST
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
            pref = bool(am & helpful)
            for k, v in enumerate(hs):
                push(queues[2 * k], (v, counter, ci))
                if pref:
                    push(queues[2 * k + 1], (v, counter, ci))
            counter += 1
    return SearchOutcome(None, expanded, evaluated, generated)
