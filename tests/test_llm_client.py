"""LLM.answer_all against the simulated endpoint behaving like a real server: the same responses,
cache bytes and accounting at any concurrency; quirks, 429s, budgets and failures mid-batch."""

from __future__ import annotations

import dataclasses
import logging
import re

import pytest

from ada.errors import BudgetExceeded, LLMConnectionError, LLMError
from ada.llm import (
    LLM,
    Budget,
    ChatRequest,
    ContextLengthExceeded,
    OpenAIBackend,
    RequestTag,
    RetryPolicy,
    SimulatedBackend,
    SimulatedServer,
    SqliteCache,
)
from ada.llm.simulated.toy import toy_oracle

MODEL = "gpt-3.5-turbo-16k"
TASKS = ("t-stick", "t-wood", "t-potato")


@pytest.fixture(autouse=True)
def _quiet_retries():
    logging.getLogger("ada.llm.openai").setLevel(logging.ERROR)
    yield
    logging.getLogger("ada.llm.openai").setLevel(logging.NOTSET)


def _reqs(iterations=4, n=2, kind="goal", max_tokens=None):
    return [
        ChatRequest.from_prompt(MODEL, f"Translate the goal of {t} (round {i})", tag=RequestTag(kind, t, i), n=n,
                                max_tokens=max_tokens)
        for i in range(iterations) for t in TASKS
    ]


def _backend(srv, sleeps=None, attempts=5, **cfg):
    return OpenAIBackend(
        srv.openai_config(retry=RetryPolicy(max_attempts=attempts, base_s=0.01, cap_s=1.0, jitter=0.0), **cfg),
        sleep=(sleeps.append if sleeps is not None else (lambda s: None)),
    )


def _records(llm):
    return [dataclasses.replace(r, latency_s=0.0) for r in llm.accountant.records]


def _run(srv, tmp_path, name, reqs, concurrency, **cfg):
    path = tmp_path / f"{name}.sqlite"
    llm = LLM(_backend(srv, **cfg), cache=SqliteCache(path), concurrency=concurrency)
    out = llm.answer_all(reqs)
    llm.close()
    return out, path.read_bytes(), _records(llm), llm.usage()


def _rows(path):
    import sqlite3

    with sqlite3.connect(path) as con:
        return con.execute("SELECT * FROM completions ORDER BY rowid").fetchall()


def _texts(responses):
    return [r.texts for r in responses]


def _same(a, b):
    for x, y in zip(a, b, strict=True):
        assert (x.request_key, x.completions, x.usage, x.provenance, x.sample_provenance) == \
               (y.request_key, y.completions, y.usage, y.provenance, y.sample_provenance)


def test_concurrency_1_8_32_identical_responses_cache_bytes_and_accounting(tmp_path):
    sim = SimulatedBackend(toy_oracle(), seed=3)
    reqs = _reqs()
    runs = {}
    with SimulatedServer(sim, latency_s=0.01, jitter_s=0.005) as srv:
        for c in (1, 8, 32):
            srv.reset_counters()
            runs[c] = _run(srv, tmp_path, f"c{c}", reqs, c)
            assert srv.max_in_flight <= c
            assert srv.requests_seen == sum(r.n for r in reqs)  # one call per sample, nothing twice
    (r1, cache1, rec1, sum1) = runs[1]
    for c in (8, 32):
        rc, cachec, recc, sumc = runs[c]
        _same(r1, rc)
        assert cachec == cache1  # the sqlite file, byte for byte
        assert recc == rec1 and sumc == sum1  # records in request order, then sample index
    assert _texts(r1) == _texts(LLM(sim).complete(r) for r in reqs)  # the HTTP path adds nothing
    assert [r.sample for r in rec1[:4]] == [0, 1, 0, 1] and rec1[0].key == "t-stick" and rec1[2].key == "t-wood"


def test_answer_all_equals_complete_one_by_one(tmp_path):
    sim = SimulatedBackend(toy_oracle(), seed=4)
    reqs = _reqs(iterations=2, n=3)
    with SimulatedServer(sim) as srv:
        one = LLM(_backend(srv), cache=SqliteCache(tmp_path / "a.sqlite"), concurrency=1)
        singly = [one.complete(r) for r in reqs]
        one.close()
        many = LLM(_backend(srv), cache=SqliteCache(tmp_path / "b.sqlite"), concurrency=8)
        batch = many.answer_all(reqs)
        many.close()
    _same(singly, batch)
    # same rows (the files differ only in sqlite's change counter: one transaction per batch)
    assert _rows(tmp_path / "a.sqlite") == _rows(tmp_path / "b.sqlite")
    assert _records(one) == _records(many)


def test_cache_hits_never_go_to_the_network(tmp_path):
    sim = SimulatedBackend(toy_oracle(), seed=5)
    reqs = _reqs(iterations=2)
    with SimulatedServer(sim) as srv:
        first = LLM(_backend(srv), cache=SqliteCache(tmp_path / "c.sqlite"), concurrency=8)
        a = first.answer_all(reqs)
        first.close()
        srv.reset_counters()
        more = [dataclasses.replace(r, n=3) for r in reqs]  # sample 2 of each is new
        second = LLM(_backend(srv), cache=SqliteCache(tmp_path / "c.sqlite"), concurrency=8)
        b = second.answer_all(more)
        assert srv.requests_seen == len(reqs)
        assert all(k.endswith("#2") for k in srv.requests_by_key)
    assert [x.completions for x in a] == [y.completions[:2] for y in b]
    assert all(p.cached for y in b for p in y.sample_provenance[:2]) and not any(y.sample_provenance[2].cached for y in b)
    s = second.usage()
    assert s.calls == 3 * len(reqs) and s.cached_calls == 2 * len(reqs)


def test_a_request_repeated_in_a_batch_is_sent_once(tmp_path):
    reqs = _reqs(iterations=1, n=2)
    with SimulatedServer(SimulatedBackend(toy_oracle(), seed=6)) as srv:
        llm = LLM(_backend(srv), concurrency=8)
        out = llm.answer_all(reqs + reqs[:1])
        assert srv.requests_seen == 2 * len(reqs)
    assert out[-1].completions == out[0].completions and out[-1].provenance.cached
    assert llm.usage().calls == 2 * len(reqs) + 2 and llm.usage().cached_calls == 2


@pytest.mark.parametrize("n_mode", ["reject", "ignore"])
def test_servers_refusing_n_give_the_same_results(tmp_path, n_mode):
    sim = SimulatedBackend(toy_oracle(), seed=7)
    reqs = _reqs(iterations=2, n=3)
    with SimulatedServer(sim) as ok_srv:
        ref = LLM(_backend(ok_srv, sample_mode="batch"), concurrency=8).answer_all(reqs)
        assert ok_srv.requests_seen == len(reqs)  # n=3 in one call each
    with SimulatedServer(sim, n_mode=n_mode) as srv:
        be = _backend(srv, sample_mode="batch")
        out = LLM(be, concurrency=8).answer_all(reqs)
        assert be.n_unsupported and not be.batches  # remembered: one sample per call from now on
        srv.reset_counters()
        LLM(be, concurrency=8).answer_all(_reqs(iterations=1, n=2, kind="decompose"))
        assert srv.statuses.get(400, 0) == 0 and all(not re.search(r"x\d+$", k) for k in srv.requests_by_key)
    assert _texts(out) == _texts(ref) == _texts(LLM(sim).complete(r) for r in reqs)


def test_ten_percent_429_same_results_retry_after_honoured_and_every_call_accounted(tmp_path):
    sim = SimulatedBackend(toy_oracle(), seed=8)
    reqs = _reqs(iterations=5)
    with SimulatedServer(sim) as clean:
        ref = _run(clean, tmp_path, "ref", reqs, 8)
    sleeps: list[float] = []
    with SimulatedServer(sim, rate_limited=0.1, retry_after_s=0.25, seed=1) as srv:
        out = _run(srv, tmp_path, "429", reqs, 8, sleeps=sleeps)
        n429, n200 = srv.statuses[429], srv.statuses[200]
    samples = sum(r.n for r in reqs)
    assert n429 > 0 and n200 == samples and srv.requests_seen == samples + n429
    assert sleeps == [0.25] * n429  # Retry-After, not the exponential schedule
    _same(ref[0], out[0])
    assert out[1] == ref[1] and out[2] == ref[2]  # cache bytes and records
    assert out[3].calls == samples and out[3].cached_calls == 0


def test_dropped_connections_are_retried_to_the_same_answers(tmp_path):
    sim = SimulatedBackend(toy_oracle(), seed=9)
    reqs = _reqs(iterations=3)
    with SimulatedServer(sim, dropped=0.3, seed=2) as srv:
        out = LLM(_backend(srv), concurrency=8).answer_all(reqs)
        assert srv.statuses["dropped"] > 0
    assert _texts(out) == _texts(LLM(sim).complete(r) for r in reqs)


def test_budget_is_enforced_across_concurrent_calls(tmp_path):
    sim = SimulatedBackend(toy_oracle(), seed=10)
    reqs = _reqs(iterations=10, n=1, max_tokens=300)
    limit = 3000
    with SimulatedServer(sim, latency_s=0.01) as srv:
        llm = LLM(_backend(srv), cache=SqliteCache(tmp_path / "c.sqlite"), budget=Budget(max_tokens=limit), concurrency=8)
        with pytest.raises(BudgetExceeded, match="stopping before the call") as info:
            llm.answer_all(reqs)
        answered = srv.statuses[200]
    s = llm.usage()
    assert 0 < answered < len(reqs)
    assert s.prompt_tokens + s.completion_tokens <= limit  # never over the limit
    assert s.calls == answered  # every call that reached the server is accounted, none refused was sent
    assert "batch of 30 requests" in str(info.value)
    kept = [r for r in reqs if llm.cache.get(llm._key(r, 0)) is not None]
    assert len(kept) == answered  # ... and kept


def test_failure_mid_batch_keeps_the_other_answers_and_a_rerun_asks_nothing_twice(tmp_path):
    sim = SimulatedBackend(toy_oracle(), seed=11)
    good = _reqs(iterations=4, n=2)
    bad = ChatRequest.from_prompt(MODEL, "Translate the goal of nope", tag=RequestTag("goal", "nope", 0), n=2)
    batch = good[:5] + [bad] + good[5:]
    cache_path = tmp_path / "run" / "llm_cache.sqlite"
    with SimulatedServer(sim, latency_s=0.005) as srv:
        llm = LLM(_backend(srv), cache=SqliteCache(cache_path), concurrency=4)
        with pytest.raises(LLMError) as info:
            llm.answer_all(batch)
        llm.close()
        err = info.value
        assert not isinstance(err, LLMConnectionError)  # HTTP 400: failed at once, with its own type
        assert "goal:nope@iter0" in str(err) and "batch of 13 requests" in str(err) and "kept in the cache" in str(err)
        assert err.request_tag == bad.tag and err.sample == 0
        first_answers = dict(srv.answers_by_key)
        assert first_answers and (tmp_path / "run" / "llm_cache.sqlite.pending.jsonl").exists()

        # "resume": the failing request fixed; nothing answered before is asked again
        again = LLM(_backend(srv), cache=SqliteCache(cache_path), concurrency=4)
        out = again.answer_all(good)
        again.close()
        assert all(n == 1 for n in srv.answers_by_key.values())
        assert set(srv.answers_by_key) >= set(first_answers)
    assert not (tmp_path / "run" / "llm_cache.sqlite.pending.jsonl").exists()  # all committed
    assert _texts(out) == _texts(LLM(sim).complete(r) for r in good)
    with SimulatedServer(sim) as srv:  # the resumed cache is the uninterrupted run's, byte for byte
        _, straight, _, _ = _run(srv, tmp_path, "straight", good, 1)
    assert cache_path.read_bytes() == straight


def test_context_length_error_is_typed_and_names_prompt_size_and_model():
    reqs = _reqs(iterations=1, n=1, max_tokens=200)
    long = ChatRequest.from_prompt(MODEL, "y" * 4000, tag=RequestTag("goal", "t-wood", 0), max_tokens=200)
    with SimulatedServer(SimulatedBackend(toy_oracle(), seed=12), context_tokens=1000) as srv:
        with pytest.raises(ContextLengthExceeded) as info:
            LLM(_backend(srv), concurrency=4).answer_all(reqs + [long])
        assert srv.statuses[400] == 1  # not retried
    e = info.value
    assert e.model == MODEL and e.prompt_tokens == 1004 and e.max_tokens == 200
    assert "~1004 tokens" in str(e) and MODEL in str(e) and "goal:t-wood@iter0" in str(e)
    assert "maximum context length is 1000" in e.server_message


def test_timeouts_are_retried_then_fail_the_step_with_a_connection_error():
    req = _reqs(iterations=1, n=1)[0]
    with SimulatedServer(SimulatedBackend(toy_oracle()), latency_s=0.5) as srv:
        llm = LLM(_backend(srv, attempts=2, timeout_s=0.05))
        with pytest.raises(LLMConnectionError, match=r"2 attempt.*timeout 0.05s") as info:
            llm.complete(req)
    assert "goal:t-stick@iter0" in str(info.value)


def test_in_process_backends_are_answered_sequentially():
    llm = LLM(SimulatedBackend(toy_oracle()), concurrency=32)
    assert llm.effective_concurrency() == 1
    out = llm.answer_all(_reqs(iterations=2))
    assert _texts(out) == _texts(LLM(SimulatedBackend(toy_oracle())).complete(r) for r in _reqs(iterations=2))
    assert llm.answer_all([]) == ()


def test_a_killed_process_loses_no_answer_it_received(tmp_path):
    """SIGKILL a concurrent batch in a child process; the resumed batch re-asks nothing the child had
    received (its journal), and ends with the uninterrupted run's cache file."""
    import json
    import os
    import signal
    import subprocess
    import sys
    import time

    sim = SimulatedBackend(toy_oracle(), seed=13)
    reqs = _reqs(iterations=10, n=1)  # 30 requests
    cache_path = tmp_path / "llm_cache.sqlite"
    journal = tmp_path / "llm_cache.sqlite.pending.jsonl"
    script = f"""
import logging; logging.disable(logging.CRITICAL)
from ada.llm import ChatRequest, RequestTag, make_llm
TASKS = {TASKS!r}
reqs = [ChatRequest.from_prompt({MODEL!r}, f"Translate the goal of {{t}} (round {{i}})", tag=RequestTag("goal", t, i), n=1)
        for i in range(10) for t in TASKS]
llm = make_llm(SPEC, cache={str(cache_path)!r}, concurrency=2)
llm.answer_all(reqs)
"""
    with SimulatedServer(sim, latency_s=0.05) as srv:
        child = subprocess.Popen([sys.executable, "-c", script.replace("SPEC", repr(srv.spec()))])
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and child.poll() is None:
            if journal.exists() and len(journal.read_text().splitlines()) >= 3:
                break
            time.sleep(0.01)
        if child.poll() is None:
            os.kill(child.pid, signal.SIGKILL)
        child.wait()
        received = set()
        if journal.exists():
            for line in journal.read_text().splitlines():
                try:
                    row = json.loads(line)["row"]
                except ValueError:
                    continue
                received.add(f"{row[4]}:{row[5]}@{row[6]}#{row[2]}")
        srv.reset_counters()
        resumed = LLM(_backend(srv), cache=SqliteCache(cache_path), concurrency=8)
        out = resumed.answer_all(reqs)
        resumed.close()
        assert not (received & set(srv.requests_by_key))  # nothing received before the kill is asked again
    assert not journal.exists()
    assert _texts(out) == _texts(LLM(sim).complete(r) for r in reqs)
    with SimulatedServer(sim) as srv:
        _, straight, _, _ = _run(srv, tmp_path, "straight", reqs, 1)
    assert cache_path.read_bytes() == straight


def test_progress_within_a_batch_reports_each_answer_and_cache_hits_report_nothing(tmp_path):
    sim = SimulatedBackend(toy_oracle(), seed=6)
    reqs = _reqs(iterations=1, n=2)  # 3 requests x 2 samples = 6 backend calls (per-sample addressing)
    seen: list[tuple[int, int, int]] = []
    with SimulatedServer(sim) as srv:
        llm = LLM(_backend(srv), cache=SqliteCache(tmp_path / "p.sqlite"), concurrency=4)
        llm.on_answers = lambda *a: seen.append(a)
        out = llm.answer_all(reqs)
        assert seen[0] == (0, 6, 0) and [d for d, _, _ in seen] == list(range(7))
        assert seen[-1][2] == sum(r.usage.completion_tokens for r in out) > 0
        seen.clear()
        llm.answer_all(reqs)  # every answer from the cache: no call, no progress
        assert seen == []
        llm.close()
