"""Canonical forms: equal up to renaming and order <=> equal keys (on the ground-truth operators)."""

from __future__ import annotations

from dataclasses import replace

from hypothesis import given, settings
from hypothesis import strategies as st

from ada.core import And, Atom, Exists, Param
from ada.envs.minecraft.ground_truth import ground_truth_library
from ada.pddl import parse_formula, parse_operator
from ada.prompts.canonical import (
    canonical_formula,
    canonical_operator,
    definition_key,
    distinct_definitions,
    formula_key,
    same_definition,
)

GT = ground_truth_library()


@st.composite
def variants(draw):
    """A ground-truth operator and the same definition with renamed, shuffled parameters and literals."""
    op = draw(st.sampled_from(GT.operators))
    names = [p.name for p in op.parameters]
    fresh = draw(st.permutations([f"?v{i}" for i in range(len(names))]))
    mapping = dict(zip(names, fresh))
    params = tuple(Param(mapping[p.name], p.type) for p in draw(st.permutations(list(op.parameters))))
    pre = op.precondition.substitute(mapping)
    pre = And(tuple(draw(st.permutations(list(pre.args)))))
    effects = tuple(draw(st.permutations([e.substitute(mapping) for e in op.effects])))
    return op, replace(op, name="other", parameters=params, precondition=pre, effects=effects)


@settings(max_examples=150, deadline=None)
@given(variants())
def test_renaming_and_reordering_do_not_change_the_key(pair):
    a, b = pair
    assert same_definition(a, b)
    assert canonical_operator(canonical_operator(a)) == canonical_operator(a)


def test_all_ground_truth_definitions_are_distinct():
    keys = {definition_key(o) for o in GT}
    assert len(keys) == len(GT) == 29
    assert distinct_definitions(list(GT) + [GT.get("move-to").renamed("x")]) == GT.operators


def test_a_changed_literal_or_type_changes_the_key():
    a = GT.get("mine-wood")
    b = replace(a, effects=a.effects[:-1])
    c = replace(a, parameters=tuple(Param(p.name, "object") for p in a.parameters))
    assert not same_definition(a, b) and not same_definition(a, c)


def test_symmetric_parameters_are_settled():
    a = parse_operator("(:action s :parameters (?a - tile ?b - tile) :precondition (and (p ?a) (q ?b)) :effect (and (r ?a ?b)))")
    b = parse_operator("(:action s :parameters (?y - tile ?x - tile) :precondition (and (q ?x) (p ?y)) :effect (and (r ?y ?x)))")
    c = parse_operator("(:action s :parameters (?y - tile ?x - tile) :precondition (and (q ?y) (p ?x)) :effect (and (r ?y ?x)))")
    assert same_definition(a, b) and not same_definition(a, c)


def test_formula_keys():
    g1 = parse_formula("(exists (?i - inventory) (exists (?o - object) (and (inventory-holding ?i ?o) (object-of-type ?o Paper))))")
    g2 = parse_formula("(exists (?x - inventory) (exists (?y - object) (and (object-of-type ?y Paper) (inventory-holding ?x ?y) (object-of-type ?y Paper))))")
    g3 = parse_formula("(exists (?x - inventory) (exists (?y - object) (and (object-of-type ?y Wood) (inventory-holding ?x ?y))))")
    assert formula_key(g1) == formula_key(g2) != formula_key(g3)
    assert canonical_formula(And((And((Atom("b"),)), Atom("a")))) == And((Atom("a"), Atom("b")))
    assert isinstance(canonical_formula(g1), Exists) and canonical_formula(g1).variables[0].name == "?q0"
