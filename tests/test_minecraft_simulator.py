"""The Mini Minecraft simulator: semantics of each primitive action, Φ, the hidden goal, invariants."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ada.core import Atom, PlanStep
from ada.envs.minecraft import (
    HYPOTHETICAL,
    MinecraftSimulator,
    generate_benchmark,
    initial_state_from_problem,
    solve_with_rules,
)
from ada.envs.minecraft.generator import exists_goal_pddl, problem_pddl
from ada.envs.minecraft.simulator import craft, mine, move_to, pick_up, place_down
from ada.errors import SimulatorError
from ada.pddl import parse_problem, parse_formula


def _problem(locations, items, slots=3, tiles=6, goal=None):
    goal = goal or exists_goal_pddl("Wood")
    return parse_problem(problem_pddl("x", tiles, slots, locations, items, goal))


@pytest.fixture
def world():
    # o1 Tree@t2, o2 WorkStation@t3, o3 PotatoPlant@t4, o4 Axe@t1, o5 Wood@t3; o6..o8 hypothetical; i1..i3
    p = _problem([("Tree", 2), ("WorkStation", 3), ("PotatoPlant", 4)], [("Axe", 1), ("Wood", 3)])
    return MinecraftSimulator(p)


def _run(sim, actions):
    state = sim.initial_state()
    for a in actions:
        out = sim.step(state, a)
        assert out.ok, out.reason
        state = out.state
    return state


def test_initial_state_and_phi_match_the_problem_init(world):
    s = world.initial_state()
    assert s.agent == "t1"
    assert world.abstract(s) == world.problem.init
    assert s.hypotheticals() == ("o6", "o7", "o8")
    assert s.empty_slots() == ("i1", "i2", "i3")


def test_mine_with_tool_then_craft_consumes_ingredient(world):
    s = _run(world, [
        pick_up("i1", "o4", "t1"),
        move_to("t1", "t2"),
        mine("t2", "o1", "i2", "o6", "i1", "o4"),
        move_to("t2", "t3"),
        craft("t3", "o2", "WoodPlank", "i3", "o7", [("i2", "o6")]),
    ])
    phi = world.abstract(s)
    assert Atom("inventory-holding", ("i3", "o7")) in phi
    assert Atom("object-of-type", ("o7", "WoodPlank")) in phi
    assert Atom("object-of-type", ("o6", HYPOTHETICAL)) in phi  # the ingredient is hypothetical again
    assert Atom("inventory-empty", ("i2",)) in phi
    assert Atom("inventory-holding", ("i1", "o4")) in phi  # tools are not consumed
    assert "o6" in s.hypotheticals()
    assert Atom("object-at", ("o1", "t2")) in phi  # resources are not consumed


@pytest.mark.parametrize("action, why", [
    (mine("t1", "o1", "i1", "o6"), "not on"),                     # the tree is not here
    (mine("t2", "o1", "i1", "o6"), "agent"),                      # the agent is not at t2
    (pick_up("i1", "o1", "t1"), "not on"),                         # the tree is on t2
    (place_down("i1", "o4", "t1"), "does not hold"),
    (move_to("t2", "t3"), "agent"),
    (move_to("t1", "t99"), "not a tile"),
    (PlanStep("jump", ()), "unknown"),
    (PlanStep("mine", ("t1",)), "arguments"),
])
def test_invalid_actions_leave_the_state_unchanged(world, action, why):
    s = world.initial_state()
    out = world.step(s, action)
    assert not out.ok and why in out.reason
    assert out.state == s


def test_mining_needs_the_right_tool_and_toolless_rules_need_none(world):
    s = _run(world, [move_to("t1", "t2")])
    out = world.step(s, mine("t2", "o1", "i1", "o6"))
    assert not out.ok and "Axe" in out.reason
    s = _run(world, [move_to("t1", "t4")])
    out = world.step(s, mine("t4", "o3", "i1", "o6"))  # potato: no tool
    assert out.ok and out.state.type_of("o6") == "Potato"
    # the target must be hypothetical, the slot empty
    assert not world.step(out.state, mine("t4", "o3", "i1", "o7")).ok
    assert not world.step(out.state, mine("t4", "o3", "i2", "o6")).ok


def test_check_station_option():
    p = _problem([("WorkStation", 2), ("Furnace", 3)], [("Wood", 3)])
    strict, loose = MinecraftSimulator(p), MinecraftSimulator(p, check_station=False)
    acts = [move_to("t1", "t3"), pick_up("i1", "o3", "t3")]
    plank_at_furnace = craft("t3", "o2", "WoodPlank", "i2", "o4", [("i1", "o3")])
    s = _run(strict, acts)
    out = strict.step(s, plank_at_furnace)
    assert not out.ok and "Furnace" in out.reason
    s = _run(loose, acts)
    out = loose.step(s, plank_at_furnace)
    assert out.ok and out.state.type_of("o4") == "WoodPlank"


def test_craft_recipe_must_match_held_ingredients(world):
    s = _run(world, [move_to("t1", "t3"), pick_up("i1", "o5", "t3")])
    assert not world.step(s, craft("t3", "o2", "Stick", "i2", "o6", [("i1", "o5")])).ok
    assert not world.step(s, craft("t3", "o2", "Diamond", "i2", "o6", [("i1", "o5")])).ok
    assert not world.step(s, craft("t3", "o2", "WoodPlank", "i1", "o6", [("i1", "o5")])).ok
    assert world.step(s, craft("t3", "o2", "WoodPlank", "i2", "o6", [("i1", "o5")])).ok


def test_hidden_goal_on_phi():
    p = _problem([("Tree", 2)], [("Axe", 1)], goal="(and (inventory-holding i3 o5) (object-of-type o5 Wood))")
    sim = MinecraftSimulator(p)
    s0 = sim.initial_state()
    assert not sim.goal_satisfied(s0)
    s = _run(sim, [pick_up("i1", "o2", "t1"), move_to("t1", "t2"), mine("t2", "o1", "i3", "o5", "i1", "o2")])
    assert sim.goal_satisfied(s)
    assert sim.goal_satisfied(s, parse_formula(exists_goal_pddl("Wood")))
    assert not sim.goal_satisfied(s, parse_formula(exists_goal_pddl("Coal")))
    s2 = _run(sim, [pick_up("i1", "o2", "t1"), move_to("t1", "t2"), mine("t2", "o1", "i2", "o5", "i1", "o2")])
    assert not sim.goal_satisfied(s2)  # wrong slot
    assert sim.goal_satisfied(s2, parse_formula(exists_goal_pddl("Wood")))


def test_inconsistent_problems_are_rejected():
    bad = _problem([("Tree", 2)], [("Axe", 1)]).with_init
    base = _problem([("Tree", 2)], [("Axe", 1)])
    with pytest.raises(SimulatorError):
        initial_state_from_problem(bad(base.init | {Atom("agent-at", ("t2",))}))
    with pytest.raises(SimulatorError):
        initial_state_from_problem(bad(base.init | {Atom("inventory-holding", ("i1", "o2"))}))
    with pytest.raises(SimulatorError):
        initial_state_from_problem(bad(base.init | {Atom("object-at", ("o3", "t1"))}))  # hypothetical placed


# --------------------------------------------------------------------------- property tests

_TASKS = generate_benchmark("compositional", seed=3, n_train=6, n_valid=0) + \
    generate_benchmark("crafting", seed=3, n_train=4, n_valid=0)


def _places(state):
    """Every (object, place) pair; place is a tile or a slot."""
    return [(o, t) for o, t in state.locations] + [(o, s) for s, o in state.inventory if o is not None]


def _check_invariants(sim, state, n_objects):
    places = _places(state)
    objs = [o for o, _ in places]
    assert len(objs) == len(set(objs)), "an object is in two places"
    assert len(state.types) == n_objects, "objects appeared or vanished"
    for o, t in state.types:  # every object is placed once, or is hypothetical and nowhere
        assert (o in objs) != (t == HYPOTHETICAL), o
    assert len(state.hypotheticals()) == sum(1 for _, t in state.types if t == HYPOTHETICAL)
    phi = sim.abstract(state)
    for s, o in state.inventory:
        assert (Atom("inventory-empty", (s,)) in phi) == (o is None)
    assert sum(1 for a in phi if a.predicate == "agent-at") == 1


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(task_index=st.integers(0, len(_TASKS) - 1), choices=st.lists(st.integers(0, 10_000), max_size=40),
       junk=st.lists(st.tuples(st.sampled_from(["move-to", "pick-up", "place-down", "mine", "craft"]),
                               st.lists(st.sampled_from(["t1", "t2", "i1", "i3", "o1", "o5", "o20", "Wood", "x"]),
                                        max_size=9)), max_size=10))
def test_random_walks_keep_invariants(task_index, choices, junk):
    task = _TASKS[task_index]
    sim = MinecraftSimulator(task.problem)
    state = sim.initial_state()
    n = len(state.types)
    for k, c in enumerate(choices):
        acts = sim.actions(state)
        assert acts == sim.actions(state)  # deterministic
        a = acts[c % len(acts)]
        out = sim.step(state, a)
        assert out.ok, f"listed action {a} failed: {out.reason}"
        state = out.state
        _check_invariants(sim, state, n)
        if k < len(junk):  # arbitrary actions: either valid or the state is unchanged
            name, args = junk[k]
            out = sim.step(state, PlanStep(name, tuple(args)))
            if not out.ok:
                assert out.state == state
            else:
                state = out.state
                _check_invariants(sim, state, n)
    hash(state)


def test_listed_actions_cover_the_rule_plan():
    """Each step of a ground-truth plan is among the simulator's listed actions at that point."""
    from ada.envs.minecraft import step_to_primitive

    for task in _TASKS:
        sim = MinecraftSimulator(task.problem)
        state = sim.initial_state()
        for step in solve_with_rules(task):
            prim = step_to_primitive(step)
            acts = sim.actions(state)
            assert prim in acts, (task.id, prim)
            state = sim.step(state, prim).state
        assert sim.goal_satisfied(state)
