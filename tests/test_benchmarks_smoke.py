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
