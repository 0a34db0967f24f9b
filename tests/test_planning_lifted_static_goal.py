"""The static-goal check (``ada.planning.lifted.static_goal``): sound, and before any grounding."""

from __future__ import annotations

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st

from ada.core.evaluate import holds
from ada.core.formula import And, Atom, Exists, Forall, Not, Or, Param
from ada.pddl import parse_domain, parse_problem
from ada.planning.base import PlanStatus
from ada.planning.lifted import LiftedPlanner
from ada.planning.lifted.static_goal import relax_fluents

OBJECTS = {"a": "object", "b": "object"}
TERMS = ("a", "b", "?v")


def formulas(depth: int = 3):
    atom = st.builds(lambda p, t: Atom(p, (t,)), st.sampled_from(["f", "s"]), st.sampled_from(TERMS))
    if depth == 0:
        return atom
    sub = formulas(depth - 1)
    return st.one_of(
        atom,
        st.builds(Not, sub),
        st.builds(lambda xs: And(tuple(xs)), st.lists(sub, max_size=3)),
        st.builds(lambda xs: Or(tuple(xs)), st.lists(sub, max_size=3)),
        st.builds(lambda b: Exists((Param("?v", "object"),), b), sub),
        st.builds(lambda b: Forall((Param("?v", "object"),), b), sub),
    )


ALL_ATOMS = [Atom(p, (o,)) for p in ("f", "s") for o in OBJECTS]
STATES = [frozenset(c) for n in range(len(ALL_ATOMS) + 1) for c in itertools.combinations(ALL_ATOMS, n)]


@settings(max_examples=300, deadline=None)
@given(formulas(), st.sampled_from(STATES))
def test_relaxed_goal_is_implied_and_the_same_in_every_state_with_the_same_static_atoms(f, state):
    f = Exists((Param("?v", "object"),), f)  # close the formula
    relaxed = relax_fluents(f, frozenset({"f"}))
    value = holds(relaxed, state, OBJECTS)
    if holds(f, state, OBJECTS):
        assert value
    static = {a for a in state if a.predicate == "s"}
    for other in STATES:
        if {a for a in other if a.predicate == "s"} == static:
            assert holds(relaxed, other, OBJECTS) == value


def test_a_goal_naming_a_missing_static_fact_is_unsolvable_without_grounding():
    domain = parse_domain("""
(define (domain d) (:requirements :strips :typing) (:types thing)
  (:predicates (kind ?x - thing ?k - thing) (have ?x - thing))
  (:action take :parameters (?x - thing) :precondition (and) :effect (and (have ?x))))""")
    problem = parse_problem("(define (problem p) (:domain d) (:objects a k - thing)"
                            " (:init (kind a a)) (:goal (exists (?x - thing) (and (have ?x) (kind ?x k)))))")
    result = LiftedPlanner().plan(domain, problem, timeout=30)
    assert result.status is PlanStatus.UNSOLVABLE and "static part" in result.message
    assert result.evaluated == 0 and result.grounding == 0
