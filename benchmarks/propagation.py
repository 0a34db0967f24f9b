"""The lifted planner's cost propagation, compiled (numba) against the reference loop in Python,
on the states its searches really evaluate.

Plans reference Mini Minecraft tasks with the ground-truth library and records every state the
heuristic evaluates; then, per task, builds the heuristic twice on the same grounded task (once
per propagation, ``ada.planning.lifted.propagation``) and times, on those states, the whole
evaluation (propagation and the three relaxed plans) and the propagation alone (to the goal's
cost). Prints per set the states timed, the time per evaluation both ways, the median of the
per-task ratios, and how many evaluations differ between the two (must be 0: the compiled loop
is the reference's algorithm).

    .venv/bin/python benchmarks/propagation.py                       # compositional, every task
    .venv/bin/python benchmarks/propagation.py --benchmarks crafting compositional --limit 20
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))


def _time(fn, states) -> float:
    t = time.perf_counter()
    for s in states:
        fn(s)
    return time.perf_counter() - t


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--benchmarks", nargs="+", default=["compositional"])
    ap.add_argument("--limit", type=int, default=None, help="the first N tasks of each set (train, then valid)")
    ap.add_argument("--data", type=Path, default=None)
    a = ap.parse_args(argv)

    from minecraft_planning import _paths

    from ada.io.paths import data_root
    from ada.pddl import parse_domain, parse_problem
    from ada.planning.lifted import LiftedPlanner
    from ada.planning.lifted import heuristic as H
    from ada.planning.lifted.propagation import compiled_available

    if not compiled_available():
        print("numba is not importable (or ADA_JIT=0): nothing to compare")
        return 1
    data = data_root(a.data, must_exist=True)
    print(f"{'benchmark':<16}{'tasks':>6}{'states':>8}{'eval µs ref':>13}{'compiled':>10}{'ratio':>7}"
          f"{'prop µs ref':>13}{'compiled':>10}{'ratio':>7}{'differ':>8}")
    recorded: list = []
    plain = H.FFHeuristic.evaluate

    def record(self, state):
        recorded.append((self, state))
        return plain(self, state)

    for bench in a.benchmarks:
        dom_path, ds_path = _paths(data, bench)
        domain = parse_domain(dom_path.read_text())
        recs = json.loads(ds_path.read_text())
        tasks = [r for split in ("train", "valid") for r in recs[split]][: a.limit]
        totals = {"ref": 0.0, "jit": 0.0, "pref": 0.0, "pjit": 0.0}
        ratios, pratios, n_states, differ = [], [], 0, 0
        for i, r in enumerate(tasks):
            recorded.clear()
            H.FFHeuristic.evaluate = record
            try:
                LiftedPlanner().plan(domain, parse_problem(r["problem_pddl"]))
            finally:
                H.FFHeuristic.evaluate = plain
            by_h: dict[int, tuple] = {}
            for h, s in recorded:
                by_h.setdefault(id(h), (h, []))[1].append(s)
            t = {"ref": 0.0, "jit": 0.0, "pref": 0.0, "pjit": 0.0}
            for h, states in by_h.values():
                ref = H.FFHeuristic(h.task, levels=h.levels, compiled=False)
                jit = H.FFHeuristic(h.task, levels=h.levels, compiled=True)
                differ += sum(ref.evaluate(s) != jit.evaluate(s) for s in states)
                n_states += len(states)
                order = (("ref", ref), ("jit", jit)) if i % 2 == 0 else (("jit", jit), ("ref", ref))
                for name, heur in order:  # alternate who goes first, task by task
                    t[name] += _time(heur.evaluate, states)
                    t["p" + name] += _time(lambda s, g=heur.graph, goal=heur.goal: g.start(s).run(goal), states)
            for k in totals:
                totals[k] += t[k]
            if t["jit"] > 0:
                ratios.append(t["ref"] / t["jit"])
                pratios.append(t["pref"] / t["pjit"])
        per = {k: 1e6 * v / max(n_states, 1) for k, v in totals.items()}
        print(f"{bench:<16}{len(tasks):>6}{n_states:>8}{per['ref']:>13.0f}{per['jit']:>10.0f}"
              f"{statistics.median(ratios) if ratios else 0:>7.1f}{per['pref']:>13.0f}{per['pjit']:>10.0f}"
              f"{statistics.median(pratios) if pratios else 0:>7.1f}{differ:>8}")
    print("ratio: median over tasks of (reference time / compiled time) on that task's states; "
          "differ: evaluations whose values or helpful atoms differ (must be 0)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
