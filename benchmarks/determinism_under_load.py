"""Results decided by work, never by the clock: the same command, idle and with CPU-bound competitors.

Runs an ``ada`` command twice — once on the machine as it is, once while ``--burners`` CPU-bound
processes (default 2: every core of a 2-core machine) compete for the cores — and compares what each
run produced: for ``evaluate`` the JSON result (solved ids, failures, per-task work counts), for
``learn`` the whole run directory, byte by byte. Prints wall times, the slow-down, safety-net hits
and whether the results are identical; exits 1 if they differ.

    .venv/bin/python benchmarks/determinism_under_load.py evaluate           # union on Compositional
    .venv/bin/python benchmarks/determinism_under_load.py learn              # ada learn crafting --llm published
    .venv/bin/python benchmarks/determinism_under_load.py evaluate --quick   # CI smoke (3 generated tasks)

``evaluate`` needs the published-run libraries: ``--runs DIR DIR`` (made with ``ada learn mining|crafting
--llm published`` if absent, into ``--work``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import multiprocessing as mp
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _published import published_runs

ROOT = Path(__file__).resolve().parents[1]
ADA = [sys.executable, "-m", "ada"]


def burn(stop) -> None:  # pragma: no cover - runs in a child process
    x = 0
    while not stop.is_set():
        for i in range(100_000):
            x = (x * 31 + i) % 1_000_003


class Burners:
    """``n`` CPU-bound processes for the duration of a ``with`` block."""

    def __init__(self, n: int):
        self.n = n

    def __enter__(self) -> "Burners":
        ctx = mp.get_context("fork")
        self.stop = ctx.Event()
        self.procs = [ctx.Process(target=burn, args=(self.stop,), daemon=True) for _ in range(self.n)]
        for p in self.procs:
            p.start()
        return self

    def __exit__(self, *exc) -> None:
        self.stop.set()
        for p in self.procs:
            p.join(timeout=5)
            if p.is_alive():
                p.kill()


def run(cmd: list[str], env: dict[str, str]) -> tuple[float, subprocess.CompletedProcess]:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    if proc.returncode not in (0,):
        sys.stderr.write(proc.stdout[-2000:] + proc.stderr[-2000:])
        raise SystemExit(f"command failed ({proc.returncode}): {' '.join(cmd)}")
    return time.perf_counter() - t0, proc


def tree(root: Path) -> dict[str, str]:
    from ada.experiments.store import file_tree

    return {name: hashlib.sha256(data).hexdigest() for name, data in file_tree(root).items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("what", choices=("evaluate", "learn"))
    ap.add_argument("--burners", type=int, default=2)
    ap.add_argument("--runs", nargs="*", type=Path, default=None, help="published-run directories for evaluate")
    ap.add_argument("--work", type=Path, default=None)
    ap.add_argument("--quick", action="store_true", help="CI smoke: 3 generated crafting tasks, ground-truth library")
    args = ap.parse_args(argv)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    tmp = tempfile.TemporaryDirectory(prefix="ada-load-")
    work = args.work or Path(tmp.name)
    work.mkdir(parents=True, exist_ok=True)

    if args.what == "evaluate":
        if args.quick:
            gt = work / "gt.pddl"
            code = ("from ada.envs.minecraft import ground_truth_domain; "
                    f"open({str(gt)!r}, 'w').write(ground_truth_domain().to_pddl())")
            subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, check=True)
            cmd = ADA + ["evaluate", "crafting", "--library", str(gt), "--source", "generated", "--limit", "3", "--json"]
        else:
            runs = args.runs or published_runs(work, env)
            cmd = ADA + ["evaluate", "compositional", *sum((["--run", str(r)] for r in runs), []),
                         "--no-check-station", "--split", "train", "--json"]
        results = []
        for label, n in (("as is", 0), (f"{args.burners} CPU-bound competitors", args.burners)):
            with Burners(n):
                wall, proc = run(cmd, env)
            results.append((label, wall, json.loads(proc.stdout)))
        (l0, w0, a), (l1, w1, b) = results
        same = a == b
        print(f"command: {' '.join(cmd[2:])}")
        for label, wall, r in results:
            print(f"  {label:28} {wall:8.1f} s  solved {r['solved']}/{r['n_tasks']}  non-reproducible "
                  f"{len(r['non_reproducible'])}  planner evaluations {r['work']['evaluations']:,}  "
                  f"low-level nodes {r['work']['lowlevel_nodes']:,}")
        print(f"slow-down under load: {w1 / w0:.2f}x; results (solved ids, failures, per-task work) identical: {same}")
        return 0 if same and not a["non_reproducible"] else 1

    dirs = []
    for i, n in enumerate((0, args.burners)):
        d = work / f"run{i}"
        cmd = ADA + ["learn", "crafting", "--llm", "published", "--iterations", "3", "--out", str(d)]
        if args.quick:
            cmd = ADA + ["learn", "mining", "--llm", "simulated", "--limit", "4", "--iterations", "1", "--out", str(d)]
        with Burners(n):
            wall, _ = run(cmd, env)
        dirs.append((d, wall, n))
    (d0, w0, _), (d1, w1, n1) = dirs
    t0, t1 = tree(d0), tree(d1)
    from ada.experiments.store import differing_files

    differ = differing_files(t0, t1)
    summary = json.loads((d0 / "summary.json").read_text())
    print(f"command: {' '.join(cmd[2:-2])}")
    print(f"  as is: {w0:.1f} s; with {n1} CPU-bound competitors: {w1:.1f} s (slow-down {w1 / w0:.2f}x)")
    print(f"  solved per iteration: {[it['solved_after'] for it in summary['iterations']]}; "
          f"non-reproducible: {len(summary.get('non_reproducible', []))}")
    print(f"  run directories: {len(t0)} files; differing: {differ or 'none'} -> identical: {not differ}")
    return 0 if not differ else 1


if __name__ == "__main__":
    raise SystemExit(main())
