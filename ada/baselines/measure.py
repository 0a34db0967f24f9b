"""Measure the baselines on the Mini Minecraft training tasks and print the figures.

    .venv/bin/python -m ada.baselines.measure                      # Low-level Planning Only, published goals
    .venv/bin/python -m ada.baselines.measure --simulated          # all three with the test double
    .venv/bin/python -m ada.baselines.measure --bench mining --no-policy

Low-level Planning Only with the published goal proposals uses the published runs' replay settings
(``ada.runs.replay.replay_setting``): ``published:mining?iterations=nearest&on_miss=empty`` on the 100
Mining training tasks, ``published:crafting?...`` on the 100 Crafting-exists tasks with
``check_station=False`` (the authors' crafting simulator), 4 goal completions per task, the
published runs' goal-supervised tasks (train_0..2), 2 rounds. Numbers measured with the simulated
model are a TEST DOUBLE's, never an LLM's, and are labelled so.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from ada.baselines.config import BaselineConfig
from ada.baselines.run import PAPER_RESULTS, baseline_name, run_baseline

PAPER_KEY = {"mining": "mining", "crafting-exists": "crafting", "crafting": "crafting", "compositional": "compositional"}


def measure_published(bench: str, *, use_policy: bool = True, iterations: int | None = None, limit: int | None = None,
                      budget: int | None = None, check_station: bool | None = None) -> dict:
    from ada.envs.registry import environment_for, load_tasks
    from ada.llm import make_llm
    from ada.runs.replay import published_task_set, replay_setting

    bench = published_task_set(bench)
    tasks = load_tasks(bench)
    rs = replay_setting(bench, tasks, check_station=check_station)
    env = environment_for(bench, check_station=rs.check_station)
    llm = make_llm(rs.llm_spec)
    rounds = {} if iterations is None else {"iterations": iterations}  # None: the replay's own
    config = BaselineConfig.from_ada(rs.config, use_policy=use_policy, budget=budget, **rounds)
    run_tasks = tasks[:limit] if limit else tasks
    t0 = time.perf_counter()
    result = run_baseline("lowlevel-only", run_tasks, env, llm, config)
    row = _row("lowlevel-only", bench, result, time.perf_counter() - t0, rs.llm_spec,
               supervised=set(config.supervised_ids or ()), check_station=rs.check_station)
    first = result.iterations[0].tasks if result.iterations else ()
    row["no_goal_candidate"] = sum(1 for r in first if not r.goals)
    row["budget"] = budget if budget is not None else env.low_level_budget
    row["policy"] = use_policy
    return row


def measure_simulated(name: str, bench: str, *, seed: int = 0, limit: int | None = None,
                      iterations: int | None = None) -> dict:
    from ada.baselines.simulated import simulated_llm
    from ada.envs.registry import environment_for, load_tasks
    from ada.steps import supervised_tasks
    from ada.runs.replay import PUBLISHED_CHECK_STATION, PUBLISHED_FOR_BENCHMARK

    tasks = load_tasks(bench)
    run_tasks = tasks[:limit] if limit else tasks
    station = PUBLISHED_CHECK_STATION.get(PUBLISHED_FOR_BENCHMARK.get(bench, ""), True)
    env = environment_for(bench, check_station=station)
    llm = simulated_llm(run_tasks, seed=seed, check_station=station)
    config = BaselineConfig(seed=seed, **({} if iterations is None else {"iterations": iterations}))
    supervised = {t.id for t in supervised_tasks(run_tasks, config)} if name == "lowlevel-only" else set()
    t0 = time.perf_counter()
    result = run_baseline(name, run_tasks, env, llm, config)
    return _row(name, bench, result, time.perf_counter() - t0, f"simulated:{seed} (TEST DOUBLE)",
                supervised=supervised, check_station=station)


def _row(name, bench, result, seconds, llm, *, supervised=frozenset(), check_station=True) -> dict:
    paper = PAPER_RESULTS[name].get(PAPER_KEY.get(bench, bench))
    return {
        "baseline": name,
        "benchmark": bench,
        "llm": llm,
        "check_station": check_station,
        "tasks": result.n_tasks,
        "solved": result.solved_count,
        "solved_by_round": [result.solved_after(i) for i in range(len(result.iterations))],
        "solved_excluding_supervised": len(result.solved_ids - set(supervised)),
        "supervised": len(supervised),
        "paper_percent": paper,
        "failures_last_round": dict(result.iterations[-1].failures_by_reason) if result.iterations else {},
        "seconds": round(seconds, 1),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", action="append", help="mining, crafting-exists, compositional (repeatable)")
    ap.add_argument("--simulated", action="store_true", help="run all three baselines with the test double")
    ap.add_argument("--baseline", action="append", help="with --simulated: which baselines")
    ap.add_argument("--no-policy", action="store_true", help="plain BFS (no learned low-level policy)")
    ap.add_argument("--check-station", choices=("yes", "no"), default=None,
                    help="override the replay setting's station check (crafting: no)")
    ap.add_argument("--iterations", type=int, default=None, help="rounds (default: the configuration's)")
    ap.add_argument("--budget", type=int, action="append", help="node budget(s) of the low-level search")
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    rows = []
    if args.simulated:
        benches = args.bench or ["mining", "crafting-exists"]
        names = [baseline_name(b) for b in (args.baseline or ["lowlevel-only", "subgoals", "code-policy"])]
        for bench in benches:
            for name in names:
                rows.append(measure_simulated(name, bench, limit=args.limit, iterations=args.iterations))
                _print(rows[-1], args.json)
    else:
        for bench in args.bench or ["mining", "crafting-exists"]:
            for budget in args.budget or [None]:
                rows.append(measure_published(bench, use_policy=not args.no_policy, iterations=args.iterations,
                                              limit=args.limit, budget=budget,
                                              check_station=None if args.check_station is None
                                              else args.check_station == "yes"))
                _print(rows[-1], args.json)
    return 0


def _print(row: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(row, sort_keys=True), flush=True)
        return
    pct = 100.0 * row["solved"] / row["tasks"] if row["tasks"] else 0.0
    print(f"{row['baseline']:14s} {row['benchmark']:16s} {row['solved']:3d}/{row['tasks']} ({pct:.0f}%) "
          f"by round {row['solved_by_round']}  w/o supervised {row['solved_excluding_supervised']}  "
          f"paper {row['paper_percent']}%  [{row['llm']}; check_station={row['check_station']}"
          f"{'; budget ' + str(row['budget']) if 'budget' in row else ''}"
          f"{'; policy ' + ('on' if row['policy'] else 'off') if 'policy' in row else ''}"
          f"{'; no goal proposed for ' + str(row['no_goal_candidate']) if 'no_goal_candidate' in row else ''}]  "
          f"{row['seconds']} s  failures {row['failures_last_round']}", flush=True)


if __name__ == "__main__":
    sys.exit(main())
