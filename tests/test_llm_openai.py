"""The OpenAI HTTP backend against local servers: retries, typed errors, secrets, config."""

from __future__ import annotations

import socket

import pytest

from ada.errors import ConfigError, LLMConnectionError, LLMError
from ada.llm import (
    LLM,
    ChatRequest,
    OpenAIBackend,
    OpenAIConfig,
    RequestTag,
    RetryPolicy,
    SimulatedBackend,
    SimulatedServer,
)
from ada.llm.simulated.toy import toy_oracle

FAKE_KEY = "sk-test-SECRET123"


def _req(n=1):
    return ChatRequest.from_prompt("gpt-3.5-turbo-16k", "goal please", tag=RequestTag("goal", "t-stick", 0), n=n)


def _backend(url, attempts=4, sleeps=None, **kw):
    cfg = OpenAIConfig(base_url=url, api_key=FAKE_KEY, send_tag=True,
                       retry=RetryPolicy(max_attempts=attempts, base_s=0.5, cap_s=4.0, jitter=0.0), **kw)
    return OpenAIBackend(cfg, sleep=(sleeps.append if sleeps is not None else (lambda s: None)))


def test_retries_on_429_and_500_then_succeeds():
    sim = SimulatedBackend(toy_oracle(), seed=1)
    sleeps: list[float] = []
    with SimulatedServer(sim, failures=[429, 500, 503]) as srv:
        reply = _backend(srv.base_url, attempts=4, sleeps=sleeps).sample(_req(), 0)
        assert srv.requests_seen == 4
    assert reply.completion == sim.sample(_req(), 0).completion
    assert sleeps == [0.5, 1.0, 2.0]  # exponential backoff, no jitter
    assert reply.provenance.simulated  # the endpoint's label survives HTTP


def test_connection_error_after_last_try_names_endpoint_not_key():
    sleeps: list[float] = []
    with SimulatedServer(SimulatedBackend(toy_oracle()), failures=[500] * 10) as srv:
        url = srv.base_url
        with pytest.raises(LLMConnectionError) as info:
            _backend(url, attempts=3, sleeps=sleeps).sample(_req(), 0)
        assert srv.requests_seen == 3
    msg = str(info.value)
    assert url in msg and "3 attempt" in msg and "HTTP 500" in msg
    assert "SECRET123" not in msg and "SECRET123" not in repr(info.value)
    assert len(sleeps) == 2


def test_unreachable_endpoint_is_a_connection_error():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # nothing listens here now
    with pytest.raises(LLMConnectionError) as info:
        _backend(f"http://127.0.0.1:{port}/v1", attempts=2).sample(_req(), 0)
    assert f"127.0.0.1:{port}" in str(info.value)
    assert "SECRET123" not in str(info.value)


def test_non_retryable_status_fails_at_once():
    with SimulatedServer(SimulatedBackend(toy_oracle()), failures=[401]) as srv:
        with pytest.raises(LLMError) as info:
            _backend(srv.base_url, attempts=5).sample(_req(), 0)
        assert srv.requests_seen == 1
    assert not isinstance(info.value, LLMConnectionError)
    assert "401" in str(info.value)


def test_unknown_task_on_simulated_endpoint_is_http_400_llm_error():
    with SimulatedServer(SimulatedBackend(toy_oracle())) as srv:
        req = ChatRequest.from_prompt("m", "x", tag=RequestTag("goal", "nope", 0))
        with pytest.raises(LLMError, match="400"):
            _backend(srv.base_url).sample(req, 0)


def test_batch_mode_one_call_n_samples():
    sim = SimulatedBackend(toy_oracle(), seed=2)
    with SimulatedServer(sim) as srv:
        llm = LLM(_backend(srv.base_url, sample_mode="batch"))
        resp = llm.complete(_req(n=4))
        assert srv.requests_seen == 1
    assert resp.completions == LLM(sim).complete(_req(n=4)).completions
    assert resp.usage.prompt_tokens > 0 and resp.usage.completion_tokens > 0


def test_per_call_bodies_carry_sample_index():
    be = _backend("http://127.0.0.1:1/v1")
    b0, b3 = be.body(_req(), [0]), be.body(_req(), [3])
    assert b0["seed"] == 0 and b3["seed"] == 3 and b0["n"] == 1
    assert b3["extra_body"]["metadata"] == {"ada_kind": "goal", "ada_key": "t-stick", "ada_iteration": "0", "ada_sample": "3"}
    off = OpenAIBackend(OpenAIConfig(base_url="http://127.0.0.1:1/v1", api_key=FAKE_KEY))
    assert "extra_body" not in off.body(_req(), [0])  # tags are off by default


def test_config_from_env_and_masking(monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", "sk-plain-0000000000")
    monkeypatch.setenv("ADA_OPENAI_API_KEY", FAKE_KEY)
    monkeypatch.setenv("OPENAI_BASE_URL", "http://127.0.0.1:5/v1")
    cfg = OpenAIConfig.from_env()
    assert cfg.api_key == FAKE_KEY  # ADA_ wins
    assert cfg.endpoint == "http://127.0.0.1:5/v1"
    assert "SECRET123" not in repr(cfg)
    be = OpenAIBackend(cfg)
    assert "SECRET123" not in repr(be) and "SECRET123" not in be.describe()
    assert OpenAIConfig.from_env(model="gpt-4").model == "gpt-4"


def test_missing_key_for_remote_endpoint_is_config_error(monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.delenv("ADA_OPENAI_API_KEY", raising=False)
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("ADA_OPENAI_BASE_URL", raising=False)
    with pytest.raises(ConfigError, match="OPENAI_API_KEY"):
        OpenAIBackend(OpenAIConfig.from_env())
    OpenAIBackend(OpenAIConfig(base_url="http://localhost:8000/v1"))  # local: no key needed


def test_retry_policy_jitter_is_deterministic():
    p = RetryPolicy(base_s=1.0, cap_s=100.0, jitter=0.5)
    assert p.delay(2, jitter_key="a") == p.delay(2, jitter_key="a")
    assert 4.0 <= p.delay(2, jitter_key="a") < 6.0
    assert p.delay(0, retry_after=3.0) == 3.0
    assert RetryPolicy(cap_s=2.0).delay(10) == 2.0
