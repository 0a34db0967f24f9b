"""ada.planning.forbidden: ground steps compiled out of a domain and problem, exactly."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings, strategies as st

from ada.core.domain import Domain, Library
from ada.core.evaluate import holds
from ada.core.problem import PlanStep
from ada.lowlevel.toyworld import LIBRARY, VOCABULARY, corridor
from ada.pddl import parse_domain, parse_formula, parse_operator, parse_problem
from ada.planning.forbidden import PREFIX, forbid_steps
from ada.planning.lifted import LiftedPlanner
from ada.planning.validate import typed_objects, validate_plan

DOMAIN = Domain(VOCABULARY, LIBRARY)
CELLS = tuple(f"c{i}" for i in range(4))
MOVES = [PlanStep("go-to", pair) for pair in itertools.product(CELLS, CELLS)]


def problem(goal: str = "(agent-at c3)"):
    return corridor(4, 0, keys={"k1": 1, "k2": 2}).problem(parse_formula(goal))


def applicable(domain, prob, step) -> bool:
    op = domain.library.get(step.action)
    binding = dict(zip((p.name for p in op.parameters), step.args))
    state = prob.init | frozenset(parse_formula(f"(agent-at {step.args[0]})").atoms())
    return holds(op.precondition.substitute(binding), state, typed_objects(domain, prob), domain.vocabulary.is_subtype)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.sampled_from(MOVES), max_size=6, unique=True))
def test_exactly_the_forbidden_instances_lose_their_precondition(forbidden):
    dom, prob = forbid_steps(DOMAIN, problem(), forbidden)
    for step in MOVES:
        assert applicable(dom, prob, step) == (applicable(DOMAIN, problem(), step) and step not in forbidden)
    assert dom.library.names() == LIBRARY.names() and dom.library.get("go-to").effects == LIBRARY.get("go-to").effects
    assert dom.library.get("pick-up") == LIBRARY.get("pick-up")  # operators without a forbidden step are kept
    n_preds = sum(p.name.startswith(PREFIX) for p in dom.vocabulary.predicates)
    assert n_preds <= 2 * len(forbidden)  # one disjunct per trie node: at most arity × |F|


@settings(max_examples=25, deadline=None)
@given(st.lists(st.sampled_from([m for m in MOVES if m.args[0] != m.args[1]]), max_size=5, unique=True))
def test_the_lifted_planner_never_uses_a_forbidden_step_and_says_unsolvable_only_when_it_is(forbidden):
    dom, prob = forbid_steps(DOMAIN, problem(), forbidden)
    r = LiftedPlanner().plan(dom, prob)
    reach, frontier = {"c0"}, ["c0"]  # the cells the allowed moves reach
    while frontier:
        here = frontier.pop()
        for m in MOVES:
            if m.args[0] == here and m not in forbidden and m.args[1] not in reach:
                reach.add(m.args[1])
                frontier.append(m.args[1])
    assert r.solved == ("c3" in reach) and r.status.value in ("solved", "unsolvable")
    if r.solved:
        assert not set(r.plan.steps) & set(forbidden)
        assert validate_plan(DOMAIN, problem(), r.plan).valid  # the steps are the original operators'


def test_the_relaxation_sees_a_forbidden_step():
    # the only way to the goal is forbidden: h = inf at once (0 evaluations), not a search of the
    # state space, which a successor-only check would need
    dom, prob = forbid_steps(DOMAIN, problem("(holding k1)"), [PlanStep("pick-up", ("k1", "c1"))])
    r = LiftedPlanner().plan(dom, prob)
    assert r.status.value == "unsolvable" and r.evaluated == 0 and "relaxed-unreachable" in r.message


def test_it_is_standard_pddl_that_reads_back():
    dom, prob = forbid_steps(DOMAIN, problem(), [PlanStep("go-to", ("c0", "c3")), PlanStep("go-to", ("c0", "c2"))])
    text_d, text_p = dom.to_pddl(), prob.to_pddl()
    assert ":disjunctive-preconditions" in text_d and ":equality" in text_d and f"({PREFIX}go-to-" in text_p
    back = parse_domain(text_d)
    assert back.library.get("go-to").precondition == dom.library.get("go-to").precondition
    assert parse_problem(text_p).init == prob.init
    r = LiftedPlanner().plan(back, parse_problem(text_p))
    assert r.solved and {s.to_pddl() for s in r.plan.steps}.isdisjoint({"(go-to c0 c3)", "(go-to c0 c2)"})


def test_nothing_to_forbid_is_the_same_pair_and_bad_steps_are_refused():
    prob = problem()
    assert forbid_steps(DOMAIN, prob, []) == (DOMAIN, prob)
    with pytest.raises(ValueError, match="no operator 'fly'"):
        forbid_steps(DOMAIN, prob, [PlanStep("fly", ("c0",))])
    with pytest.raises(ValueError, match="takes 2 arguments"):
        forbid_steps(DOMAIN, prob, [PlanStep("go-to", ("c0",))])
    # an operator without parameters whose one step is forbidden leaves the library
    wait = parse_operator("(:action wait :parameters () :precondition (and) :effect (and))")
    dom, _ = forbid_steps(Domain(VOCABULARY, Library(LIBRARY.operators + (wait,))), prob, [PlanStep("wait", ())])
    assert "wait" not in dom.library and dom.library.names() == LIBRARY.names()
