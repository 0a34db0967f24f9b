"""Record once (make_llm(..., record=PATH)), replay forever (cassette:PATH): offline, strict,
deterministic bytes, secrets scrubbed."""

from __future__ import annotations

import dataclasses
import json
import logging
import socket

import pytest

from ada.errors import ConfigError, ReplayMiss, ReplayMismatch
from ada.llm import (
    LLM,
    ChatMessage,
    ChatRequest,
    RequestTag,
    SimulatedBackend,
    SimulatedServer,
    CassetteBackend,
    is_ada_cassette,
    make_llm,
    read_cassette,
)
from ada.llm.simulated.toy import toy_oracle

MODEL = "gpt-3.5-turbo-16k"
FAKE_KEY = "sk-test-SECRET1234567890"


@pytest.fixture(autouse=True)
def _env(monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.delenv("ADA_OPENAI_API_KEY", raising=False)
    logging.getLogger("ada.llm.openai").setLevel(logging.ERROR)
    yield
    logging.getLogger("ada.llm.openai").setLevel(logging.NOTSET)


def _reqs():
    reqs = [ChatRequest.from_prompt(MODEL, f"Translate the goal of {t}", tag=RequestTag("goal", t, 0), n=3)
            for t in ("t-stick", "t-wood", "t-potato")]
    reqs.append(ChatRequest(MODEL, (ChatMessage("system", "You write PDDL."), ChatMessage("user", "Define craft-stick")),
                            tag=RequestTag("operator", "craft-stick", 0), n=2, stop=("<END>",), max_tokens=600))
    reqs.append(ChatRequest.from_prompt(MODEL, "Plan t-wood", tag=RequestTag("decompose", "t-wood", 1), n=2))
    return reqs


def _block_network(monkeypatch):
    def refuse(*a, **k):
        raise OSError("network blocked by the test")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)


def _record(tmp_path, name, concurrency=8, **server):
    sim = SimulatedBackend(toy_oracle(), seed=3)
    tape = tmp_path / f"{name}.json"
    with SimulatedServer(sim, latency_s=0.005, **server) as srv:
        llm = make_llm(srv.spec(), cache=tmp_path / f"{name}.sqlite", concurrency=concurrency,
                       record=tape, record_mode="fresh", api_key=FAKE_KEY)
        out = llm.answer_all(_reqs())
        llm.close()
    return tape, out, sim


def test_record_then_replay_with_the_network_blocked(tmp_path, monkeypatch):
    tape, recorded, sim = _record(tmp_path, "rec")
    assert is_ada_cassette(tape) and len(read_cassette(tape).answers) == sum(r.n for r in _reqs())
    _block_network(monkeypatch)
    llm = make_llm(f"cassette:{tape}", cache=tmp_path / "replay.sqlite", concurrency=8)
    assert isinstance(llm.backend, CassetteBackend) and llm.simulated  # recorded from the simulated endpoint
    replayed = llm.answer_all(_reqs())
    assert llm.sample(_reqs()[0], 2) == recorded[0].completions[2]
    llm.close()
    for a, b in zip(recorded, replayed, strict=True):
        assert (a.completions, a.usage, a.provenance, a.sample_provenance) == \
               (b.completions, b.usage, b.provenance, b.sample_provenance)
    # the replayed run's cache is the recorded run's, byte for byte (same keys, usage, provenance)
    assert (tmp_path / "replay.sqlite").read_bytes() == (tmp_path / "rec.sqlite").read_bytes()
    assert [r.texts for r in replayed] == [LLM(sim).complete(r).texts for r in _reqs()]


def test_cassette_bytes_do_not_depend_on_concurrency_or_429s(tmp_path):
    one, _, _ = _record(tmp_path, "c1", concurrency=1)
    many, _, _ = _record(tmp_path, "c8", concurrency=8, rate_limited=0.3, retry_after_s=0, seed=4)
    assert one.read_bytes() == many.read_bytes()
    json.loads(one.read_text())  # valid JSON


def test_secrets_are_scrubbed_from_the_cassette_file(tmp_path, monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", "sk-envkey-ABCDEFGH12345678")
    sim = SimulatedBackend(toy_oracle(), seed=0)
    tape = tmp_path / "leak.json"
    leaky = ChatRequest.from_prompt(
        MODEL, f"my key is {FAKE_KEY}, the env one sk-envkey-ABCDEFGH12345678, another sk-proj-abcdefgh12345678 "
               "and Authorization: Bearer abcdefghijklmnop; a desk-lamp-thing stays",
        tag=RequestTag("goal", "t-stick", 0))
    with SimulatedServer(sim) as srv:
        llm = make_llm(f"openai:{MODEL}@{srv.base_url}?send_tag=1", record=tape, record_mode="fresh", api_key=FAKE_KEY)
        llm.complete(leaky)
        llm.close()
        port = srv.base_url.split(":")[2].split("/")[0]
    text = tape.read_text()
    for secret in ("SECRET1234567890", "ABCDEFGH12345678", "abcdefgh12345678", "abcdefghijklmnop"):
        assert secret not in text
    low = text.lower()
    assert "authorization\":" not in low and "api-key" not in low and "x-stainless" not in low
    assert port not in text and "127.0.0.1" not in text  # host and port are not stored
    assert "<REDACTED>" in text and "desk-lamp-thing" in text
    # the scrubbed prompt still replays: answers are found by the original request's key
    assert LLM(CassetteBackend(tape)).complete(leaky).texts == LLM(sim).complete(leaky).texts


def test_a_changed_prompt_is_an_error_naming_the_request(tmp_path):
    tape, _, _ = _record(tmp_path, "rec")
    replay = LLM(CassetteBackend(tape))
    changed = dataclasses.replace(_reqs()[0], messages=(ChatMessage("user", "Translate the goal of t-stick, please"),))
    with pytest.raises(ReplayMismatch) as info:
        replay.sample(changed, 1)
    msg = str(info.value)
    assert "kind=goal key=t-stick iteration=0 sample=1" in msg
    assert "closest recorded: kind=goal key=t-stick iteration=0" in msg and "please" in msg
    with pytest.raises(ReplayMiss, match=r"holds samples \[0, 1, 2\]"):
        replay.sample(_reqs()[0], 7)  # a sample index never recorded is a miss, not another's answer
    other = ChatRequest.from_prompt(MODEL, "Plan t-wood now", tag=None)
    with pytest.raises(ReplayMismatch, match="closest recorded: kind=decompose key=t-wood"):
        replay.sample(other, 0)


def test_append_mode_keeps_what_a_resumed_run_does_not_ask_again(tmp_path):
    sim = SimulatedBackend(toy_oracle(), seed=5)
    tape = tmp_path / "t.json"
    first, rest = _reqs()[:2], _reqs()[2:]
    with SimulatedServer(sim) as srv:
        a = make_llm(srv.spec(), record=tape, record_mode="fresh")
        a.answer_all(first)
        a.close()
        b = make_llm(srv.spec(), record=tape, record_mode="append")
        b.answer_all(rest)
        b.close()
        whole = tmp_path / "whole.json"
        c = make_llm(srv.spec(), record=whole, record_mode="fresh")
        c.answer_all(_reqs())
        c.close()
    assert tape.read_bytes() == whole.read_bytes()
    # "fresh" never replaces an existing cassette (its answers may have been paid for) ...
    before = tape.read_bytes()
    with pytest.raises(ConfigError, match=r"exists \(a cassette of \d+ answers\).*--resume"):
        make_llm(srv.spec(), record=tape, record_mode="fresh")
    assert tape.read_bytes() == before
    # ... "replace" does, on purpose (ada cassettes record)
    replaced = make_llm(srv.spec(), record=tape, record_mode="replace")
    replaced.close()
    assert read_cassette(tape).answers == ()


def test_recording_refuses_a_directory_and_keeps_a_foreign_file(tmp_path):
    with pytest.raises(ConfigError, match="is a directory"):
        make_llm("simulated:2", oracle=toy_oracle(), record=tmp_path, record_mode="append")
    notes = tmp_path / "notes.txt"
    notes.write_text("my notes")
    with pytest.raises(ConfigError, match=r"exists \(a file\)"):
        make_llm("simulated:2", oracle=toy_oracle(), record=notes, record_mode="fresh")
    assert notes.read_text() == "my notes"


def test_cache_hits_are_recorded_too(tmp_path):
    sim = SimulatedBackend(toy_oracle(), seed=6)
    cache = tmp_path / "c.sqlite"
    with SimulatedServer(sim) as srv:
        warm = make_llm(srv.spec(), cache=cache)
        warm.answer_all(_reqs())
        warm.close()
        srv.reset_counters()
        rec = make_llm(srv.spec(), cache=cache, record=tmp_path / "t.json", record_mode="fresh")
        rec.answer_all(_reqs())
        rec.close()
        assert srv.requests_seen == 0
    assert len(read_cassette(tmp_path / "t.json").answers) == sum(r.n for r in _reqs())


def test_tag_keyed_backends_record_and_replay_by_tag(tmp_path):
    tape = tmp_path / "sim.json"
    same_text = [ChatRequest.from_prompt(MODEL, "same prompt text", tag=RequestTag("goal", t, 0), n=2)
                 for t in ("t-stick", "t-wood")]
    rec = make_llm("simulated:2", oracle=toy_oracle(), record=tape, record_mode="fresh", cache=tmp_path / "a.sqlite")
    out = rec.answer_all(same_text)
    rec.close()
    t = read_cassette(tape)
    assert t.keyed_by_tag and t.namespace.startswith("simulated:") and len(t.answers) == 4 and len(t.requests) == 1
    replay = make_llm(f"cassette:{tape}", cache=tmp_path / "b.sqlite")
    again = replay.answer_all(same_text)
    replay.close()
    assert [r.texts for r in again] == [r.texts for r in out] and out[0].texts != out[1].texts
    assert (tmp_path / "a.sqlite").read_bytes() == (tmp_path / "b.sqlite").read_bytes()


def test_appending_to_another_kind_of_cassette_is_refused(tmp_path):
    tape = tmp_path / "sim.json"
    rec = make_llm("simulated:2", oracle=toy_oracle(), record=tape, record_mode="fresh")
    rec.complete(_reqs()[0])
    rec.close()
    with pytest.raises(ConfigError, match="another kind of backend"):
        make_llm("simulated:3", oracle=toy_oracle(), record=tape)
    vcr_like = tmp_path / "vcr.json"
    vcr_like.write_text('{"version": 1, "interactions": []}')
    assert not is_ada_cassette(vcr_like)
    with pytest.raises(ConfigError, match="not an ada cassette"):
        make_llm("simulated:3", oracle=toy_oracle(), record=vcr_like)


def test_probe_request_replays_the_first_recorded(tmp_path):
    tape, recorded, _ = _record(tmp_path, "rec")
    be = CassetteBackend(tape)
    req, k = be.probe_request()
    assert LLM(be).sample(req, k).text
    assert "ada cassette" in be.describe() and "SIMULATED" in be.describe()


def test_a_cassette_that_inflates_past_the_read_limit_is_refused(tmp_path, monkeypatch):
    # issue #32, item 9: every file ada reads has a size limit, a gzip cassette's inflated size included
    import gzip

    from ada.errors import FileFormatError

    bomb = tmp_path / "bomb.json.gz"
    bomb.write_bytes(gzip.compress(b'{"format": "ada-cassette/1", "pad": "' + b"0" * 3_000_000 + b'"}', mtime=0))
    assert bomb.stat().st_size < 100_000
    monkeypatch.setenv("ADA_MAX_FILE_MB", "1")
    with pytest.raises(FileFormatError, match="inflates past what ada reads"):
        read_cassette(bomb)
