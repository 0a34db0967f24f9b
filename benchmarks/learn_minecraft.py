"""Wall time and peak memory of replaying the authors' published GPT-3.5 runs through ada's loop.

    python benchmarks/learn_minecraft.py                 # Mining (2 iterations) and Crafting (3)
    python benchmarks/learn_minecraft.py --limit 10      # quick smoke (first 10 tasks)
    python benchmarks/learn_minecraft.py --keep DIR      # keep the run directories (DIR/mining, DIR/crafting)

Each replay runs in a fresh process (so peak RSS is that run's alone: ``ru_maxrss`` of the child,
interpreter and data included) writing a throw-away run directory. Target: each under 120 s.
Needs ../shared/data (or $ADA_DATA).
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RUNS = {"mining": 2, "crafting": 3}


def one(benchmark: str, iterations: int, limit: int | None, keep: Path | None = None) -> dict:
    from ada.runs.learning import learn_benchmark

    with tempfile.TemporaryDirectory() as tmp:
        out = (keep / benchmark) if keep else Path(tmp) / "run"
        t0, c0 = time.perf_counter(), time.process_time()
        state, setup = learn_benchmark(benchmark, out, llm="published", iterations=iterations, limit=limit)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return {
        "benchmark": setup.benchmark, "tasks": len(setup.tasks), "solved": len(state.solved),
        "per_iteration": [h.solved_after for h in state.history], "wall_s": round(wall, 1), "cpu_s": round(cpu, 1),
        "evaluations": sum(h.work.evaluations for h in state.history),
        "lowlevel_nodes": sum(h.work.lowlevel_nodes for h in state.history),
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--keep", type=Path, default=None, help="keep the run directories under this folder")
    ap.add_argument("--one", choices=sorted(RUNS), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        print(json.dumps(one(args.one, RUNS[args.one], args.limit, args.keep)))
        return
    from ada.runs.replay import PUBLISHED_COUNTS

    print(f"{'run':10} {'tasks':>5} {'solved per iteration':>22} {'published':>14} {'wall s':>7} {'cpu s':>7} "
          f"{'evaluations':>11} {'ll nodes':>8} {'peak RSS MB':>11}")
    for bench in RUNS:
        cmd = [sys.executable, __file__, "--one", bench] + (["--limit", str(args.limit)] if args.limit else [])
        cmd += ["--keep", str(args.keep.resolve())] if args.keep else []
        out = subprocess.run(cmd, capture_output=True, text=True)
        if out.returncode != 0:
            print(f"{bench}: failed\n{out.stderr[-2000:]}")
            sys.exit(1)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        per = " -> ".join(map(str, r["per_iteration"]))
        pub = " -> ".join(map(str, PUBLISHED_COUNTS[bench]))
        print(f"{bench:10} {r['tasks']:>5} {per:>22} {pub:>14} {r['wall_s']:>7} {r['cpu_s']:>7} "
              f"{r['evaluations']:>11,} {r['lowlevel_nodes']:>8,} {r['peak_rss_mb']:>11}")


if __name__ == "__main__":
    main()
