"""Negative preconditions compiled into complement atoms (``ada.planning.lifted.complement``)."""

from __future__ import annotations

from ada.pddl import parse_domain, parse_problem
from ada.planning.base import PlanStatus
from ada.planning.lifted import LiftedPlanner
from ada.planning.lifted.complement import PREFIX, compile_negative_preconditions
from ada.planning.lifted.normalize import normalize
from ada.planning.validate import validate_plan

SHUFFLE = """
(define (domain shuffle)
  (:requirements :strips :typing :negative-preconditions)
  (:types spot)
  (:predicates (at ?s - spot) (won))
  (:action shuffle :parameters (?a - spot ?b - spot)
    :precondition (and (at ?a))
    :effect (and (not (at ?a)) (at ?b)))
  (:action win :parameters (?x - spot)
    :precondition (and (not (at ?x)))
    :effect (and (won))))
"""


def _problem(spots: list[str]) -> str:
    return (f"(define (problem p) (:domain shuffle) (:objects {' '.join(spots)} - spot)"
            f" (:init (at {spots[0]})) (:goal (won)))")


def test_negative_literals_become_complement_atoms_with_mirrored_effects():
    domain = parse_domain(SHUFFLE)
    task = compile_negative_preconditions(normalize(domain, parse_problem(_problem(["s1", "s2"]))))
    win = next(o for o in task.operators if o.source == "win")
    shuffle = next(o for o in task.operators if o.source == "shuffle")
    assert win.neg == () and (PREFIX + "at", win.variables[0]) in win.pos
    assert (PREFIX + "at", "?a") in shuffle.add and (PREFIX + "at", "?b") in shuffle.delete
    assert (PREFIX + "at", "s2") in task.init and (PREFIX + "at", "s1") not in task.init


def test_an_atom_both_deleted_and_added_keeps_its_complement_false():
    """``shuffle s1 s1`` deletes and adds ``(at s1)``: it stays true (delete-then-add), so
    ``(not (at s1))`` must stay false — with one spot the goal is unreachable."""
    domain = parse_domain(SHUFFLE)
    planner = LiftedPlanner()
    one = planner.plan(domain, parse_problem(_problem(["s1"])), timeout=30)
    assert one.status is PlanStatus.UNSOLVABLE, one
    two_problem = parse_problem(_problem(["s1", "s2"]))
    two = planner.plan(domain, two_problem, timeout=30)
    assert two.status is PlanStatus.SOLVED and validate_plan(domain, two_problem, two.plan).valid


def test_static_negative_literals_stay_negative():
    domain = parse_domain("""
(define (domain d) (:requirements :strips :negative-preconditions) (:predicates (blocked ?x) (done ?x))
  (:action go :parameters (?x) :precondition (and (not (blocked ?x))) :effect (and (done ?x))))""")
    problem = parse_problem("(define (problem p) (:domain d) (:objects a b) (:init (blocked a))"
                            " (:goal (done b)))")
    task = normalize(domain, problem)
    assert compile_negative_preconditions(task) is task  # nothing fluent is negated: unchanged
    result = LiftedPlanner().plan(domain, problem, timeout=30)
    assert result.status is PlanStatus.SOLVED and [s.args for s in result.plan.steps] == [("b",)]
