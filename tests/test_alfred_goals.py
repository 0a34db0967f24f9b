"""Hidden goals from ALFRED task descriptors."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ada.core.evaluate import holds
from ada.core.formula import And, Exists, free_variables
from ada.core.problem import PlanStep
from ada.envs.alfred import toy
from ada.envs.alfred.goals import TASK_TYPES, UnknownTaskType, hidden_goal, nested_exists
from ada.envs.alfred.simulator import AlfredSimulator
from ada.envs.alfred.toy import toy_scene
from ada.envs.alfred.traj import PddlParams
from ada.envs.alfred.vocabulary import alfred_vocabulary
from ada.pddl import parse_formula

P = PddlParams("Apple", "DiningTable", "", "FloorLamp", False)


def flatten(f):
    """(exists (x) (and a (exists (y) b))) -> ([x, y], [a, b])"""
    vs, cs = [], []

    def walk(g):
        if isinstance(g, Exists):
            vs.extend(g.variables)
            walk(g.body)
        elif isinstance(g, And):
            for a in g.args:
                walk(a)
        else:
            cs.append(g)

    walk(f)
    return vs, cs


@pytest.mark.parametrize("task_type", TASK_TYPES)
def test_every_task_type_has_a_closed_goal_over_the_vocabulary(task_type):
    g = hidden_goal(task_type, P if task_type != "pick_and_place_with_movable_recep" else PddlParams("Apple", "DiningTable", "Mug"))
    assert free_variables(g) == frozenset()
    preds = {p.name for p in alfred_vocabulary().predicates} | {"="}
    assert {a.predicate for a in g.atoms()} <= preds
    assert parse_formula(g.to_pddl()) == g


def test_goal_contents():
    _, cs = flatten(hidden_goal("pick_heat_then_place_in_recep", PddlParams("Tomato", "Fridge", object_sliced=True)))
    text = {c.to_pddl() for c in cs}
    assert {"(objectType ?o TomatoType)", "(receptacleType ?r FridgeType)", "(inReceptacle ?o ?r)",
            "(heatable ?o)", "(isHot ?o)", "(sliceable ?o)", "(isSliced ?o)"} == text


def test_unknown_task_type():
    with pytest.raises(UnknownTaskType):
        hidden_goal("make_coffee", P)


def sim_states(choices):
    sim = AlfredSimulator(toy_scene())
    s = sim.initial_state()
    out = [s]
    for c in choices:
        acts = sim.actions(s)
        s = sim.step(s, acts[c % len(acts)]).state
        out.append(s)
    return sim, out


@settings(max_examples=30, deadline=None)
@given(st.lists(st.integers(0, 1000), max_size=25), st.sampled_from(TASK_TYPES[:5]),
       st.sampled_from(["Apple", "Mug", "Book", "Tomato"]), st.sampled_from(["DiningTable", "CounterTop", "Fridge"]),
       st.booleans())
def test_nested_form_is_equivalent_to_the_flat_one(choices, task_type, obj, recep, sliced):
    g = hidden_goal(task_type, PddlParams(obj, recep, "", "FloorLamp", sliced))
    vs, cs = flatten(g)
    flat = Exists(tuple(vs), And(tuple(cs)))
    assert nested_exists(tuple(vs), cs) == g
    sim, states = sim_states(choices)
    v = alfred_vocabulary()
    for s in states:
        phi, objs = sim.abstract(s), sim.objects(s)
        assert holds(g, phi, objs, v.is_subtype) == holds(flat, phi, objs, v.is_subtype)


def test_toy_goal_reached_by_expert_like_plan():
    sim = AlfredSimulator(toy_scene())
    g = hidden_goal("pick_heat_then_place_in_recep", PddlParams("Apple", "DiningTable"))
    v = alfred_vocabulary()
    s = sim.initial_state()
    assert not holds(g, sim.abstract(s), sim.objects(s), v.is_subtype)
    for name, *args in [("goto", toy.L_COUNTER), ("pickup", toy.APPLE), ("goto", toy.L_MW), ("open", toy.MW),
                        ("put", toy.APPLE, toy.MW), ("close", toy.MW), ("toggle_on", toy.MW), ("open", toy.MW),
                        ("pickup", toy.APPLE), ("goto", toy.L_TABLE)]:
        s = sim.step(s, PlanStep(name, tuple(args))).state
    assert not holds(g, sim.abstract(s), sim.objects(s), v.is_subtype)
    s = sim.step(s, PlanStep("put", (toy.APPLE, toy.TABLE))).state
    assert holds(g, sim.abstract(s), sim.objects(s), v.is_subtype)
