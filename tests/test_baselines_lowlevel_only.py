from __future__ import annotations

import pytest

from ada.baselines import BaselineConfig, run_baseline, simulated_llm
from ada.baselines.goals import repaired_goals
from ada.envs.registry import environment_for, load_tasks
from ada.llm import RequestTag, make_llm
from ada.learner.config import AdaConfig
from ada.steps.goals import repaired_goals as ada_repaired_goals
from ada.envs.minecraft import generate_benchmark

MINING = generate_benchmark("mining", seed=31)[:5]


def test_end_to_end_with_the_simulated_model():
    env = environment_for("mining")
    r = run_baseline("lowlevel-only", MINING, env, simulated_llm(MINING, seed=0), BaselineConfig(iterations=2))
    assert r.name == "lowlevel-only" and r.n_tasks == 5 and 1 <= r.solved_count <= 5
    first = r.iterations[0]
    assert first.summary.n_tasks == 5 and first.summary.llm_calls >= 4  # one goal request per unsupervised task
    for rec in first.tasks:
        assert rec.solved == any(a.success for a in rec.attempts)
        for a in rec.attempts:
            assert a.goal in rec.goals
            assert a.success or a.failure in ("subgoal-failed", "hidden-goal-not-reached")
    for s in r.solved:  # the recorded actions reach the hidden goal in a fresh simulator
        task = next(t for t in MINING if t.id == s.task_id)
        sim = env.simulator(task)
        out, _ = sim.run(sim.initial_state(), s.actions)
        assert out.ok and sim.goal_satisfied(out.state)


def test_budget_bounds_the_search():
    env = environment_for("mining")
    r = run_baseline("lowlevel-only", MINING, env, simulated_llm(MINING), BaselineConfig(iterations=1, budget=3,
                                                                                       use_policy=False))
    for rec in r.iterations[0].tasks:
        for a in rec.attempts:
            assert a.nodes_expanded <= 3
    big = run_baseline("lowlevel-only", MINING, env, simulated_llm(MINING), BaselineConfig(iterations=1,
                                                                                         use_policy=False))
    assert big.solved_count >= r.solved_count


def test_same_seed_same_result():
    env = environment_for("mining")
    a = run_baseline("llm+p", MINING[:3], env, simulated_llm(MINING, seed=5), BaselineConfig(seed=5))
    b = run_baseline("lowlevel-only", MINING[:3], env, simulated_llm(MINING, seed=5), BaselineConfig(seed=5))
    assert a == b


@pytest.fixture(scope="module")
def mining_published(shared_data):
    tasks = load_tasks("mining")
    return tasks, make_llm("published:mining?iterations=nearest&on_miss=empty")


def test_published_goals_replay_as_for_ada(mining_published):
    from ada.runs.replay import replay_setting

    tasks, llm = mining_published
    rs = replay_setting("mining", tasks)
    env = environment_for("mining")
    picked = tasks[3:9]
    r = run_baseline("lowlevel-only", picked, env, llm, rs.config)  # an AdaConfig is accepted
    ada_cfg = AdaConfig(n_goals=4)
    for rec in r.iterations[0].tasks:
        task = next(t for t in picked if t.id == rec.task_id)
        resp = llm.complete(llm.request("x", tag=RequestTag("goal", task.id, 0), n=4))
        ada_goals, _ = ada_repaired_goals([c.text for c in resp.completions], task, env, ada_cfg.n_goals)
        assert rec.goals == tuple(g.to_pddl() for g in ada_goals)
        assert rec.goals == tuple(g.to_pddl() for g in repaired_goals([c.text for c in resp.completions], task, env, 4)[0])
    assert r.solved_count >= 1
    again = run_baseline("lowlevel-only", picked, env, llm, rs.config)
    assert again == r


def test_published_crafting_goals_with_existential_goals(shared_data):
    from ada.runs.replay import replay_setting

    tasks = load_tasks("crafting-exists")
    rs = replay_setting("crafting", tasks)
    env = environment_for("crafting-exists", check_station=rs.check_station)
    llm = make_llm(rs.llm_spec)
    picked = [t for t in tasks if "paper" in t.language.lower()][:2]
    r = run_baseline("lowlevel-only", picked, env, llm, BaselineConfig.from_ada(rs.config, iterations=1))
    goals = [g for rec in r.iterations[0].tasks for g in rec.goals]
    assert goals and all(g.startswith("(exists") for g in goals)
    assert r.solved_count == 2  # paper: two moves, a pick-up and a craft from the sugar cane on the map


@pytest.mark.slow
def test_all_published_mining_tasks_with_a_right_two_action_goal_are_solved(mining_published):
    """Plain BFS, budget 1000: every task whose published candidates include the hidden goal and
    whose resource needs no tool (move, mine: two actions) must be solved."""
    from ada.envs.minecraft.rules import MINING_RULES
    from ada.runs.replay import replay_setting

    tasks, llm = mining_published
    rs = replay_setting("mining", tasks)
    cfg = BaselineConfig.from_ada(rs.config, iterations=1, use_policy=False)
    r = run_baseline("lowlevel-only", tasks, environment_for("mining"), llm, cfg)
    no_tool = {rule.product for rule in MINING_RULES if rule.tool is None}
    must = set()
    for rec in r.iterations[0].tasks:
        task = next(t for t in tasks if t.id == rec.task_id)
        product = next(a.args[1] for a in task.problem.goal.atoms() if a.predicate == "object-of-type")
        if product in no_tool and task.problem.goal.to_pddl() in rec.goals:
            must.add(task.id)
    assert len(must) >= 25
    assert must <= r.solved_ids
    assert r.solved_count >= len(must)


def test_goals_are_asked_as_one_batch_per_round_with_the_same_result():
    # issue #31 item 5 / #30: the baseline asked one request at a time, so --llm-concurrency did nothing
    env = environment_for("mining")
    tasks = MINING[:6]
    one_by_one = simulated_llm(MINING, seed=3)
    batched = simulated_llm(MINING, seed=3)
    calls: list[int] = []
    real = batched.answer_all
    batched.answer_all = lambda reqs, **k: (calls.append(len(reqs)), real(reqs, **k))[1]  # type: ignore[method-assign]
    b = run_baseline("lowlevel-only", tasks, env, batched, BaselineConfig(iterations=2, seed=3))
    assert calls and calls[0] >= 2 and len(calls) == len(b.iterations)  # one batch per round
    # the result is what answering each request on its own gives
    single = one_by_one.answer_all
    one_by_one.answer_all = lambda reqs, **k: tuple(x for r in reqs for x in single([r], **k))  # type: ignore[method-assign]
    a = run_baseline("lowlevel-only", tasks, env, one_by_one, BaselineConfig(iterations=2, seed=3))
    assert a == b
