"""Where a learning run's planner work goes: every planner call of every iteration, by how it ended.

Each attempt in a run directory's ``iterations/<i>/tasks.json`` is one high-level planner call (with
its low-level refinement). The script sorts them into

- **solved** — the attempt passed the hidden goal;
- **failed in execution** — a plan was found, but a step missed its subgoal, the simulator rejected
  it, or the hidden goal was false at the end (the goal is planned again without the failed operator:
  operator retries);
- **proved unsolvable** — the planner proved the goal unreachable (relaxed reachability, the
  projection proof, or an exhausted search space);
- **budget exhausted** — the planner's work budget ran out (no answer);
- **planner error** — the planner failed on the problem (e.g. a grounding too large);
- **safety net** — a wall-clock safety net stopped the call (non-reproducible; should never occur),

and prints, per benchmark and iteration, the calls and the planner evaluations of each kind, plus the
goals the LLM step rejected before any planner saw them (repair), which cost no planner work.

    .venv/bin/python benchmarks/learning_cost.py                          # the four shipped cassettes' default runs
    .venv/bin/python benchmarks/learning_cost.py mining compositional     # some of them
    .venv/bin/python benchmarks/learning_cost.py --run runs/alfred-sim    # an existing run directory
    .venv/bin/python benchmarks/learning_cost.py alfred --llm simulated   # any ``ada learn`` arguments after the name
    .venv/bin/python benchmarks/learning_cost.py --smoke                  # CI smoke: Mining, checks the table adds up

Each benchmark runs ``ada learn BENCH`` (its default: the project cassette of the simulated model, a
TEST DOUBLE, not an LLM) in a fresh process into a temporary run directory; the wall time printed is
that process's. Every figure but the wall time is deterministic (counted work).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from ada.steps.bilevel import TaskFailure  # noqa: E402
from ada.planning.base import PlanStatus  # noqa: E402

KINDS = ("solved", "failed in execution", "proved unsolvable", "budget exhausted", "planner error", "safety net")
EXECUTION_FAILURES = {f.value for f in (TaskFailure.SUBGOAL_FAILED, TaskFailure.EXECUTION_FAILED,
                                        TaskFailure.HIDDEN_GOAL_NOT_REACHED, TaskFailure.UNKNOWN_OPERATOR,
                                        TaskFailure.BAD_STEP)}


def kind_of(attempt: dict) -> str:
    """The class of one recorded attempt (see the module docstring). A planner call without a plan
    is recorded as ``plan-not-found`` with the message ``planner NAME: STATUS ...`` (``ada.steps.bilevel``)."""
    if attempt.get("success"):
        return "solved"
    failure = attempt.get("failure", "")
    if failure == TaskFailure.NON_REPRODUCIBLE.value:
        return "safety net"
    if failure in EXECUTION_FAILURES:
        return "failed in execution"
    status = attempt.get("message", "").partition(": ")[2].split(" ", 1)[0]
    if status == PlanStatus.LIMIT.value:
        return "budget exhausted"
    if status == PlanStatus.UNSOLVABLE.value:
        return "proved unsolvable"
    return "planner error"


def run_cost(run_dir: Path) -> list[dict]:
    """Per iteration: calls and evaluations per kind, goal rejections, tasks solved."""
    out = []
    for it_dir in sorted((run_dir / "iterations").iterdir(), key=lambda p: int(p.name)):
        records = json.loads((it_dir / "tasks.json").read_text())
        calls, evals = Counter(), Counter()
        rejected = 0
        for rec in records:
            rejected += len(rec.get("goal_rejections", []))
            for a in rec.get("attempts", []):
                k = kind_of(a)
                calls[k] += 1
                evals[k] += int(a.get("work", {}).get("evaluations", 0))
        out.append({"iteration": int(it_dir.name), "tasks": len(records),
                    "solved": sum(1 for r in records if r.get("solved")),
                    "calls": dict(calls), "evaluations": dict(evals), "goals_rejected": rejected})
    return out


def learn(bench: str, extra: list[str], out: Path) -> float:
    cmd = [str(ROOT / ".venv/bin/ada") if (ROOT / ".venv/bin/ada").exists() else "ada",
           "learn", bench, "--out", str(out), *extra]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout[-2000:]}{r.stderr[-2000:]}")
    return wall


def table(name: str, cost: list[dict], wall: float | None) -> str:
    lines = [f"## {name}" + (f"  (wall {wall:.1f} s)" if wall is not None else ""),
             "| iteration | solved | goals rejected by repair | " + " | ".join(f"{k}: calls / evaluations" for k in KINDS)
             + " | total evaluations |",
             "|---|---|---|" + "---|" * len(KINDS) + "---|"]
    tot_calls, tot_evals, tot_rej = Counter(), Counter(), 0
    for c in cost:
        tot_calls.update(c["calls"])
        tot_evals.update(c["evaluations"])
        tot_rej += c["goals_rejected"]
        cells = [f"{c['calls'].get(k, 0):,} / {c['evaluations'].get(k, 0):,}" for k in KINDS]
        lines.append(f"| {c['iteration']} | {c['solved']}/{c['tasks']} | {c['goals_rejected']:,} | "
                     + " | ".join(cells) + f" | {sum(c['evaluations'].values()):,} |")
    cells = [f"{tot_calls.get(k, 0):,} / {tot_evals.get(k, 0):,}" for k in KINDS]
    lines.append(f"| all | | {tot_rej:,} | " + " | ".join(cells) + f" | {sum(tot_evals.values()):,} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("benchmark", nargs="*", help="benchmarks to learn (default: the four shipped cassettes)")
    ap.add_argument("--run", action="append", type=Path, default=[], help="an existing run directory (repeatable)")
    ap.add_argument("--smoke", action="store_true", help="Mining only, and check the table adds up")
    ap.add_argument("--json", type=Path, help="also write the figures as JSON")
    args, extra = ap.parse_known_args(argv)
    results = {}
    for run in args.run:
        results[str(run)] = (run_cost(run), None)
    benches = args.benchmark or ([] if args.run else (["mining"] if args.smoke else
                                                     ["mining", "crafting", "crafting-exists", "compositional"]))
    for bench in benches:
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "run"
            wall = learn(bench, extra, out)
            results[bench + (" " + " ".join(extra) if extra else "")] = (run_cost(out), wall)
    for name, (cost, wall) in results.items():
        print(table(name, cost, wall))
        print()
        if args.smoke:  # every solved task has exactly one solved call; every call has a kind
            for c in cost:
                assert c["calls"].get("solved", 0) == c["solved"], c
                assert set(c["calls"]) <= set(KINDS), c
    if args.json:
        args.json.write_text(json.dumps({k: {"iterations": c, "wall_s": w} for k, (c, w) in results.items()},
                                        indent=1, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
