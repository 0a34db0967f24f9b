"""The project cassettes (``cassettes/``): the simulated model's answers (a TEST DOUBLE, not an LLM) to
each shipped benchmark's default ``ada learn``, replayed strictly as the regression suite.

Each replay runs ``ada learn BENCHMARK`` in a fresh process whose sockets refuse to connect and in
which constructing the in-process simulated model raises: the answers can only come from the
cassette. The run must end exactly as the recorded run did (``NAME.expected.json``, written by
``ada cassettes record``); a changed prompt is a replay miss that names the request.
"""

from __future__ import annotations

import gzip
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from ada.runs.cassettes import SHIPPED, expected_path, outcome_mismatch, run_outcome
from ada.runs.learning import default_cassette
from ada.llm.types import SIMULATED_MODEL
from ada.llm.cassettes.format import read_cassette

ROOT = Path(__file__).resolve().parents[1]

OFFLINE = textwrap.dedent("""
    import socket, sys
    def refuse(*a, **k):
        raise OSError("network blocked by the cassette regression test")
    socket.socket.connect = refuse
    socket.create_connection = refuse
    import ada.llm.simulated.model as m
    def no_model(*a, **k):
        raise AssertionError("the in-process simulated model was constructed during a cassette replay")
    m.SimulatedBackend.__init__ = no_model
    from ada.cli import main
    sys.argv = ["ada"] + sys.argv[1:]
    main()
""")


def replay(benchmark: str, out: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", OFFLINE, "learn", benchmark, "--out", str(out), *extra],
                          capture_output=True, text=True, cwd=ROOT, timeout=4 * 3600)  # a safety net: a loaded machine can take an hour


def _cassette(bench: str) -> Path:
    path = default_cassette(bench, "generated")
    assert path.exists(), f"{path} missing: record it with `ada cassettes record {bench}` (a full simulated run)"
    return path


@pytest.mark.parametrize("bench", SHIPPED)
def test_each_shipped_benchmark_has_a_small_labelled_cassette(bench):
    path = _cassette(bench)
    assert expected_path(path).exists()
    tape = read_cassette(path)
    assert tape.simulated, path
    models = {r.get("model") for r in tape.requests.values()}
    assert models == {SIMULATED_MODEL}, (path, models)
    assert all(a.provenance.simulated for a in tape.answers)
    assert path.read_bytes()[:2] == b"\x1f\x8b"  # gzipped
    gzip.decompress(path.read_bytes())


def test_the_cassettes_folder_stays_small():
    total = sum(f.stat().st_size for f in (ROOT / "cassettes").iterdir() if f.is_file())
    assert total < 8 * 1024 * 1024, f"cassettes/ holds {total / 1e6:.1f} MB"


@pytest.mark.parametrize("bench", SHIPPED)
def test_default_run_replays_its_cassette_offline_and_ends_as_recorded(tmp_path, bench):
    _cassette(bench)
    r = replay(bench, tmp_path / "run")
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "SIMULATED" in r.stdout + r.stderr
    expected = json.loads(expected_path(default_cassette(bench, "generated")).read_text())
    mismatch = outcome_mismatch(bench, expected, run_outcome(tmp_path / "run"))
    assert mismatch is None, mismatch
    config = json.loads((tmp_path / "run" / "config.json").read_text())
    assert "simulated" in json.dumps(config).lower()


def test_a_moved_outcome_fails_with_the_re_record_hint():
    expected = {"solved_per_iteration": [91, 100], "library": ["a", "b"], "work_per_iteration": [{"evaluations": 5}]}
    got = {"solved_per_iteration": [90, 100], "library": ["a", "b"], "work_per_iteration": [{"evaluations": 7}]}
    text = outcome_mismatch("mining", expected, got)
    assert text is not None
    assert "solved_per_iteration" in text and "work_per_iteration" in text and "library" not in text.split("\n")[0]
    assert "ada cassettes record mining" in text and "commit" in text
    assert outcome_mismatch("mining", expected, dict(expected)) is None


def test_a_cassette_missing_one_answer_fails_the_replay_loudly(tmp_path):
    # copy the Mining cassette without its last answer: the strict replay must stop at that request
    raw = json.loads(gzip.decompress(_cassette("mining").read_bytes()))
    dropped = raw["answers"].pop()
    short = tmp_path / "short.json.gz"
    short.write_bytes(gzip.compress(json.dumps(raw).encode()))
    r = replay("mining", tmp_path / "run", "--llm", f"cassette:{short}")
    assert r.returncode == 2, r.stdout[-2000:] + r.stderr[-2000:]
    text = " ".join((r.stdout + r.stderr).split())
    assert "Traceback" not in text
    assert "no recorded answer" in text or "strict replay" in text, text
    tag = dropped.get("tag") or {}
    if tag.get("key"):
        assert str(tag["key"]) in text, (tag, text[-1500:])


def test_a_changed_prompt_fails_loudly_naming_the_request(tmp_path):
    # the cassette holds the default run's prompts; --limit changes the goal examples the prompts
    # show, so the strict replay misses: exit 2 and a message naming the request
    r = replay("mining", tmp_path / "run", "--limit", "5")
    assert r.returncode == 2, r.stdout[-2000:] + r.stderr[-2000:]
    text = " ".join((r.stdout + r.stderr).split())
    assert "Traceback" not in text
    assert "strict replay" in text or "no recorded answer" in text, text
