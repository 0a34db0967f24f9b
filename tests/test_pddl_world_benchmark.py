"""Smoke run of ``benchmarks/pddl_worlds.py --quick`` (its figures are measured, not asserted)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_pddl_worlds_benchmark_quick_runs():
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "pddl_worlds.py"), "--quick", "--worlds", "gripper"],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "SIMULATED model (a test double, not an LLM)" in out.stdout
    assert "ground truth solved 6/6" in out.stdout and "audit:" in out.stdout
