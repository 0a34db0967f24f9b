"""ALFRED bi-level planning benchmark: success per task type, planning time, peak memory.

    .venv/bin/python benchmarks/alfred_planning.py [--benchmark alfred-223] [--library gt]
        [--planner fd|lifted] [--no-prune] [--macros] [--limit N] [--every K] [--budget 50] [--timeout 60]
        [--json out.json]

For every task: bi-level planning + execution (``ada.envs.alfred.bilevel``) with the chosen library
and the hidden goal as the planning goal (the oracle setting). Prints one line per task, then
success per task type, median / p95 high-level planning time per task, and peak memory (this
process's RSS, and the largest planner subprocess's RSS).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import threading  # noqa: E402

import psutil  # noqa: E402

from ada.envs.alfred.operators import ground_truth_library, initial_library, reference_skill_library  # noqa: E402
from ada.envs.alfred.pruning import PrunedPlanner  # noqa: E402
from ada.envs.alfred.bilevel import ALFRED_BUDGET, solve  # noqa: E402
from ada.envs.alfred.tasks import load_benchmark  # noqa: E402

LIBRARIES = {"gt": ground_truth_library, "initial": initial_library, "reference": reference_skill_library}


def percentile(xs: list[float], q: float) -> float:
    if not xs:
        return float("nan")
    xs = sorted(xs)
    k = (len(xs) - 1) * q
    lo, hi = int(k), min(int(k) + 1, len(xs) - 1)
    return xs[lo] + (xs[hi] - xs[lo]) * (k - lo)


class ChildMemory:
    """Samples the summed RSS of this process's descendants (the planner processes) every 10 ms.

    (``RUSAGE_CHILDREN`` cannot be used: a forked child's high-water mark includes the parent's
    pages before ``exec``.)"""

    def __init__(self, interval: float = 0.01):
        self.interval, self.peak, self._stop = interval, 0, threading.Event()
        self._me = psutil.Process()
        self._t = threading.Thread(target=self._run, daemon=True)
        self._t.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            total = 0
            try:
                for c in self._me.children(recursive=True):
                    try:
                        total += c.memory_info().rss
                    except psutil.Error:
                        pass
            except psutil.Error:
                pass
            self.peak = max(self.peak, total)
            self._stop.wait(self.interval)

    def take(self) -> int:
        p, self.peak = self.peak, 0
        return p

    def stop(self) -> None:
        self._stop.set()
        self._t.join()


def make_planner(name: str, prune: bool):
    if name == "fd":
        from ada.planning.fast_downward import FastDownwardPlanner

        inner = FastDownwardPlanner()
    elif name == "lifted":
        from ada.planning.lifted import LiftedPlanner

        inner = LiftedPlanner()
    else:
        raise SystemExit(f"unknown planner {name}")
    return PrunedPlanner(inner) if prune else inner


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--benchmark", default="alfred-223")
    ap.add_argument("--library", default="gt", choices=sorted(LIBRARIES))
    ap.add_argument("--planner", default="fd", choices=("fd", "lifted"))
    ap.add_argument("--no-prune", action="store_true")
    ap.add_argument("--macros", action="store_true", help="simulator with heat/cool/clean macro actions")
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--every", type=int, default=1, help="run every k-th task only")
    ap.add_argument("--budget", type=int, default=ALFRED_BUDGET)
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--data", default=None)
    ap.add_argument("--json", default=None, help="write per-task results here")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)

    t0 = time.perf_counter()
    bench = load_benchmark(args.benchmark, args.data, limit=args.limit)
    t_load = time.perf_counter() - t0
    print(bench.summary(), f"(loaded in {t_load:.1f}s)")
    library = LIBRARIES[args.library]()
    planner = make_planner(args.planner, not args.no_prune)
    proc = psutil.Process()
    peak_self = proc.memory_info().rss
    rows = []
    mem = ChildMemory()
    for task in bench.tasks[:: max(1, args.every)]:
        t1 = time.perf_counter()
        res, _ = solve(task, library, planner, budget=args.budget, timeout=args.timeout, data_root=args.data,
                       macros=args.macros)
        wall = time.perf_counter() - t1
        peak_self = max(peak_self, proc.memory_info().rss)
        child_peak = mem.take()
        meta = dict(task.metadata)
        row = {
            "task": task.id, "type": meta["goal_prefix"], "success": res.success,
            "failure": res.failure.value if res.failure else "", "message": res.message,
            "plan_time": res.timing("plan"), "lowlevel_time": res.timing("lowlevel"), "wall": wall,
            "plan_length": len(res.plan) if res.plan else None, "actions": len(res.actions),
            "nodes": res.nodes_expanded, "planner_peak_rss_mb": child_peak / 2**20,
            "steps": len(res.steps), "multi_action_steps": sum(1 for s in res.steps if len(s.actions) > 1),
            "max_step_actions": max((len(s.actions) for s in res.steps), default=0),
        }
        rows.append(row)
        if not args.quiet:
            print(f"{'ok  ' if res.success else 'FAIL'} {row['plan_time']:6.2f}s plan {row['lowlevel_time']:5.2f}s low "
                  f"{row['nodes']:4d} nodes  {task.id}  {row['failure']} {res.message[:120]}", flush=True)

    by_type: dict[str, list[bool]] = defaultdict(list)
    for r in rows:
        by_type[r["type"]].append(r["success"])
    print()
    print(f"{'task type':42s} {'solved':>8s} {'tasks':>6s} {'rate':>7s}")
    for t in sorted(by_type):
        v = by_type[t]
        print(f"{t:42s} {sum(v):8d} {len(v):6d} {100 * sum(v) / len(v):6.1f}%")
    n_ok = sum(r["success"] for r in rows)
    print(f"{'all':42s} {n_ok:8d} {len(rows):6d} {100 * n_ok / max(1, len(rows)):6.1f}%")
    pt = [r["plan_time"] for r in rows]
    wt = [r["wall"] for r in rows]
    mem.stop()
    child = [r["planner_peak_rss_mb"] for r in rows]
    print()
    print(f"planning time per task: median {statistics.median(pt) if pt else float('nan'):.3f}s  "
          f"p95 {percentile(pt, 0.95):.3f}s  max {max(pt) if pt else float('nan'):.3f}s")
    print(f"wall time per task (plan + low-level + execution): median {statistics.median(wt) if wt else float('nan'):.3f}s  "
          f"p95 {percentile(wt, 0.95):.3f}s")
    print(f"peak RSS: this process {peak_self / 2**20:.0f} MB; planner processes per task (sampled every 10 ms): "
          f"median {statistics.median(child) if child else 0:.0f} MB, max {max(child, default=0):.0f} MB")
    steps = sum(r["steps"] for r in rows)
    multi = sum(r["multi_action_steps"] for r in rows)
    nodes = [r["nodes"] for r in rows]
    print(f"high-level steps executed: {steps}, refined by more than one primitive action: {multi}; "
          f"low-level expansions per task: median {statistics.median(nodes) if nodes else 0:.0f}, max {max(nodes, default=0)}")
    print(f"planner {planner.name}, library {args.library} ({len(library)} operators), budget {args.budget}"
          f"{', macro actions' if args.macros else ''}")
    failures = [r for r in rows if not r["success"]]
    if failures:
        print("\nfailures:")
        for r in failures:
            print(f"  {r['task']}: {r['failure']} {r['message'][:200]}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
