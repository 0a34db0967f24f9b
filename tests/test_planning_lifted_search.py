"""The lifted planner's search: FIFO and LIFO greedy searches interleaved with doubling slices.

The search is driven by a stand-in successor generator and heuristic over a binary tree of states
(a plateau: every state has the same heuristic value), so how many evaluations each tie-breaking
rule needs is known exactly: FIFO sweeps the tree breadth-first, LIFO dives into the newest child.
"""

from __future__ import annotations

import time
from types import SimpleNamespace

import pytest

from ada.planning.budget import SafetyNetReached
from ada.planning.lifted.search import FIRST_SLICE, GreedySearch, greedy_search


class Tree:
    """States ``n << 1`` for the nodes n >= 1 of a binary tree of ``depth`` (children 2n, 2n+1,
    generated in that order); bit 0 is the goal atom, set in the states of the ``goals``."""

    def __init__(self, depth: int, goals: set[int]) -> None:
        self.depth, self.goals = depth, goals

    def state(self, n: int) -> int:
        return (n << 1) | (1 if n in self.goals else 0)

    def applicable(self, state: int):
        n = state >> 1
        if n >= 1 << self.depth:  # a leaf
            return []
        return [(0, (str(c),), self.state(c), state) for c in (2 * n, 2 * n + 1)]


class Plateau:
    """Every state has the same value and no helpful atom: the tie-breaking alone decides."""

    def evaluate(self, state: int):
        return 1, 0


def search(tree: Tree, **kw):
    return greedy_search(tree.state(1), 0, tree, Plateau(), time.perf_counter() + 60, **kw)


def path_nodes(outcome) -> list[int]:
    return [int(a[1][0]) for a in outcome.actions]


DEPTH = 9
DEEP_RIGHT = (1 << (DEPTH + 1)) - 1  # the last leaf: the newest child at every level
SHALLOW_LEFT = 4  # depth 2, first generated


def test_fifo_sweeps_the_plateau_and_lifo_dives():
    tree = Tree(DEPTH, {DEEP_RIGHT})
    fifo = GreedySearch(tree.state(1), 0, tree, Plateau()).run(1 << 30, time.perf_counter() + 60)
    lifo = GreedySearch(tree.state(1), 0, tree, Plateau(), lifo=True).run(1 << 30, time.perf_counter() + 60)
    assert fifo.evaluated == (1 << DEPTH) - 1  # every inner node, breadth-first
    assert lifo.evaluated == DEPTH  # straight down the newest children
    assert path_nodes(fifo) == path_nodes(lifo) == [(1 << k) - 1 for k in range(2, DEPTH + 2)]


def test_interleaving_costs_at_most_about_twice_the_better_search():
    tree = Tree(DEPTH, {DEEP_RIGHT})
    alone = search(tree, first_slice=0)
    for first in (1, 2, 8, 32):
        both = search(tree, first_slice=first)
        assert both.actions is not None and path_nodes(both)[-1] == DEEP_RIGHT
        # LIFO finishes (after DEPTH evaluations) in the first slice s = first * 2**k >= DEPTH; FIFO
        # has run to s by then
        s = first
        while s < DEPTH:
            s *= 2
        assert both.evaluated == min(s, alone.evaluated) + DEPTH
        assert both.evaluated <= 2 * max(DEPTH, first) + DEPTH < alone.evaluated


def test_the_fifo_search_wins_when_the_goal_is_shallow():
    tree = Tree(DEPTH, {SHALLOW_LEFT})
    alone = search(tree, first_slice=0)
    both = search(tree, first_slice=1)
    assert alone.evaluated == 2  # the root and node 2
    assert both.actions is not None and path_nodes(both) == [2, 4]
    assert both.evaluated <= 2 * alone.evaluated + 1


def test_a_call_finished_within_the_first_slice_is_exactly_the_fifo_search():
    tree = Tree(DEPTH, {DEEP_RIGHT})
    alone = search(tree, first_slice=0)
    assert alone.evaluated <= 1 << DEPTH
    same = search(tree, first_slice=1 << DEPTH)
    assert same == alone
    assert FIRST_SLICE > 0 and search(tree) == search(tree, first_slice=FIRST_SLICE)


def test_the_budget_bounds_both_searches_together():
    tree = Tree(DEPTH + 4, set())
    for first in (0, 1, 7):
        out = search(tree, first_slice=first, max_evaluations=50)
        assert out.limited and out.actions is None and out.evaluated == 50


def test_an_exhausted_space_is_unsolvable_not_limited():
    tree = Tree(5, set())
    for first in (0, 1, 4):
        out = search(tree, first_slice=first, max_evaluations=10_000)
        assert out.actions is None and not out.limited
        # the first search to exhaust the 63 nodes proves it; the other may have done some work
        assert 63 <= out.evaluated <= 2 * 63


def test_the_safety_net_reports_the_work_of_both_searches(monkeypatch):
    import ada.planning.lifted.search as search_module

    tree = Tree(DEPTH + 4, set())
    clock = iter(range(10**6))
    monkeypatch.setattr(search_module, "time", SimpleNamespace(perf_counter=lambda: next(clock)))
    with pytest.raises(SafetyNetReached) as err:
        greedy_search(tree.state(1), 0, tree, Plateau(), 5, first_slice=1)
    progress = err.value.progress
    assert progress.evaluated > 0 and progress.actions is None


def test_planner_specs_name_the_search_and_reject_unknown_options():
    from ada.errors import ConfigError
    from ada.planning.registry import make_planner

    default = make_planner("lifted")
    assert default.first_slice == FIRST_SLICE and f"-fl{FIRST_SLICE}[" in default.name
    fifo = make_planner("lifted:h01:fifo")
    assert fifo.first_slice == 0 and fifo.portfolio == (0, 1) and "-h01-fifo[" in fifo.name
    assert make_planner("lifted:fl16").first_slice == 16
    # different searches never share a plan-cache entry
    assert len({default.name, fifo.name, make_planner("lifted:fl16").name}) == 3
    for bad in ("lifted:fl0", "lifted:lifo", "lifted:h3"):
        with pytest.raises(ConfigError, match="flN"):
            make_planner(bad)
