"""The supported PDDL fragment: constructs outside it fail with ``UnsupportedPDDL`` naming the
construct and its line in the file (``ada.envs.pddl.fragment``)."""

from __future__ import annotations

import pytest

from ada.envs.pddl import read_domain, read_problem, register_pddl_world
from ada.errors import ParseError, UnsupportedPDDL

HEAD = """;; a comment line
;; another one

(define (domain d)
  (:requirements :strips :typing)
  (:types thing)
  (:predicates (p ?x - thing) (q ?x - thing))
"""
# line numbers: HEAD ends at line 7; the construct under test is on line 8 or 9

DOMAIN_CASES = [
    ("when", "  (:action a :parameters (?x - thing) :precondition (p ?x)\n   :effect (when (q ?x) (not (p ?x))))\n)",
     "conditional effects ('when')", 9),
    ("forall-when", "  (:action a :parameters ()\n   :effect (forall (?x - thing) (when (q ?x) (p ?x))))\n)",
     "conditional effects ('forall' ... 'when')", 9),
    ("forall-effect", "  (:action a :parameters ()\n   :effect (forall (?x - thing) (p ?x)))\n)",
     "universally quantified effects", 9),
    ("increase", "  (:action a :parameters (?x - thing) :precondition (p ?x)\n   :effect (and (q ?x) (increase (fuel ?x) 1)))\n)",
     "numeric fluents ('increase' in an effect)", 9),
    ("comparison", "  (:action a :parameters (?x - thing)\n   :precondition (and (p ?x) (> (fuel ?x) 0)) :effect (q ?x))\n)",
     "numeric fluents (a comparison '>')", 9),
    ("durative", "  (:durative-action a :parameters (?x - thing) :duration (= ?duration 1)\n"
                 "   :condition (at start (p ?x)) :effect (at end (q ?x)))\n)", "durative actions", 8),
    ("derived", "  (:derived (q ?x - thing) (p ?x))\n)", "derived predicates (:derived)", 8),
    ("imply", "  (:action a :parameters (?x - thing)\n   :precondition (imply (p ?x) (q ?x)) :effect (q ?x))\n)",
     "an implication ('imply')", 9),
    ("either", "  (:action a :parameters (?x - (either thing object)) :precondition (p ?x) :effect (q ?x))\n)",
     "'either' types outside predicate declarations", 8),
]


@pytest.mark.parametrize("name,body,construct,line", DOMAIN_CASES, ids=[c[0] for c in DOMAIN_CASES])
def test_unsupported_domain_construct_names_construct_and_line(name, body, construct, line):
    with pytest.raises(UnsupportedPDDL) as e:
        read_domain(HEAD + body, source="d.pddl")
    assert construct in str(e.value)
    assert e.value.line == line, str(e.value)
    assert str(e.value).startswith(f"d.pddl:{line}:")


PROBLEM_HEAD = """; problem
(define (problem p1) (:domain d)
  (:objects a b - thing)
"""

PROBLEM_CASES = [
    ("timed", "  (:init (p a) (at 10 (q b)))\n  (:goal (q a)))", "timed initial literals", 4),
    ("goal-comparison", "  (:init (p a))\n  (:goal (and (q a) (< (fuel a) 2))))", "numeric fluents (a comparison '<')", 5),
    ("preference", "  (:init (p a))\n  (:goal (preference p0 (q a))))", "preferences", 5),
]


@pytest.mark.parametrize("name,body,construct,line", PROBLEM_CASES, ids=[c[0] for c in PROBLEM_CASES])
def test_unsupported_problem_construct_names_construct_and_line(name, body, construct, line):
    with pytest.raises(UnsupportedPDDL) as e:
        read_problem(PROBLEM_HEAD + body, source="p.pddl")
    assert construct in str(e.value)
    assert e.value.line == line, str(e.value)


def test_supported_fragment_reads():
    text = HEAD + """  (:constants c - thing)
  (:action a :parameters (?x - thing ?y - thing)
   :precondition (and (p ?x) (not (q ?y)) (not (= ?x ?y)) (or (p ?y) (exists (?z - thing) (q ?z)))
                      (forall (?z - thing) (p ?z)))
   :effect (and (q ?x) (not (p ?x)))))
"""
    d = read_domain(text, source="d.pddl")
    assert d.library.names() == ("a",)
    p = read_problem(PROBLEM_HEAD + "  (:init (p a))\n  (:goal (exists (?t - thing) (q ?t))))", source="p.pddl")
    assert p.name == "p1"


def test_shared_parser_errors_get_the_files_line_numbers():
    # the shared parser counts lines from the (define block; the PDDL-world reader reports the file's
    text = HEAD + "  (:action a :parameters (?x - thing) :precondition (p ?x)\n   :effect (q ?x) :effect (p ?x))\n)"
    with pytest.raises(ParseError) as e:
        read_domain(text, source="d.pddl")
    assert "duplicate :effect" in str(e.value)
    assert e.value.line == 9


def test_register_pddl_world_rejects_unsupported_domain_file(tmp_path):
    (tmp_path / "domain.pddl").write_text(HEAD + DOMAIN_CASES[0][1])
    (tmp_path / "p1.pddl").write_text(PROBLEM_HEAD + "  (:init (p a))\n  (:goal (q a)))")
    with pytest.raises(UnsupportedPDDL) as e:
        register_pddl_world("pddl:bad", tmp_path / "domain.pddl", tmp_path)
    assert "conditional effects" in str(e.value) and ":9:" in str(e.value)


def test_action_costs_are_read_and_ignored():
    """The competitions' action costs (``ada.pddl.costs``): ``:functions``, ``(increase (total-cost) N)``,
    ``(= (total-cost) 0)`` in ``:init`` and ``:metric`` are read and dropped; the rest is as without them."""
    from ada.pddl.costs import mentions_action_costs

    costly = HEAD + """  (:functions (total-cost) - number (weight ?x - thing) - number)
  (:action a :parameters (?x - thing) :precondition (p ?x)
   :effect (and (q ?x) (increase (total-cost) (weight ?x))))
)
"""
    plain = HEAD + "  (:action a :parameters (?x - thing) :precondition (p ?x)\n   :effect (and (q ?x)))\n)\n"
    assert read_domain(costly, source="d.pddl") == read_domain(plain, source="d.pddl")
    assert mentions_action_costs(costly) and not mentions_action_costs(plain)
    p = read_problem(PROBLEM_HEAD + "  (:init (p a) (= (total-cost) 0) (= (weight a) 3))\n  (:goal (q a))\n"
                     "  (:metric minimize (total-cost)))", source="p.pddl")
    assert p == read_problem(PROBLEM_HEAD + "  (:init (p a))\n  (:goal (q a)))", source="p.pddl")


def test_either_in_a_predicate_declaration_is_the_members_common_type():
    d = read_domain(HEAD.replace("(:types thing)", "(:types thing - object a b - thing c)")
                    .replace("(:predicates", "(:predicates (at ?x - (either a b) ?y - (either a c))") + ")\n", source="d.pddl")
    assert [x.type for x in d.vocabulary.predicate("at").params] == ["thing", "object"]
