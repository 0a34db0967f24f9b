"""The built-in PDDL worlds (``ada.envs.pddl``): problems, ground-truth bi-level planning, learning
with the simulated model (a TEST DOUBLE, not an LLM), the learned operators' audit, and optionally
the three baselines.

Per world and seed it prints:

- ``problems``: training / test problems and their sizes;
- ``ground truth``: bi-level planning with the ground-truth operators, the hidden goal as planning
  goal, the world's planner (lifted, injective parameters) — solved / problems, with direct execution
  (1 low-level node per step, the learning setting) on every problem of both splits;
- ``learn``: ``learn_benchmark(WORLD, llm="simulated:SEED")`` — training tasks solved after each
  iteration, the learned operators (SIMULATED model: its numbers are never an LLM's);
- ``audit``: the learned library against the ground truth (micro precision / recall of
  preconditions, add and delete effects; exact operators);
- ``test``: the learned library evaluated on the test split (larger problems, true goals,
  ``evaluate_library``);
- with ``--baselines``: Low-level Planning Only, Subgoal Prediction and Code Policy on the training
  tasks (same test double, 2 rounds).

    .venv/bin/python benchmarks/pddl_worlds.py --quick                 # CI smoke: first 6 problems, seed 0
    .venv/bin/python benchmarks/pddl_worlds.py                         # every problem, seed 0
    .venv/bin/python benchmarks/pddl_worlds.py --seeds 0 1 2 3 4       # fresh generator seeds too
    .venv/bin/python benchmarks/pddl_worlds.py --baselines             # + the three baselines
    .venv/bin/python benchmarks/pddl_worlds.py --balance drop          # the project-default repair
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from ada.audit import audit_run  # noqa: E402
from ada.steps.bilevel import solve_task  # noqa: E402
from ada.core.domain import Domain  # noqa: E402
from ada.envs.pddl.domains import BUILTIN_DOMAINS  # noqa: E402
from ada.envs.registry import environment_for, load_tasks  # noqa: E402
from ada.runs.learning import evaluate_library, learn_benchmark  # noqa: E402
from ada.learner.config import AdaConfig  # noqa: E402

LABEL = "SIMULATED model (a test double, not an LLM)"


def ground_truth(world: str, seed: int, limit: int | None) -> tuple[int, int, float]:
    env = environment_for(world)
    tasks = load_tasks(world, splits=None, seed=seed)
    if limit:
        tasks = tasks[:limit]
    planner = env.planner()
    domain = Domain(env.vocabulary, env.ground_truth_library)
    t0 = time.perf_counter()
    solved = sum(solve_task(t, domain, env.simulator(t), planner, budget=1)[0].success for t in tasks)
    return solved, len(tasks), time.perf_counter() - t0


def learn(world: str, seed: int, limit: int | None, balance: str | None, out: Path):
    per_it: list[str] = []
    config = AdaConfig(balance=balance) if balance else None

    def on_iteration(state, report):
        s = report.summary
        per_it.append(f"{s.solved_after}/{s.n_tasks}")

    t0 = time.perf_counter()
    kw = {"config": config} if config is not None else {}
    state, setup = learn_benchmark(world, out, llm=f"simulated:{seed}", source="generated", seed=seed, limit=limit,
                                   on_iteration=on_iteration, **kw)
    return state, setup, per_it, time.perf_counter() - t0


def audit_line(out: Path) -> str:
    a = audit_run(out)
    s = a.library_summary
    m = s.micro
    return (f"{s.n} learned, {s.n_exact} exact; micro P/R pre {m.pre.precision:.2f}/{m.pre.recall:.2f} "
            f"add {m.add.precision:.2f}/{m.add.recall:.2f} del {m.delete.precision:.2f}/{m.delete.recall:.2f}")


def baselines(world: str, seed: int, limit: int | None) -> str:
    from ada.baselines.config import BaselineConfig
    from ada.baselines.run import run_baseline
    from ada.baselines.simulated import make_baseline_llm

    tasks = load_tasks(world, seed=seed)[:limit] if limit else load_tasks(world, seed=seed)
    env = environment_for(world)
    parts = []
    for name in ("lowlevel-only", "subgoals", "code-policy"):
        llm = make_baseline_llm(f"simulated:{seed}", tasks)
        try:
            r = run_baseline(name, tasks, env, llm, BaselineConfig(iterations=2, seed=seed))
        finally:
            llm.close()
        parts.append(f"{name} {r.solved_count}/{r.n_tasks}")
    return ", ".join(parts)


def ranges(d, sizes) -> str:
    """``blocks 3-10`` per size dimension."""
    out = []
    for i, n in enumerate(d.size_names):
        lo, hi = min(s[i] for s in sizes), max(s[i] for s in sizes)
        out.append(f"{n} {lo}" if lo == hi else f"{n} {lo}-{hi}")
    return ", ".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--worlds", nargs="+", default=list(BUILTIN_DOMAINS), choices=list(BUILTIN_DOMAINS))
    ap.add_argument("--seeds", nargs="+", type=int, default=[0])
    ap.add_argument("--quick", action="store_true", help="CI smoke: the first 6 problems, no test split")
    ap.add_argument("--baselines", action="store_true", help="also run the three baselines (training tasks)")
    ap.add_argument("--balance", choices=("drop", "reject", "off"), default=None,
                    help="repair's delete balance (default: the worlds' setting, off)")
    args = ap.parse_args(argv)
    limit = 6 if args.quick else None
    print(f"PDDL worlds — learning numbers are the {LABEL}'s")
    for world in args.worlds:
        d = BUILTIN_DOMAINS[world]
        print(f"\n{world}: {len(d.train)} training problems ({ranges(d, d.train)}); {len(d.test)} test problems "
              f"({ranges(d, d.test)}); given {', '.join(d.given)}")
        for seed in args.seeds:
            gs, gn, gt_s = ground_truth(world, seed, limit)
            with tempfile.TemporaryDirectory() as tmp:
                out = Path(tmp) / "run"
                state, setup, per_it, learn_s = learn(world, seed, limit, args.balance, out)
                learned = sorted(n for n in state.library.names() if n not in setup.env.initial_library)
                print(f"  seed {seed}: ground truth solved {gs}/{gn} ({gt_s:.1f}s); "
                      f"learn [{LABEL}] solved per iteration {' -> '.join(per_it)} ({learn_s:.1f}s), "
                      f"learned {', '.join(learned) or 'none'}")
                print(f"    audit: {audit_line(out)}")
                if not args.quick:
                    res = evaluate_library(state.library, world, splits=("test",), config=AdaConfig(operator_retries=6))
                    print(f"    test split with the learned library (true goals): {len(res.solved)}/{res.n_tasks}")
            if args.baselines:
                print(f"    baselines [{LABEL}]: {baselines(world, seed, limit)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
