from __future__ import annotations

import pytest

from ada.baselines.code_api import MinecraftWorld
from ada.baselines.simulated import (
    BaselineSimulatedBackend,
    CodeErrorRates,
    SubgoalErrorRates,
    make_baseline_llm,
    minecraft_baseline_oracle,
    simulated_llm,
)
from ada.core import And
from ada.core.evaluate import holds
from ada.envs.minecraft import generate_benchmark, vocabulary
from ada.errors import ConfigError
from ada.llm import RequestTag
from ada.prompts.baseline_code import parse_code_completion
from ada.prompts.baseline_subgoals import parse_subgoal_completion, subgoals_from_plan

TASKS = generate_benchmark("mining", seed=21)[:8]
ORACLE = minecraft_baseline_oracle(TASKS)


def _as_and(g):
    return g if isinstance(g, And) else And((g,))


def test_error_free_subgoals_are_the_true_plan_effects():
    be = BaselineSimulatedBackend(ORACLE, subgoal_rates=SubgoalErrorRates.none())
    for t in TASKS:
        ans = be.answer(RequestTag("other", f"subgoals:{t.id}", 0), 0)
        assert ans.errors == () and ans.finish_reason == "stop"
        parsed = parse_subgoal_completion(ans.text)
        truth = subgoals_from_plan(ORACLE.plan(t.id), ORACLE.library)
        assert tuple(_as_and(g) for g in parsed.subgoals) == tuple(_as_and(g) for g in truth)


def test_error_free_code_solves_every_task_in_process():
    be = BaselineSimulatedBackend(ORACLE, code_rates=CodeErrorRates.none())
    for t in TASKS:
        ans = be.answer(RequestTag("other", f"code:{t.id}", 0), 0)
        program = parse_code_completion(ans.text)
        assert ans.errors == () and not program.issues
        world = MinecraftWorld(t.problem)
        exec(program.source, dict(world.functions()))  # our own generated text, trusted here
        sim = world._sim
        assert holds(t.problem.goal, sim.abstract(world.state), sim.objects(world.state), vocabulary().is_subtype)


def test_answers_are_deterministic_and_seeded():
    a = BaselineSimulatedBackend(ORACLE, seed=1)
    b = BaselineSimulatedBackend(ORACLE, seed=1)
    c = BaselineSimulatedBackend(ORACLE, seed=2)
    keys = [RequestTag("other", f"{p}:{t.id}", 0) for t in TASKS for p in ("subgoals", "code")]
    first = [a.answer(tag, k) for tag in keys for k in range(3)]
    assert first == [b.answer(tag, k) for tag in keys for k in range(3)]
    assert first != [c.answer(tag, k) for tag in keys for k in range(3)]


def test_default_rates_inject_every_code_and_subgoal_error_mode_somewhere():
    be = BaselineSimulatedBackend(ORACLE, seed=0,
                                  subgoal_rates=SubgoalErrorRates(**{m: 0.5 for m in SubgoalErrorRates.none().as_dict()}),
                                  code_rates=CodeErrorRates(**{m: 0.5 for m in CodeErrorRates.none().as_dict()}))
    seen_sub, seen_code = set(), set()
    for t in TASKS:
        for k in range(6):
            seen_sub |= set(be.answer(RequestTag("other", f"subgoals:{t.id}", 0), k).errors)
            seen_code |= set(be.answer(RequestTag("other", f"code:{t.id}", 0), k).errors)
    assert seen_sub == set(SubgoalErrorRates.none().as_dict())
    assert seen_code == set(CodeErrorRates.none().as_dict())


def test_rates_are_validated():
    with pytest.raises(ConfigError):
        CodeErrorRates(truncated=1.5)
    with pytest.raises(ConfigError):
        SubgoalErrorRates(coarse=-0.1)


def test_llm_is_labelled_a_test_double_and_delegates_goals():
    llm = simulated_llm(TASKS, seed=0)
    assert llm.simulated and "TEST DOUBLE" in llm.describe()
    sub = llm.complete(llm.request("x", tag=RequestTag("other", f"subgoals:{TASKS[0].id}", 0), n=2))
    assert sub.provenance.simulated and "baseline test double" in sub.provenance.source
    goal = llm.complete(llm.request("x", tag=RequestTag("goal", TASKS[0].id, 0), n=1))
    assert goal.provenance.simulated and "(:goal" in goal.completions[0].text
    bare = BaselineSimulatedBackend(ORACLE)
    with pytest.raises(ConfigError):
        bare.sample(llm.request("x", tag=RequestTag("goal", TASKS[0].id, 0)), 0)


def test_make_baseline_llm_specs():
    llm = make_baseline_llm("simulated:4?rates=none", TASKS)
    assert isinstance(llm.backend, BaselineSimulatedBackend) and llm.backend.seed == 4
    ans = llm.complete(llm.request("x", tag=RequestTag("goal", TASKS[0].id, 0)))
    assert TASKS[0].problem.goal.to_pddl().split()[0] in ans.completions[0].text  # rates=none: the true goal
    other = make_baseline_llm("simulated", TASKS)
    assert other.backend.cache_namespace != llm.backend.cache_namespace
