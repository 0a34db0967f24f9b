"""Inequalities in the lifted planner: pigeonhole pruning (sound, checked by brute force), with
domains narrowed by static preconditions."""

from __future__ import annotations

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st

from ada.pddl import parse_domain, parse_problem
from ada.planning.base import PlanStatus
from ada.planning.budget import WorkMeter
from ada.planning.distinct import DistinctParametersPlanner
from ada.planning.lifted import LiftedPlanner
from ada.planning.lifted.normalize import NormalOperator, NormalTask
from ada.planning.lifted.pigeonhole import never_applicable

OBJECTS = (("a1", "ta"), ("a2", "ta"), ("a3", "ta"), ("b1", "tb"), ("b2", "tb"), ("c1", "tc"))


def _is_subtype(sub: str, sup: str) -> bool:
    return (sub, sup) in {("tc", "ta")}


def _task(op: NormalOperator, init: frozenset = frozenset()) -> NormalTask:
    return NormalTask((op,), OBJECTS, init, _is_subtype)


@st.composite
def operators(draw):
    n = draw(st.integers(1, 5))
    types = tuple((draw(st.sampled_from(["ta", "tb", "tc"])),) for _ in range(n))
    variables = tuple(f"?v{i}" for i in range(n))
    pairs = [(a, b) for a, b in itertools.combinations(variables, 2)]
    neq = tuple(p for p in pairs if draw(st.booleans()))
    # static unary preconditions (nothing adds k): they narrow the variables' domains
    pos = tuple(("k", v) for v in variables if draw(st.booleans()))
    return NormalOperator("op", "op", variables, types, variables, pos, (), neq, (), ())


STATIC_K = frozenset({("k", "a1"), ("k", "a2"), ("k", "b1"), ("k", "c1")})


def _has_assignment(op: NormalOperator, task: NormalTask) -> bool:
    domains = [task.objects_of_types(ts) for ts in op.var_types]
    index = {v: i for i, v in enumerate(op.variables)}
    for values in itertools.product(*domains):
        if all(values[index[a]] != values[index[b]] for a, b in op.neq) and all(
            (lit[0], *(values[index[x]] for x in lit[1:])) in task.init for lit in op.pos
        ):
            return True
    return False


@settings(max_examples=300, deadline=None)
@given(operators())
def test_never_applicable_is_sound(op):
    task = _task(op, STATIC_K)
    if never_applicable(op, task):
        assert not _has_assignment(op, task)


def _all_different(vs, t):
    return NormalOperator("op", "op", vs, ((t,),) * len(vs), vs, (), (), tuple(itertools.combinations(vs, 2)), (), ())


def test_detects_more_distinct_variables_than_objects():
    vs = ("?x", "?y", "?z", "?w", "?u")
    assert not never_applicable(_all_different(vs[:4], "ta"), _task(_all_different(vs[:4], "ta")))  # a1..a3 + c1
    five = _all_different(vs, "ta")
    assert never_applicable(five, _task(five))
    three_b = _all_different(vs[:3], "tb")
    assert never_applicable(three_b, _task(three_b))
    # not all pairs different: ?x = ?z allowed, so two tb objects suffice
    partial = NormalOperator("op", "op", vs[:3], (("tb",),) * 3, vs[:3], (), (), (("?x", "?y"), ("?y", "?z")), (), ())
    assert not never_applicable(partial, _task(partial))


DOMAIN = """
(define (domain slots)
  (:requirements :strips :typing :negative-preconditions)
  (:types slot item)
  (:predicates (holding ?s - slot ?i - item) (empty ?s - slot) (have-sword))
  (:action pick
    :parameters (?s - slot ?i - item)
    :precondition (and (empty ?s) (not (holding ?s ?i)))
    :effect (and (holding ?s ?i) (not (empty ?s))))
  (:action craft-sword
    :parameters (?s1 - slot ?s2 - slot ?s3 - slot ?t - slot ?i - item ?j - item)
    :precondition (and (holding ?s1 ?i) (holding ?s2 ?i) (holding ?s3 ?j) (empty ?t))
    :effect (and (have-sword))))
"""


def _problem(n_slots: int) -> str:
    slots = " ".join(f"s{i}" for i in range(n_slots))
    empties = " ".join(f"(empty s{i})" for i in range(n_slots))
    return f"""
(define (problem p) (:domain slots)
  (:objects {slots} - slot stick iron - item)
  (:init {empties})
  (:goal (have-sword)))
"""


def test_injective_semantics_proves_unsolvable_without_search():
    domain = parse_domain(DOMAIN)
    planner = DistinctParametersPlanner(LiftedPlanner())
    three = planner.plan(domain, parse_problem(_problem(3)), timeout=30)
    assert three.status is PlanStatus.UNSOLVABLE
    assert three.expanded in (None, 0)
    # plain semantics: two slots may coincide, so three slots suffice
    plain = LiftedPlanner().plan(domain, parse_problem(_problem(3)), timeout=30)
    assert plain.status is PlanStatus.SOLVED


def test_enough_objects_still_plans():
    # four slots: the injective sword has instances (pick does not consume the item), pruning
    # keeps it and the search finds the plan
    domain = parse_domain(DOMAIN)
    r = DistinctParametersPlanner(LiftedPlanner()).plan(domain, parse_problem(_problem(4)), timeout=30)
    assert r.status is PlanStatus.SOLVED
    assert r.plan.steps[-1].action == "craft-sword"


def _two_woods_domain(with_maker: bool) -> str:
    maker = """
  (:action grow :parameters (?x - item)
    :precondition (and (sapling ?x))
    :effect (and (wood ?x) (not (sapling ?x))))""" if with_maker else ""
    return f"""
(define (domain woods)
  (:requirements :strips :typing)
  (:types item)
  (:predicates (wood ?x - item) (sapling ?x - item) (boat))
  (:action boat :parameters (?x - item ?y - item)
    :precondition (and (wood ?x) (wood ?y))
    :effect (and (boat))){maker})
"""


WOODS_PROBLEM = """(define (problem p) (:domain woods) (:objects w s - item)
  (:init (wood w) (sapling s)) (:goal (boat)))"""


def test_static_preconditions_narrow_the_domains():
    planner = DistinctParametersPlanner(LiftedPlanner())
    # one wood and nothing makes wood: two different woods are impossible, proved without search
    r = planner.plan(parse_domain(_two_woods_domain(False)), parse_problem(WOODS_PROBLEM), timeout=30)
    assert r.status is PlanStatus.UNSOLVABLE and r.expanded in (None, 0)
    # an operator that makes wood: (wood ?x) is not static, the boat is reachable
    r = planner.plan(parse_domain(_two_woods_domain(True)), parse_problem(WOODS_PROBLEM), timeout=30)
    assert r.status is PlanStatus.SOLVED
    assert [s.action for s in r.plan.steps] == ["grow", "boat"]


def _initial_h(domain_text: str, problem_text: str) -> tuple:
    from ada.planning.distinct import with_distinct_parameters
    from ada.planning.lifted.grounding import ground
    from ada.planning.lifted.heuristic import FFHeuristic
    from ada.planning.lifted.normalize import normalize
    from ada.planning.lifted.relevance import relevant_operators

    from test_planning_lifted import evaluate_in_full

    task = normalize(with_distinct_parameters(parse_domain(domain_text)), parse_problem(problem_text))
    gtask = ground(task, relevant_operators(task), WorkMeter("grounding", 10**12, float("inf")))
    value = FFHeuristic(gtask, levels=(0, 1, 2)).evaluate(gtask.init_mask)
    # the portfolio's sharing of h_FF's relaxed plan changes nothing (an inequality repair is a choice)
    assert value == evaluate_in_full(FFHeuristic(gtask, levels=(0, 1, 2)), gtask.init_mask)
    return value[0]


def test_relaxed_plan_keeps_inequalities_between_components():
    # (wood ?x) and (wood ?y) are two components of the boat; ?x != ?y spans them. With one wood
    # and a sapling, the relaxed plan must grow a second wood: h = 2 (grow, boat) in all three
    # variants (h_FF, h_1, h_cc), not 1 (the one wood as both ingredients)
    assert _initial_h(_two_woods_domain(True), WOODS_PROBLEM) == (2, 2, 2)
    two_woods = WOODS_PROBLEM.replace("(sapling s)", "(wood s)")
    assert _initial_h(_two_woods_domain(True), two_woods) == (1, 1, 1)


CRAFT_ONTO = """(define (domain onto) (:requirements :strips :typing) (:types thing)
  (:predicates (blank ?x - thing) (plank ?x - thing) (bed ?x - thing) (used ?x - thing))
  (:action craft :parameters (?t - thing ?i - thing)
    :precondition (and (blank ?t) (plank ?i))
    :effect (and (bed ?t) (used ?i) (not (blank ?t)) (not (plank ?i)))))"""
"""One operator whose two precondition components (the target ?t, the ingredient ?i) are linked
only by its injective parameters (?t != ?i, ``ada.planning.distinct``)."""


def test_relaxed_plan_merges_effect_instances_only_into_a_legal_action():
    # (bed a) needs craft(a, ?i), (used a) needs craft(?t, a): one action would need ?t = ?i = a,
    # which the inequality forbids, so the relaxed plan has two actions (as the real plan:
    # craft(a, b), craft(b, a)), not one; before 2026-12-24 it merged them (h = 1)
    problem = ("(define (problem p) (:domain onto) (:objects a b - thing)"
               " (:init (blank a) (plank a) (blank b) (plank b)) (:goal (and (bed a) (used a))))")
    assert _initial_h(CRAFT_ONTO, problem) == (2, 2, 2)
    # one effect instance per action where they can share one: (bed a) and (used b) are
    # craft(a, b) alone
    problem_one = problem.replace("(used a)", "(used b)")
    assert _initial_h(CRAFT_ONTO, problem_one) == (1, 1, 1)
    plan = DistinctParametersPlanner(LiftedPlanner()).plan(parse_domain(CRAFT_ONTO), parse_problem(problem), timeout=30)
    assert plan.status is PlanStatus.SOLVED and len(plan.plan.steps) == 2
