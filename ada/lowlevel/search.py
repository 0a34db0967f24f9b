"""Breadth-first search over a simulator's primitive actions for a subgoal, within a node budget.

:func:`bfs_until` is the one search, parametrised by a goal test ``(state, Φ(state)) -> bool``;
:func:`bfs` and :func:`bfs_subgoal` test a conjunction of ground literals, and the baselines'
``ada.baselines.search.search_formula`` tests an arbitrary formula with the same search.

The search is deterministic: successors are generated in the order of ``Simulator.actions(state)``
and duplicates are detected on the (hashable) simulator state. The goal test runs when a node is
*generated*, so the first solution found has the fewest primitive actions. The budget bounds the
number of node *expansions* (a node is expanded when its successors are generated); the root counts
as the first expansion. A subgoal that already holds in the start state is solved with no actions and
no expansions.

With ``observe=True`` the search also returns, for every generated node whose abstract state differs
from the root's, the atoms the path added and deleted and the path itself: the raw material for the
policy's hindsight records (``ada.lowlevel.policy``).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from enum import Enum
from typing import Callable, Generic, Hashable, Iterable, TypeVar

from ada.core.env import Simulator
from ada.core.formula import Atom, Formula, Literal
from ada.core.problem import PlanStep
from ada.lowlevel.subgoal import as_subgoal, subgoal_holds

S = TypeVar("S", bound=Hashable)

DEFAULT_BUDGET = 1000
"""Low-level search nodes per step when nothing else is configured (evaluation, the baselines, Mini
Minecraft and the PDDL worlds; ALFRED and learning use their own budgets)."""


class FailureReason(str, Enum):
    BUDGET_EXHAUSTED = "budget-exhausted"
    SPACE_EXHAUSTED = "space-exhausted"
    # direct execution (ada.steps.bilevel.execute_directly)
    NO_NAMED_ACTION = "no-named-action"  # the step names no primitive action
    ACTION_INVALID = "action-invalid"  # the named action does not apply in the state
    EFFECTS_NOT_ACHIEVED = "effects-not-achieved"  # it applies, but the step's effects do not hold after it


class SearchMethod(str, Enum):
    SATISFIED = "satisfied"  # the subgoal held in the start state
    POLICY = "policy"  # a trajectory from the learned policy achieved it
    BFS = "bfs"  # breadth-first search (found it or failed)
    DIRECT = "direct"  # direct execution: the one action the step names


@dataclass(frozen=True, slots=True)
class SearchResult(Generic[S]):
    """The outcome of one low-level search.

    ``nodes_expanded`` is the total work: BFS expansions plus the simulator steps spent checking
    policy trajectories (``bfs_expanded`` and ``policy_steps`` separately). On failure
    ``final_state`` is the start state and ``actions`` is empty.
    """

    success: bool
    actions: tuple[PlanStep, ...]
    nodes_expanded: int
    final_state: S
    reason: FailureReason | None = None
    method: SearchMethod = SearchMethod.BFS
    bfs_expanded: int = 0
    nodes_generated: int = 0
    policy_steps: int = 0
    policy_attempts: int = 0


@dataclass(frozen=True, slots=True)
class Observation:
    """A state change seen during search: what the path from the root added to and deleted from Φ."""

    added: frozenset[Atom]
    deleted: frozenset[Atom]
    actions: tuple[PlanStep, ...]


@dataclass(frozen=True, slots=True)
class BFSRun(Generic[S]):
    result: SearchResult[S]
    observations: tuple[Observation, ...] = ()


GoalTest = Callable[[S, frozenset[Atom]], bool]
"""A goal test ``(state, Φ(state)) -> bool``: the one thing a breadth-first search is parametrised by."""


def _check_budget(budget: int) -> None:
    if budget < 0:
        raise ValueError(f"budget must be >= 0, got {budget}")


def bfs_until(
    sim: Simulator[S],
    state: S,
    reached: GoalTest[S],
    budget: int = DEFAULT_BUDGET,
    *,
    observe: bool = False,
    max_observations: int | None = None,
) -> BFSRun[S]:
    """Breadth-first search from ``state`` until ``reached(state, sim.abstract(state))`` is true.

    The one BFS of the project: successors in ``sim.actions`` order, duplicates detected on the
    simulator state, the goal tested when a node is generated, ``budget`` bounding expansions (see
    the module docstring). ``sim.abstract`` is computed once per generated node and handed to
    ``reached``. ``max_observations`` caps the recorded observations (the shallowest ones are kept;
    the solution's own observation is always included).
    """
    _check_budget(budget)
    root_atoms = sim.abstract(state)
    if reached(state, root_atoms):
        return BFSRun(SearchResult(True, (), 0, state, method=SearchMethod.SATISFIED))

    states: list[S] = [state]
    parents: list[int] = [-1]
    via: list[PlanStep | None] = [None]
    seen: set[S] = {state}
    frontier: deque[int] = deque([0])
    observed: list[tuple[int, frozenset[Atom], frozenset[Atom]]] = []
    cap = max_observations if max_observations is not None else -1
    expanded = 0
    generated = 0

    def path(nid: int) -> tuple[PlanStep, ...]:
        out: list[PlanStep] = []
        while nid > 0:
            out.append(via[nid])  # type: ignore[arg-type]
            nid = parents[nid]
        return tuple(reversed(out))

    def observations() -> tuple[Observation, ...]:
        return tuple(Observation(add, dele, path(nid)) for nid, add, dele in observed)

    reason = FailureReason.SPACE_EXHAUSTED
    while frontier:
        if expanded >= budget:
            reason = FailureReason.BUDGET_EXHAUSTED
            break
        nid = frontier.popleft()
        current = states[nid]
        expanded += 1
        for action in sim.actions(current):
            outcome = sim.step(current, action)
            if not outcome.ok:
                continue
            child = outcome.state
            if child in seen:
                continue
            seen.add(child)
            generated += 1
            cid = len(states)
            states.append(child)
            parents.append(nid)
            via.append(action)
            atoms = sim.abstract(child)
            hit = reached(child, atoms)
            if observe and (cap < 0 or len(observed) < cap or hit):
                added = atoms - root_atoms
                deleted = root_atoms - atoms
                if added or deleted:
                    observed.append((cid, added, deleted))
            if hit:
                result = SearchResult(True, path(cid), expanded, child, None, SearchMethod.BFS, expanded, generated)
                return BFSRun(result, observations())
            frontier.append(cid)
    result = SearchResult(False, (), expanded, state, reason, SearchMethod.BFS, expanded, generated)
    return BFSRun(result, observations())


def bfs(
    sim: Simulator[S],
    state: S,
    subgoal: Formula | Iterable[Literal],
    budget: int = DEFAULT_BUDGET,
    *,
    observe: bool = False,
    max_observations: int | None = None,
) -> BFSRun[S]:
    """Breadth-first search from ``state`` until the ground-literal ``subgoal`` holds on
    ``sim.abstract`` (:func:`bfs_until` with the test :func:`~ada.lowlevel.subgoal.subgoal_holds`)."""
    _check_budget(budget)
    goal = as_subgoal(subgoal)
    return bfs_until(sim, state, lambda _state, atoms: subgoal_holds(goal, atoms), budget,
                     observe=observe, max_observations=max_observations)


def bfs_subgoal(
    sim: Simulator[S],
    state: S,
    subgoal: Formula | Iterable[Literal],
    budget: int = DEFAULT_BUDGET,
) -> SearchResult[S]:
    """Plain BFS for ``subgoal`` (no policy, no recording)."""
    return bfs(sim, state, subgoal, budget).result
