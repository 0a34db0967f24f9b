"""How the baselines ask the LLM (``ada.baselines.results.answered``): per round, one
``LLM.answer_all`` batch where the requests are independent of one another (Low-level Planning Only
and Subgoal Prediction always: their examples are fixed at the round's start; Code Policy with
``max_prompt_skills=0``), else one task at a time — with the default settings a Code Policy prompt
shows the skills the tasks before it in the round added (Voyager's order) — and the same
result and LLM cache at concurrency 1 and 8 against the simulated endpoint (a TEST DOUBLE, answering
out of request order)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import ada.baselines.code_policy as code_policy
import ada.baselines.rounds as rounds
import ada.baselines.subgoals as subgoals
from ada.baselines import BaselineConfig, BaselineSimulatedBackend, make_baseline_llm, run_baseline, simulated_llm
from ada.baselines.results import answered
from ada.baselines.simulated import minecraft_baseline_oracle
from ada.envs.registry import environment_for, oracle_for
from ada.envs.minecraft import generate_benchmark
from ada.llm import LLM, RequestTag, SimulatedBackend
from ada.llm.cache import SqliteCache
from ada.llm.simulated.server import SimulatedServer

MINING = generate_benchmark("mining", seed=41)[:4]
ENV = environment_for("mining")
PREFIX = {"lowlevel-only": "", "subgoals": "subgoals:", "code-policy": "code:"}


class Counting(LLM):
    """The LLM facade, keeping every ``answer_all`` batch's keys and the requests' messages
    (``complete`` is a one-request ``answer_all`` too)."""

    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self.batches: list[tuple[str, ...]] = []
        self.prompts: list[str] = []

    def answer_all(self, requests, **kw):
        requests = tuple(requests)
        self.batches.append(tuple(r.tag.key for r in requests))
        self.prompts.extend("\n".join(m.content for m in r.messages) for r in requests)
        return super().answer_all(requests, **kw)


def _counting() -> Counting:
    return Counting(simulated_llm(MINING, seed=0).backend)


def _by_round(llm: Counting, result) -> list[list[tuple[str, ...]]]:
    """The batches asked, split by round (every round asks one request per task it tried)."""
    out, batches = [], iter(llm.batches)
    for it in result.iterations:
        got: list[tuple[str, ...]] = []
        while sum(len(b) for b in got) < len(it.tasks):
            got.append(next(batches))
        out.append(got)
    assert next(batches, None) is None
    return out


def _keys(name: str, it) -> tuple[str, ...]:
    return tuple(PREFIX[name] + t.task_id for t in it.tasks)


# ----------------------------------------------------------------------------- the helper


def _request_for(llm: LLM, skip: str):
    return lambda t: None if t.id == skip else llm.request("x", tag=RequestTag("other", "subgoals:" + t.id, 0))


def test_answered_in_one_batch_in_task_order_skipping_tasks_without_a_request():
    llm = _counting()
    got = list(answered(llm, MINING, _request_for(llm, MINING[1].id), batch=True))
    assert [t.id for t, _ in got] == [t.id for t in MINING]
    assert got[1][1] is None and all(a is not None for i, (_, a) in enumerate(got) if i != 1)
    assert llm.batches == [tuple("subgoals:" + t.id for t in MINING if t.id != MINING[1].id)]
    one_at_a_time = _counting()
    lazy = list(answered(one_at_a_time, MINING, _request_for(one_at_a_time, MINING[1].id), batch=False))
    assert one_at_a_time.batches == [("subgoals:" + t.id,) for t in MINING if t.id != MINING[1].id]
    assert [a and a.completions for _, a in lazy] == [a and a.completions for _, a in got]


def test_answered_one_at_a_time_builds_a_request_only_after_the_task_before_is_done():
    llm = _counting()
    seen: list[tuple[str, int]] = []
    done: list[str] = []

    def request_for(t):
        seen.append((t.id, len(done)))  # how many tasks the loop body had finished by then
        return llm.request("x", tag=RequestTag("other", "code:" + t.id, 0))

    for t, _ in answered(llm, MINING, request_for, batch=False):
        done.append(t.id)
    assert seen == [(t.id, i) for i, t in enumerate(MINING)]


# ----------------------------------------------------------------------------- the baselines


def test_lowlevel_only_asks_one_batch_per_round():
    llm = _counting()
    r = run_baseline("lowlevel-only", MINING, ENV, llm, BaselineConfig(iterations=2, goal_supervision=0.0))
    assert [b for b in _by_round(llm, r)] == [[_keys("lowlevel-only", it)] for it in r.iterations]


@pytest.mark.parametrize("name,independent", [("subgoals", {}), ("subgoals", {"n_solved_examples": 0}),
                                              ("code-policy", {"max_prompt_skills": 0})])
def test_independent_requests_are_one_batch_per_round_and_give_the_one_at_a_time_result(
        name, independent, monkeypatch):
    config = BaselineConfig(iterations=2, **independent)
    llm = _counting()
    batched = run_baseline(name, MINING, ENV, llm, config)
    assert _by_round(llm, batched) == [[_keys(name, it)] for it in batched.iterations]

    def one_at_a_time(llm_, tasks, request_for, *, batch):
        return answered(llm_, tasks, request_for, batch=False)

    monkeypatch.setattr(rounds, "answered", one_at_a_time)  # the baselines' one loop (ada.baselines.rounds)
    seq = _counting()
    sequential = run_baseline(name, MINING, ENV, seq, config)
    assert all(len(b) == 1 for b in seq.batches) and seq.prompts == llm.prompts
    assert sequential.to_dict() == batched.to_dict()


def _at_round_start(llm: LLM, name: str, task, config: BaselineConfig) -> str:
    """The request ``task`` would get in round 0 from the state at the round's start (nothing solved,
    no skill), as a batch built then would ask it."""
    if name == "subgoals":
        req = subgoals.subgoal_request(llm, task, ENV, subgoals.constructed_subgoal_examples(ENV, config), (), config, 0)
    else:
        api = code_policy.world_spec_for(ENV.simulator(task)).api
        req = code_policy.code_request(llm, task, ENV, code_policy.api_doc(api), {},
                                       code_policy.constructed_code_examples(ENV, config, api), config, 0)
    return "\n".join(m.content for m in req.messages)


def test_subgoal_prompts_show_the_earlier_rounds_solved_tasks_only():
    """Subgoal Prediction's examples are fixed at the round's start (its documented design, as Ada's
    decomposition prompt): in round 0 no solved sequence is shown, however many tasks the round
    solves first; in round 1 a sequence solved in round 0 may be."""
    config = BaselineConfig(iterations=2, goal_supervision=0.0)
    llm = _counting()
    r = run_baseline("subgoals", MINING, ENV, llm, config)
    assert r.iterations[0].tasks[0].solved
    round0 = llm.prompts[:len(llm.batches[0])]
    assert all(p == _at_round_start(llm, "subgoals", t, config) for p, t in zip(round0, MINING))
    if len(r.iterations) > 1:  # something left for round 1: its prompts may show round 0's sequences
        solved0 = [s.output for s in r.solved if s.iteration == 0]
        later = llm.prompts[len(llm.batches[0]):]
        assert any(seq.splitlines()[-1].strip() in p for p in later for seq in solved0)


@pytest.mark.parametrize("name", ["code-policy"])
def test_with_the_default_settings_a_prompt_shows_what_earlier_tasks_of_the_round_produced(name):
    """Why Code Policy asks one task at a time by default: once the round's first task is solved, the
    next task's prompt shows its skills (Voyager's order), so a batch built at the round's start
    would ask other prompts (other cache keys and tokens; with a real model, other answers)."""
    config = BaselineConfig(iterations=1)
    llm = _counting()
    r = run_baseline(name, MINING, ENV, llm, config)
    assert llm.batches == [(PREFIX[name] + t.id,) for t in MINING]
    assert r.iterations[0].tasks[0].solved
    assert llm.prompts[0] == _at_round_start(llm, name, MINING[0], config)
    assert llm.prompts[1] != _at_round_start(llm, name, MINING[1], config)
    first = r.solved[0]
    shown = first.output if name == "subgoals" else next(s for s in r.skills if s.task_id == first.task_id).source
    assert shown.splitlines()[-1].strip() in llm.prompts[1]


# ----------------------------------------------------------------------------- concurrency 1 vs 8


@pytest.fixture(scope="module")
def endpoint():
    """The simulated model's OpenAI-compatible endpoint (a TEST DOUBLE) answering the baselines'
    requests, with jitter so that answers arrive out of request order."""
    inner = SimulatedBackend(oracle_for("mining", MINING, True), seed=0)
    backend = BaselineSimulatedBackend(minecraft_baseline_oracle(MINING), inner, seed=0)
    with SimulatedServer(backend, latency_s=0.05, jitter_s=0.03, seed=1) as srv:
        yield srv


@pytest.fixture(autouse=True)
def _no_key(monkeypatch):  # the endpoint is local: no key is needed, none is sent
    for name in ("OPENAI_API_KEY", "ADA_OPENAI_API_KEY"):
        monkeypatch.delenv(name, raising=False)


def _run(endpoint, name: str, config: BaselineConfig, concurrency: int, d: Path) -> tuple[bytes, bytes, int, int]:
    """(the result's JSON, the canonical LLM cache file, the most calls one batch asked, the most
    calls the endpoint had in flight)."""
    endpoint.reset_counters()
    llm = make_baseline_llm(endpoint.spec(), MINING, concurrency=concurrency, cache=SqliteCache(d / "llm-cache.sqlite"))
    largest = [0]
    llm.on_answers = lambda answered_, calls, tokens: largest.__setitem__(0, max(largest[0], calls))
    try:
        r = run_baseline(name, MINING, ENV, llm, config)
        llm.cache.canonicalize()
    finally:
        llm.close()
    return (json.dumps(r.to_dict(), sort_keys=True).encode(), (d / "llm-cache.sqlite").read_bytes(), largest[0],
            endpoint.max_in_flight)


@pytest.mark.parametrize("name,settings", [
    ("lowlevel-only", {}),
    ("subgoals", {}),
    ("subgoals", {"n_solved_examples": 0}),
    ("code-policy", {}),
    ("code-policy", {"max_prompt_skills": 0}),
])
def test_concurrency_1_and_8_give_the_same_result_and_cache(endpoint, tmp_path, name, settings):
    config = BaselineConfig(iterations=1, goal_supervision=0.0, **settings)  # (rounds: tested above)
    result1, cache1, batch1, in_flight1 = _run(endpoint, name, config, 1, tmp_path / "c1")
    result8, cache8, batch8, in_flight8 = _run(endpoint, name, config, 8, tmp_path / "c8")
    assert result1 == result8 and cache1 == cache8
    # per-call sampling: a request's 4 samples are 4 calls; a round's batch up to 4 tasks x 4 samples
    # (train_1 and train_2 have the same goal prompt: content-keyed, it is asked once — 12)
    assert batch1 == batch8 and (batch8 > 4 if name != "code-policy" or settings else batch8 == 4)
    assert in_flight1 == 1 and in_flight8 <= min(8, batch8)
