"""The symbolic ALFRED simulator: ALFRED's state rules on the toy kitchen, invariants by hypothesis
on the toy kitchen and on sampled real scenes."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ada.core.formula import Atom
from ada.core.problem import PlanStep
from ada.envs.alfred import toy
from ada.envs.alfred.simulator import AlfredSimulator
from ada.envs.alfred.toy import toy_scene


@pytest.fixture(scope="module")
def sim():
    return AlfredSimulator(toy_scene())


def run(sim, *steps, state=None):
    s = state if state is not None else sim.initial_state()
    for name, *args in steps:
        out = sim.step(s, PlanStep(name, tuple(args)))
        assert out.ok, (name, args, out.reason)
        s = out.state
    return s


def atoms(sim, s):
    return sim.abstract(s)


def A(pred, *args):
    return Atom(pred, tuple(args))


def test_initial_state_is_closed_and_off(sim):
    s = sim.initial_state()
    phi = atoms(sim, s)
    assert A("atLocation", "agent1", toy.L_START) in phi
    assert not any(a.predicate in ("opened", "isOn", "isToggled", "holds", "holdsAny", "isHot", "isClean") for a in phi)
    # ALFWorld says the tomato in the fridge is cool; ALFRED only cools on closing the fridge
    assert A("isCool", toy.TOMATO) not in phi
    assert A("inReceptacle", toy.FORK, toy.CAB) in phi and A("inReceptacleObject", toy.FORK, toy.MUG) in phi


def test_alfworld_initial_cool_is_optional():
    s = AlfredSimulator(toy_scene(), alfworld_initial_cool=True).initial_state()
    assert s.cold


def test_pickup_and_put(sim):
    s = run(sim, ("goto", toy.L_COUNTER), ("pickup", toy.APPLE))
    phi = atoms(sim, s)
    assert A("holds", "agent1", toy.APPLE) in phi and A("holdsAny", "agent1") in phi
    assert not any(a.args[:1] == (toy.APPLE,) and a.predicate in ("inReceptacle", "objectAtLocation") for a in phi)
    s = run(sim, ("goto", toy.L_TABLE), ("put", toy.APPLE, toy.TABLE), state=s)
    phi = atoms(sim, s)
    assert A("inReceptacle", toy.APPLE, toy.TABLE) in phi and A("objectAtLocation", toy.APPLE, toy.L_TABLE) in phi
    assert A("holdsAny", "agent1") not in phi


def test_closed_receptacle_hides_contents(sim):
    s = run(sim, ("goto", toy.L_COUNTER))
    out = sim.step(s, PlanStep("pickup", (toy.MUG,)))
    assert not out.ok and "closed" in out.reason and out.state == s
    assert PlanStep("pickup", (toy.MUG,)) not in sim.actions(s)
    s = run(sim, ("open", toy.CAB), ("pickup", toy.MUG), state=s)
    # the fork inside the mug travels with it
    phi = atoms(sim, s)
    assert A("inReceptacleObject", toy.FORK, toy.MUG) in phi
    assert not any(a.predicate == "objectAtLocation" and a.args[0] == toy.FORK for a in phi)


def test_put_needs_open_receptacle_and_can_contain(sim):
    s = run(sim, ("goto", toy.L_COUNTER), ("pickup", toy.APPLE), ("goto", toy.L_FRIDGE))
    out = sim.step(s, PlanStep("put", (toy.APPLE, toy.FRIDGE)))
    assert not out.ok and "closed" in out.reason
    s2 = run(sim, ("goto", toy.L_COUNTER), ("pickup", toy.KNIFE), ("goto", toy.L_TABLE))
    assert run(sim, ("put", toy.KNIFE, toy.TABLE), state=s2)  # knives go anywhere
    s3 = run(sim, ("goto", toy.L_TABLE), ("pickup", toy.BOOK), ("goto", toy.L_SINK))
    out = sim.step(s3, PlanStep("put", (toy.BOOK, toy.SINK)))
    assert not out.ok and "cannot contain" in out.reason


def test_heat_needs_closed_microwave_switched_on(sim):
    s = run(sim, ("goto", toy.L_COUNTER), ("pickup", toy.APPLE), ("goto", toy.L_MW), ("open", toy.MW),
            ("put", toy.APPLE, toy.MW))
    out = sim.step(s, PlanStep("toggle_on", (toy.MW,)))
    assert not out.ok and "open" in out.reason
    s = run(sim, ("close", toy.MW), ("toggle_on", toy.MW), state=s)
    assert A("isHot", toy.APPLE) in atoms(sim, s)
    assert not sim.step(s, PlanStep("toggle_on", (toy.MW,))).ok  # already on
    s = run(sim, ("open", toy.MW), state=s)  # opening switches it off
    assert not sim.step(s, PlanStep("toggle_off", (toy.MW,))).ok
    s = run(sim, ("pickup", toy.APPLE), state=s)
    assert A("isHot", toy.APPLE) in atoms(sim, s)  # stays hot


def test_cool_on_closing_the_fridge(sim):
    s = run(sim, ("goto", toy.L_COUNTER), ("pickup", toy.APPLE), ("goto", toy.L_FRIDGE), ("open", toy.FRIDGE),
            ("put", toy.APPLE, toy.FRIDGE))
    assert A("isCool", toy.APPLE) not in atoms(sim, s)
    s = run(sim, ("close", toy.FRIDGE), state=s)
    phi = atoms(sim, s)
    assert A("isCool", toy.APPLE) in phi and A("isCool", toy.TOMATO) in phi  # everything inside


def test_clean_with_the_faucet_of_the_basin(sim):
    scene = sim.scene
    assert scene.faucets() == ((toy.FAUCET, toy.SINK),)
    s = run(sim, ("goto", toy.L_COUNTER), ("pickup", toy.APPLE), ("goto", toy.L_SINK), ("put", toy.APPLE, toy.SINK))
    assert PlanStep("toggle_on", (toy.FAUCET,)) in sim.actions(s)
    s = run(sim, ("toggle_on", toy.FAUCET), state=s)
    phi = atoms(sim, s)
    assert A("isClean", toy.APPLE) in phi and A("isToggled", toy.FAUCET) in phi
    # an object put in after the faucet was turned on is not cleaned (ALFRED cleans on switching on)
    s2 = run(sim, ("goto", toy.L_COUNTER), ("pickup", toy.KNIFE), ("goto", toy.L_SINK), ("toggle_on", toy.FAUCET),
             ("put", toy.KNIFE, toy.SINK))
    assert A("isClean", toy.KNIFE) not in atoms(sim, s2)


def test_slice_makes_pieces_and_resets_state(sim):
    s = run(sim, ("goto", toy.L_COUNTER), ("pickup", toy.APPLE))
    assert not sim.step(s, PlanStep("slice", (toy.APPLE,))).ok
    s = run(sim, ("goto", toy.L_MW), ("open", toy.MW), ("put", toy.APPLE, toy.MW), ("close", toy.MW),
            ("toggle_on", toy.MW), ("toggle_off", toy.MW), ("open", toy.MW), ("pickup", toy.APPLE),
            ("goto", toy.L_COUNTER), ("put", toy.APPLE, toy.C), state=s)
    assert A("isHot", toy.APPLE) in atoms(sim, s)
    out = sim.step(s, PlanStep("slice", (toy.APPLE,)))
    assert not out.ok and "knife" in out.reason
    s = run(sim, ("pickup", toy.BKNIFE), ("slice", toy.APPLE), state=s)
    phi = atoms(sim, s)
    pieces = sim.scene.pieces(toy.APPLE)
    assert pieces and all(A("isSliced", p) in phi and A("objectType", p, "AppleType") in phi for p in pieces)
    assert A("isSliced", toy.APPLE) in phi and A("isHot", toy.APPLE) not in phi  # piece 0 keeps the name
    assert all(A("inReceptacle", p, toy.C) in phi for p in pieces)
    assert sim.objects(s)[pieces[0]] == "object" and pieces[0] not in sim.objects(sim.initial_state())
    assert not sim.step(s, PlanStep("slice", (toy.APPLE,))).ok


def test_look_at_lamp(sim):
    s = run(sim, ("goto", toy.L_TABLE), ("pickup", toy.BOOK), ("toggle_on", toy.LAMP))
    phi = atoms(sim, s)
    assert A("isToggled", toy.LAMP) in phi and A("objectAtLocation", toy.LAMP, toy.L_TABLE) in phi


def test_invalid_actions_report_and_change_nothing(sim):
    s = sim.initial_state()
    for step in (PlanStep("fly", ()), PlanStep("goto", ("nowhere",)), PlanStep("pickup", ("ghost",)),
                 PlanStep("pickup", (toy.APPLE,)), PlanStep("put", (toy.APPLE, toy.C)), PlanStep("open", (toy.APPLE,)),
                 PlanStep("goto", (toy.L_START,)), PlanStep("pickup", ()), PlanStep("toggle_on", (toy.BOOK,))):
        out = sim.step(s, step)
        assert not out.ok and out.reason and out.state is s, step


def test_goto_accepts_things(sim):
    s = run(sim, ("goto", toy.TOMATO))
    assert sim.locations[s.agent] == toy.L_FRIDGE


# ------------------------------------------------------------------------ invariants (hypothesis)


def check_invariants(sim, s):
    phi = sim.abstract(s)
    held = [a for a in phi if a.predicate == "holds"]
    assert len(held) <= 1, "the hand holds at most one object"
    assert (A("holdsAny", "agent1") in phi) == bool(held)
    where: dict[str, list[Atom]] = {}
    for a in phi:
        if a.predicate in ("objectAtLocation", "inReceptacle"):
            where.setdefault((a.predicate, a.args[0]), []).append(a)
    assert all(len(v) == 1 for v in where.values()), "an object is in at most one place"
    for h in held:
        o = h.args[1]
        assert ("objectAtLocation", o) not in where and ("inReceptacle", o) not in where
    assert sum(1 for a in phi if a.predicate == "atLocation") == 1
    objs = sim.objects(s)
    for a in phi:
        for x in a.args:
            assert x in objs or x.endswith("Type"), (a, x)
    # contents of closed receptacles cannot be taken
    for act in sim.actions(s):
        if act.action == "pickup":
            c = sim.container_of(s, act.args[0])
            while c is not None and c in sim._obj:
                c = sim.container_of(s, c)
            if c is not None:
                r = sim.scene.receptacle_by_name[c]
                assert not r.openable or A("opened", c) in phi


def random_walk(sim, choices, junk):
    s = sim.initial_state()
    check_invariants(sim, s)
    for c, j in zip(choices, junk):
        acts = sim.actions(s)
        assert acts == sim.actions(s), "actions() is deterministic"
        if j is not None:  # an arbitrary, probably invalid action
            names = sorted(sim.objects(s))
            step = PlanStep(j[0], tuple(names[k % len(names)] for k in j[1]))
            out = sim.step(s, step)
            if not out.ok:
                assert out.state == s and out.reason
            s = out.state
        elif acts:
            out = sim.step(s, acts[c % len(acts)])
            assert out.ok, (acts[c % len(acts)], out.reason)
            assert out.state != s
            s = out.state
        check_invariants(sim, s)
    return s


junk_actions = st.one_of(
    st.none(), st.none(), st.none(),
    st.tuples(st.sampled_from(["goto", "pickup", "put", "open", "close", "toggle_on", "toggle_off", "slice", "jump"]),
              st.lists(st.integers(0, 500), min_size=0, max_size=3)),
)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.integers(0, 10_000), min_size=1, max_size=40), st.data())
def test_invariants_on_random_walks_toy(choices, data):
    sim = AlfredSimulator(toy_scene())
    junk = data.draw(st.lists(junk_actions, min_size=len(choices), max_size=len(choices)))
    random_walk(sim, choices, junk)


@pytest.fixture(scope="module")
def real_sims(shared_data):
    from ada.envs.alfred.trials import list_trials, load_trial

    ids = list_trials(data_root=shared_data)
    sample = ids[:: max(1, len(ids) // 6)][:6]
    return [AlfredSimulator(load_trial(t, shared_data).scene) for t in sample]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.integers(0, 5), st.lists(st.integers(0, 10_000), min_size=1, max_size=30), st.data())
def test_invariants_on_random_walks_real_scenes(real_sims, k, choices, data):
    sim = real_sims[k % len(real_sims)]
    junk = data.draw(st.lists(junk_actions, min_size=len(choices), max_size=len(choices)))
    random_walk(sim, choices, junk)


# ------------------------------------------------------------------------ macro actions


def test_macros_are_off_by_default(sim):
    s = run(sim, ("goto", toy.L_COUNTER), ("pickup", toy.APPLE), ("goto", toy.L_MW))
    assert not sim.step(s, PlanStep("heat", (toy.APPLE, toy.MW))).ok
    assert all(a.action not in ("heat", "cool", "clean") for a in sim.actions(s))


def test_macros_run_the_expert_procedures():
    msim = AlfredSimulator(toy_scene(), macros=True)
    s = run(msim, ("goto", toy.L_COUNTER), ("pickup", toy.APPLE), ("goto", toy.L_MW))
    assert PlanStep("heat", (toy.APPLE, toy.MW)) in msim.actions(s)
    s = run(msim, ("heat", toy.APPLE, toy.MW), state=s)
    phi = msim.abstract(s)
    assert A("isHot", toy.APPLE) in phi and A("holds", "agent1", toy.APPLE) in phi and A("opened", toy.MW) not in phi
    assert not s.on_receptacles
    s = run(msim, ("goto", toy.L_FRIDGE), ("cool", toy.APPLE, toy.FRIDGE), ("goto", toy.L_SINK),
            ("clean", toy.APPLE, toy.SINK), state=s)
    phi = msim.abstract(s)
    assert {A("isCool", toy.APPLE), A("isClean", toy.APPLE), A("isCool", toy.TOMATO)} <= phi
    assert A("holds", "agent1", toy.APPLE) in phi and not s.on and A("opened", toy.FRIDGE) not in phi
    out = msim.step(s, PlanStep("heat", (toy.APPLE, toy.SINK)))
    assert not out.ok and "Microwave" in out.reason
    # a macro whose put is refused changes nothing
    s2 = run(msim, ("goto", toy.L_TABLE), ("pickup", toy.BOOK), ("goto", toy.L_SINK))
    out = msim.step(s2, PlanStep("clean", (toy.BOOK, toy.SINK)))
    assert not out.ok and "cannot contain" in out.reason and out.state is s2
