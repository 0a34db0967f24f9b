"""The cost propagation (``ada.planning.lifted.propagation``): the compiled loop gives what the
reference gives, step by step, and both give ``h_add``."""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ada.planning.lifted.propagation import INF, CompiledGraph, PythonGraph, compiled_available


def random_graph(rng: random.Random):
    """An AND/OR graph in the heuristic's encoding: nodes ``0..n_atoms-1`` are atoms (OR), the
    rest AND or OR at random, edges anywhere (cycles included), weights 0-3 (long chains make
    costs above the compiled queue's initial 64 buckets); and a state over the atoms."""
    n_atoms = rng.randint(1, 8)
    n = n_atoms + rng.randint(0, 40)
    is_and = [False] * n_atoms + [rng.random() < 0.6 for _ in range(n - n_atoms)]
    children: list[set[int]] = [set() for _ in range(n)]
    for v in range(n_atoms, n):
        for _ in range(rng.choice([0, 1, 1, 2, 2, 3])):
            children[v].add(rng.randrange(n))
        children[v].discard(v)
    for v in range(n_atoms):  # atoms have achievers sometimes
        if rng.random() < 0.5 and n > n_atoms:
            children[v].add(rng.randrange(n_atoms, n))
    if rng.random() < 0.3:  # a long weighted chain
        prev = rng.randrange(n_atoms)
        for _ in range(rng.randint(10, 40)):
            is_and.append(True)
            children.append({prev})
            prev = len(children) - 1
        n = len(children)
    weight = [0 if not a else rng.choice([0, 1, 1, 3]) for a in is_and]
    parents: list[list[int]] = [[] for _ in range(n)]
    for p, cs in enumerate(children):
        for c in sorted(cs):
            parents[c].append(p)
    n_children = [len(cs) if is_and[v] else 0 for v, cs in enumerate(children)]
    sources = [v for v in range(n) if is_and[v] and not children[v]]
    state = rng.getrandbits(n_atoms)
    return parents, is_and, n_children, weight, sources, state, children


def brute_force_h_add(n, is_and, children, weight, state):
    """``h_add`` by iteration from infinity: an atom of the state costs 0, an OR node its
    cheapest child, an AND node the sum of its children plus its weight."""
    cost = [0 if (state >> v) & 1 else INF for v in range(n)]
    changed = True
    while changed:
        changed = False
        for v in range(n):
            if cost[v] == 0 and not is_and[v]:
                continue
            if is_and[v]:
                c = sum(cost[u] for u in children[v]) + weight[v]
            else:
                c = min((cost[u] for u in children[v]), default=INF)
            if c < cost[v]:
                cost[v] = c
                changed = True
    return cost


needs_compiled = pytest.mark.skipif(not compiled_available(), reason="numba is not importable (or ADA_JIT=0)")


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_reference_propagation_computes_h_add(seed):
    rng = random.Random(seed)
    parents, is_and, n_children, weight, sources, state, children = random_graph(rng)
    n = len(parents)
    p = PythonGraph(parents, is_and, n_children, weight, sources).start(state)
    p.run(-1)
    assert p.known == INF
    assert p.cost == brute_force_h_add(n, is_and, children, weight, state)
    for v in range(n):  # an OR node's best supporter is a child as cheap as it
        if not is_and[v] and p.cost[v] not in (0, INF):
            assert p.best[v] in children[v] and p.cost[p.best[v]] == p.cost[v]


@needs_compiled
@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_compiled_propagation_is_the_reference_step_by_step(seed):
    """Stopped at a goal, then resumed bucket by bucket: the same costs, best supporters (ties
    included) and ``known`` after every step."""
    rng = random.Random(seed)
    *graph, state, _ = random_graph(rng)
    goal = rng.randrange(len(graph[0]))
    ref = PythonGraph(*graph).start(state)
    jit = CompiledGraph(*graph).start(state)
    ref.run(goal)
    jit.run(goal)
    while True:
        assert list(jit.cost) == ref.cost
        assert list(jit.best) == ref.best
        assert jit.known == ref.known
        more = ref.advance()
        assert jit.advance() == more
        if not more:
            break


def test_compiled_propagation_grows_its_bucket_queue():
    # costs up to 200 (the queue starts with 64 buckets)
    n = 201
    parents = [[i + 1] for i in range(n - 1)] + [[]]
    is_and = [False] + [True] * (n - 1)
    weight = [0] + [1] * (n - 1)
    n_children = [0] + [1] * (n - 1)
    if not compiled_available():
        pytest.skip("numba is not importable (or ADA_JIT=0)")
    jit = CompiledGraph(parents, is_and, n_children, weight, []).start(1)
    jit.run(n - 1)  # stops where the goal (cost 200) pops
    assert jit.known == 199
    assert list(jit.cost) == [float(i) for i in range(n)]
    assert jit.advance() and jit.known == INF  # bucket 200 was the last
    assert not jit.advance()


def test_the_adaptive_graph_switches_after_its_work_and_gives_the_same_values(monkeypatch):
    import ada.planning.lifted.propagation as prop

    if not compiled_available():
        pytest.skip("numba is not importable (or ADA_JIT=0)")
    rng = random.Random(5)
    *graph, state, _ = random_graph(rng)
    monkeypatch.setattr(prop, "kernels_loaded", lambda: False)
    monkeypatch.setattr(prop, "SWITCH_WORK", 3 * len(graph[0]))
    ref = PythonGraph(*graph)

    def kinds(calls: int, evaluations: int) -> list[bool]:
        """Per evaluation, compiled or not, over ``calls`` graphs (one per planner call) of
        ``evaluations`` starts each, from a fresh process's count; values checked against the reference."""
        monkeypatch.setattr(prop, "_reference_work", [0])
        out = []
        for _ in range(calls):
            g = prop.AdaptiveGraph(*graph)
            for _ in range(evaluations):
                p, r = g.start(state), ref.start(state)
                out.append(g.compiled)
                p.run(-1)
                r.run(-1)
                assert list(p.cost) == r.cost and list(p.best) == r.best
        return out

    assert kinds(1, 6) == [False, False, False, True, True, True]
    # the work is the process's: two calls' graphs of two evaluations each switch in the second
    assert kinds(2, 2) == [False, False, False, True]
    monkeypatch.setattr(prop, "kernels_loaded", lambda: True)
    assert prop.AdaptiveGraph(*graph).compiled  # a process that loaded them uses them at once


def test_a_short_plan_never_loads_numba(tmp_path):
    # issue #35 item 3: ada plan on a Mining task paid half a second for numba it did not need
    import subprocess
    import sys

    from ada.envs.minecraft import generate_benchmark

    task = generate_benchmark("mining", seed=7)[0]
    from ada.core.domain import Domain
    from ada.envs.minecraft import ground_truth_library, vocabulary

    (tmp_path / "d.pddl").write_text(Domain(vocabulary(), ground_truth_library(True)).to_pddl())
    (tmp_path / "p.pddl").write_text(task.problem.to_pddl())
    code = ("import sys; sys.argv = ['ada', 'plan', sys.argv[1], sys.argv[2], '--planner', 'lifted']\n"
            "from ada.__main__ import main\n"
            "try:\n    main()\nexcept SystemExit:\n    pass\n"
            "print('numba loaded:', 'numba' in sys.modules)")
    r = subprocess.run([sys.executable, "-c", code, str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")],
                       capture_output=True, text=True, timeout=300)
    assert "plan valid" in r.stdout and "numba loaded: False" in r.stdout, r.stdout + r.stderr
