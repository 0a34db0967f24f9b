"""The PDDL-world simulator: the validator's semantics over the ground-truth actions."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from ada.core.evaluate import holds
from ada.core.formula import Atom
from ada.core.problem import PlanStep
from ada.envs.pddl import PDDLSimulator, builtin_world, read_domain, read_problem
from ada.planning.validate import validate_plan
from ada.core.problem import Plan

DOMAIN = """(define (domain sim)
  (:requirements :strips :typing :negative-preconditions :equality)
  (:types item - object box - item)
  (:constants lid - item)
  (:predicates (on ?x - item) (lit ?x - item) (boxed ?b - box))
  (:action toggle :parameters (?x - item)
    :precondition (and (on ?x) (not (lit ?x)))
    :effect (and (lit ?x) (not (on ?x)) (on ?x)))
  (:action swap :parameters (?x - item ?y - item)
    :precondition (and (not (= ?x ?y)) (on ?x))
    :effect (and (on ?y) (not (on ?x))))
  (:action seal :parameters (?b - box)
    :precondition (and (on lid) (forall (?i - item) (or (lit ?i) (= ?i ?b) (= ?i lid))))
    :effect (boxed ?b)))
"""

PROBLEM = """(define (problem p) (:domain sim)
  (:objects a - item b - box)
  (:init (on a) (on lid))
  (:goal (exists (?b - box) (boxed ?b))))
"""


def _sim():
    d = read_domain(DOMAIN)
    return d, PDDLSimulator(d, read_problem(PROBLEM))


def test_add_after_delete_negative_preconditions_and_equality():
    _, sim = _sim()
    s0 = sim.initial_state()
    out = sim.step(s0, PlanStep("toggle", ("a",)))
    assert out.ok and Atom("lit", ("a",)) in out.state and Atom("on", ("a",)) in out.state  # add wins
    again = sim.step(out.state, PlanStep("toggle", ("a",)))
    assert not again.ok and "(not (lit a))" in again.reason and again.state == out.state
    same = sim.step(s0, PlanStep("swap", ("a", "a")))
    assert not same.ok and "static precondition" in same.reason
    assert sim.step(s0, PlanStep("swap", ("a", "b"))).ok


def test_subtypes_constants_and_quantified_preconditions():
    _, sim = _sim()
    s = sim.initial_state()
    assert PlanStep("toggle", ("b",)) not in sim.actions(s)  # b is not on
    assert PlanStep("seal", ("b",)) not in sim.actions(s)  # a is not lit yet
    s = sim.step(s, PlanStep("toggle", ("a",))).state
    assert PlanStep("seal", ("b",)) in sim.actions(s)
    s = sim.step(s, PlanStep("seal", ("b",))).state
    d, _ = _sim()
    assert holds(read_problem(PROBLEM).goal, sim.abstract(s), sim.objects(s), d.vocabulary.is_subtype)
    assert sim.objects(s) == {"a": "item", "b": "box", "lid": "item"}


def test_unknown_actions_and_objects_are_results_with_reasons():
    _, sim = _sim()
    s = sim.initial_state()
    assert "no action 'fly'" in sim.step(s, PlanStep("fly", ("a",))).reason
    assert "takes 1 arguments" in sim.step(s, PlanStep("toggle", ())).reason
    assert "no object 'zz'" in sim.step(s, PlanStep("toggle", ("zz",))).reason
    assert "precondition is false" in sim.step(s, PlanStep("seal", ("b",))).reason  # only the forall fails
    assert "a is of type item, ?b needs type box" in sim.step(s, PlanStep("seal", ("a",))).reason
    assert sim.step(s, PlanStep("TOGGLE", ("a",))).ok  # PDDL names are case-insensitive


def _brute_force(sim, state):
    """Every instance whose full precondition holds, in the simulator's grounding order."""
    return [a.step for a in sim._g.actions if sim._applicable(a, state)]


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 12))
def test_actions_are_the_applicable_instances_in_a_fixed_order(seed, steps):
    import random

    world = builtin_world("blocksworld")
    problem = world.tasks(seed=seed % 7)[min(seed % 20, 19)].problem
    sim = world.simulator(problem)
    rng = random.Random(seed)
    state = sim.initial_state()
    for _ in range(steps):
        acts = sim.actions(state)
        assert acts == _brute_force(sim, state)
        assert acts == PDDLSimulator(world.domain, problem).actions(state)  # deterministic
        assert all(sim.step(state, a).ok for a in acts)
        if not acts:
            break
        state = sim.step(state, rng.choice(acts)).state


def test_simulator_agrees_with_the_plan_validator():
    world = builtin_world("logistics")
    from ada.envs.pddl import ground_truth_plans

    tasks = world.tasks()[:5]
    for t, (tid, plan) in zip(tasks, ground_truth_plans(world, tasks).items()):
        assert plan is not None
        report = validate_plan(world.domain, t.problem, Plan(plan))
        assert report.valid, report.reason
        sim = world.simulator(t.problem)
        s = sim.initial_state()
        for step in plan:
            out = sim.step(s, step)
            assert out.ok, out.reason
            s = out.state
        assert holds(t.problem.goal, s, sim.objects(s), world.vocabulary.is_subtype)


def test_grounding_limits_count_what_static_facts_leave_not_raw_combinations():
    """Untyped domains type their parameters with static facts (IPC zenotravel: ``(aircraft ?a)``):
    an action of 6 parameters over 30 objects has 30⁶ = 729,000,000 raw combinations, far over
    ``MAX_GROUND_ACTIONS``; checking each static fact as soon as its parameters are bound grounds
    only the instances they allow, in the same order as before."""
    from ada.envs.pddl.simulator import grounding
    from ada.pddl import parse_domain, parse_problem

    domain = parse_domain("""(define (domain z) (:requirements :strips)
      (:predicates (plane ?x) (city ?x) (lvl ?x) (next ?a ?b) (at ?x ?c) (fuel ?a ?l))
      (:action zoom :parameters (?a ?c1 ?c2 ?l1 ?l2 ?l3)
        :precondition (and (plane ?a) (city ?c1) (city ?c2) (lvl ?l1) (lvl ?l2) (lvl ?l3)
                           (next ?l2 ?l1) (next ?l3 ?l2) (at ?a ?c1) (fuel ?a ?l1) (not (= ?c1 ?c2)))
        :effect (and (not (at ?a ?c1)) (at ?a ?c2) (not (fuel ?a ?l1)) (fuel ?a ?l3))))""")
    planes, cities, levels = [f"p{i}" for i in range(2)], [f"c{i}" for i in range(22)], [f"l{i}" for i in range(6)]
    objects = " ".join(planes + cities + levels)
    init = " ".join([f"(plane {p})" for p in planes] + [f"(city {c})" for c in cities] + [f"(lvl {x})" for x in levels]
                    + [f"(next {levels[i]} {levels[i + 1]})" for i in range(5)] + ["(at p0 c0)", "(fuel p0 l5)"])
    problem = parse_problem(f"(define (problem q) (:domain z) (:objects {objects}) (:init {init}) (:goal (at p0 c1)))")
    g = grounding(domain, problem)
    # 2 planes x 22 x 21 ordered city pairs x 4 level triples (l3 < l2 < l1 consecutive)
    assert len(g.actions) == 2 * 22 * 21 * 4
    steps = [a.step.args for a in g.actions]
    assert steps == sorted(steps, key=lambda s: [(planes + cities + levels).index(x) for x in s])
