"""ada.planning.lifted.successors: the per-component memo gives what a plain scan gives."""

from __future__ import annotations

from hypothesis import given, settings, strategies as st

import ada.planning.lifted.successors as successors
from ada.core.domain import Domain
from ada.lowlevel.toyworld import LIBRARY, VOCABULARY, corridor
from ada.pddl import parse_formula
from ada.planning.budget import WorkMeter
from ada.planning.lifted.complement import compile_negative_preconditions
from ada.planning.lifted.grounding import ground
from ada.planning.lifted.normalize import normalize
from ada.planning.lifted.pigeonhole import prune_never_applicable
from ada.planning.lifted.relevance import relevant_operators

WORLD = corridor(24, 0, keys={"k1": 5, "k2": 17}, doors={"d1": 9}, opens={"k1": "d1"})


def grounded():
    problem = WORLD.problem(parse_formula("(and (holding k2) (agent-at c23))"))
    task = compile_negative_preconditions(prune_never_applicable(normalize(Domain(VOCABULARY, LIBRARY), problem)))
    return ground(task, relevant_operators(task), WorkMeter("grounding", 10**9, float("inf")))


GTASK = grounded()


def test_the_task_has_a_component_the_memo_serves():
    sizes = [len(c.masks) for op in GTASK.operators for c in op.components]
    assert max(sizes) >= successors.MEMO_BINDINGS


@settings(max_examples=60, deadline=None)
@given(st.lists(st.lists(st.integers(0, len(GTASK.atoms) - 1), max_size=12), min_size=1, max_size=8))
def test_applicable_with_the_memo_equals_the_scan(states):
    memo = successors.SuccessorGenerator(GTASK)
    saved = successors.MEMO_BINDINGS
    successors.MEMO_BINDINGS = 10**9  # no component memoised: the plain scan
    try:
        scan = successors.SuccessorGenerator(GTASK)
    finally:
        successors.MEMO_BINDINGS = saved
    for atoms in states + states:  # each state twice: the second time from the memo
        state = GTASK.init_mask
        for a in atoms:
            state ^= 1 << a
        assert memo.applicable(state) == scan.applicable(state)


def test_a_full_memo_starts_afresh_and_stays_right(monkeypatch):
    monkeypatch.setattr(successors, "MEMO_STATES", 2)
    gen = successors.SuccessorGenerator(GTASK)
    monkeypatch.setattr(successors, "MEMO_BINDINGS", 10**9)
    scan = successors.SuccessorGenerator(GTASK)
    for i in range(len(GTASK.atoms)):
        state = GTASK.init_mask ^ (1 << i)
        assert gen.applicable(state) == scan.applicable(state)
