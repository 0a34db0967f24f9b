from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from ada.baselines.search import achieve, goal_test, search_formula
from ada.core import And, Atom, Exists, Not, Or, Param
from ada.core.evaluate import holds
from ada.envs.minecraft import MinecraftSimulator, generate_benchmark, vocabulary
from ada.lowlevel import bfs_subgoal

VOCAB = vocabulary()
TASKS = generate_benchmark("crafting", seed=11)[:3]


def _random_states(task, rng, n=25, depth=6):
    sim = MinecraftSimulator(task.problem, check_station=False)
    out = [sim.initial_state()]
    for _ in range(n):
        s = sim.initial_state()
        for _ in range(rng.randrange(depth)):
            acts = sim.actions(s)
            s = sim.step(s, acts[rng.randrange(len(acts))]).state
        out.append(s)
    return sim, out


def _goals(task):
    types = sorted({a.args[1] for a in task.problem.init if a.predicate == "object-of-type"})
    i, o = Param("?i", "inventory"), Param("?o", "object")
    for t in types[:6]:
        body = And((Atom("inventory-holding", ("?i", "?o")), Atom("object-of-type", ("?o", t))))
        yield Exists((i,), Exists((o,), body))
        yield Exists((i, o), And((body, Not(Atom("inventory-empty", ("i1",))))))
        yield Exists((o,), And((Atom("object-of-type", ("?o", t)), Not(Atom("object-at", ("?o", "t1"))))))
    yield Exists((Param("?x", "object"),), Not(Atom("object-at", ("?x", "t1"))))
    yield Or((Atom("agent-at", ("t2",)), Atom("agent-at", ("t3",))))
    yield And((Atom("agent-at", ("t1",)),))


@settings(max_examples=6, deadline=None)
@given(st.integers(0, 10_000))
def test_goal_test_agrees_with_holds(seed):
    rng = random.Random(seed)
    task = TASKS[seed % len(TASKS)]
    sim, states = _random_states(task, rng)
    for g in _goals(task):
        test = goal_test(g, VOCAB)
        for s in states:
            atoms, objects = sim.abstract(s), sim.objects(s)
            assert test(atoms, objects) == holds(g, atoms, objects, VOCAB.is_subtype), g.to_pddl()


def test_formula_search_matches_bfs_on_ground_goals():
    tasks = generate_benchmark("mining", seed=5)
    easy = next(t for t in tasks if "potato" in t.language.lower() or "sugar" in t.language.lower())
    hard = next(t for t in tasks if "iron" in t.language.lower())
    outcomes = set()
    for task, budget in ((easy, 300), (hard, 40)):
        sim = MinecraftSimulator(task.problem)
        s0 = sim.initial_state()
        a = search_formula(sim, s0, task.problem.goal, budget, VOCAB)
        b = bfs_subgoal(sim, s0, task.problem.goal, budget)
        assert (a.success, a.actions, a.nodes_expanded, a.reason) == (b.success, b.actions, b.nodes_expanded, b.reason)
        outcomes.add(a.success)
    assert outcomes == {True, False}


def test_disjunctive_goal_search_stops_at_the_first_disjunct_the_shared_bfs_reaches():
    """search_formula runs the same BFS as bfs_subgoal: for (or A B) it stops where the first of the
    two ground searches stops, with that search's plan and expansion count."""
    task = generate_benchmark("mining", seed=5)[0]
    sim = MinecraftSimulator(task.problem)
    s0 = sim.initial_state()
    placed = sorted((a for a in task.problem.init if a.predicate == "object-at"), key=lambda a: a.to_pddl())
    ground = [task.problem.goal, Atom("agent-at", ("t5",))] + [Not(a) for a in placed[:4]]
    checked = 0
    for i, x in enumerate(ground):
        for y in ground[i + 1:]:
            rx, ry = bfs_subgoal(sim, s0, x, 300), bfs_subgoal(sim, s0, y, 300)
            r = search_formula(sim, s0, Or((x, y)), 300, VOCAB)
            if not (rx.success and ry.success) or rx.nodes_expanded == ry.nodes_expanded:
                continue
            first = rx if rx.nodes_expanded < ry.nodes_expanded else ry
            assert (r.success, r.actions, r.nodes_expanded, r.final_state) == (
                True, first.actions, first.nodes_expanded, first.final_state)
            checked += 1
    assert checked >= 3


def test_existential_goal_is_one_search_with_one_budget():
    task = generate_benchmark("crafting", seed=2)[0]
    sim = MinecraftSimulator(task.problem, check_station=False)
    product = task.problem.goal  # ground (inventory-holding iN oM) (object-of-type oM X)
    atoms = [a for a in product.args] if isinstance(product, And) else [product]
    ptype = next(a.args[1] for a in atoms if a.predicate == "object-of-type")
    ex = Exists((Param("?i", "inventory"), Param("?o", "object")),
                And((Atom("inventory-holding", ("?i", "?o")), Atom("object-of-type", ("?o", ptype)))))
    r, _ = achieve(sim, sim.initial_state(), ex, 200, vocabulary=VOCAB)
    assert r.nodes_expanded <= 200
    if r.success:
        ok, final, _ = _run(sim, r.actions)
        assert ok and holds(ex, sim.abstract(final), sim.objects(final), VOCAB.is_subtype)


def _run(sim, actions):
    from ada.lowlevel import simulate

    return simulate(sim, sim.initial_state(), actions)
