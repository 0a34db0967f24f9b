"""Quick smoke runs of the benchmark scripts (their figures are measured by hand, not asserted)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

SMOKES = [
    ("minecraft_planning.py", ["--limit", "2"], True),
    ("learn_minecraft.py", ["--limit", "5"], True),
    ("alfred_planning.py", ["--benchmark", "alfred-223", "--limit", "3"], True),
    ("bench_lowlevel.py", ["--tasks", "3", "--bilevel", "2"], True),
    ("bench_minecraft_simulator.py", [], False),
]


@pytest.mark.parametrize("script,args,needs_data", SMOKES, ids=[s[0] for s in SMOKES])
def test_benchmark_script_runs(script, args, needs_data, request):
    if needs_data:
        request.getfixturevalue("shared_data")
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / script), *args],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.strip(), "a benchmark prints its figures"


def test_planners_quick_prints_checked_figures(shared_data):
    # benchmarks/planners.py --quick: ada's lifted planner on 2 tasks of two reference sets; the
    # figures it prints must be there and consistent (every task solved, ratios to itself 1.00)
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "planners.py"), "--quick"],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-3000:]
    rows = {}
    for line in out.stdout.splitlines():
        parts = line.split()
        if len(parts) >= 12 and parts[1] == "lifted":
            rows[parts[0]] = parts
    assert set(rows) == {"mining", "compositional"}, out.stdout
    for name, parts in rows.items():
        assert parts[2] == "2/2", " ".join(parts)
        assert parts[3] == "0"  # nothing skipped
        cpu_med, p95, mx = (float(x) for x in parts[4:7])
        assert 0 < cpu_med <= p95 <= mx
        assert parts[-2:] == ["1.00", "1.00"]  # time and memory ratios of ada to itself
