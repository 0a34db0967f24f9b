"""Which relaxed plans the lifted planner's search should alternate: the measurement behind
``ada.planning.lifted.heuristic.PORTFOLIO``.

Evaluates chosen Compositional reference tasks with the union of the published-run libraries (``ada
evaluate compositional --run MINING --run CRAFTING --no-check-station``, true goals) once per
portfolio (``--planner lifted:hLEVELS``: 0 h_FF, 1 h_1, 2 h_cc) and prints, per task, the heuristic
evaluations its planner calls needed and whether it was solved. Work counts only: the figures are
the same on any machine. ``--max-evaluations`` caps every call (a task over the cap prints ">CAP").

    .venv/bin/python benchmarks/heuristic_portfolios.py                 # train_64 train_11, cap 3000
    .venv/bin/python benchmarks/heuristic_portfolios.py --tasks train_64 --portfolios h02 h012

The Crafting side of the choice is a whole replay per portfolio: ``ada learn crafting --llm published
--iterations 3 --planner lifted:hLEVELS`` prints the evaluations of each iteration.
    .venv/bin/python benchmarks/heuristic_portfolios.py --quick         # CI smoke: one easy task

The published-run libraries come from ``--runs MINING_RUN CRAFTING_RUN`` (made with ``ada learn
mining|crafting --llm published`` into ``--work`` if not given: a few minutes).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from _published import published_runs  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tasks", nargs="+", default=["train_64", "train_11"])
    ap.add_argument("--portfolios", nargs="+", default=["h01", "h02", "h012", "h12"])
    ap.add_argument("--max-evaluations", type=int, default=3000)
    ap.add_argument("--runs", nargs=2, type=Path, default=None, metavar=("MINING_RUN", "CRAFTING_RUN"))
    ap.add_argument("--work", type=Path, default=None, help="where to make the published runs if --runs is absent")
    ap.add_argument("--quick", action="store_true", help="CI smoke: train_0, portfolios h012 and h0, cap 300")
    a = ap.parse_args(argv)
    if a.quick:
        a.tasks, a.portfolios, a.max_evaluations = ["train_0"], ["h012", "h0"], 300

    from ada.learner.config import AdaConfig
    from ada.runs.learning import evaluate_library, load_runs
    from ada.planning.budget import PlanningBudget

    with tempfile.TemporaryDirectory() as tmp:
        runs = a.runs or published_runs(a.work or Path(tmp))
        lib, policy = load_runs(runs)
        cap = a.max_evaluations
        print(f"union of {', '.join(str(r) for r in runs)}: {len(lib)} operators; cap {cap:,} evaluations per call")
        print(f"{'portfolio':<10}" + "".join(f"{t:>14}" for t in a.tasks))
        for pf in a.portfolios:
            cells = []
            for tid in a.tasks:
                r = evaluate_library(lib, "compositional", check_station=False, policy=policy, task_ids=[tid],
                                     planner=f"lifted:{pf}",
                                     config=AdaConfig(operator_retries=6, planning=PlanningBudget(max_evaluations=cap)))
                t = r.tasks[0]
                ev = t.work.evaluations
                cells.append(f"{ev:,}" if t.solved else f"net@{ev:,}" if t.non_reproducible
                             else f">{cap:,}" if t.failure else f"{ev:,}?")
            print(f"{pf:<10}" + "".join(f"{c:>14}" for c in cells), flush=True)
    print("(evaluations over all planner calls of the task; '>CAP': not solved within the cap; 'net@N': "
          "stopped by the wall-clock safety net after N evaluations, non-reproducible: rerun on a less loaded machine)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
