"""The three baselines at ``--llm-concurrency`` 1 and 8, against the simulated endpoint (a TEST DOUBLE).

Runs Low-level Planning Only, Subgoal Prediction and Code Policy on the first ``--limit`` generated
Mining tasks (2 rounds) against the simulated model's local OpenAI-compatible HTTP endpoint — the
baseline test double (``BaselineSimulatedBackend``: subgoal sequences and programs from the ground
truth, goals from the simulated model) behind ``SimulatedServer``, answering each call after a seeded
2 s ± 0.2 s — once per concurrency level, each into a directory of its own (``result.json``: the
``BaselineResult``; ``llm-cache.sqlite``: every answer, rewritten in key order), and prints per
baseline the wall time at each level, its ratio to concurrency 1, the seconds the endpoint was
answering, the calls, the most calls one batch asked and the most in flight, and a byte comparison of the directories with
concurrency 1's (``diff -r``).

How each baseline asks (``ada.baselines.results.answered``): Low-level Planning Only and Subgoal
Prediction ask a round's requests as one ``LLM.answer_all`` batch (their examples are fixed at the
round's start). Code Policy, with its default settings, asks one task at a time — a task's prompt
shows the skills the tasks before it in the round added (Voyager's order) — so only a task's own
samples are in flight together (``n=4``: four calls with the default per-call sampling; one call
with ``--sample-mode batch``). The row marked ``independent`` runs it with the setting that removes
that dependency (``max_prompt_skills=0``): then each round is one batch too.

    python benchmarks/baseline_concurrency.py            # 8 tasks, 2 s ± 0.2 s per call (about 8 minutes)
    python benchmarks/baseline_concurrency.py --quick    # 3 tasks, 50 ± 10 ms: a CI smoke

The endpoint is a test double: every number here times ada against a simulated server, never a
language model. The runs are in this process (the endpoint in a thread of it); wall times include
prompt building, the low-level searches and the sandbox (CPU work concurrency does not shorten); an
untimed warm-up run per baseline at no latency comes first (imports, cached prompt examples).
Exit code 1 if any directory differs from its concurrency-1 twin.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from llm_concurrency import MeasuredServer, compare, load  # the sibling benchmark (benchmarks/ is sys.path[0])

from ada.llm.simulated.behaviour import ServerBehaviour

VARIANTS = (
    ("lowlevel-only", "", {}),
    ("subgoals", "", {}),
    ("code-policy", "", {}),
    ("code-policy", "independent", {"max_prompt_skills": 0}),
)
"""(baseline, label, BaselineConfig settings): the defaults (as Table 1 runs them), then the settings
under which a round's requests no longer depend on one another."""


def run_once(spec: str, name: str, settings: dict, tasks, env, concurrency: int, out: Path,
             iterations: int) -> tuple[float, int]:
    """Run one baseline into ``out``: (wall seconds, the most backend calls one batch asked)."""
    from ada.baselines import BaselineConfig, make_baseline_llm, run_baseline
    from ada.llm.cache import SqliteCache

    out.mkdir(parents=True)
    largest = [0]

    def progress(answered: int, calls: int, _tokens: int) -> None:
        largest[0] = max(largest[0], calls)

    t0 = time.perf_counter()
    llm = make_baseline_llm(spec, tasks, concurrency=concurrency, cache=SqliteCache(out / "llm-cache.sqlite"))
    llm.on_answers = progress
    try:
        result = run_baseline(name, tasks, env, llm, BaselineConfig(iterations=iterations, **settings))
        llm.cache.canonicalize()
    finally:
        llm.close()
    wall = time.perf_counter() - t0
    (out / "result.json").write_text(json.dumps(result.to_dict(), indent=1, sort_keys=True, default=str))
    return wall, largest[0]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--limit", type=int, default=None, help="tasks (default 8; 3 with --quick)")
    ap.add_argument("--quick", action="store_true", help="3 tasks, 50 ± 10 ms: a smoke run")
    ap.add_argument("--latency", type=float, default=None, help="seconds per call (default 2.0; 0.05 with --quick)")
    ap.add_argument("--jitter", type=float, default=None, help="± seconds (default 0.2; 0.01 with --quick)")
    ap.add_argument("--levels", default="1,8", help="concurrency levels, comma-separated (first = reference)")
    ap.add_argument("--iterations", type=int, default=2, help="rounds (default 2, as in Table 1)")
    ap.add_argument("--sample-mode", choices=("per_call", "batch"), default="per_call",
                    help="per_call (default): one call per sample; batch: a request's n samples in one call")
    ap.add_argument("--baselines", default=None,
                    help="comma-separated subset of lowlevel-only, subgoals, code-policy (default: all)")
    ap.add_argument("--keep", type=Path, default=None, help="write the run directories here (default: a temp dir)")
    args = ap.parse_args(argv)
    limit = args.limit or (3 if args.quick else 8)
    latency = args.latency if args.latency is not None else (0.05 if args.quick else 2.0)
    jitter = args.jitter if args.jitter is not None else (0.01 if args.quick else 0.2)
    levels = [int(x) for x in args.levels.split(",")]
    chosen = None if args.baselines is None else set(args.baselines.split(","))
    variants = [v for v in VARIANTS if chosen is None or v[0] in chosen]

    os.environ.pop("OPENAI_API_KEY", None)  # the endpoint is local; no key is sent anywhere
    os.environ.pop("ADA_OPENAI_API_KEY", None)
    from ada.baselines import BaselineSimulatedBackend
    from ada.baselines.simulated import minecraft_baseline_oracle
    from ada.envs.registry import environment_for, load_tasks, oracle_for
    from ada.llm import SimulatedBackend

    tasks = load_tasks("mining", source="generated")[:limit]
    env = environment_for("mining")
    inner = SimulatedBackend(oracle_for("mining", tasks, True), seed=0)
    backend = BaselineSimulatedBackend(minecraft_baseline_oracle(tasks), inner, seed=0)
    print("the three baselines against the SIMULATED endpoint (a test double, not a language model)")
    print(f"tasks: the first {len(tasks)} generated Mining tasks, {args.iterations} rounds; endpoint latency "
          f"{latency * 1000:.0f} ms ± {jitter * 1000:.0f} ms per call; sample_mode={args.sample_mode}; {load()}")
    work_ctx = tempfile.TemporaryDirectory() if args.keep is None else None
    work = Path(work_ctx.name) if work_ctx else args.keep
    work.mkdir(parents=True, exist_ok=True)
    ok = True
    ref = levels[0]
    with MeasuredServer(backend) as srv:
        spec = srv.spec() + ("&sample_mode=batch" if args.sample_mode == "batch" else "")
        print(f"LLM spec: {spec.split('@')[0]}@<local endpoint>?send_tag=1"
              + ("&sample_mode=batch" if args.sample_mode == "batch" else ""))
        print("wall = the baseline run in this process; LLM = seconds in which the endpoint was answering at least "
              "one call; calls = HTTP calls answered; batch = the most calls one LLM.answer_all asked (it may have "
              "up to --llm-concurrency of them in flight); in flight = the most calls in flight at once")
        print(f"\n{'baseline':<26} {'concurrency':>11} {'wall s':>7} {'ratio':>6} {'LLM s':>6} {'calls':>6} {'batch':>6} "
              f"{'in flight':>9}  run dir vs c={ref}")
        # warm-up, untimed and at no latency: imports, the constructed examples (cached per process),
        # the sandbox's first start — so that the first timed level does not pay for them
        srv.behaviour = ServerBehaviour(latency_s=0.0, seed=1)
        for name, label, settings in variants:
            run_once(spec, name, settings, tasks, env, levels[-1], work / f"warm-{name}-{label}", 1)
        srv.behaviour = ServerBehaviour(latency_s=latency, jitter_s=jitter, seed=1)
        ratios: dict[str, float] = {}
        for name, label, settings in variants:
            title = name + (f" ({label})" if label else "")
            walls: dict[int, float] = {}
            for level in levels:
                srv.reset_counters()
                d = work / f"{name}{'-' + label if label else ''}-c{level}"
                walls[level], batch = run_once(spec, name, settings, tasks, env, level, d, args.iterations)
                c = srv.counts()
                cmp = compare(work / f"{name}{'-' + label if label else ''}-c{ref}", d)
                ok &= cmp["identical"]
                print(f"{title:<26} {level:>11} {walls[level]:>7.1f} {walls[ref] / walls[level]:>5.1f}x "
                      f"{c['llm_s']:>6.1f} {c['statuses'].get(200, 0):>6} {batch:>6} {c['max_in_flight']:>9}  "
                      f"identical: {cmp['identical']} ({cmp['files']} files"
                      + (f"; differ: {', '.join(cmp['differing'])}" if cmp["differing"] else "") + ")")
            if 1 in walls and 8 in walls:
                ratios[title] = walls[1] / walls[8]
        if ratios:
            print("\nwall-time ratio, concurrency 1 / 8 (simulated endpoint): "
                  + "; ".join(f"{t} {r:.1f}x" for t, r in ratios.items()))
    if work_ctx is not None:
        work_ctx.cleanup()
    print("\nresult:", "every run directory identical at every concurrency" if ok else "DIFFERENCES FOUND")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
