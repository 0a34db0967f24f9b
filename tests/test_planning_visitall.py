"""The relaxed-plan extraction on long relaxed plans (IPC-2011 Visitall): the action merging
(``heuristic._MergedActions`` and the one-pattern key sets) gives exactly the counts of the
in-order scan it replaced, and the lifted planner solves generated Visitall grids with the
evaluation counts it had before the merge was indexed."""

from __future__ import annotations

import random

import pytest

from ada.pddl import parse_domain, parse_problem
from ada.planning.base import PlanStatus
from ada.planning.lifted import LiftedPlanner
from ada.planning.lifted.heuristic import _MergedActions
from ada.planning.validate import validate_plan

VISITALL_DOMAIN = """
(define (domain grid-visit-all)
(:requirements :typing)
(:types place - object)
(:predicates (connected ?x ?y - place) (at-robot ?x - place) (visited ?x - place))
(:action move
:parameters (?curpos ?nextpos - place)
:precondition (and (at-robot ?curpos) (connected ?curpos ?nextpos))
:effect (and (at-robot ?nextpos) (not (at-robot ?curpos)) (visited ?nextpos))))
"""


def visitall_problem(width: int, height: int) -> str:
    """A ``width`` x ``height`` grid, the robot in a corner, every cell to visit (as IPC-2011)."""
    cells = [f"loc-x{x}-y{y}" for x in range(width) for y in range(height)]
    conn = [f"(connected loc-x{x}-y{y} loc-x{x + dx}-y{y + dy})"
            for x in range(width) for y in range(height)
            for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
            if 0 <= x + dx < width and 0 <= y + dy < height]
    return (f"(define (problem grid-{width}x{height}) (:domain grid-visit-all)\n"
            f"(:objects {' '.join(cells)} - place)\n"
            f"(:init (at-robot loc-x0-y0) (visited loc-x0-y0) {' '.join(conn)})\n"
            f"(:goal (and {' '.join(f'(visited {c})' for c in cells)})))\n")


def scan_merge(instances: list[tuple[tuple[int, ...], list[int]]], n_comp: int) -> int:
    """The merge rule as ``_extract`` applied it before the index, verbatim: actions as lists of
    (constrained, binding) per component, an instance joining the first one it agrees with."""
    groups: list[list[tuple[bool, int]]] = []
    for comps, binds in instances:
        constrained = tuple(c in comps for c in range(n_comp))
        for g in groups:
            if all(not (gc and con and gb != b) for (gc, gb), con, b in zip(g, constrained, binds)):
                for j, (con, b) in enumerate(zip(constrained, binds)):
                    if con:
                        g[j] = (True, b)
                break
        else:
            groups.append(list(zip(constrained, binds)))
    return len(groups)


@pytest.mark.parametrize("seed", range(300))
def test_merged_actions_count_as_the_in_order_scan(seed):
    rng = random.Random(seed)
    n_comp = rng.randint(1, 4)
    subsets = [tuple(c for c in range(n_comp) if m >> c & 1) for m in range(1 << n_comp)]
    patterns = tuple(dict.fromkeys(rng.choice(subsets) for _ in range(rng.randint(1, 4))))
    n_values = rng.randint(1, 5)  # few binding nodes: many instances agree, actions merge and grow
    instances = [(rng.choice(patterns), [rng.randrange(n_values) for _ in range(n_comp)])
                 for _ in range(rng.randint(0, 60))]
    expected = scan_merge(instances, n_comp)
    for scan in (0, 1, _MergedActions.SCAN):  # index from the start, early, and as configured
        actions = _MergedActions(patterns, scan)
        for comps, binds in instances:
            actions.add(comps, binds)
        assert len(actions) == expected, (scan, patterns, instances)


@pytest.mark.parametrize("width, height, evaluated, length", [(4, 4, 124, 25), (6, 6, 207, 49), (8, 8, 475, 117)])
def test_visitall_grids_solve_with_unchanged_counts(width, height, evaluated, length):
    """Counts recorded with the in-order scan (before 2026-12-24): indexing the merge changed
    only the time per evaluation."""
    domain = parse_domain(VISITALL_DOMAIN)
    problem = parse_problem(visitall_problem(width, height))
    result = LiftedPlanner().plan(domain, problem)
    assert result.status is PlanStatus.SOLVED
    assert validate_plan(domain, problem, result.plan).valid
    assert (result.evaluated, len(result.plan.steps)) == (evaluated, length)
