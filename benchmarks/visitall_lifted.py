"""The lifted planner on IPC-2011 Visitall (sequential satisficing): evaluations, time per evaluation.

Visitall's relaxed plans are long (one move per unvisited cell: over a hundred on instance 1), which
once made the relaxed-plan extraction quadratic in their length (50 ms per evaluation; the action
merging is indexed since 2026-12-24, ``ada/planning/lifted/heuristic.py``, ``_MergedActions``). For
each instance this prints the planner's status, its work counts, the plan length, the wall and CPU
time of the call and the CPU time per evaluation. The files are read from a local clone of
potassco/pddl-instances under ``--root`` (default ``$ADA_IPC_ROOT``, else ``~/.cache/ada/ipc``; see
``benchmarks/ipc_domains.py``)::

    .venv/bin/python benchmarks/visitall_lifted.py --instances 1-5
    .venv/bin/python benchmarks/visitall_lifted.py --instances 1 --max-evaluations 500   # a quick look
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

from ada.api import plan
from ada.planning.budget import DEFAULT_MAX_EVALUATIONS, PlanningBudget

DOMAIN_DIR = "pddl-instances/ipc-2011/domains/visit-all-sequential-satisficing"


def instance_numbers(spec: str) -> list[int]:
    """``1-5`` or ``1,3,7`` (or a mix) as a list of instance numbers."""
    out: list[int] = []
    for part in spec.split(","):
        lo, _, hi = part.partition("-")
        out.extend(range(int(lo), int(hi or lo) + 1))
    return out


def run(directory: Path, number: int, budget: PlanningBudget, timeout: float) -> dict:
    start, cpu = time.perf_counter(), time.process_time()
    r = plan(directory / "domain.pddl", directory / "instances" / f"instance-{number}.pddl",
             planner="lifted", budget=budget, timeout=timeout)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    return {"instance": number, "status": r.status.value, "evaluated": r.evaluated, "expanded": r.expanded,
            "generated": r.generated, "plan_length": len(r.plan.steps) if r.plan else None,
            "wall_s": round(wall, 2), "cpu_s": round(cpu, 2),
            "cpu_ms_per_evaluation": round(1000 * cpu / max(r.evaluated or 0, 1), 2)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", type=Path, default=Path(os.environ.get("ADA_IPC_ROOT", Path.home() / ".cache/ada/ipc")))
    ap.add_argument("--instances", default="1-5")
    ap.add_argument("--max-evaluations", type=int, default=DEFAULT_MAX_EVALUATIONS)
    ap.add_argument("--timeout", type=float, default=600.0, help="wall-clock safety net per call")
    ap.add_argument("--json", type=Path, help="also write the rows here")
    args = ap.parse_args()
    directory = args.root / DOMAIN_DIR
    if not (directory / "domain.pddl").exists():
        raise SystemExit(f"{directory} missing: clone potassco/pddl-instances under {args.root}")
    budget = PlanningBudget(max_evaluations=args.max_evaluations)
    rows = []
    for n in instance_numbers(args.instances):
        row = run(directory, n, budget, args.timeout)
        rows.append(row)
        print("  ".join(f"{k}={v}" for k, v in row.items()), flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2) + "\n")


if __name__ == "__main__":
    main()
