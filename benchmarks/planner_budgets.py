"""How much work the lifted planner's calls need — the measurement behind the default work budgets.

Runs the shipped benchmarks with every lifted-planner call recorded and prints, per source: calls,
outcomes (solved / unsolvable / budget-exhausted / safety-net hits), the evaluations the *solved*
calls needed (median / p99 / max), the largest grounding, the slowest call in seconds, and the
margins the defaults leave: ``budget / max evaluations of a solved call`` and
``safety net / slowest call``. A default budget is sound when every source shows a margin >= 10 and
no safety-net hit (``ada.planning.budget``).

    .venv/bin/python benchmarks/planner_budgets.py --quick            # CI smoke: a few reference tasks
    .venv/bin/python benchmarks/planner_budgets.py                    # reference sets, replays, union, ALFRED
    .venv/bin/python benchmarks/planner_budgets.py --sources simulated --seeds 0 1   # simulated runs (slow)

Sources: ``reference`` (every reference Mini Minecraft task, ground-truth library, the environment's
planner), ``generated`` (freshly generated task sets, new seeds, ground-truth library), ``replay``
(``ada learn mining|crafting --llm published``), ``union`` (``ada evaluate compositional`` with the
published-run union), ``alfred`` (the 223 ALFRED tasks, ground-truth library), ``alfred-replay``
(``ada learn alfred --llm published``: learned libraries and candidate goals; slow), ``simulated`` (``ada
learn`` with the simulated model, a TEST DOUBLE, on the generated Mini Minecraft sets).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from ada.planning.budget import DEFAULT_MAX_EVALUATIONS, DEFAULT_MAX_GROUNDING, DEFAULT_SAFETY_SECONDS  # noqa: E402
from ada.planning.lifted.planner import LiftedPlanner  # noqa: E402

MINECRAFT = ("mining", "crafting", "crafting-exists", "compositional")


@dataclass
class Calls:
    """Every lifted-planner call made while a source ran (the planner class is wrapped in this process)."""

    rows: list[dict] = field(default_factory=list)

    def __enter__(self) -> "Calls":
        self._orig = LiftedPlanner.plan
        rows = self.rows

        def plan(planner, domain, problem, timeout=None):
            t0 = time.perf_counter()
            r = self._orig(planner, domain, problem, timeout)
            rows.append({"status": r.status.value, "evaluated": r.evaluated or 0, "grounding": r.grounding or 0,
                         "seconds": time.perf_counter() - t0, "problem": problem.name})
            return r

        LiftedPlanner.plan = plan
        return self

    def __exit__(self, *exc) -> None:
        LiftedPlanner.plan = self._orig


def pct(xs: list[float], q: float) -> float:
    if not xs:
        return 0.0
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(q * (len(xs) - 1))))]


def summarise(name: str, rows: list[dict], budget: int = DEFAULT_MAX_EVALUATIONS) -> dict:
    solved = [r for r in rows if r["status"] == "solved"]
    ev = [r["evaluated"] for r in solved]
    slowest = max((r["seconds"] for r in rows), default=0.0)
    out = {
        "source": name, "calls": len(rows), "solved": len(solved),
        "unsolvable": sum(r["status"] == "unsolvable" for r in rows),
        "budget_exhausted": sum(r["status"] == "budget-exhausted" for r in rows),
        "safety_net": sum(r["status"] == "timeout" for r in rows),
        "eval_median": statistics.median(ev) if ev else 0, "eval_p99": pct(ev, 0.99), "eval_max": max(ev, default=0),
        "grounding_max": max((r["grounding"] for r in rows), default=0),
        "slowest_s": round(slowest, 3),
        "slowest_solved_s": round(max((r["seconds"] for r in solved), default=0.0), 3),
    }
    out["budget"] = budget
    out["eval_margin"] = round(budget / out["eval_max"], 1) if out["eval_max"] else None
    out["net_margin"] = round(DEFAULT_SAFETY_SECONDS / slowest, 1) if slowest else None
    return out


# ----------------------------------------------------------------------------- sources


def plan_tasks(benchmark: str, tasks, limit: int | None) -> None:
    from ada.core.domain import Domain
    from ada.envs.registry import environment_for

    from ada.envs.registry import default_budget

    env = environment_for(benchmark)
    planner = env.planner(default_budget(benchmark))
    domain = Domain(env.vocabulary, env.ground_truth_library)
    for t in tasks[:limit]:
        planner.plan(domain, t.problem)


def source_reference(args) -> list[tuple[str, list[dict]]]:
    from ada.envs.registry import load_tasks

    out = []
    for b in MINECRAFT:
        tasks = load_tasks(b, source="reference", splits=None, data_root=args.data)
        with Calls() as c:
            plan_tasks(b, tasks, args.limit)
        out.append((f"reference {b} (ground truth)", c.rows))
    return out


def source_generated(args) -> list[tuple[str, list[dict]]]:
    from ada.envs.registry import load_tasks

    out = []
    for seed in args.seeds:
        for b in MINECRAFT:
            tasks = load_tasks(b, source="generated", seed=1000 + seed, splits=None)
            with Calls() as c:
                plan_tasks(b, tasks, args.limit)
            out.append((f"generated {b} seed {1000 + seed} (ground truth)", c.rows))
    return out


def _learn(benchmark: str, work: Path, **kw) -> None:
    from ada.runs.learning import learn_benchmark

    learn_benchmark(benchmark, work, **kw)


def source_replay(args) -> list[tuple[str, list[dict]]]:
    out = []
    for b, its in (("mining", 2), ("crafting", 3)):
        with Calls() as c:
            _learn(b, args.work / f"{b}-published", llm="published", iterations=its, data_root=args.data,
                   limit=args.limit)
        out.append((f"replay {b} (published GPT-3.5)", c.rows))
    return out


def source_union(args) -> list[tuple[str, list[dict]]]:
    from ada.runs.learning import evaluate_library, load_runs

    runs = [args.work / "mining-published", args.work / "crafting-published"]
    if not all((r / "library.pddl").exists() for r in runs):
        source_replay(args)
    lib, policy = load_runs(runs)
    with Calls() as c:
        evaluate_library(lib, "compositional", splits=("train",), check_station=False, policy=policy,
                         data_root=args.data, limit=args.limit)
    return [("union on compositional (published-run libraries)", c.rows)]


def source_alfred(args) -> list[tuple[str, list[dict]]]:
    from ada.envs.registry import load_tasks

    from ada.envs.registry import default_budget

    tasks = load_tasks("alfred", data_root=args.data)
    with Calls() as c:
        plan_tasks("alfred", tasks, args.limit)
    return [("ALFRED-223 (ground truth)", c.rows, default_budget("alfred").max_evaluations)]


def source_alfred_replay(args) -> list[tuple[str, list[dict], int]]:
    from ada.envs.registry import default_budget

    with Calls() as c:
        _learn("alfred", args.work / "alfred-published", llm="published", iterations=2, data_root=args.data,
               limit=args.limit)
    return [("replay alfred (published GPT-3.5, alfred-dev)", c.rows, default_budget("alfred").max_evaluations)]


def source_simulated(args) -> list[tuple[str, list[dict]]]:
    out = []
    for seed in args.seeds:
        for b in MINECRAFT:
            with Calls() as c:
                _learn(b, args.work / f"{b}-simulated-{seed}", llm=f"simulated:{seed}", source="generated",
                       seed=seed, limit=args.limit)
            out.append((f"simulated {b} seed {seed} (TEST DOUBLE)", c.rows))
    return out


SOURCES = {"reference": source_reference, "generated": source_generated, "replay": source_replay,
           "union": source_union, "alfred": source_alfred, "alfred-replay": source_alfred_replay,
           "simulated": source_simulated}
DEFAULT_SOURCES = ("reference", "generated", "replay", "union", "alfred")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sources", nargs="+", choices=sorted(SOURCES), default=list(DEFAULT_SOURCES))
    ap.add_argument("--limit", type=int, default=None, help="at most N tasks per set")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0], help="generated / simulated seeds")
    ap.add_argument("--data", default=None)
    ap.add_argument("--work", type=Path, default=None, help="where replay runs go (default: a temp dir)")
    ap.add_argument("--json", type=Path, default=None, help="write the summaries here")
    ap.add_argument("--quick", action="store_true", help="CI smoke: 3 reference tasks per set")
    args = ap.parse_args(argv)
    if args.quick:
        args.sources, args.limit = ["reference"], 3
    tmp = tempfile.TemporaryDirectory(prefix="ada-budgets-")
    args.work = args.work or Path(tmp.name)
    from ada.envs.registry import default_budget

    print(f"defaults: max_evaluations {DEFAULT_MAX_EVALUATIONS:,} (ALFRED's own: "
          f"{default_budget('alfred').max_evaluations:,}; a margin is against its source's budget), "
          f"max_grounding {DEFAULT_MAX_GROUNDING:,}, safety net {DEFAULT_SAFETY_SECONDS:g} s per call")
    summaries = []
    header = (f"{'source':52} {'calls':>6} {'solved':>6} {'unsolv':>6} {'budget':>6} {'net':>4} "
              f"{'eval med':>8} {'p99':>6} {'max':>6} {'ground max':>10} {'slowest s':>9} "
              f"{'eval margin':>11} {'net margin':>10}")
    print(header)
    for s in args.sources:
        for name, rows, *budget in SOURCES[s](args):
            m = summarise(name, rows, *budget)
            summaries.append(m)
            print(f"{name:52} {m['calls']:>6} {m['solved']:>6} {m['unsolvable']:>6} {m['budget_exhausted']:>6} "
                  f"{m['safety_net']:>4} {m['eval_median']:>8} {m['eval_p99']:>6} {m['eval_max']:>6} "
                  f"{m['grounding_max']:>10,} {m['slowest_s']:>9} {str(m['eval_margin']):>11} "
                  f"{str(m['net_margin']):>10}", flush=True)
    worst = min((m["eval_margin"] for m in summaries if m["eval_margin"]), default=None)
    nets = sum(m["safety_net"] for m in summaries)
    print(f"smallest evaluation margin: {worst}; safety-net hits: {nets}")
    if args.json:
        args.json.write_text(json.dumps(summaries, indent=1))
    return 0 if nets == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
