"""The learned lifted policy: hindsight recording, reuse, success counts, pure updates, JSON."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ada.core.formula import Atom, Literal
from ada.core.problem import PlanStep
from ada.errors import ParseError
from ada.lowlevel import (
    Lifter,
    LiftedSubgoal,
    LiftedTrajectory,
    Policy,
    PolicyConfig,
    PolicyRecord,
    SearchMethod,
    bfs,
    search_subgoal,
)
from ada.lowlevel.toyworld import corridor


def agent_at(c):
    return Literal(Atom("agent-at", (c,)))


def holding(k):
    return Literal(Atom("holding", (k,)))


def unlocked(d):
    return Literal(Atom("locked", (d,)), False)


def world_a():
    return corridor(7, 0, keys={"k1": 2}, doors={"d1": 3}, opens={"k1": "d1"})


def world_b():
    """Isomorphic to world_a up to names, shifted by two cells in a longer corridor."""
    return corridor(10, 2, keys={"key": 4}, doors={"gate": 5}, opens={"key": "gate"}, cell_prefix="x")


def test_first_search_is_bfs_and_records_the_solution():
    w = world_a()
    r, p = search_subgoal(w, w.initial_state(), [agent_at("c6")], 1000, Policy.empty())
    assert r.success and r.method is SearchMethod.BFS and r.policy_attempts == 0
    key, _ = Lifter(w.objects()).lift_subgoal([agent_at("c6")])
    trajs = p.trajectories(key)
    assert trajs and trajs[0].successes == 1
    assert len(trajs[0].actions) == len(r.actions)
    assert all(a.startswith("?v") for s in trajs[0].actions for a in s.args)


def test_reuse_on_a_similar_task_expands_fewer_nodes():
    a, b = world_a(), world_b()
    fresh_b, _ = search_subgoal(b, b.initial_state(), [agent_at("x8")], 1000, Policy.empty())
    _, learned = search_subgoal(a, a.initial_state(), [agent_at("c6")], 1000, Policy.empty())
    reused_b, after = search_subgoal(b, b.initial_state(), [agent_at("x8")], 1000, learned)
    assert fresh_b.success and reused_b.success
    assert reused_b.method is SearchMethod.POLICY
    assert reused_b.actions == fresh_b.actions  # the same (shortest) trajectory, found by reuse
    assert reused_b.nodes_expanded < fresh_b.nodes_expanded
    key, _ = Lifter(b.objects()).lift_subgoal([agent_at("x8")])
    assert after.trajectories(key)[0].successes == learned.trajectories(key)[0].successes + 1


def test_updates_are_pure():
    w = world_a()
    p0 = Policy.empty()
    _, p1 = search_subgoal(w, w.initial_state(), [agent_at("c6")], 1000, p0)
    assert len(p0) == 0
    snapshot = p1.to_json()
    _, p2 = search_subgoal(w, w.initial_state(), [agent_at("c6")], 1000, p1)
    _, p3 = search_subgoal(w, w.initial_state(), [holding("k1")], 1000, p2)
    assert p1.to_json() == snapshot
    assert p2 != p1 and p3 != p2
    with pytest.raises(TypeError):
        p1.table[next(iter(p1.table))] = ()  # type: ignore[index]


def test_policies_are_hashable_values():
    w = world_a()
    _, p1 = search_subgoal(w, w.initial_state(), [agent_at("c6")], 1000, Policy.empty())
    _, p2 = search_subgoal(w, w.initial_state(), [holding("k1")], 1000, p1)
    same = Policy.from_json(p2.to_json())
    assert same == p2 and hash(same) == hash(p2)  # equal values hash alike, so a LearnerState can be hashed
    assert len({Policy.empty(), p1, p2, same}) == 3


def test_success_counts_grow_with_each_success():
    w = world_a()
    p = Policy.empty()
    key, _ = Lifter(w.objects()).lift_subgoal([agent_at("c6")])
    counts = []
    for _ in range(3):
        r, p = search_subgoal(w, w.initial_state(), [agent_at("c6")], 1000, p)
        assert r.success
        counts.append(p.trajectories(key)[0].successes)
    assert counts == [1, 2, 3]


def test_hindsight_records_every_observed_change():
    w = world_a()
    s0 = w.initial_state()
    cfg = PolicyConfig(max_trajectories_per_key=1000, max_key_literals=100, max_trajectory_length=100)
    r, p = search_subgoal(w, s0, [agent_at("c6")], 1000, Policy.empty(), config=cfg)
    run = bfs(w, s0, [agent_at("c6")], 1000, observe=True)
    lifter = Lifter(w.objects())
    keys = set()
    for obs in run.observations:
        lits = [Literal(a, True) for a in obs.added] + [Literal(a, False) for a in obs.deleted]
        key, _ = lifter.lift_subgoal(lits)
        keys.add(key)
        assert key in p, key.to_pddl()
    # plus the solution under the pending literals themselves
    goal_key, _ = lifter.lift_subgoal([agent_at("c6")])
    assert set(p.keys()) == keys | {goal_key}
    # "the agent moved": one lifted trajectory per distance reachable before the door (c1, c2, c3),
    # each recorded once per search, shortest first, with the start-state context that binds it again
    move_key, _ = lifter.lift_subgoal([agent_at("c1"), Literal(Atom("agent-at", ("c0",)), False)])
    trajs = p.trajectories(move_key)
    assert [len(t.actions) for t in trajs] == [1, 2, 3] and all(t.successes == 1 for t in trajs)
    t = trajs[0]
    assert t.actions == (PlanStep("move", ("?v0", "?v1")),)
    assert Atom("agent-at", ("?v0",)) in t.context and Atom("adjacent", ("?v0", "?v1")) in t.context


def test_recording_is_bounded():
    w = corridor(9, 0, keys={"k1": 1, "k2": 3, "k3": 5})
    cfg = PolicyConfig(max_trajectories_per_key=2, max_key_literals=3, max_trajectory_length=4, max_context_atoms=5)
    _, p = search_subgoal(w, w.initial_state(), [agent_at("c8")], 1000, Policy.empty(), config=cfg)
    assert len(p) > 0
    for key in p.keys():
        trajs = p.trajectories(key)
        assert 1 <= len(trajs) <= 2
        for t in trajs:
            assert len(t.context) <= 5
        if key.literals != Lifter(w.objects()).lift_subgoal([agent_at("c8")])[0].literals:
            assert len(key.literals) <= 3
            assert all(len(t.actions) <= 4 for t in trajs)


def test_failed_reuse_is_counted_and_bfs_takes_over():
    open_world = corridor(5, 0, keys={"k": 1}, doors={"d": 2}, opens={"k": "d"})
    _, p = search_subgoal(open_world, open_world.initial_state(), [agent_at("c4")], 1000, Policy.empty())
    # no key in this world: the key trajectory cannot be grounded; relaxed groundings of other
    # trajectories may be simulated, within the attempt cap, and fail
    keyless = corridor(5, 0, doors={"d": 2})
    r, _ = search_subgoal(keyless, keyless.initial_state(), [agent_at("c4")], 1000, p, config=PolicyConfig(max_policy_attempts=3))
    assert not r.success and r.policy_attempts <= 3 and r.method is SearchMethod.BFS
    # same layout plus a second locked door the trajectory does not know about: it grounds, then fails
    blocked = corridor(5, 0, keys={"k": 1}, doors={"d": 2, "d2": 3}, opens={"k": "d"})
    r3, p3 = search_subgoal(blocked, blocked.initial_state(), [agent_at("c4")], 1000, p)
    assert not r3.success and r3.policy_attempts >= 1 and r3.policy_steps >= 1
    assert r3.nodes_expanded == r3.bfs_expanded + r3.policy_steps
    key, _ = Lifter(blocked.objects()).lift_subgoal([agent_at("c4")])
    assert p3.trajectories(key)[0].failures == 1
    assert p.trajectories(key)[0].failures == 0


def test_record_false_leaves_the_policy_alone():
    w = world_a()
    _, p = search_subgoal(w, w.initial_state(), [agent_at("c6")], 1000, Policy.empty())
    r, same = search_subgoal(w, w.initial_state(), [agent_at("c6")], 1000, p, config=PolicyConfig(record=False))
    assert r.success and same is p


def test_use_policy_false_always_searches():
    w = world_a()
    _, p = search_subgoal(w, w.initial_state(), [agent_at("c6")], 1000, Policy.empty())
    r, _ = search_subgoal(w, w.initial_state(), [agent_at("c6")], 1000, p, config=PolicyConfig(use_policy=False))
    assert r.method is SearchMethod.BFS and r.policy_attempts == 0


def test_satisfied_subgoal_returns_the_policy_unchanged():
    w = world_a()
    r, p = search_subgoal(w, w.initial_state(), [agent_at("c0")], 1000, Policy.empty())
    assert r.success and r.method is SearchMethod.SATISFIED and len(p) == 0


def test_only_pending_literals_are_looked_up():
    a, b = world_a(), world_b()
    _, learned = search_subgoal(a, a.initial_state(), [holding("k1")], 1000, Policy.empty())
    # the subgoal also mentions a literal that already holds; reuse must still apply
    r, _ = search_subgoal(b, b.initial_state(), [holding("key"), Literal(Atom("locked", ("gate",)))], 1000, learned)
    assert r.success and r.method is SearchMethod.POLICY


def test_ranking_prefers_more_successes_then_fewer_failures_then_shorter():
    key = LiftedSubgoal((Literal(Atom("p", ("?v0",))),), ("t",))
    t1 = LiftedTrajectory((PlanStep("a"), PlanStep("a")), successes=3)
    t2 = LiftedTrajectory((PlanStep("b"),), successes=3, failures=1)
    t3 = LiftedTrajectory((PlanStep("c"),), successes=5)
    t4 = LiftedTrajectory((PlanStep("d"),), successes=3)
    p = Policy.empty().updated([PolicyRecord(key, t) for t in (t1, t2, t3, t4)], max_per_key=10)
    assert [t.actions[0].action for t in p.trajectories(key)] == ["c", "d", "a", "b"]
    p2 = Policy.empty().updated([PolicyRecord(key, t) for t in (t1, t2, t3, t4)], max_per_key=2)
    assert [t.actions[0].action for t in p2.trajectories(key)] == ["c", "d"]
    merged = p.updated([PolicyRecord(key, LiftedTrajectory((PlanStep("b"),), successes=2))], max_per_key=10)
    assert [(t.actions[0].action, t.successes) for t in merged.trajectories(key)] == [("c", 5), ("b", 5), ("d", 3), ("a", 3)]


# -- JSON -------------------------------------------------------------------------------------------------


def test_json_round_trip():
    w = world_a()
    p = Policy.empty(constants=("Wood",))
    for goal in ([agent_at("c6")], [holding("k1")], [unlocked("d1")]):
        _, p = search_subgoal(w, w.initial_state(), goal, 1000, p)
    text = p.to_json()
    back = Policy.from_json(text)
    assert back == p
    assert back.to_json() == text
    assert json.loads(text)["constants"] == ["Wood"]
    # reused after loading: same behaviour
    r1, _ = search_subgoal(w, w.initial_state(), [agent_at("c6")], 1000, p)
    r2, _ = search_subgoal(w, w.initial_state(), [agent_at("c6")], 1000, back)
    assert r1 == r2


@settings(max_examples=40, deadline=None)
@given(order=st.permutations(range(4)))
def test_json_is_independent_of_insertion_order(order):
    recs = [
        PolicyRecord(LiftedSubgoal((Literal(Atom("p", ("?v0",))),), ("t",)), LiftedTrajectory((PlanStep("a", ("?v0",)),), successes=1)),
        PolicyRecord(LiftedSubgoal((Literal(Atom("q", ("?v0",)), False),), ("t",)), LiftedTrajectory((PlanStep("b"),), successes=2)),
        PolicyRecord(LiftedSubgoal((Literal(Atom("r", ("?v0", "K"))),), ("u",)), LiftedTrajectory((PlanStep("c", ("?v1",)),), ("t",), (Atom("s", ("?v1",)),), 1)),
        PolicyRecord(LiftedSubgoal((Literal(Atom("p", ("?v0",))),), ("t",)), LiftedTrajectory((PlanStep("d"),), successes=1)),
    ]
    p = Policy.empty()
    for i in order:
        p = p.updated([recs[i]])
    reference = Policy.empty().updated(recs)
    assert p.to_json() == reference.to_json()


@pytest.mark.parametrize("text", ["not json", "[]", '{"format": "other"}', '{"format": "ada.lowlevel.policy", "version": 99}',
                                  '{"format": "ada.lowlevel.policy", "version": 1, "entries": [{"subgoal": 3}]}'])
def test_bad_json_raises_parse_error(text):
    with pytest.raises(ParseError):
        Policy.from_json(text)


# -- properties over random corridors ---------------------------------------------------------------------


@st.composite
def corridors(draw):
    n = draw(st.integers(3, 7))
    n_keys = draw(st.integers(0, 2))
    keys = {f"k{i}": draw(st.integers(0, n - 1)) for i in range(n_keys)}
    door_pos = draw(st.lists(st.integers(0, n - 2), max_size=2, unique=True))
    doors = {f"d{i}": p for i, p in enumerate(door_pos)}
    opens = {}
    for k in keys:
        if doors and draw(st.booleans()):
            opens[k] = draw(st.sampled_from(sorted(doors)))
    return corridor(n, draw(st.integers(0, n - 1)), keys, doors, opens, cell_prefix=draw(st.sampled_from(["c", "x"])))


@st.composite
def subgoal_for(draw, w):
    objs = w.objects()
    cells = sorted(o for o, t in objs.items() if t == "cell")
    choices = [Literal(Atom("agent-at", (c,))) for c in cells]
    choices += [holding(k) for k in w.keys()]
    choices += [unlocked(d) for d, _ in w.doors]
    return draw(st.lists(st.sampled_from(choices), min_size=1, max_size=2, unique=True))


@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_policy_never_loses_a_solution_and_every_success_replays(data):
    worlds = [data.draw(corridors()) for _ in range(3)]
    policy = Policy.empty()
    for w in worlds:
        goal = data.draw(subgoal_for(w))
        plain, _ = search_subgoal(w, w.initial_state(), goal, 200, Policy.empty(), config=PolicyConfig(use_policy=False))
        guided, policy = search_subgoal(w, w.initial_state(), goal, 200, policy)
        if plain.success:
            assert guided.success  # the BFS fallback keeps its full budget
        if guided.success:
            state = w.initial_state()
            for a in guided.actions:
                out = w.step(state, a)
                assert out.ok
                state = out.state
            assert state == guided.final_state
            assert all((l.atom in w.abstract(state)) == l.positive for l in goal)
        else:
            assert guided.actions == () and guided.final_state == w.initial_state()
    assert Policy.from_json(policy.to_json()) == policy
