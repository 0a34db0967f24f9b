"""Smoke run of ``benchmarks/llm_concurrency.py --quick``: whole ``ada learn`` runs against the
simulated endpoint (a TEST DOUBLE, not a language model). The printed figures must be there and
consistent, and every identity / accounting line must say so; no timing is asserted (the machine is
shared). Plus quick checks of the benchmark's run-directory comparison.
"""

from __future__ import annotations

import importlib.util
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "benchmarks" / "llm_concurrency.py"


def _bench():
    spec = importlib.util.spec_from_file_location("_bench_llm_concurrency", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# ----------------------------------------------------------------------------- the comparison helper


def _write(d: Path, files: dict[str, object]) -> Path:
    for name, content in files.items():
        p = d / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(content if isinstance(content, str) else json.dumps(content, sort_keys=True))
    return d


def test_compare_says_identical_only_for_byte_identical_directories(tmp_path):
    compare = _bench().compare
    a = _write(tmp_path / "a", {"x.txt": "1", "iterations/0/y.json": {"k": 1}})
    b = _write(tmp_path / "b", {"x.txt": "1", "iterations/0/y.json": {"k": 1}})
    assert compare(a, b) == {"identical": True, "files": 2, "differing": [], "identical_but_source": True,
                             "source_fields": []}
    c = _write(tmp_path / "c", {"x.txt": "1", "iterations/0/y.json": {"k": 2}})
    r = compare(a, c)
    assert not r["identical"] and r["differing"] == ["iterations/0/y.json"] and not r["identical_but_source"]
    d = _write(tmp_path / "d", {"x.txt": "1"})  # a missing file is a difference
    assert compare(a, d)["differing"] == ["iterations/0/y.json"]


def test_compare_separates_the_llm_source_fields_from_real_differences(tmp_path):
    compare = _bench().compare
    cfg = {"llm": "openai:m@http://127.0.0.1:1/v1", "setup": {"llm": "openai:m", "limit": 3}, "simulated": False}
    a = _write(tmp_path / "a", {"config.json": cfg, "summary.json": {"llm": {"source": "A", "calls": 9}}})
    other = {"llm": "cassette:t.json", "setup": {"llm": "cassette:t.json", "limit": 3}, "simulated": True}
    b = _write(tmp_path / "b", {"config.json": other, "summary.json": {"llm": {"source": "B", "calls": 9}}})
    r = compare(a, b)
    assert not r["identical"] and r["identical_but_source"]
    assert r["source_fields"] == ["config.json:llm", "config.json:setup.llm", "config.json:simulated",
                                  "summary.json:llm.source"]
    other["setup"]["limit"] = 4  # a difference outside the source fields
    c = _write(tmp_path / "c", {"config.json": other, "summary.json": {"llm": {"source": "B", "calls": 9}}})
    assert not compare(a, c)["identical_but_source"]


def test_the_benchmark_labels_the_endpoint_a_test_double():
    doc = _bench().__doc__
    assert "TEST DOUBLE" in doc and "never a\nlanguage model" in doc


# ----------------------------------------------------------------------------- the smoke run

ROW = re.compile(r"^\s*(\d+)\s+([\d.]+)\s+([\d.]+)x\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)x\s+(-?[\d.]+)\s+(\d+)ms"
                 r"\s+(\d+)\s+(\d+)\s+(\d+)\s+(\d+)\s+identical: (True|False) \((\d+) files")


@pytest.mark.slow  # 8 `ada learn` processes: about 2 minutes on the shared 2-core machine
def test_llm_concurrency_quick_prints_consistent_figures_and_identities():
    out = subprocess.run([sys.executable, str(SCRIPT), "--quick"], capture_output=True, text=True, timeout=1200,
                         cwd=ROOT)
    text = out.stdout
    assert out.returncode == 0, text[-4000:] + out.stderr[-3000:]
    assert "SIMULATED endpoint (a test double, not a language model)" in text
    assert "latency 40 ms ± 10 ms" in text and "tasks: 3 of the generated Mining tasks" in text

    # 1. the concurrency table: one row per level, figures present and consistent
    rows = {int(m[1]): m for m in (ROW.match(ln) for ln in text.splitlines()) if m}
    assert sorted(rows) == [1, 8, 32], text
    for level, m in rows.items():
        wall, cpu, llm, rest = float(m[2]), float(m[4]), float(m[5]), float(m[7])
        in_flight, batches, reqs, answers = (int(m[i]) for i in (9, 10, 11, 12))
        assert wall > 0 and cpu > 0 and 0 < llm <= wall and abs(wall - llm - rest) < 0.15, m[0]
        assert int(m[8]) >= 30  # the endpoint's median answer (its seeded sleep is 40 ± 10 ms)
        assert 1 <= in_flight <= level and batches >= 1 and reqs == answers > 0, m[0]
        assert m[13] == "True" and int(m[14]) >= 5, m[0]  # run directory byte-identical to c=1
    assert rows[1][3] == "1.0" and rows[1][6] == "1.0"  # ratios of the reference to itself
    assert int(rows[1][9]) == 1 and int(rows[8][9]) > 1  # sequential at 1, really concurrent at 8
    assert len({(rows[k][11], rows[k][12]) for k in rows}) == 1  # the same calls at every level
    assert re.search(r"speed-up at 8 vs 1: whole run [\d.]+x, LLM waiting [\d.]+x", text)
    assert "accounting at c=8:" in text

    # 2. n > 1 refused, 10 % 429s: same run directory, every call accounted for
    assert text.count("all calls accounted for: True") == 3 and "accounted for: False" not in text, text
    refused = text.split("n-refused:")[1].split("rate-limited:")[0]
    assert "apart from the LLM spec (asked with sample_mode=batch): True" in refused, refused
    assert "fields that differ: config.json:llm, config.json:setup.llm, summary.json:llm.source" in refused
    assert not re.search(r"\b0 refused \(n > 1\)", refused), refused  # n > 1 really was refused
    limited = text.split("rate-limited:")[1].split("\n3.")[0]
    assert "run dir identical: True" in limited and not re.search(r"\b0 x 429", limited), limited
    for part in (refused, limited):
        assert "each once: True" in part, part

    # 3. killed mid-batch, resumed: nothing answered is asked again
    killed = text.split("\n3.")[1].split("\n4.")[0]
    m = re.search(r"killed with (\d+) answers received \((\d+) of this batch in the receipt journal\) and (\d+) "
                  r"requests in flight", killed)
    assert m and int(m[1]) > 0 and int(m[2]) > 0 and int(m[3]) > 0, killed
    assert "asked again after being answered: 0 |" in killed
    assert "answered exactly once over both runs, as in the uninterrupted run: True" in killed
    assert "run dir identical to the uninterrupted c=8 run: True" in killed

    # 4. record -> replay with the network blocked
    replay = text.split("\n4.")[1]
    assert "differ: config.json, summary.json, only in the LLM-source fields: True" in replay, replay
    assert "result: all comparisons and accounting checks passed" in text
