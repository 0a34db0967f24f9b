"""vcrpy cassettes recorded through the real HTTP path (openai client -> simulated endpoint)."""

from __future__ import annotations

import dataclasses

import httpx2
import pytest

from ada.errors import DataNotFound, ReplayMiss, ReplayMismatch
from ada.llm import LLM, ChatMessage, ChatRequest, RequestTag, SimulatedBackend, SimulatedServer
from ada.llm.cassettes.vcr import VcrBackend
from ada.llm.simulated.toy import toy_oracle

FAKE_KEY = "sk-test-SECRET123"


def _requests():
    reqs = [
        ChatRequest.from_prompt("gpt-3.5-turbo-16k", f"Translate the goal of {key}", tag=RequestTag("goal", key, 0), n=3)
        for key in ("t-stick", "t-wood")
    ]
    reqs.append(ChatRequest(
        "gpt-3.5-turbo-16k",
        (ChatMessage("system", "You write PDDL."), ChatMessage("user", "Define craft-stick")),
        tag=RequestTag("operator", "craft-stick", 0), n=2, stop=("<END>",), max_tokens=600,
    ))
    reqs.append(ChatRequest.from_prompt("gpt-3.5-turbo-16k", "Plan t-wood", tag=RequestTag("decompose", "t-wood", 1), n=2))
    return reqs


@pytest.fixture()
def recorded(tmp_path, monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.delenv("ADA_OPENAI_API_KEY", raising=False)
    path = tmp_path / "cassettes" / "sim.yaml"
    sim = SimulatedBackend(toy_oracle(), seed=3)
    server = SimulatedServer(sim).start()
    try:
        llm = LLM(VcrBackend(path, "record", base_url=server.base_url, api_key=FAKE_KEY, send_tag=True))
        responses = [llm.complete(r) for r in _requests()]
        seen = server.requests_seen
    finally:
        server.stop()
    return path, responses, sim, seen


def test_record_then_replay_byte_identical_with_server_stopped(recorded):
    path, responses, sim, seen = recorded
    assert seen == sum(r.n for r in _requests())  # one HTTP call per sample
    assert path.exists()
    replay = LLM(VcrBackend(path))  # strict replay, no key, no server
    for req, original in zip(_requests(), responses):
        again = replay.complete(req)
        assert again.texts == original.texts
        assert all(a.encode() == b.encode() for a, b in zip(again.texts, original.texts))
        assert again.completions == original.completions
        assert again.usage == original.usage
        # ... and equal to the in-process simulated model: the HTTP path adds nothing
        assert again.completions == LLM(sim).complete(req).completions
        assert again.provenance.simulated and again.provenance.backend == "simulated"
    # sample k on its own replays too
    assert replay.sample(_requests()[0], 2) == responses[0].completions[2]


def test_replay_ignores_host_and_port(recorded):
    path, responses, _, _ = recorded
    elsewhere = LLM(VcrBackend(path, base_url="http://10.255.255.1:9/v1"))
    assert elsewhere.complete(_requests()[0]).texts == responses[0].texts


def test_changed_prompt_in_strict_replay_names_the_call(recorded):
    path, _, _, _ = recorded
    replay = LLM(VcrBackend(path))
    changed = dataclasses.replace(
        _requests()[0], messages=(ChatMessage("user", "Translate the goal of t-stick, please"),)
    )
    with pytest.raises(ReplayMismatch) as info:
        replay.sample(changed, 1)
    msg = str(info.value)
    assert "kind=goal key=t-stick iteration=0 sample=1" in msg  # the call
    assert "closest recorded: kind=goal key=t-stick iteration=0 sample=1" in msg  # the nearest one
    assert "please" in msg  # the first difference
    assert isinstance(info.value, ReplayMiss)
    # a sample index never recorded is a miss too (not another sample's answer)
    with pytest.raises(ReplayMiss):
        replay.sample(_requests()[0], 7)


def test_api_key_never_written(recorded):
    path, _, _, _ = recorded
    data = path.read_bytes()
    assert b"SECRET123" not in data
    assert FAKE_KEY.encode() not in data
    assert b"authorization" not in data.lower()
    assert b"bearer" not in data.lower()
    assert b"x-stainless" not in data


def test_key_in_body_is_scrubbed(tmp_path, monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    path = tmp_path / "leak.json"
    with SimulatedServer(SimulatedBackend(toy_oracle(), seed=0)) as srv:
        be = VcrBackend(path, "record", base_url=srv.base_url, api_key=FAKE_KEY, send_tag=True)
        req = ChatRequest.from_prompt("m", f"my key is {FAKE_KEY}", tag=RequestTag("goal", "t-stick", 0))
        LLM(be).sample(req, 0)
    assert b"SECRET123" not in path.read_bytes()
    assert b"<REDACTED>" in path.read_bytes()
    # the scrubbed request still replays (the same scrubbing is applied before matching)
    assert LLM(VcrBackend(path, api_key=FAKE_KEY)).sample(req, 0).text


def test_vcr_intercepts_the_openai_clients_http_library(recorded):
    """The openai client uses httpx2 here; vcrpy must patch it (else replay would hit the network)."""
    import openai._base_client as base_client
    import vcr

    assert "httpx2" in base_client.__dict__ or hasattr(base_client, "httpx2")
    original = httpx2.HTTPTransport.handle_request
    with vcr.VCR(record_mode="none").use_cassette(str(recorded[0])):
        assert httpx2.HTTPTransport.handle_request is not original
    assert httpx2.HTTPTransport.handle_request is original


def test_new_episodes_appends_and_replays(tmp_path, monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    path = tmp_path / "ep.yaml"
    sim = SimulatedBackend(toy_oracle(), seed=4)
    r1, r2 = _requests()[:2]
    with SimulatedServer(sim) as srv:
        LLM(VcrBackend(path, "record", base_url=srv.base_url, send_tag=True)).complete(r1)
        n_first = srv.requests_seen
        LLM(VcrBackend(path, "new_episodes", base_url=srv.base_url, send_tag=True)).complete(
            dataclasses.replace(r1, n=4)
        )
        assert srv.requests_seen == n_first + 1  # only sample 3 was new
        LLM(VcrBackend(path, "new_episodes", base_url=srv.base_url)).complete(r2)  # send_tag auto-detected
    replay = LLM(VcrBackend(path))
    assert replay.complete(r2).texts == LLM(sim).complete(r2).texts
    assert replay.complete(dataclasses.replace(r1, n=4)).texts == LLM(sim).complete(dataclasses.replace(r1, n=4)).texts


def test_record_mode_starts_afresh(tmp_path, monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    path = tmp_path / "fresh.yaml"
    r1, r2 = _requests()[:2]
    with SimulatedServer(SimulatedBackend(toy_oracle(), seed=4)) as srv:
        LLM(VcrBackend(path, "record", base_url=srv.base_url, send_tag=True)).sample(r1, 0)
        LLM(VcrBackend(path, "record", base_url=srv.base_url, send_tag=True)).sample(r2, 0)
    replay = LLM(VcrBackend(path))
    replay.sample(r2, 0)
    with pytest.raises(ReplayMiss):
        replay.sample(r1, 0)


def test_missing_cassette_for_replay():
    with pytest.raises(DataNotFound):
        VcrBackend("/nonexistent/cassette.yaml")


def test_probe_request_replays_first_recorded(recorded):
    be = VcrBackend(recorded[0])
    req, k = be.probe_request()
    assert req.tag == RequestTag("goal", "t-stick", 0) and k == 0
    assert LLM(be).sample(req, k) == recorded[1][0].completions[0]


def test_failed_responses_are_not_recorded(tmp_path, monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    from ada.llm import RetryPolicy

    path = tmp_path / "flaky.yaml"
    sim = SimulatedBackend(toy_oracle(), seed=5)
    req = _requests()[0]
    with SimulatedServer(sim, failures=[429, 500]) as srv:
        be = VcrBackend(path, "record", base_url=srv.base_url, send_tag=True,
                             retry=RetryPolicy(max_attempts=3, base_s=0.0, jitter=0.0), sleep=lambda s: None)
        recorded = LLM(be).sample(req, 0)
        assert srv.requests_seen == 3
    import yaml

    statuses = [i["response"]["status"]["code"] for i in yaml.safe_load(path.read_text())["interactions"]]
    assert statuses == [200]  # the 429 and the 500 were not stored
    assert LLM(VcrBackend(path)).sample(req, 0) == recorded == LLM(sim).sample(req, 0)


def test_spec_helpers_of_the_simulated_server(monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    from ada.llm import OpenAIBackend, make_llm

    sim = SimulatedBackend(toy_oracle(), seed=5)
    req = _requests()[1]
    with SimulatedServer(sim) as srv:
        assert LLM(OpenAIBackend(srv.openai_config())).complete(req).completions == LLM(sim).complete(req).completions
        assert make_llm(srv.spec()).complete(req).completions == LLM(sim).complete(req).completions
