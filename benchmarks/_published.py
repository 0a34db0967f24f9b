"""The published-run libraries the benchmarks plan with (shared by several scripts, not a benchmark).

``published_runs(work)`` replays the authors' GPT-3.5 runs (``ada learn mining --llm published
--iterations 2`` and ``ada learn crafting --llm published --iterations 3``, the Table 1 settings)
into ``work/{mining,crafting}-published`` unless a finished run is already there, and returns the two
run directories: their union is the library Ada evaluates the Compositional tasks with.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PUBLISHED_RUNS = (("mining", 2), ("crafting", 3))


def published_runs(work: Path, env: dict[str, str] | None = None) -> list[Path]:
    out = []
    env = {**os.environ, "PYTHONPATH": str(ROOT)} if env is None else env
    for bench, iterations in PUBLISHED_RUNS:
        d = Path(work) / f"{bench}-published"
        if not (d / "library.pddl").exists():
            cmd = [sys.executable, "-m", "ada", "learn", bench, "--llm", "published", "--iterations",
                   str(iterations), "--out", str(d)]
            proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
            if proc.returncode != 0:
                sys.stderr.write(proc.stdout[-2000:] + proc.stderr[-2000:])
                raise SystemExit(f"command failed ({proc.returncode}): {' '.join(cmd)}")
        out.append(d)
    return out
