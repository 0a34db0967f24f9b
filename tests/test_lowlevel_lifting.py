"""Canonical lifting of subgoals, grounding by unification, context binding."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from ada.core.formula import Atom, Literal
from ada.core.problem import PlanStep
from ada.lowlevel.lifting import Lifter, LiftedSubgoal, bind_context, ground_actions, index_atoms, match_subgoal

OBJECTS = {"i1": "inventory", "i2": "inventory", "o1": "object", "o2": "object", "o3": "object", "t1": "tile", "t2": "tile"}
CONSTANTS = frozenset({"Wood", "Hypothetical", "Axe"})


def lit(pred, *args, positive=True):
    return Literal(Atom(pred, tuple(args)), positive)


def test_example_from_the_brief():
    lifter = Lifter(OBJECTS, CONSTANTS)
    key, mapping = lifter.lift_subgoal([lit("object-of-type", "o2", "Wood"), lit("inventory-holding", "i2", "o2")])
    assert key.to_pddl() == "(inventory-holding ?v0 ?v1) (object-of-type ?v1 Wood)"
    assert key.types == ("inventory", "object")
    assert mapping == {"i2": "?v0", "o2": "?v1"}


def test_constants_and_unknown_terms_stay():
    lifter = Lifter({**OBJECTS, "Wood": "object-type"}, CONSTANTS)
    key, _ = lifter.lift_subgoal([lit("object-of-type", "o1", "Wood"), lit("p", "not-an-object")])
    assert "Wood" in key.to_pddl() and "not-an-object" in key.to_pddl()


def test_renaming_objects_gives_the_same_key():
    lifter = Lifter(OBJECTS, CONSTANTS)
    a, _ = lifter.lift_subgoal([
        lit("inventory-holding", "i1", "o1"), lit("object-of-type", "o1", "Wood"),
        lit("inventory-empty", "i1", positive=False), lit("object-of-type", "o1", "Hypothetical", positive=False),
    ])
    b, _ = lifter.lift_subgoal([
        lit("inventory-holding", "i2", "o3"), lit("object-of-type", "o3", "Wood"),
        lit("inventory-empty", "i2", positive=False), lit("object-of-type", "o3", "Hypothetical", positive=False),
    ])
    assert a == b


def test_different_structure_gives_different_keys():
    lifter = Lifter(OBJECTS, CONSTANTS)
    a, _ = lifter.lift_subgoal([lit("on", "o1", "o2"), lit("on", "o2", "o3")])  # a chain
    b, _ = lifter.lift_subgoal([lit("on", "o1", "o2"), lit("on", "o3", "o2")])  # a fork
    assert a != b


# -- property: canonical under renaming ---------------------------------------------------------------

NAMES = [f"x{i}" for i in range(6)]
TYPES = {n: ("a" if i % 2 else "b") for i, n in enumerate(NAMES)}
PREDS = [("p", 1), ("q", 2), ("r", 2), ("s", 3)]

literal_st = st.builds(
    lambda pred, args, pos: Literal(Atom(pred[0], tuple(args[: pred[1]])), pos),
    st.sampled_from(PREDS),
    st.lists(st.sampled_from(NAMES + ["K"]), min_size=3, max_size=3),
    st.booleans(),
)


@settings(max_examples=200, deadline=None)
@given(lits=st.lists(literal_st, min_size=1, max_size=6), perm=st.permutations(NAMES))
def test_lifting_is_invariant_under_type_preserving_renaming(lits, perm):
    lifter = Lifter(TYPES, {"K"})
    # a renaming that preserves types: permute within each type class
    by_type: dict[str, list[str]] = {}
    for n in perm:
        by_type.setdefault(TYPES[n], []).append(n)
    ren = {}
    for t in ("a", "b"):
        src = [n for n in NAMES if TYPES[n] == t]
        ren.update(dict(zip(src, by_type[t])))
    renamed = [l.substitute(ren) for l in lits]
    k1, m1 = lifter.lift_subgoal(lits)
    k2, m2 = lifter.lift_subgoal(renamed)
    assert k1 == k2
    # grounding back with the inverse mapping gives the input
    inv = {v: o for o, v in m1.items()}
    assert k1.ground(inv) == tuple(sorted(set(lits)))


@settings(max_examples=150, deadline=None)
@given(lits=st.lists(literal_st, min_size=1, max_size=5))
def test_match_recovers_the_lifting_binding(lits):
    lifter = Lifter(TYPES, {"K"})
    key, mapping = lifter.lift_subgoal(lits)
    target = tuple(sorted(set(lits)))
    inv = {v: o for o, v in mapping.items()}
    found = list(match_subgoal(key, target, TYPES, limit=1000))
    assert inv in found
    for b in found:  # every binding grounds the key onto exactly the target
        assert key.ground(b) == target
        assert len(set(b.values())) == len(b)


def test_match_a_subset_with_side_effects():
    key = LiftedSubgoal(
        (lit("agent-at", "?v0", positive=False), lit("agent-at", "?v1")),
        ("tile", "tile"),
    )
    found = list(match_subgoal(key, [lit("agent-at", "t2")], OBJECTS, limit=10))
    assert found == [{"?v1": "t2"}]
    assert list(match_subgoal(key, [lit("agent-at", "o1")], OBJECTS, limit=10)) == []  # wrong type
    assert list(match_subgoal(key, [lit("agent-at", "t2"), lit("agent-at", "t1")], OBJECTS, 10)) == []


def test_match_respects_injectivity_and_constants():
    key = LiftedSubgoal((lit("holding", "?v0", "?v1"), lit("object-of-type", "?v1", "Wood")), ("inventory", "object"))
    assert list(match_subgoal(key, [lit("object-of-type", "o1", "Axe")], OBJECTS, 10)) == []
    key2 = LiftedSubgoal((lit("near", "?v0", "?v1"),), ("tile", "tile"))
    assert list(match_subgoal(key2, [lit("near", "t1", "t1")], OBJECTS, 10)) == []


def test_bind_context_joins_against_the_state():
    state = [
        Atom("agent-at", ("t1",)),
        Atom("object-at", ("o1", "t2")), Atom("object-of-type", ("o1", "Axe")),
        Atom("object-at", ("o2", "t2")), Atom("object-of-type", ("o2", "Wood")),
    ]
    context = (Atom("agent-at", ("?v0",)), Atom("object-at", ("?v2", "?v1")), Atom("object-of-type", ("?v2", "Axe")))
    types = ("tile", "tile", "object")
    out = list(bind_context(context, {"?v1": "t2"}, ("?v0", "?v1", "?v2"), types, index_atoms(state), OBJECTS, 10))
    assert out == [{"?v0": "t1", "?v1": "t2", "?v2": "o1"}]
    none = list(bind_context(context, {"?v1": "t1"}, ("?v0", "?v1", "?v2"), types, index_atoms(state), OBJECTS, 10))
    assert none == []  # ?v0 must be t1 too: injectivity


def test_bind_context_enumerates_unconstrained_variables_by_type():
    out = list(bind_context((), {}, ("?v0",), ("inventory",), {}, OBJECTS, 10))
    assert out == [{"?v0": "i1"}, {"?v0": "i2"}]
    assert len(list(bind_context((), {}, ("?v0",), ("inventory",), {}, OBJECTS, 1))) == 1


def test_ground_actions():
    acts = (PlanStep("move", ("?v0", "?v1")), PlanStep("craft", ("?v1", "Wood")))
    assert ground_actions(acts, {"?v0": "t1", "?v1": "t2"}) == (PlanStep("move", ("t1", "t2")), PlanStep("craft", ("t2", "Wood")))


def test_trajectory_extension_orders_new_objects_by_appearance():
    lifter = Lifter(OBJECTS, CONSTANTS)
    _, mapping = lifter.lift_subgoal([lit("agent-at", "t2")])
    full, extra = lifter.extend_mapping(mapping, [PlanStep("pick", ("i1", "o3")), PlanStep("move", ("t1", "t2"))])
    assert full == {"t2": "?v0", "i1": "?v1", "o3": "?v2", "t1": "?v3"}
    assert extra == ("inventory", "object", "tile")
    ctx = lifter.lift_context(full, [Atom("agent-at", ("t1",)), Atom("object-at", ("o1", "t1")), Atom("k", ("Wood",))], 10)
    assert ctx == (Atom("agent-at", ("?v3",)),)
