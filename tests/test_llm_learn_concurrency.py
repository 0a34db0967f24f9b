"""Whole ``ada learn`` runs against the simulated endpoint (a TEST DOUBLE): concurrency does not change
the run directory, a killed concurrent run resumes without re-asking anything answered, a recorded
run replays offline to the same run directory, and no secret reaches the cassette.

Small runs (the first 3 generated Mining tasks); no timing assertions (the figures are in
``benchmarks/llm_concurrency.py``).
"""

from __future__ import annotations

import dataclasses
import json
import logging
import os
import signal
import socket
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import pytest

from ada.cli.learn import new_run_setup
from ada.envs.registry import oracle_for
from ada.runs.learning import LLMOptions, learn_benchmark, resolve_setup
from ada.llm import SimulatedBackend
from ada.llm.simulated.server import HoldingServer
from _files import file_tree
from ada.experiments.store import differing_files

ROOT = Path(__file__).resolve().parents[1]
LIMIT = 3
RUN_ADA = "import sys; from ada.cli import main; sys.argv[0] = 'ada'; main()"
SOURCE_FIELDS = {"config.json": ("llm", "setup.llm", "simulated"), "summary.json": ("llm.source",)}
"""The fields that name the LLM source (documented in docs/llm.md): a run replayed from a cassette
was asked with another ``--llm`` spec than the recorded run, and stores it (``--resume`` needs it)."""


class Endpoint(HoldingServer):
    """The simulated endpoint (holding a batch on ``arm``, see ``HoldingServer``), also remembering
    the Authorization headers it was sent."""

    def __init__(self, *a: Any, **k: Any):
        super().__init__(*a, **k)
        self.auth: list[str | None] = []

    def _handler(self):
        base = super()._handler()
        server = self

        class Handler(base):  # type: ignore[misc, valid-type]
            def do_POST(self) -> None:  # noqa: N802
                server.auth.append(self.headers.get("Authorization"))
                super().do_POST()

        return Handler

    def snapshot(self) -> dict:
        with self._lock:
            return {"requests": Counter(self.requests_by_key), "answers": Counter(self.answers_by_key),
                    "statuses": Counter(self.statuses), "max_in_flight": self.max_in_flight}


@pytest.fixture(autouse=True)
def _no_key(monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.delenv("ADA_OPENAI_API_KEY", raising=False)
    logging.getLogger("ada.llm.openai").setLevel(logging.ERROR)  # the seeded 429 retries are expected
    yield
    logging.getLogger("ada.llm.openai").setLevel(logging.NOTSET)


@pytest.fixture(scope="module")
def endpoint():
    setup = resolve_setup("mining", llm="simulated", source="generated", limit=LIMIT)
    backend = SimulatedBackend(oracle_for(setup.benchmark, setup.tasks, setup.check_station), seed=0)
    # jitter, so that answers arrive out of request order
    with Endpoint(backend, latency_s=0.02, jitter_s=0.015, seed=1) as srv:
        yield srv


def _kwargs(srv: Endpoint) -> dict:
    """What ``ada learn mining --llm SPEC --limit 3`` passes to ``learn_benchmark`` (so that a Python
    API run and a CLI run write the same config.json)."""
    return new_run_setup({"llm": srv.spec(), "limit": LIMIT})


def _learn(srv: Endpoint, out: Path, **options: Any) -> dict:
    srv.reset_counters()
    learn_benchmark("mining", out, llm_options=LLMOptions(**options), **_kwargs(srv))
    return srv.snapshot()


@pytest.fixture(scope="module")
def reference(endpoint, tmp_path_factory):
    """An uninterrupted run at concurrency 8, recorded to an ada cassette."""
    d = tmp_path_factory.mktemp("reference")
    counts = _learn(endpoint, d / "run", concurrency=8, record=str(d / "tape.json"))
    return d / "run", d / "tape.json", counts


def _differing(a: Path, b: Path) -> list[str]:
    fa, fb = file_tree(a), file_tree(b)
    assert fa, f"{a} is empty"
    return differing_files(fa, fb)


def _without(d: dict, dotted: str) -> dict:
    d = json.loads(json.dumps(d))
    *head, last = dotted.split(".")
    inner = d
    for part in head:
        inner = inner[part]
    inner.pop(last)
    return d


# ----------------------------------------------------------------------------- concurrency


def test_concurrency_1_and_8_give_byte_identical_run_directories(endpoint, reference, tmp_path):
    ref_dir, _, ref_counts = reference
    one = _learn(endpoint, tmp_path / "c1", concurrency=1)
    assert one["max_in_flight"] == 1
    assert ref_counts["max_in_flight"] > 1  # the reference really ran calls in parallel
    assert _differing(ref_dir, tmp_path / "c1") == []
    assert one["answers"] == ref_counts["answers"] and set(one["answers"].values()) == {1}


def test_rate_limited_and_dropping_endpoint_gives_the_same_run_directory_and_every_call_is_accounted(
        endpoint, reference, tmp_path):
    ref_dir, _, ref_counts = reference
    old = endpoint.behaviour
    endpoint.behaviour = dataclasses.replace(old, rate_limited=0.3, retry_after_s=0.05, dropped=0.1)
    try:
        counts = _learn(endpoint, tmp_path / "r", concurrency=8)
    finally:
        endpoint.behaviour = old
    assert counts["statuses"][429] > 0 and counts["statuses"]["dropped"] > 0
    assert sum(counts["requests"].values()) == sum(counts["statuses"].values())
    assert counts["answers"] == ref_counts["answers"]  # each (request, sample) answered once
    assert _differing(ref_dir, tmp_path / "r") == []


def _same_but_source(a: Path, b: Path) -> None:
    """Byte-identical run directories, apart from the fields that name the LLM spec."""
    assert _differing(a, b) == ["config.json", "summary.json"]
    for name, fields in SOURCE_FIELDS.items():
        x, y = (json.loads((d / name).read_text()) for d in (a, b))
        for f in fields:
            x, y = _without(x, f), _without(y, f)
        assert x == y, name


@pytest.mark.parametrize("n_mode,status", [("reject", 400), ("reject", 500), ("ignore", None)],
                         ids=["llama.cpp-400", "llama.cpp-500", "ollama-ignores-n"])
def test_endpoint_without_n_gives_the_same_run_directory_in_batch_mode(endpoint, reference, tmp_path, n_mode, status):
    # sample_mode=batch sends n > 1; a server refusing it (llama.cpp) or answering one choice
    # (Ollama) is detected and the rest is asked one sample per call: same answers, same run
    ref_dir, _, ref_counts = reference
    old = endpoint.behaviour
    endpoint.behaviour = dataclasses.replace(old, n_mode=n_mode, n_reject_status=status or 400)
    endpoint.reset_counters()
    try:
        learn_benchmark("mining", tmp_path / "n", llm_options=LLMOptions(concurrency=8),
                        **new_run_setup({"llm": endpoint.spec() + "&sample_mode=batch", "limit": LIMIT}))
        counts = endpoint.snapshot()
    finally:
        endpoint.behaviour = old
    batched = {k for k in counts["requests"] if "x" in k.rsplit("#", 1)[1]}
    assert batched  # n > 1 was sent ...
    if n_mode == "reject":
        assert counts["statuses"][status] == sum(counts["requests"][k] for k in batched)  # ... and refused
        assert counts["answers"] == ref_counts["answers"]  # then each sample answered once, per call
    else:
        assert all(counts["answers"][k] == 1 for k in batched)  # one choice came back for each n > 1 call
    assert sum(counts["requests"].values()) == sum(counts["statuses"].values())
    _same_but_source(ref_dir, tmp_path / "n")


# ----------------------------------------------------------------------------- kill and resume


def _ada(*args: str) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if k not in ("OPENAI_API_KEY", "ADA_OPENAI_API_KEY")}
    return subprocess.Popen([sys.executable, "-c", RUN_ADA, *args], cwd=ROOT, env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)


def test_killed_concurrent_run_resumes_without_asking_anything_answered_again(endpoint, reference, tmp_path):
    ref_dir, _, ref_counts = reference
    run = tmp_path / "killed"
    journal = run / "llm-cache.sqlite.pending.jsonl"
    after = 2  # goal answers of iteration 0 before the endpoint holds the rest of that batch
    # the decompositions travel in the same batch as the goals: wait until all of them are answered
    decompositions = {k for k in ref_counts["answers"] if k.startswith("decompose:") and "@0#" in k}

    def settled() -> bool:  # every answer the endpoint gave is in the journal, the rest of the batch held
        answered = endpoint.snapshot()["answers"]
        return (journal.exists() and endpoint.only_held_in_flight() and decompositions <= set(answered)
                and journal.read_text().count("\n") == sum(answered.values()))

    endpoint.reset_counters()
    endpoint.arm("goal", after)
    proc = _ada("learn", "mining", "--llm", endpoint.spec(), "--limit", str(LIMIT), "--llm-concurrency", "8",
                "--out", str(run))
    try:
        deadline = time.monotonic() + 300  # a generous bound on reaching the held batch, not a timing assertion
        while not settled():
            assert proc.poll() is None, proc.communicate()[0][-3000:]
            assert time.monotonic() < deadline, "the run never reached the held batch"
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
        answered = endpoint.snapshot()["answers"]
        held = list(endpoint.held)
        endpoint.release()
    assert proc.returncode == -signal.SIGKILL
    assert held, "some calls of the batch were in flight when the run was killed"
    # the answers of the unfinished batch are kept
    assert journal.read_text().count("\n") == sum(answered.values()) == len(decompositions) + after
    assert not (run / "iterations").exists() or not any((run / "iterations").iterdir())

    endpoint.reset_counters()
    out = _ada("learn", "--resume", str(run), "--llm-concurrency", "8")
    stdout, _ = out.communicate(timeout=600)
    assert out.returncode == 0, stdout[-3000:]
    resumed = endpoint.snapshot()
    asked_again = sorted(k for k in resumed["requests"] if k in answered)
    assert asked_again == []  # no (request, sample) asked twice after it was answered
    assert set(held) <= set(resumed["answers"])  # what was in flight was asked again
    assert answered + resumed["answers"] == ref_counts["answers"]  # all answered once, as uninterrupted
    assert not journal.exists()
    assert _differing(ref_dir, run) == []


# ----------------------------------------------------------------------------- record, replay offline


def _block_network(monkeypatch):
    def refuse(*a, **k):
        raise OSError("network blocked by the test")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)


def test_recorded_run_replays_with_the_network_blocked_to_the_same_run_directory(reference, tmp_path, monkeypatch):
    ref_dir, tape, _ = reference
    _block_network(monkeypatch)
    learn_benchmark("mining", tmp_path / "replay", llm_options=LLMOptions(concurrency=8),
                    **new_run_setup({"llm": f"cassette:{tape}", "limit": LIMIT}))
    # every file is byte-identical except the two that name the LLM source, and those only there
    _same_but_source(ref_dir, tmp_path / "replay")
    rec, rep = (json.loads((d / "config.json").read_text()) for d in (ref_dir, tmp_path / "replay"))
    assert rec["setup"]["llm"].startswith("openai:") and rep["setup"]["llm"] == f"cassette:{tape}"
    # before any answer the HTTP endpoint is not known to be the test double; the cassette is
    assert (rec["simulated"], rep["simulated"]) == (False, True)
    summaries = [json.loads((d / "summary.json").read_text())["llm"] for d in (ref_dir, tmp_path / "replay")]
    assert [s["simulated"] for s in summaries] == [True, True]
    assert all("SIMULATED" in s["source"] for s in summaries)


def test_no_secret_reaches_the_cassette(endpoint, tmp_path, monkeypatch):
    key = "ada-test-env-key-7f3a9c2e41d8b6"  # not shaped like sk-...: only known-secret scrubbing could hide it
    monkeypatch.setenv("OPENAI_API_KEY", key)
    endpoint.auth.clear()
    tape = tmp_path / "tape.json"
    learn_benchmark("mining", tmp_path / "run", llm_options=LLMOptions(concurrency=8, record=str(tape)),
                    **new_run_setup({"llm": endpoint.spec(), "limit": 1}))
    assert endpoint.auth and set(endpoint.auth) == {f"Bearer {key}"}  # the key went out as an auth header
    text = tape.read_text()
    assert json.loads(text)["format"] == "ada-cassette/1" and len(text) > 1000
    assert key not in text and "bearer" not in text.lower() and "authorization" not in text.lower()
    for name, data in file_tree(tmp_path / "run").items():
        assert key.encode() not in data, name


# ----------------------------------------------------------------------------- a server on another port


def test_resume_reaches_the_same_model_on_another_port(endpoint, reference, tmp_path):
    # issue #32, item 4: a local server restarted on another port; the run folder holds no URL-bound answer
    import shutil
    import sqlite3

    ref_dir, _, ref_counts = reference
    run = tmp_path / "moved"
    shutil.copytree(ref_dir, run)
    stored = (run / "config.json").read_bytes()
    # a run killed in iteration 0 before its goal answers came: their rows and the iteration are not there
    with sqlite3.connect(run / "llm-cache.sqlite") as conn:
        lost = {r[0] for r in conn.execute("SELECT tag_key FROM completions WHERE kind = 'goal'")}
        conn.execute("DELETE FROM completions WHERE kind = 'goal'")
    shutil.rmtree(run / "iterations")
    for f in ("library.pddl", "summary.json"):
        (run / f).unlink()
    assert lost
    setup = resolve_setup("mining", llm="simulated", source="generated", limit=LIMIT)
    backend = SimulatedBackend(oracle_for(setup.benchmark, setup.tasks, setup.check_station), seed=0)
    with Endpoint(backend) as moved:
        assert moved.base_url != endpoint.base_url
        refused = _ada("learn", "--resume", str(run), "--llm", moved.spec(model="another-model"))
        out, _ = refused.communicate(timeout=120)
        assert refused.returncode == 2 and "contradict" in out, out[-2000:]
        proc = _ada("learn", "--resume", str(run), "--llm", moved.spec(), "--llm-concurrency", "8")
        out, _ = proc.communicate(timeout=600)
        assert proc.returncode == 0, out[-3000:]
        asked = moved.snapshot()["requests"]
    assert asked and all(k.startswith("goal:") for k in asked)  # only what was lost, at the new port
    assert (run / "config.json").read_bytes() == stored  # the run keeps its own spec
    assert _differing(ref_dir, run) == []  # as if it had never moved
