"""Backend spec strings, the make_llm factory and ``ada llm check``."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from ada.errors import ConfigError
from ada.llm import (
    ChatRequest,
    ErrorRates,
    OpenAIBackend,
    RequestTag,
    SimulatedBackend,
    SimulatedServer,
    make_backend,
    make_llm,
    parse_spec,
)
from ada.llm.cassettes.vcr import VcrBackend
from ada.llm.cli import llm_app
from ada.llm.simulated.toy import toy_oracle


def test_parse_specs():
    s = parse_spec("openai:gpt-3.5-turbo-16k")
    assert (s.kind, s.target, s.url) == ("openai", "gpt-3.5-turbo-16k", None)
    s = parse_spec("openai:my-model@http://127.0.0.1:8000/v1?send_tag=1")
    assert (s.target, s.url, s.option("send_tag")) == ("my-model", "http://127.0.0.1:8000/v1", "1")
    s = parse_spec("cassette:cassettes/x.yaml?mode=record&url=http://h:1/v1")
    assert (s.target, s.option("mode"), s.option("url")) == ("cassettes/x.yaml", "record", "http://h:1/v1")
    assert parse_spec("published:mining").target == "mining"
    assert parse_spec("simulated").target == "" and parse_spec("simulated:42").target == "42"
    for bad in ["", "claude:x", "cassette:", "published:", "simulated:abc", "openai:m@ftp://x"]:
        with pytest.raises(ConfigError):
            parse_spec(bad)


def test_make_backend_kinds(tmp_path, monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test-SECRET123")
    be = make_backend("openai:gpt-4@http://127.0.0.1:9/v1?sample_mode=batch&attempts=2")
    assert isinstance(be, OpenAIBackend)
    assert be.config.model == "gpt-4" and be.config.endpoint == "http://127.0.0.1:9/v1"
    assert be.batches and be.config.retry.max_attempts == 2
    sim = make_backend("simulated:3?truncated=0.5&rates=none", oracle=toy_oracle())
    assert isinstance(sim, SimulatedBackend) and sim.seed == 3
    assert sim.rates == ErrorRates.none().__class__(**{**ErrorRates.none().as_dict(), "truncated": 0.5})
    with pytest.raises(ConfigError):
        make_backend("simulated?truncated=x")


def test_make_llm_simulated_roundtrip():
    llm = make_llm("simulated:1", oracle=toy_oracle())
    req = llm.request("prompt", tag=RequestTag("decompose", "t-stick", 0), n=2)
    assert req.model == llm.model
    assert llm.complete(req).provenance.simulated


def test_make_llm_cassette_record_and_replay(tmp_path, monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    path = tmp_path / "c.yaml"
    req = ChatRequest.from_prompt("gpt-3.5-turbo-16k", "g", tag=RequestTag("goal", "t-wood", 0), n=2)
    with SimulatedServer(SimulatedBackend(toy_oracle(), seed=6)) as srv:
        rec = make_llm(f"cassette:{path}?mode=record&send_tag=1&url={srv.base_url}")
        assert isinstance(rec.backend, VcrBackend)
        texts = rec.complete(req).texts
    assert make_llm(f"cassette:{path}").complete(req).texts == texts


def test_cli_check_simulated_and_failure(tmp_path, monkeypatch):
    runner = CliRunner()
    ok = runner.invoke(llm_app, ["check", "--backend", "simulated:0"])
    assert ok.exit_code == 0, ok.output
    assert "OK" in ok.output and "simulated" in ok.output.lower() and "test double" in ok.output.lower()
    bad = runner.invoke(llm_app, ["check", "--backend", f"cassette:{tmp_path / 'none.yaml'}"])
    assert bad.exit_code == 1 and "FAIL" in bad.output
    bad = runner.invoke(llm_app, ["check", "--backend", "nonsense:x"])
    assert bad.exit_code == 1 and "unknown LLM backend" in bad.output


def test_cli_check_openai_against_local_endpoint_and_dead_endpoint(monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test-SECRET123")
    runner = CliRunner()
    with SimulatedServer(SimulatedBackend(None)) as srv:
        res = runner.invoke(llm_app, ["check", "--backend", f"openai:gpt-3.5-turbo@{srv.base_url}"])
    assert res.exit_code == 0, res.output
    assert "prompt_tokens" in res.output and "latency_s" in res.output
    res = runner.invoke(llm_app, ["check", "--backend", f"openai:m@{srv.base_url}?attempts=1"])
    assert res.exit_code == 1 and "LLMConnectionError" in res.output
    assert "SECRET123" not in res.output


def test_spec_options_concurrency_timeout_record(tmp_path, monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    llm = make_llm("openai:m@http://127.0.0.1:9/v1?concurrency=16&timeout=7.5&attempts=2")
    assert llm.concurrency == 16 and llm.backend.config.timeout_s == 7.5 and llm.backend.config.retry.max_attempts == 2
    assert make_llm("openai:m@http://127.0.0.1:9/v1", concurrency=3, timeout=2).backend.config.timeout_s == 2
    assert make_llm("openai:m@http://127.0.0.1:9/v1").concurrency == 8
    for bad in ("?concurrency=many", "?timeout=soon", "?concurrency=0", "?timeout=0"):
        with pytest.raises(ConfigError):
            make_llm("openai:m@http://127.0.0.1:9/v1" + bad)
    tape = tmp_path / "t.json"
    rec = make_llm(f"simulated:1?record={tape}&record_mode=fresh", oracle=toy_oracle())
    rec.complete(ChatRequest.from_prompt("m", "g", tag=RequestTag("goal", "t-wood", 0), n=2))
    rec.close()
    res = CliRunner().invoke(llm_app, ["check", "--backend", f"cassette:{tape}"])
    assert res.exit_code == 0, res.output
    assert "test double" in res.output.lower()


@pytest.mark.parametrize("spec", [
    "openai:gpt-4o-mini@http://alice:s3cret-pass@127.0.0.1:8000/v1",
    "openai:gpt-4o-mini@https://token-only@api.example.com/v1",
    "openai:gpt-4o-mini@http://127.0.0.1:8000/v1?api_key=abc123def",
    "openai:gpt-4o-mini@http://127.0.0.1:8000/v1?token=abc123def",
    "cassette:x.json?mode=record&url=http://h:1/v1&key=abc123def",
])
def test_a_spec_carrying_credentials_is_refused_without_echoing_them(spec):
    # issue #32, item 6: a spec is written to config.json and printed; a credential must not ride in it
    with pytest.raises(ConfigError, match="OPENAI_API_KEY") as e:
        parse_spec(spec)
    assert "s3cret" not in str(e.value) and "abc123def" not in str(e.value)


def test_an_unknown_spec_option_is_refused_naming_the_known_ones():
    with pytest.raises(ConfigError, match=r"unknown option 'concurency'.*concurrency"):
        parse_spec("simulated:0?concurency=4")
    with pytest.raises(ConfigError, match="unknown option 'sampel_mode'"):
        parse_spec("openai:m@http://127.0.0.1:1/v1?sampel_mode=batch")
    # every documented option still parses
    parse_spec("openai:m@http://127.0.0.1:1/v1?send_tag=1&sample_mode=batch&seed_base=3&attempts=2&timeout=5"
               "&concurrency=2&record=t.json&record_mode=append&prices=p.toml")
    parse_spec("simulated:1?rates=none&missing_precondition=0.3")
    parse_spec("published:mining?on_miss=empty&data_root=/d&iterations=nearest")
