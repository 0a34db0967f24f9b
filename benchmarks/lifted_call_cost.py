"""Per-call cost of the lifted planner on real calls of a learning run (issues #29, #35 item 2).

Capture the planner calls a learning run makes, then replay them and report per-phase CPU time and a
digest of every call's result (status, plan, message, work counts), so an implementation speedup can
be checked to change nothing:

    python benchmarks/lifted_call_cost.py capture --dir /tmp/calls            # ada learn compositional --limit 20 --iterations 1 --llm simulated
    python benchmarks/lifted_call_cost.py replay --dir /tmp/calls --save digest.json
    python benchmarks/lifted_call_cost.py replay --dir /tmp/calls --check digest.json   # exit 1 on any difference
    python benchmarks/lifted_call_cost.py replay --dir /tmp/calls --quick              # a few calls
    python benchmarks/lifted_call_cost.py replay --dir /tmp/calls --profile 40         # cProfile, by tottime

``capture`` wraps ``LiftedPlanner.plan`` during an in-process learning run (``ADA_WORKERS=1``) and
pickles each call's (planner, domain, problem, timeout) into the directory. ``replay`` plans each
call again with the same planner settings; the CPU time of each phase is measured with
``time.process_time`` around the planner's own phases (the wall-clock ``timings`` of ``PlanResult``
are scaled by the call's CPU/wall ratio: the planner runs in one thread). Without ``--dir`` the
replay plans the packaged examples instead (``ada/examples``: workshop and keys; no data needed),
which is what the smoke test runs with ``--quick``. Timings are CPU seconds (the machine is shared:
interleave before/after runs and compare medians); ``--repeat N`` takes each call's median of N.
"""

from __future__ import annotations

import argparse
import cProfile
import hashlib
import json
import os
import pickle
import pstats
import statistics
import sys
import time
from pathlib import Path

PHASES = ("prune", "ground", "heuristic", "search")


def digest(result) -> dict:
    """Everything a call returns that counts: status, plan, message, work."""
    plan = None if result.plan is None else [[s.action, list(s.args)] for s in result.plan.steps]
    return {"status": result.status.value if hasattr(result.status, "value") else str(result.status),
            "planner": result.planner, "message": result.message, "plan": plan,
            "expanded": result.expanded, "evaluated": result.evaluated, "generated": result.generated,
            "grounding": result.grounding}


def capture(directory: Path, benchmark: str, limit: int | None, iterations: int, out: Path | None,
            llm: str | None) -> int:
    os.environ["ADA_WORKERS"] = "1"
    from ada.planning.lifted.planner import LiftedPlanner

    directory.mkdir(parents=True, exist_ok=True)
    original = LiftedPlanner.plan
    counter = [len(list(directory.glob("call-*.pkl")))]

    def plan(self, domain, problem, timeout=None):
        path = directory / f"call-{counter[0]:05d}.pkl"
        counter[0] += 1
        with open(path, "wb") as f:
            pickle.dump({"planner": self, "domain": domain, "problem": problem, "timeout": timeout}, f)
        return original(self, domain, problem, timeout)

    LiftedPlanner.plan = plan
    from ada.cli import main

    args = ["learn", benchmark, "--iterations", str(iterations),
            "--out", str(out or directory / "run")]
    if limit:
        args += ["--limit", str(limit)]
    if llm:
        args += ["--llm", llm]
    sys.argv = ["ada"] + args
    try:
        main()
    except SystemExit as e:
        if e.code not in (0, None):
            print(f"learning run exited {e.code}", file=sys.stderr)
    finally:
        LiftedPlanner.plan = original
    print(f"captured {counter[0]} calls in {directory}")
    return 0


def builtin_calls(n: int) -> list[dict]:
    """Calls without a capture: the packaged examples (``ada/examples``: keys, workshop)."""
    import ada
    from ada.pddl import parse_domain, parse_problem
    from ada.planning.lifted.planner import LiftedPlanner

    root = Path(ada.__file__).parent / "examples"
    pairs = [(root / "workshop" / "domain.pddl", root / "workshop" / "problem.pddl")]
    pairs += [(root / "keys" / "keys.pddl", p) for p in sorted((root / "keys" / "problems").glob("*.pddl"))]
    calls = []
    for d, p in pairs[:n]:
        domain = parse_domain(d.read_text(), source=str(d))
        calls.append({"planner": LiftedPlanner(), "domain": domain,
                      "problem": parse_problem(p.read_text(), source=str(p)), "timeout": None})
    return calls


def load_calls(directory: Path | None, quick: bool, limit: int | None) -> list[tuple[str, dict]]:
    if directory is None:
        calls = [(f"builtin-{i}", c) for i, c in enumerate(builtin_calls(4 if quick else 20))]
    else:
        paths = sorted(directory.glob("call-*.pkl"))
        if quick:
            paths = paths[:: max(1, len(paths) // 6)][:6]
        calls = []
        for p in paths:
            with open(p, "rb") as f:
                calls.append((p.stem, pickle.load(f)))
    if limit:
        calls = calls[:limit]
    return calls


EXTRACTIONS: dict[int, int] = {}
"""Relaxed plans extracted per level (0 h_FF, 1 h_1, 2 h_cc) in the replay: the portfolio gives h_FF's
plan to the levels that would repeat it (``heuristic.FFHeuristic.evaluate``), so h_1 and h_cc count
fewer than h_FF."""


def _count_extractions() -> None:
    from ada.planning.lifted.heuristic import FFHeuristic

    if getattr(FFHeuristic._extract, "counted", False):
        return
    real = FFHeuristic._extract

    def extract(self, rest, level, *args, **kwargs):
        EXTRACTIONS[level] = EXTRACTIONS.get(level, 0) + 1
        return real(self, rest, level, *args, **kwargs)

    extract.counted = True  # type: ignore[attr-defined]
    FFHeuristic._extract = extract


def replay_once(calls) -> tuple[dict[str, dict], dict[str, list[float]]]:
    _count_extractions()
    EXTRACTIONS.clear()
    digests: dict[str, dict] = {}
    phases: dict[str, list[float]] = {p: [] for p in PHASES + ("total",)}
    for name, c in calls:
        w0, c0 = time.perf_counter(), time.process_time()
        r = c["planner"].plan(c["domain"], c["problem"], None)  # no wall-clock net: work decides
        w1, c1 = time.perf_counter(), time.process_time()
        cpu, wall = c1 - c0, max(w1 - w0, 1e-9)
        ratio = cpu / wall
        digests[name] = digest(r)
        for p in PHASES:
            phases[p].append(r.timing(p) * ratio)
        phases["total"].append(cpu)
    return digests, phases


def fingerprint(digests: dict) -> str:
    return hashlib.sha256(json.dumps(digests, sort_keys=True).encode()).hexdigest()[:16]


def replay(args) -> int:
    calls = load_calls(args.dir, args.quick, args.limit)
    if args.profile:
        prof = cProfile.Profile()
        prof.enable()
        digests, phases = replay_once(calls)
        prof.disable()
        pstats.Stats(prof).sort_stats("tottime").print_stats(args.profile)
    else:
        runs = []
        for _ in range(args.repeat):
            digests, phases = replay_once(calls)
            runs.append(phases)
        # per call: the median over repeats; then the sum and median over calls
        phases = {p: [statistics.median(r[p][i] for r in runs) for i in range(len(calls))]
                  for p in runs[0]}
    print(f"{len(calls)} calls; digest {fingerprint(digests)}")
    print(f"{'phase':<10} {'sum CPU s':>10} {'median ms':>10} {'max ms':>9}")
    for p, v in phases.items():
        print(f"{p:<10} {sum(v):>10.3f} {1000 * statistics.median(v):>10.2f} {1000 * max(v):>9.1f}")
    evals = sum(d["evaluated"] or 0 for d in digests.values())
    print(f"evaluations {evals:,}; statuses "
          + ", ".join(f"{s} {n}" for s, n in sorted(_count(d['status'] for d in digests.values()).items())))
    names = {0: "h_FF", 1: "h_1", 2: "h_cc"}
    print("relaxed plans extracted (last run): "
          + ", ".join(f"{names.get(k, k)} {n:,}" for k, n in sorted(EXTRACTIONS.items())))
    if args.save:
        Path(args.save).write_text(json.dumps(digests, indent=1, sort_keys=True))
        print(f"saved {args.save}")
    if args.check:
        expected = json.loads(Path(args.check).read_text())
        bad = [k for k in digests if k in expected and expected[k] != digests[k]]
        missing = [k for k in digests if k not in expected]
        for k in bad[:10]:
            print(f"DIFFERENT {k}:\n  expected {expected[k]}\n  got      {digests[k]}")
        if missing:
            print(f"{len(missing)} calls not in {args.check}")
        if bad or missing:
            print(f"check FAILED: {len(bad)} different")
            return 1
        print(f"check ok: {len(digests)} calls identical to {args.check}")
    return 0


def _count(xs):
    out: dict = {}
    for x in xs:
        out[x] = out.get(x, 0) + 1
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("capture")
    c.add_argument("--dir", type=Path, required=True)
    c.add_argument("--benchmark", default="compositional")
    c.add_argument("--limit", type=int, default=20)
    c.add_argument("--iterations", type=int, default=1)
    c.add_argument("--out", type=Path, default=None, help="the learning run's directory")
    c.add_argument("--llm", default="simulated",
                   help="LLM source (default simulated: the cassette's test double answering live, since "
                        "the project cassette records only the default run; '' for the cassette)")
    r = sub.add_parser("replay")
    r.add_argument("--dir", type=Path, default=None)
    r.add_argument("--quick", action="store_true")
    r.add_argument("--limit", type=int, default=None)
    r.add_argument("--repeat", type=int, default=1)
    r.add_argument("--profile", type=int, default=0, metavar="N")
    r.add_argument("--save", default=None)
    r.add_argument("--check", default=None)
    a = ap.parse_args(argv)
    if a.cmd == "capture":
        return capture(a.dir, a.benchmark, a.limit, a.iterations, a.out, a.llm)
    return replay(a)


if __name__ == "__main__":
    sys.exit(main())
