"""Standard PDDL as the competitions publish it (issue #33's three minimal repros): names are
case-insensitive (IPC-2002 depots' ``- Depot`` against the domain's ``depot``), a variable glued to
its predicate (zenotravel's ``(aircraft?a)``) is read as Fast Downward reads it, an undeclared
predicate is refused, and a domain whose own
plans need coinciding parameters (rovers' ``communicate_rock_data rover0 general waypoint0
waypoint1 waypoint0``) gets plain parameter semantics without a flag."""

from __future__ import annotations

import random
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ada
from ada.core.domain import Domain, Library, Operator
from ada.core.formula import And, Atom, Literal, Not, Param
from ada.core.problem import Problem
from ada.pddl import parse_domain, parse_problem
from ada.pddl.check import DomainInconsistent, require_valid_domain
from ada.pddl.names import canonical_domain, canonical_problem

DEPOT = """(define (domain depot-mini)
  (:requirements :strips :typing)
  (:types place truck - object depot - place)
  (:predicates (at ?t - truck ?p - place) (road ?a - place ?b - place))
  (:action drive
    :parameters (?T - truck ?from - place ?to - place)
    :precondition (and (AT ?t ?From) (Road ?from ?to))
    :effect (and (not (at ?t ?from)) (at ?T ?to))))
"""

DEPOT_PROBLEM = """(define (problem p1) (:domain DEPOT-MINI)
  (:objects Depot0 Depot1 - Depot truck0 - TRUCK)
  (:init (AT Truck0 depot0) (road DEPOT0 Depot1))
  (:goal (and (At truck0 depot1))))
"""


def test_names_differing_only_in_case_are_one_name_in_the_files_spelling():
    d = parse_domain(DEPOT)
    drive = d.library.get("drive")
    assert [p.name for p in drive.parameters] == ["?T", "?from", "?to"]
    assert {a.predicate for a in drive.precondition.atoms()} == {"at", "road"}
    assert all(x in ("?T", "?from", "?to") for a in drive.precondition.atoms() for x in a.args)
    p = canonical_problem(d, parse_problem(DEPOT_PROBLEM))
    assert [(o.name, o.type) for o in p.objects] == [("Depot0", "depot"), ("Depot1", "depot"), ("truck0", "truck")]
    assert p.init == {Atom("at", ("truck0", "Depot0")), Atom("road", ("Depot0", "Depot1"))}
    result = ada.plan(d, p)
    assert result.solved and [s.to_pddl() for s in result.plan.steps] == ["(drive truck0 Depot0 Depot1)"]


def test_ada_plan_accepts_the_case_mismatch_it_used_to_refuse(tmp_path: Path):
    (tmp_path / "d.pddl").write_text(DEPOT)
    (tmp_path / "p.pddl").write_text(DEPOT_PROBLEM)
    r = subprocess.run([sys.executable, "-m", "ada", "plan", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "(drive truck0 Depot0 Depot1)" in r.stdout and "plan valid: 1 steps" in r.stdout


def test_names_that_already_agree_come_back_as_the_same_objects():
    d = parse_domain(DEPOT.replace("?T", "?t").replace("AT", "at").replace("?From", "?from").replace("Road", "road"))
    assert canonical_domain(d) is d
    p = parse_problem("(define (problem q) (:domain depot-mini) (:objects a b - depot t - truck)"
                      " (:init (at t a) (road a b)) (:goal (at t b)))")
    assert canonical_problem(d, p) is p


def _recase(name: str, rnd: random.Random) -> str:
    return "".join(c.upper() if rnd.random() < 0.5 else c.lower() for c in name)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10**9))
def test_any_recasing_of_the_uses_gives_back_the_declared_spelling(seed):
    """Property: change the case of every use of a type, predicate, variable or object at random (the
    declarations keep theirs); canonicalising gives back the domain and problem as declared."""
    rnd = random.Random(seed)
    d = parse_domain(DEPOT.replace("?T", "?t").replace("AT", "at").replace("?From", "?from").replace("Road", "road"))
    p = parse_problem("(define (problem q) (:domain depot-mini) (:objects a b - depot t - truck)"
                      " (:init (at t a) (road a b)) (:goal (and (at t b) (not (at t a)))))")

    def atom(a: Atom) -> Atom:
        return Atom(_recase(a.predicate, rnd), tuple(_recase(x, rnd) for x in a.args))

    ops = []
    for op in d.library:
        ops.append(Operator(op.name, tuple(Param(x.name, _recase(x.type, rnd)) for x in op.parameters),
                            And(tuple(atom(a) for a in op.precondition.atoms())),
                            tuple(Literal(atom(e.atom), e.positive) for e in op.effects)))
    mutated = Domain(d.vocabulary, Library(tuple(ops)))
    assert canonical_domain(mutated) == d
    mp = Problem(p.name, p.domain_name, tuple(Param(o.name, _recase(o.type, rnd)) for o in p.objects),
                 frozenset(atom(a) for a in p.init), And((atom(Atom("at", ("t", "b"))), Not(atom(Atom("at", ("t", "a")))))))
    assert canonical_problem(d, mp) == p


ZENO = """(define (domain zeno-mini)
  (:requirements :strips)
  (:predicates (aircraft ?x) (city ?x) (at ?x ?c) (fuelled ?a))
  (:action refuel
    :parameters (?a ?c)
    :precondition (and (aircraft?a) (city ?c) (at ?a ?c))
    :effect (fuelled ?a)))
"""


def test_a_variable_glued_to_its_predicate_is_read_as_fast_downward_reads_it():
    """zenotravel-STRIPS writes ``(aircraft?a)``. ada used to read a zero-argument predicate
    ``aircraft?a`` (and ``refuel`` silently never applied); a PDDL name cannot hold ``?``, and Fast
    Downward's reader splits there: so does ada's now, and the file is accepted unedited."""
    d = parse_domain(ZENO)
    require_valid_domain(d, "zeno-mini.pddl")
    assert Atom("aircraft", ("?a",)) in set(d.library.get("refuel").precondition.atoms())
    p = parse_problem("(define (problem z) (:domain zeno-mini) (:objects plane1 c1)"
                      " (:init (aircraft plane1) (city c1) (at plane1 c1)) (:goal (fuelled plane1)))")
    assert ada.plan(d, p).solved


def test_an_undeclared_predicate_in_an_action_is_refused_naming_it():
    d = parse_domain(ZENO.replace("(aircraft?a)", "(aircarft ?a)"))
    with pytest.raises(DomainInconsistent, match="undeclared predicate 'aircarft'"):
        require_valid_domain(d, "zeno-mini.pddl")


ROVERS = """(define (domain rovers-mini)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates (at ?r - rover ?w - waypoint) (visible ?a - waypoint ?b - waypoint)
               (sample ?w - waypoint) (sent ?w - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (at ?r ?from) (visible ?from ?to))
    :effect (and (not (at ?r ?from)) (at ?r ?to)))
  (:action communicate
    :parameters (?r - rover ?here - waypoint ?sampled - waypoint ?lander - waypoint)
    :precondition (and (at ?r ?here) (sample ?sampled) (visible ?here ?lander))
    :effect (sent ?sampled)))
"""


def _rovers_problem(i: int, sampled: str) -> str:
    return (f"(define (problem p{i}) (:domain rovers-mini) (:objects r - rover w0 w1 - waypoint)"
            f" (:init (at r w0) (visible w0 w1) (visible w1 w0) (sample {sampled}))"
            f" (:goal (sent {sampled})))")


@pytest.fixture
def rovers(tmp_path: Path) -> Path:
    (tmp_path / "rovers.pddl").write_text(ROVERS)
    probs = tmp_path / "problems"
    probs.mkdir()
    # p1: sampled w0 seen from w0 means ?here (w1 or w0) must equal ?sampled or ?lander:
    # with r at w0, "communicate r w0 w0 w1" reuses w0 — injective parameters cannot solve it
    (probs / "p1.pddl").write_text(_rovers_problem(1, "w0"))
    (probs / "p2.pddl").write_text(_rovers_problem(2, "w0"))
    return tmp_path


def test_a_domain_whose_own_plans_need_coinciding_parameters_gets_plain_semantics(rovers: Path):
    from ada.envs.pddl import pddl_world, world_from_files

    spec = world_from_files(rovers / "rovers.pddl", rovers / "problems", given=("navigate",), name="pddl:rovers-auto")
    world = pddl_world(spec.name)
    assert world.distinct_parameters is False
    assert any("plain PDDL parameter semantics" in n and "p1" in n for n in world.notes)
    env = ada.environment(spec.name)
    assert any("plain PDDL parameter semantics" in n for n in env.notes)
    told = world_from_files(rovers / "rovers.pddl", rovers / "problems", given=("navigate",),
                            name="pddl:rovers-told", distinct_parameters=True)
    assert pddl_world(told.name).distinct_parameters is True and not pddl_world(told.name).notes


def test_learning_on_it_solves_every_task_and_the_flag_is_accepted(rovers: Path, tmp_path: Path):
    state, _ = ada.learn(None, tmp_path / "auto", domain=str(rovers / "rovers.pddl"),
                         problems=str(rovers / "problems"), given=["navigate"], llm="simulated:0", iterations=1)
    assert len(state.solved) == 2
    state, _ = ada.learn(None, tmp_path / "forced", domain=str(rovers / "rovers.pddl"),
                         problems=str(rovers / "problems"), given=["navigate"], llm="simulated:0", iterations=1,
                         distinct_parameters=True)
    assert len(state.solved) == 0  # injective parameters cannot solve them: the reason the default is plain


def test_the_parameter_flag_goes_with_a_domain():
    r = subprocess.run([sys.executable, "-m", "ada", "learn", "mining", "--plain-parameters"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "go with --domain" in r.stdout + r.stderr


def test_the_oracle_names_the_tasks_it_has_no_plan_for(rovers: Path, caplog):
    """With injective parameters forced, the ground truth solves neither rovers task: the simulated
    model's oracle says so, naming them, instead of answering with empty sketches in silence."""
    from ada.envs.pddl import pddl_oracle, pddl_world, world_from_files

    spec = world_from_files(rovers / "rovers.pddl", rovers / "problems", given=("navigate",),
                            name="pddl:rovers-warn", distinct_parameters=True)
    with caplog.at_level("WARNING", logger="ada"):
        oracle = pddl_oracle(pddl_world(spec.name), ada.tasks(spec.name))
    assert oracle.plans == {"p1": (), "p2": ()}
    assert "no plan sketch for 2 of 2 task(s)" in caplog.text and "p1, p2" in caplog.text
