"""Mini Minecraft high-level planning with the full ground-truth library: the lifted planner.

For each benchmark (mining, crafting, crafting-exists, compositional; train + valid) every task is
planned with ``LiftedPlanner`` on the reference 29-operator domain, every plan is validated on the
symbolic model (``ada.planning.validate``), and the script prints per benchmark: tasks, solved
(and valid), median / p95 / max planning time (wall clock of ``plan()``: normalise, prune, ground,
search), and the peak RSS of the process that planned that benchmark. Each benchmark runs in its
own fresh Python process, so its peak RSS (``resource.getrusage(RUSAGE_SELF).ru_maxrss``) is the
whole process's high-water mark: interpreter, imports, data and planner included.

    .venv/bin/python benchmarks/minecraft_planning.py            # full sweep (~ a few minutes)
    .venv/bin/python benchmarks/minecraft_planning.py --limit 5  # CI smoke
    .venv/bin/python benchmarks/minecraft_planning.py --fd       # + Fast Downward on one mining task
    .venv/bin/python benchmarks/minecraft_planning.py --phases   # + the planner's phases (prune, ground, heuristic, search)
    .venv/bin/python benchmarks/minecraft_planning.py --union RUN_MINING RUN_CRAFTING --seeds 101 102 103 104 105
    .venv/bin/python benchmarks/minecraft_planning.py --slowest 3  # + each set's 3 slowest tasks (either mode)

``--union``: what ``ada evaluate compositional --run RUN_MINING --run RUN_CRAFTING --no-check-station``
does (for a fresh set with ``--source generated --seed S``: bi-level planning and execution with the
union of the two run directories' libraries and policies, injective parameters, default work budgets), on the reference compositional set and on
freshly generated compositional sets (``--seeds``; the reference sizes). Per set: tasks solved, the
lifted planner's calls, their outcomes, and the planner time per task (all its calls: CPU and wall
clock, median and max) and evaluations per call (max). The run directories come from ``ada learn
mining --llm published --out RUN_MINING`` and ``ada learn crafting --llm published --iterations 3
--out RUN_CRAFTING``.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

DATASETS = {
    "mining": "crafting_world_v20230204_mining_only",
    "crafting": "crafting_world_v20230829_crafting_only",
    "crafting-exists": "crafting_world_v20230829_crafting_only_exists",
    "compositional": "crafting_world_v20230913_mixed",
}
DOMAIN = "ada-reference/data/domains/crafting_world_teleport/domain.pddl"


def _paths(data: Path, bench: str) -> tuple[Path, Path]:
    return data / DOMAIN, data / "ada-reference/data/dataset" / DATASETS[bench] / "dataset.json"


def run_benchmark(data: Path, bench: str, limit: int | None, timeout: float) -> dict:
    from ada.pddl import parse_domain, parse_problem
    from ada.planning.lifted import LiftedPlanner
    from ada.planning.validate import validate_plan

    dom_path, ds_path = _paths(data, bench)
    domain = parse_domain(dom_path.read_text(), source=str(dom_path))
    records = json.loads(ds_path.read_text())
    tasks = [r for split in ("train", "valid") for r in records[split]]
    if limit is not None:
        tasks = tasks[:limit]
    planner = LiftedPlanner()
    times, cpus, lengths, failures, expanded = [], [], [], [], []
    phases: dict[str, float] = {}  # the planner's own timings, summed over the tasks
    evaluations = 0
    per_task: list[tuple[float, str, int]] = []  # (cpu s, task, evaluations)
    for r in tasks:
        problem = parse_problem(r["problem_pddl"], source=f"{bench}/{r['split']}/{r['problem_id']}")
        t0, c0 = time.perf_counter(), time.process_time()
        res = planner.plan(domain, problem, timeout=timeout)
        dt = time.perf_counter() - t0
        times.append(dt)
        cpus.append(time.process_time() - c0)
        per_task.append((cpus[-1], f"{r['split']}/{r['problem_id']}", res.evaluated or 0))
        for phase, seconds in res.timings:
            phases[phase] = phases.get(phase, 0.0) + seconds
        evaluations += res.evaluated or 0
        valid = res.solved and validate_plan(domain, problem, res.plan).valid
        if valid:
            lengths.append(len(res.plan))
            expanded.append(res.expanded or 0)
        else:
            failures.append(f"{r['split']}/{r['problem_id']}: {res.status.value} {res.message}")
    times.sort()
    cpus.sort()
    return {
        "benchmark": bench,
        "tasks": len(tasks),
        "solved": len(lengths),
        "median_s": statistics.median(times) if times else 0.0,
        "p95_s": times[max(0, -(-95 * len(times) // 100) - 1)] if times else 0.0,
        "max_s": times[-1] if times else 0.0,
        "cpu_median_s": statistics.median(cpus) if cpus else 0.0,
        "cpu_p95_s": cpus[max(0, -(-95 * len(cpus) // 100) - 1)] if cpus else 0.0,
        "cpu_max_s": cpus[-1] if cpus else 0.0,
        "mean_plan_length": statistics.mean(lengths) if lengths else 0.0,
        "median_expanded": statistics.median(expanded) if expanded else 0,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "phases_s": {k: round(v, 2) for k, v in phases.items()},
        "evaluations": evaluations,
        "slowest": [[t, round(c, 3), e] for c, t, e in sorted(per_task, reverse=True)],
        "failures": failures,
    }


def fast_downward_once(data: Path, timeout: float) -> str:
    try:
        from ada.planning.fast_downward import FastDownwardPlanner
    except ImportError as e:  # pragma: no cover
        return f"Fast Downward adapter unavailable ({e})"
    from ada.pddl import parse_domain, parse_problem

    dom_path, ds_path = _paths(data, "mining")
    domain = parse_domain(dom_path.read_text())
    rec = json.loads(ds_path.read_text())["train"][0]
    problem = parse_problem(rec["problem_pddl"])
    t0 = time.perf_counter()
    res = FastDownwardPlanner().plan(domain, problem, timeout=timeout)
    dt = time.perf_counter() - t0
    from ada.planning.lifted import LiftedPlanner

    t1 = time.perf_counter()
    lres = LiftedPlanner().plan(domain, problem, timeout=timeout)
    dl = time.perf_counter() - t1
    return (f"mining train/{rec['problem_id']}: Fast Downward (lama-first, via ada.planning.fast_downward) "
            f"{res.status.value} in {dt:.2f} s; lifted {lres.status.value} in {dl:.3f} s")


def _slowest(rows, k: int) -> str:
    """``task cpu s / evaluations`` of the ``k`` slowest tasks (rows: [task, cpu s, evaluations])."""
    return ", ".join(f"{t} {c:.2f} s / {e:,} ev" for t, c, e in rows[:k])


def union_sets(runs: list[Path], seeds: list[int], data: Path, limit: int | None, slowest: int = 0) -> bool:
    """Evaluate the union of the run directories' libraries on compositional sets (see --union)."""
    from ada.runs.learning import evaluate_library, load_runs
    from ada.planning.lifted.planner import LiftedPlanner

    lib, policy = load_runs(runs)
    calls: list[dict] = []
    orig = LiftedPlanner.plan

    def done(i, n, tid, solved):  # the calls since the last finished task were this task's
        for c in calls:
            c.setdefault("task", tid)

    def plan(self, domain, problem, timeout=None):
        t0, c0 = time.perf_counter(), time.process_time()
        r = orig(self, domain, problem, timeout)
        calls.append({"status": r.status.value, "evaluated": r.evaluated or 0,
                      "wall": time.perf_counter() - t0, "cpu": time.process_time() - c0})
        return r

    print(f"union of {len(lib)} operators from {', '.join(map(str, runs))}; default work budgets")
    print(f"{'set':36} {'solved':>9} {'calls':>5} {'budget':>6} {'net':>3} {'cpu/task med':>12} {'max':>6} "
          f"{'wall/task med':>13} {'max':>6} {'evals/call max':>14}  unsolved")
    ok = True
    LiftedPlanner.plan = plan
    try:
        for source, seed in [("reference", 0)] + [("generated", s) for s in seeds]:
            calls.clear()
            res = evaluate_library(lib, "compositional", source=source, seed=seed, check_station=False,
                                   policy=policy, data_root=data, limit=limit, on_task=done)
            per_task: dict[str, list[dict]] = {}
            for c in calls:
                per_task.setdefault(c["task"], []).append(c)
            cpu = sorted(sum(c["cpu"] for c in cs) for cs in per_task.values())
            wall = sorted(sum(c["wall"] for c in cs) for cs in per_task.values())
            name = "reference compositional" if source == "reference" else f"generated compositional seed {seed}"
            unsolved = [f for f, _ in res.failures]
            print(f"{name:36} {len(res.solved):>4}/{res.n_tasks:<4} "
                  f"{len(calls):>5} {sum(c['status'] == 'budget-exhausted' for c in calls):>6} "
                  f"{sum(c['status'] == 'timeout' for c in calls):>3} {statistics.median(cpu) if cpu else 0:12.3f} "
                  f"{cpu[-1] if cpu else 0:6.2f} {statistics.median(wall) if wall else 0:13.3f} {wall[-1] if wall else 0:6.2f} "
                  f"{max((c['evaluated'] for c in calls), default=0):>14}  {' '.join(unsolved)}", flush=True)
            if slowest:
                rows = sorted(([t, sum(c["cpu"] for c in cs), max(c["evaluated"] for c in cs)]
                               for t, cs in per_task.items()), key=lambda x: -x[1])
                print(f"    slowest (CPU, max evaluations per call): {_slowest(rows, slowest)}", flush=True)
            ok = ok and not unsolved
    finally:
        LiftedPlanner.plan = orig
    print("cpu/wall per task = all lifted-planner calls of the task (retries included); budget = calls that "
          "exhausted the evaluation budget; net = safety-net hits (non-reproducible).")
    return ok


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", type=Path, default=None, help="benchmark data root (default: ../shared/data or $ADA_DATA)")
    ap.add_argument("--limit", type=int, default=None, help="plan only the first N tasks of each benchmark")
    ap.add_argument("--timeout", type=float, default=60.0, help="per-task planner timeout in seconds")
    ap.add_argument("--benchmarks", default=",".join(DATASETS), help="comma-separated subset")
    ap.add_argument("--fd", action="store_true", help="also time Fast Downward on one mining task")
    ap.add_argument("--json", action="store_true", help="print one JSON line per benchmark")
    ap.add_argument("--phases", action="store_true",
                    help="also print, per benchmark, the planner's phases (wall seconds summed over the tasks) "
                         "and its evaluations")
    ap.add_argument("--union", nargs=2, type=Path, default=None, metavar=("RUN_MINING", "RUN_CRAFTING"),
                    help="evaluate the union of two published-run directories on compositional sets")
    ap.add_argument("--seeds", type=int, nargs="*", default=[], help="with --union: generated compositional seeds")
    ap.add_argument("--slowest", type=int, default=0, metavar="K",
                    help="also print, per set, the K slowest tasks with their CPU seconds and evaluations")
    ap.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    from ada.io.paths import data_root

    data = args.data if args.data is not None else data_root()
    if args.worker:
        print(json.dumps(run_benchmark(data, args.worker, args.limit, args.timeout)))
        return 0
    if not (data / DOMAIN).exists():
        print(f"benchmark data not found at {data} (use --data or ADA_DATA)", file=sys.stderr)
        return 2
    if args.union:
        return 0 if union_sets(list(args.union), args.seeds, data, args.limit, args.slowest) else 1
    ok = True
    print(f"{'benchmark':16} {'tasks':>5} {'solved':>6} {'median s':>9} {'p95 s':>7} {'max s':>7} "
          f"{'cpu med':>8} {'p95':>6} {'max':>6} {'max/med':>7} {'len':>5} {'exp':>5} {'peak RSS MB':>11}")
    for bench in [b for b in args.benchmarks.split(",") if b]:
        cmd = [sys.executable, __file__, "--worker", bench, "--data", str(data), "--timeout", str(args.timeout)]
        if args.limit is not None:
            cmd += ["--limit", str(args.limit)]
        out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
        r = json.loads(out.strip().splitlines()[-1])
        if args.json:
            print(json.dumps(r))
        else:
            ratio = r['cpu_max_s'] / r['cpu_median_s'] if r['cpu_median_s'] else 0.0
            print(f"{bench:16} {r['tasks']:5d} {r['solved']:6d} {r['median_s']:9.3f} {r['p95_s']:7.3f} "
                  f"{r['max_s']:7.2f} {r['cpu_median_s']:8.3f} {r['cpu_p95_s']:6.3f} {r['cpu_max_s']:6.2f} {ratio:7.1f} "
                  f"{r['mean_plan_length']:5.1f} {r['median_expanded']:5.0f} {r['peak_rss_mb']:11.1f}")
            if args.phases:
                parts = "  ".join(f"{k} {v:.1f}" for k, v in r["phases_s"].items())
                print(f"    phases, s summed over tasks: {parts}; evaluations {r['evaluations']:,}")
            if args.slowest:
                print(f"    slowest (CPU, evaluations): {_slowest(r['slowest'], args.slowest)}")
        for f in r["failures"]:
            print(f"    not solved: {f}")
        ok = ok and r["solved"] == r["tasks"]
    print("time = wall clock of LiftedPlanner.plan (normalise + prune + ground + search); validation excluded;")
    print("cpu = the same call's CPU seconds of the process (robust to other jobs on the machine); max/med on cpu.")
    print("peak RSS = ru_maxrss of the fresh process that planned the benchmark (interpreter and data included).")
    if args.fd:
        print(fast_downward_once(data, args.timeout))
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
