from __future__ import annotations

from ada.baselines import BaselineConfig, SubgoalErrorRates, run_baseline, simulated_llm
from ada.baselines.subgoals import constructed_subgoal_examples, repaired_sequences
from ada.envs.registry import environment_for
from ada.envs.minecraft import generate_benchmark
from ada.llm import LLM
from ada.llm.backend import BaseBackend
from ada.llm.types import Completion, Provenance, SampleReply, Usage

MINING = generate_benchmark("mining", seed=41)[:4]


class Scripted(BaseBackend):
    """Answers kind-``other`` requests with fixed texts per key (a test stub)."""

    name = "scripted"
    keyed_by_tag = True
    cache_namespace = "scripted"

    def __init__(self, answers):
        self.answers = answers

    def sample(self, request, k):
        texts = self.answers.get(request.tag.key, [""])
        text = texts[k % len(texts)]
        return SampleReply(Completion(text, k), Usage(1, 1, True), Provenance("scripted", "test"))


def test_end_to_end_with_the_simulated_model():
    env = environment_for("mining")
    r = run_baseline("subgoals", MINING, env, simulated_llm(MINING, seed=0), BaselineConfig(iterations=2))
    assert r.name == "subgoals" and r.solved_count >= 1
    it0 = r.iterations[0]
    assert it0.summary.llm_calls == 4 * len(MINING)  # n_subgoal_samples per task
    for rec in it0.tasks:
        for a in rec.attempts:
            assert a.success or a.failure in ("subgoal-failed", "hidden-goal-not-reached")
            if a.failure == "subgoal-failed":
                assert a.failed_step is not None and f"subgoal {a.failed_step}" in a.message
    for s in r.solved:
        task = next(t for t in MINING if t.id == s.task_id)
        sim = env.simulator(task)
        out, _ = sim.run(sim.initial_state(), s.actions)
        assert out.ok and sim.goal_satisfied(out.state)


def test_error_free_subgoals_solve_every_task():
    env = environment_for("mining")
    llm = simulated_llm(MINING, subgoal_rates=SubgoalErrorRates.none())
    r = run_baseline("saycan", MINING, env, llm, BaselineConfig(iterations=1, n_subgoal_samples=1))
    assert r.solved_count == len(MINING)


def test_same_seed_same_result():
    env = environment_for("mining")
    a = run_baseline("subgoals", MINING[:2], env, simulated_llm(MINING, seed=3), BaselineConfig(seed=3, iterations=1))
    b = run_baseline("subgoals", MINING[:2], env, simulated_llm(MINING, seed=3), BaselineConfig(seed=3, iterations=1))
    assert a == b


def test_repair_and_failures_are_recorded():
    env = environment_for("mining")
    t = MINING[0]
    text = "(and (holding-thing i1 o1))\n(and (agent-at t2) (invented x))\n<END>"
    seqs, rejections = repaired_sequences([text, "", "no subgoals here"], t, env, 40)
    assert len(seqs) == 1 and seqs[0][0].to_pddl() in ("(agent-at t2)", "(and (agent-at t2))")
    assert any(r.startswith("repair") for r in rejections)
    assert "no-proposal: empty completion" in rejections
    llm = LLM(Scripted({f"subgoals:{t.id}": ["(agent-at t2)\n<END>"]}))
    r = run_baseline("subgoals", [t], env, llm, BaselineConfig(iterations=1, n_subgoal_samples=1))
    rec = r.iterations[0].tasks[0]
    assert not rec.solved and rec.attempts[0].failure == "hidden-goal-not-reached"
    assert r.iterations[0].failures_by_reason == (("hidden-goal-not-reached", 1),)


def test_examples_are_built_from_the_initial_library_only():
    env = environment_for("mining")
    exs = constructed_subgoal_examples(env, BaselineConfig())
    assert len(exs) == 3 and all(e.subgoals and "(agent-at" in e.state for e in exs)
    # every example subgoal speaks only of what an initial-library step makes true
    effects = {e.atom.predicate for op in env.initial_library for e in op.effects if e.positive}
    for e in exs:
        for g in e.subgoals:
            assert {a.predicate for a in g.atoms()} <= effects


def test_published_backend_has_no_subgoal_answers_and_the_run_records_it(shared_data):
    from ada.envs.registry import load_tasks
    from ada.llm import make_llm

    tasks = load_tasks("mining")[3:5]
    llm = make_llm("published:mining?iterations=nearest&on_miss=empty")
    r = run_baseline("subgoals", tasks, environment_for("mining"), llm, BaselineConfig(iterations=1))
    assert r.solved_count == 0
    assert dict(r.iterations[0].summary.goals_rejected_by_reason) == {"no-proposal": 4 * len(tasks)}
    assert r.iterations[0].failures_by_reason == (("no-candidate", len(tasks)),)
