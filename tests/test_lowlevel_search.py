"""BFS over primitive actions: shortest solutions, budget, exhaustion, determinism, observations."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ada.core.env import StepOutcome
from ada.core.formula import And, Atom, Literal, Not, Or
from ada.core.problem import PlanStep
from ada.lowlevel import FailureReason, SearchMethod, bfs, bfs_subgoal, bfs_until
from ada.lowlevel.search import Observation
from ada.lowlevel.toyworld import corridor

MOVES = {"up": (0, 1), "down": (0, -1), "left": (-1, 0), "right": (1, 0)}


def cell(x: int, y: int) -> str:
    return f"g{x}_{y}"


@dataclass(frozen=True)
class Grid:
    """An open grid with walls; 4 moves, all listed in every state (off-grid / wall moves fail)."""

    width: int
    height: int
    walls: frozenset = frozenset()
    start: tuple[int, int] = (0, 0)
    order: tuple[str, ...] = ("up", "down", "left", "right")

    def initial_state(self):
        return self.start

    def actions(self, state):
        return [PlanStep(m) for m in self.order]

    def step(self, state, action):
        dx, dy = MOVES[action.action]
        x, y = state[0] + dx, state[1] + dy
        if not (0 <= x < self.width and 0 <= y < self.height) or (x, y) in self.walls:
            return StepOutcome(False, state, "blocked")
        return StepOutcome(True, (x, y))

    def abstract(self, state):
        return frozenset({Atom("at", (cell(*state),))})

    def objects(self, state=None):
        return {cell(x, y): "cell" for x in range(self.width) for y in range(self.height)}


def at(x, y, positive=True):
    return Literal(Atom("at", (cell(x, y),)), positive)


def reference_distance(grid: Grid, goal: tuple[int, int]) -> int | None:
    """Independent shortest-path length (plain BFS over coordinates)."""
    seen = {grid.start: 0}
    q = deque([grid.start])
    while q:
        p = q.popleft()
        if p == goal:
            return seen[p]
        for dx, dy in MOVES.values():
            n = (p[0] + dx, p[1] + dy)
            if 0 <= n[0] < grid.width and 0 <= n[1] < grid.height and n not in grid.walls and n not in seen:
                seen[n] = seen[p] + 1
                q.append(n)
    return None


def replay(sim, state, actions):
    for a in actions:
        out = sim.step(state, a)
        assert out.ok, a
        state = out.state
    return state


@settings(max_examples=60, deadline=None)
@given(
    w=st.integers(1, 6),
    h=st.integers(1, 6),
    data=st.data(),
)
def test_bfs_finds_a_shortest_solution(w, h, data):
    sx, sy = data.draw(st.integers(0, w - 1)), data.draw(st.integers(0, h - 1))
    gx, gy = data.draw(st.integers(0, w - 1)), data.draw(st.integers(0, h - 1))
    walls = data.draw(st.frozensets(st.tuples(st.integers(0, w - 1), st.integers(0, h - 1)), max_size=w * h // 3))
    walls = walls - {(sx, sy), (gx, gy)}
    grid = Grid(w, h, walls, (sx, sy))
    r = bfs_subgoal(grid, grid.start, [at(gx, gy)], budget=10_000)
    expected = reference_distance(grid, (gx, gy))
    if expected is None:
        assert not r.success and r.reason is FailureReason.SPACE_EXHAUSTED
        assert r.final_state == grid.start and r.actions == ()
    else:
        assert r.success and len(r.actions) == expected
        assert replay(grid, grid.start, r.actions) == (gx, gy) == r.final_state
        assert r.nodes_expanded <= w * h


def test_already_satisfied_subgoal_needs_no_search():
    grid = Grid(3, 3, start=(1, 1))
    r = bfs_subgoal(grid, (1, 1), [at(1, 1), at(0, 0, False)])
    assert r.success and r.actions == () and r.nodes_expanded == 0 and r.method is SearchMethod.SATISFIED


@pytest.mark.parametrize("budget", [0, 1, 3, 7, 20])
def test_budget_is_respected(budget):
    grid = Grid(30, 30)
    r = bfs_subgoal(grid, (0, 0), [at(29, 29)], budget=budget)
    assert not r.success
    assert r.reason is FailureReason.BUDGET_EXHAUSTED
    assert r.nodes_expanded == budget
    assert r.final_state == (0, 0)


def test_budget_just_enough_succeeds_and_one_less_fails():
    grid = Grid(8, 1)
    full = bfs_subgoal(grid, (0, 0), [at(7, 0)], budget=1000)
    assert full.success and len(full.actions) == 7
    exact = bfs_subgoal(grid, (0, 0), [at(7, 0)], budget=full.nodes_expanded)
    assert exact.success and exact.actions == full.actions
    short = bfs_subgoal(grid, (0, 0), [at(7, 0)], budget=full.nodes_expanded - 1)
    assert not short.success and short.reason is FailureReason.BUDGET_EXHAUSTED


def test_space_exhausted_when_goal_walled_off():
    grid = Grid(5, 5, frozenset({(3, 4), (4, 3)}))
    r = bfs_subgoal(grid, (0, 0), [at(4, 4)], budget=1000)
    assert not r.success and r.reason is FailureReason.SPACE_EXHAUSTED
    assert r.nodes_expanded == 5 * 5 - 3  # every reachable cell expanded once


def test_negative_literals_and_formulas():
    grid = Grid(4, 1)
    r = bfs_subgoal(grid, (0, 0), Not(Atom("at", (cell(0, 0),))))
    assert r.success and len(r.actions) == 1
    r2 = bfs_subgoal(grid, (0, 0), And((Atom("at", (cell(2, 0),)),)))
    assert r2.success and len(r2.actions) == 2
    with pytest.raises(ValueError):
        bfs_subgoal(grid, (0, 0), Or((Atom("at", (cell(2, 0),)),)))


def test_contradictory_subgoal_exhausts_the_space():
    grid = Grid(3, 1)
    r = bfs_subgoal(grid, (0, 0), [at(1, 0), at(1, 0, False)])
    assert not r.success and r.reason is FailureReason.SPACE_EXHAUSTED


def test_deterministic_and_follows_action_order():
    a = Grid(4, 4, order=("up", "down", "left", "right"))
    b = Grid(4, 4, order=("right", "left", "down", "up"))
    r1 = bfs_subgoal(a, (0, 0), [at(2, 2)])
    r2 = bfs_subgoal(a, (0, 0), [at(2, 2)])
    assert r1 == r2
    rb = bfs_subgoal(b, (0, 0), [at(2, 2)])
    assert len(rb.actions) == len(r1.actions) == 4
    assert r1.actions[0].action == "up" and rb.actions[0].action == "right"


def test_invalid_actions_are_skipped_not_raised():
    w = corridor(4, 0, doors={"d": 1})  # c1 | c2 locked, no key
    r = bfs_subgoal(w, w.initial_state(), [Literal(Atom("agent-at", ("c3",)))])
    assert not r.success and r.reason is FailureReason.SPACE_EXHAUSTED
    assert r.nodes_expanded == 2


def test_observations_record_every_change_from_the_root():
    grid = Grid(3, 1)
    run = bfs(grid, (0, 0), [at(2, 0)], observe=True)
    assert run.result.success
    obs = run.observations
    assert [o.actions for o in obs] == [(PlanStep("right"),), (PlanStep("right"), PlanStep("right"))]
    assert obs[0] == Observation(frozenset({Atom("at", (cell(1, 0),))}), frozenset({Atom("at", (cell(0, 0),))}), obs[0].actions)
    assert bfs(grid, (0, 0), [at(2, 0)]).observations == ()


def test_observation_cap_keeps_the_solution():
    grid = Grid(6, 6)
    run = bfs(grid, (0, 0), [at(5, 5)], observe=True, max_observations=3)
    assert run.result.success
    assert len(run.observations) == 4
    assert run.observations[-1].actions == run.result.actions


def test_negative_budget_rejected():
    with pytest.raises(ValueError):
        bfs_subgoal(Grid(2, 2), (0, 0), [at(1, 1)], budget=-1)


# --------------------------------------------------------------------------- bfs_until: the one BFS


@settings(max_examples=40, deadline=None)
@given(w=st.integers(1, 5), h=st.integers(1, 5), budget=st.integers(0, 30), observe=st.booleans(), data=st.data())
def test_bfs_until_with_a_state_test_is_bfs_on_the_same_goal(w, h, budget, observe, data):
    """Two goal tests that accept the same nodes give the same search: result and observations."""
    gx, gy = data.draw(st.integers(0, w - 1)), data.draw(st.integers(0, h - 1))
    walls = data.draw(st.frozensets(st.tuples(st.integers(0, w - 1), st.integers(0, h - 1)), max_size=w * h // 3))
    grid = Grid(w, h, walls - {(0, 0), (gx, gy)})
    by_state = bfs_until(grid, (0, 0), lambda s, atoms: s == (gx, gy), budget, observe=observe, max_observations=5)
    by_subgoal = bfs(grid, (0, 0), [at(gx, gy)], budget, observe=observe, max_observations=5)
    assert by_state == by_subgoal


def test_bfs_until_tests_the_root_and_each_generated_node_once_with_its_abstract_state():
    grid = Grid(4, 3, frozenset({(1, 1)}))
    calls = []

    def reached(state, atoms):
        calls.append((state, atoms))
        return state == (3, 2)

    r = bfs_until(grid, (0, 0), reached, 1000).result
    assert r.success and r.final_state == (3, 2) and len(r.actions) == 5
    assert len(calls) == r.nodes_generated + 1
    assert calls[0][0] == (0, 0)
    assert len({s for s, _ in calls}) == len(calls)  # duplicates are never tested again
    assert all(atoms == grid.abstract(s) for s, atoms in calls)


def test_bfs_until_a_test_no_state_passes_exhausts_the_space_or_the_budget():
    grid = Grid(3, 3)
    r = bfs_until(grid, (0, 0), lambda s, atoms: False, 1000).result
    assert not r.success and r.reason is FailureReason.SPACE_EXHAUSTED and r.nodes_expanded == 9
    r = bfs_until(grid, (0, 0), lambda s, atoms: False, 4).result
    assert not r.success and r.reason is FailureReason.BUDGET_EXHAUSTED and r.nodes_expanded == 4
    with pytest.raises(ValueError):
        bfs_until(grid, (0, 0), lambda s, atoms: True, -1)
