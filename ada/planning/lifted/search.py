"""Greedy best-first search with lazy evaluation and preferred successors (complete), run as an
interleaved pair of tie-breaking rules.

Children are generated and de-duplicated at expansion time but evaluated only when popped (with
their parent's value as priority until then). Two open lists per heuristic value, as in Fast
Downward's lazy greedy search: every child goes to the regular list, children that achieve a helpful
atom of the relaxed plan also go to the preferred list, which gets a boost whenever the best
heuristic value improves.

Among children of equal priority, :class:`GreedySearch` pops the oldest first (FIFO) or, with
``lifo=True``, the newest (LIFO). On a plateau — many states of one heuristic value — FIFO sweeps
it breadth-first and LIFO follows one branch deep, and which is fast depends on the task: greedy
search's run time is heavy-tailed, and a single rule has rare tasks that cost thousands of
evaluations where the other needs a hundred (``docs/planner.md``, "Weak spots"). :func:`greedy_search`
therefore runs the FIFO search alone for ``FIRST_SLICE`` evaluations, then the LIFO search to the
same count, then alternates the two with doubling slices (FIFO to ``2 s``, LIFO to ``2 s``, FIFO to
``4 s``, …, ``s = FIRST_SLICE``; each search's own evaluations): a call
either search finishes within the first slice costs exactly what the FIFO search costs, and any
other costs at most about twice the better search's work (plus one slice). The work budget
(``max_evaluations``) bounds the two searches' evaluations together; the counts reported are their
sums. Every step is decided by evaluation counts, never by the clock.

Completeness: every generated state enters the regular list, states are expanded at most once and
only dead ends (``h = inf``, relaxed-unreachable goal) are dropped, so in the finite state space
each search either finds a plan or exhausts every reachable state — then the task is unsolvable,
and the first search to exhaust it says so.
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass
from typing import Callable

from ada.planning.budget import SafetyNetReached
from ada.planning.lifted.heuristic import INF, FFHeuristic
from ada.planning.lifted.successors import Action, SuccessorGenerator

BOOST = 1000
FIRST_SLICE = 128
"""Evaluations the FIFO search runs alone before the LIFO search gets a slice: a power of two well
above a typical call (a median of 10-20 evaluations on the Mini Minecraft sets) and small
against the default budget of 20,000, which leaves seven doublings."""


@dataclass(frozen=True, slots=True)
class SearchOutcome:
    actions: tuple[Action, ...] | None  # None: proven unsolvable, or the budget ran out (``limited``)
    expanded: int
    evaluated: int
    generated: int
    limited: bool = False
    """True when ``max_evaluations`` ended the search (a deterministic "no plan within budget")."""
    proved: bool = False
    """True when an unsolvability proof (``projection.py``) ended the search: no plan exists."""


class GreedySearch:
    """One resumable greedy best-first search; ``run(until)`` continues it up to ``until``
    evaluations and returns its outcome, or None when it stopped at ``until`` unfinished."""

    def __init__(self, init: int, goal_bit: int, successors: SuccessorGenerator, heuristic: FFHeuristic,
                 canonical=None, lifo: bool = False) -> None:
        self.goal_mask = 1 << goal_bit
        self.successors, self.heuristic = successors, heuristic
        self.canon = canonical or (lambda s: s)
        self.lifo = lifo
        self.states: list[int] = [init]
        self.parent: list[int] = [-1]
        self.via: list[Action | None] = [None]
        self.seen: dict[int, int] = {self.canon(init): 0}
        self.expanded_flags = bytearray(1)
        # one regular and one preferred open list per heuristic value; queues[2k] regular, [2k+1] preferred
        self.queues: list[list[tuple[float, int, int]]] = [[(0, 0, 0)], []]
        self.prio = [0, 0]
        self.best_h: list[float] = []
        self.counter = 1
        self.expanded = self.evaluated = self.generated = 0

    def outcome(self, actions=None, limited: bool = False, proved: bool = False) -> SearchOutcome:
        return SearchOutcome(actions, self.expanded, self.evaluated, self.generated, limited, proved)

    def _path(self, i: int) -> tuple[Action, ...]:
        out = []
        while self.parent[i] >= 0:
            out.append(self.via[i])
            i = self.parent[i]
        return tuple(reversed(out))  # type: ignore[arg-type]

    def run(self, until: int, deadline: float) -> SearchOutcome | None:
        queues, prio, states, seen, flags = self.queues, self.prio, self.states, self.seen, self.expanded_flags
        parent, via, canon, goal_mask = self.parent, self.via, self.canon, self.goal_mask
        heuristic, successors = self.heuristic, self.successors
        push, pop = heapq.heappush, heapq.heappop
        sign = -1 if self.lifo else 1
        while True:
            if (self.evaluated & 31) == 0 and time.perf_counter() > deadline:
                raise SafetyNetReached(progress=self.outcome())
            if self.evaluated >= until:
                return None
            qi = -1
            for k, q in enumerate(queues):
                if q and (qi < 0 or prio[k] < prio[qi]):
                    qi = k
            if qi < 0:
                return self.outcome()
            _, _, ni = pop(queues[qi])
            prio[qi] += 1
            if flags[ni]:
                continue
            flags[ni] = 1
            state = states[ni]
            h, helpful = heuristic.evaluate(state)
            self.evaluated += 1
            if h == INF:
                continue
            hs = h if isinstance(h, tuple) else (h,)
            if len(queues) < 2 * len(hs):
                queues.extend([] for _ in range(2 * len(hs) - len(queues)))
                prio.extend(0 for _ in range(len(queues) - len(prio)))
            best_h = self.best_h
            if not best_h:
                best_h.extend([INF] * len(hs))
            progress = False
            for k, v in enumerate(hs):
                if v < best_h[k]:
                    best_h[k] = v
                    progress = True
            if progress:
                for k in range(1, len(queues), 2):
                    prio[k] -= BOOST
            self.expanded += 1
            for action in successors.applicable(state):
                _, _, am, dm = action
                child = (state & ~dm) | am
                if child == state:
                    continue
                key = canon(child)
                if key in seen:
                    continue
                self.generated += 1
                ci = len(states)
                seen[key] = ci
                states.append(child)
                parent.append(ni)
                via.append(action)
                flags.append(0)
                if child & goal_mask:
                    return self.outcome(self._path(ci))
                pref = bool(am & helpful)
                tb = sign * self.counter
                for k, v in enumerate(hs):
                    push(queues[2 * k], (v, tb, ci))
                    if pref:
                        push(queues[2 * k + 1], (v, tb, ci))
                self.counter += 1


def greedy_search(
    init: int,
    goal_bit: int,
    successors: SuccessorGenerator,
    heuristic: FFHeuristic,
    deadline: float,
    canonical=None,
    max_evaluations: int | None = None,
    first_slice: int = FIRST_SLICE,
    proof: Callable[[], bool] | None = None,
) -> SearchOutcome:
    """Search from ``init`` for a state containing atom ``goal_bit``: the FIFO and LIFO searches
    interleaved (module docstring), or the FIFO search alone with ``first_slice=0``.

    At most ``max_evaluations`` states are evaluated by the two together (the work budget: then the
    outcome has ``limited=True``); ``deadline`` (``time.perf_counter()`` value) is only the safety
    net: reaching it raises ``SafetyNetReached`` with the counts reached. ``canonical`` (optional)
    maps a state to a representative of its symmetry class; states are de-duplicated by
    representative, while the stored states and actions stay the real ones.

    ``proof`` (optional): an unsolvability proof tried once, when the FIFO search has spent its
    first slice (``first_slice`` evaluations, ``FIRST_SLICE`` when that is 0) without an answer —
    so a call that is answered within the slice never pays for it. When it returns True the search
    stops with ``proved=True`` (no plan exists); it decides nothing by the clock.
    """
    limit = max_evaluations if max_evaluations is not None else 1 << 62
    a = GreedySearch(init, goal_bit, successors, heuristic, canonical)
    checkpoint = first_slice if first_slice > 0 else FIRST_SLICE
    if proof is not None and limit > checkpoint:
        out = a.run(checkpoint, deadline)
        if out is not None:
            return out
        if proof():
            return a.outcome(proved=True)
    if first_slice <= 0:
        out = a.run(limit, deadline)
        return out if out is not None else a.outcome(limited=True)
    b = GreedySearch(init, goal_bit, successors, heuristic, canonical, lifo=True)
    slice_ = first_slice
    while True:
        for s in (a, b):
            until = min(slice_, s.evaluated + limit - a.evaluated - b.evaluated)
            try:
                out = s.run(until, deadline)
            except SafetyNetReached:
                raise SafetyNetReached(progress=_sum(a, b)) from None
            if out is not None:  # a plan, or the state space exhausted (unsolvable)
                return _sum(a, b, out.actions)
            if a.evaluated + b.evaluated >= limit:
                return _sum(a, b, limited=True)
        slice_ *= 2


def _sum(a: GreedySearch, b: GreedySearch, actions=None, limited: bool = False) -> SearchOutcome:
    return SearchOutcome(actions, a.expanded + b.expanded, a.evaluated + b.evaluated, a.generated + b.generated, limited)
