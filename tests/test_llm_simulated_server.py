"""The simulated endpoint as a realistic server: seeded latency, 429 + Retry-After, dropped
connections, n ignored or refused, a context limit, counters (no timing assertions)."""

from __future__ import annotations

import httpx
import pytest

from ada.errors import ConfigError
from ada.llm import ServerBehaviour, SimulatedBackend, SimulatedServer
from ada.llm.simulated.behaviour import request_id
from ada.llm.simulated.toy import toy_oracle


def _body(key="t-stick", sample=0, n=1, **extra):
    return {"model": "m", "messages": [{"role": "user", "content": f"goal of {key}"}], "n": n, "seed": sample,
            "metadata": {"ada_kind": "goal", "ada_key": key, "ada_iteration": "0", "ada_sample": str(sample)}, **extra}


def _post(srv, body):
    return httpx.post(srv.base_url + "/chat/completions", json=body, timeout=10)


def test_fates_are_seeded_and_bounded():
    b = ServerBehaviour(latency_s=0.3, jitter_s=0.1, rate_limited=0.1, dropped=0.05, seed=7)
    fates = [b.fate(f"goal:t{i}@0#0", 0, 0) for i in range(2000)]
    assert fates == [b.fate(f"goal:t{i}@0#0", 0, 0) for i in range(2000)]  # same seed, same fates
    answers = [f.latency_s for f in fates if f.action == "answer"]
    assert all(0.2 <= s <= 0.4 for s in answers) and max(answers) > 0.38 and min(answers) < 0.22
    share429 = sum(f.action == "429" for f in fates) / len(fates)
    share_drop = sum(f.action == "drop" for f in fates) / len(fates)
    assert 0.06 < share429 < 0.14 and 0.02 < share_drop < 0.08
    assert all(b.fate(f"goal:t{i}@0#0", 1, 1).action == "answer" for i in range(200))  # one failure per request
    assert ServerBehaviour(seed=8).fate("x", 0, 0) == ServerBehaviour(seed=8).fate("x", 0, 0)
    with pytest.raises(ConfigError):
        ServerBehaviour(n_mode="sometimes")


def test_request_ids():
    assert request_id(_body("t-wood", 2)) == "goal:t-wood@0#2"
    assert request_id(_body("t-wood", 2, n=4)) == "goal:t-wood@0#2x4"
    assert request_id({"model": "m", "messages": []}).startswith("untagged:")


def test_429_carries_retry_after_and_counters_count():
    with SimulatedServer(SimulatedBackend(toy_oracle()), rate_limited=1.0, retry_after_s=2.5) as srv:
        first = _post(srv, _body())
        second = _post(srv, _body())  # failures_per_request=1: the retry is answered
        assert first.status_code == 429 and first.headers["retry-after"] == "2.5"
        assert second.status_code == 200
        assert srv.requests_seen == 2 and srv.requests_by_key["goal:t-stick@0#0"] == 2
        assert srv.answers_by_key["goal:t-stick@0#0"] == 1 and srv.statuses == {429: 1, 200: 1}
        srv.reset_counters()
        assert srv.requests_seen == 0 and not srv.statuses


def test_dropped_connection_is_a_hang_up():
    with SimulatedServer(SimulatedBackend(toy_oracle()), dropped=1.0) as srv:
        with pytest.raises(httpx.RemoteProtocolError):
            _post(srv, _body())
        assert _post(srv, _body()).status_code == 200
        assert srv.statuses["dropped"] == 1


def test_n_modes():
    sim = SimulatedBackend(toy_oracle(), seed=1)
    with SimulatedServer(sim) as ok, SimulatedServer(sim, n_mode="ignore") as ig, \
            SimulatedServer(sim, n_mode="reject", n_reject_status=500) as rj:
        assert len(_post(ok, _body(n=3)).json()["choices"]) == 3
        assert len(_post(ig, _body(n=3)).json()["choices"]) == 1
        r = _post(rj, _body(n=3))
        assert r.status_code == 500 and "Only one completion choice" in r.json()["error"]["message"]
        assert _post(rj, _body(n=1)).status_code == 200


def test_context_limit_answers_400_like_vllm():
    with SimulatedServer(SimulatedBackend(toy_oracle()), context_tokens=50) as srv:
        r = _post(srv, _body(max_tokens=100))
        assert r.status_code == 400 and "maximum context length is 50 tokens" in r.json()["error"]["message"]


def test_latency_is_served_and_in_flight_is_observed():
    with SimulatedServer(SimulatedBackend(toy_oracle()), latency_s=0.02) as srv:
        assert _post(srv, _body()).status_code == 200
        assert srv.max_in_flight == 1 and srv.in_flight == 0


def test_behaviour_and_fields_are_exclusive():
    with pytest.raises(TypeError):
        SimulatedServer(SimulatedBackend(toy_oracle()), behaviour=ServerBehaviour(), latency_s=1)
