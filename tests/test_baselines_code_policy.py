from __future__ import annotations

import random

import pytest

from ada.baselines import BaselineConfig, CodeErrorRates, SandboxLimits, run_baseline, simulated_llm
from ada.baselines.simulated import code_answer, minecraft_baseline_oracle
from ada.core.work import NON_REPRODUCIBLE
from ada.envs.registry import environment_for
from ada.envs.minecraft import generate_benchmark
from ada.llm import LLM
from ada.llm.backend import BaseBackend
from ada.llm.types import Completion, Provenance, SampleReply, Usage

MINING = generate_benchmark("mining", seed=51)[:6]
LIMITS = SandboxLimits(max_actions=200)


class Scripted(BaseBackend):
    name = "scripted"
    keyed_by_tag = True
    cache_namespace = "scripted"

    def __init__(self, answers):
        self.answers = answers

    def sample(self, request, k):
        texts = self.answers.get(request.tag.key, [""])
        return SampleReply(Completion(texts[k % len(texts)], k), Usage(1, 1, True), Provenance("scripted", "test"))


def _true_program(task):
    oracle = minecraft_baseline_oracle([task])
    return code_answer(oracle, task.id, CodeErrorRates.none(), random.Random(0)).text


def test_misbehaving_programs_are_recorded_and_the_run_goes_on():
    env = environment_for("mining")
    bad = {
        MINING[0].id: ("step-limit", "```python\ndef spin():\n    while True:\n        pass\n\nspin()\n```"),
        MINING[1].id: ("memory", "a = []\nwhile True:\n    a.append([0] * 100000)\n"),
        MINING[2].id: ("forbidden-import", "import os\nos.system('echo hi')\n"),
        MINING[3].id: ("forbidden-call", "print(open('/etc/passwd').read())\n"),
        MINING[4].id: ("forbidden-import", "import subprocess\nsubprocess.run(['ls'])\n"),
    }
    answers = {f"code:{tid}": [text] for tid, (_, text) in bad.items()}
    answers[f"code:{MINING[5].id}"] = [_true_program(MINING[5])]
    llm = LLM(Scripted(answers))
    r = run_baseline("code-policy", MINING, env, llm, BaselineConfig(iterations=1, n_code_samples=1, limits=LIMITS))
    recs = {rec.task_id: rec for rec in r.iterations[0].tasks}
    assert set(recs) == {t.id for t in MINING}
    for tid, (kind, _) in bad.items():
        assert not recs[tid].solved and recs[tid].attempts[0].failure == kind, recs[tid].attempts[0]
    assert recs[MINING[0].id].attempts[0].message.startswith("step-limit")
    assert recs[MINING[5].id].solved and r.solved_ids == {MINING[5].id}
    assert {s.name for s in r.skills} >= {"go_to"} and r.iterations[0].summary.library_size == len(r.skills)
    assert "spin" not in {s.name for s in r.skills}
    # the looping skill was called and did not return (the step budget stopped it): not kept
    assert dict(r.iterations[0].summary.rejected_by_reason).get("raised") == 1


def test_a_program_stopped_by_a_safety_net_is_non_reproducible_not_failed():
    """The same solving program followed by an endless loop: stopped by the step budget it is judged on
    its trace (solved); stopped by the CPU clock it is never judged, and none of its skills is kept."""
    env = environment_for("mining")
    t = MINING[5]
    text = _true_program(t).replace("\n```\n<END>", "\nwhile True:\n    pass\n```\n<END>")
    assert text.count("while True") == 1
    llm = LLM(Scripted({f"code:{t.id}": [text]}))
    counted = run_baseline("code-policy", [t], env, llm, BaselineConfig(iterations=1, n_code_samples=1, limits=LIMITS))
    rec = counted.iterations[0].tasks[0]
    assert rec.solved and rec.attempts[0].success and counted.skills
    assert rec.attempts[0].message.startswith("solved, then step-limit")
    net = SandboxLimits(max_actions=200, max_steps=10**12, cpu_seconds=1)
    clocked = run_baseline("code-policy", [t], env, llm, BaselineConfig(iterations=1, n_code_samples=1, limits=net))
    rec = clocked.iterations[0].tasks[0]
    assert not rec.solved and rec.attempts[0].failure == f"{NON_REPRODUCIBLE}: cpu-timeout", rec.attempts[0]
    assert rec.attempts[0].message.startswith(NON_REPRODUCIBLE) and rec.attempts[0].plan  # the cut trace, for reading
    assert clocked.skills == ()
    assert dict(clocked.iterations[0].summary.rejected_by_reason) == {f"program-{NON_REPRODUCIBLE}": len(counted.skills)}
    assert dict(clocked.iterations[0].failures_by_reason) == {f"{NON_REPRODUCIBLE}: cpu-timeout": 1}
    # the limits identify the run
    assert dict(clocked.config)["limits"]["cpu_seconds"] == 1 and dict(counted.config)["limits"]["max_steps"] == LIMITS.max_steps


def test_end_to_end_with_the_simulated_model_keeps_verified_skills():
    env = environment_for("mining")
    r = run_baseline("code-policy", MINING[:4], env, simulated_llm(MINING, seed=0),
                     BaselineConfig(iterations=2, limits=LIMITS))
    assert r.solved_count >= 2
    it0 = r.iterations[0].summary
    assert it0.n_candidates >= len(it0.accepted) > 0
    assert r.iterations[-1].summary.library_size == len(r.skills) > 0
    for s in r.solved:
        task = next(t for t in MINING if t.id == s.task_id)
        sim = env.simulator(task)
        out, _ = sim.run(sim.initial_state(), s.actions)
        assert out.ok and sim.goal_satisfied(out.state)
    for skill in r.skills:
        assert skill.source.startswith(f"def {skill.name}(")


def test_later_prompts_show_the_library():
    env = environment_for("mining")
    seen = []

    class Recorder(Scripted):
        def sample(self, request, k):
            seen.append(request.messages[0].content)
            return super().sample(request, k)

    answers = {f"code:{t.id}": [_true_program(t)] for t in MINING[:2]}
    run_baseline("code-policy", MINING[:2], env, LLM(Recorder(answers)),
                 BaselineConfig(iterations=1, n_code_samples=1, limits=LIMITS))
    assert "Skill library: (empty)" in seen[0]
    assert "def go_to(obj):" in seen[1] and "verified skills" in seen[1]


def test_keep_rule_solved_keeps_only_skills_of_solved_programs():
    env = environment_for("mining")
    t = MINING[0]
    wrong = "def wander():\n    \"\"\"Move somewhere.\"\"\"\n    move_to(tiles()[-1])\n\nwander()\n"
    llm = LLM(Scripted({f"code:{t.id}": [wrong]}))
    ran = run_baseline("code-policy", [t], env, llm, BaselineConfig(iterations=1, n_code_samples=1, limits=LIMITS))
    assert [s.name for s in ran.skills] == ["wander"]
    strict = run_baseline("code-policy", [t], env, llm, BaselineConfig(iterations=1, n_code_samples=1, limits=LIMITS,
                                                                      keep_rule="solved"))
    assert strict.skills == () and dict(strict.iterations[0].summary.rejected_by_reason) == {"task-not-solved": 1}


def test_same_seed_same_result():
    env = environment_for("mining")
    cfg = BaselineConfig(iterations=1, seed=2, limits=LIMITS, n_code_samples=2)
    a = run_baseline("code-policy", MINING[:3], env, simulated_llm(MINING, seed=2), cfg)
    b = run_baseline("voyager", MINING[:3], env, simulated_llm(MINING, seed=2), cfg)
    assert a == b


def test_unknown_baseline_name():
    from ada.errors import ConfigError

    with pytest.raises(ConfigError):
        run_baseline("nope", MINING, environment_for("mining"), LLM(Scripted({})))
