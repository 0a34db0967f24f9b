"""Concurrency at the level of whole ``ada learn`` runs, against the simulated endpoint (a TEST DOUBLE).

Runs ``ada learn mining`` (the default generated Mining tasks; ``--limit`` tasks, ``--full`` for all
100) as a subprocess against the simulated model's local OpenAI-compatible HTTP endpoint, which
answers each request after a seeded 300 ms ± 100 ms, and prints:

1. the wall time of the run at ``--llm-concurrency`` 1, 8 and 32, the ratio to concurrency 1, the
   ``ada`` process's CPU seconds, the time the endpoint spent answering the run's LLM requests (the
   seconds during which at least one request was being answered) and its ratio, the rest
   (wall - LLM), the endpoint's median answer time, and a byte comparison of every file of the three
   run directories (``diff -r``); with ``--repeat R`` each level runs R times (interleaved) and the
   medians are printed;
2. the same run (concurrency 8) with the endpoint refusing ``n > 1`` (like llama.cpp's server; the
   run asks in ``sample_mode=batch`` so that ``n > 1`` is sent at all) and with 10 % of requests
   answered 429 with ``Retry-After``: the run directory compared with the base run's, and the
   endpoint's request counts against the calls the run recorded;
3. a run killed (SIGKILL) in the middle of a batch and continued with ``ada learn --resume``: how
   many (request, sample) the resumed run asked again after they had been answered (must be 0), and
   the resumed run directory compared with the uninterrupted one;
4. the base run's cassette (``--record``) replayed with ``--llm cassette:PATH`` in a process whose
   sockets refuse to connect: the run directory compared with the recorded run's (the fields that name
   the LLM source differ by design and are listed).

    python benchmarks/llm_concurrency.py            # 20 tasks, 300 ± 100 ms (several minutes)
    python benchmarks/llm_concurrency.py --full     # all 100 tasks (much longer)
    python benchmarks/llm_concurrency.py --quick    # 3 tasks, 40 ± 10 ms: a CI smoke
    python benchmarks/llm_concurrency.py --repeat 3 # medians of 3 runs per level

The endpoint is a test double: every number here times ada against a simulated server, never a
language model. Wall times include process start-up and planning (CPU work that concurrency does not
shorten), so the whole-run ratio is smaller than the LLM-phase ratio; the machine's load is printed.
Exit code 1 if any comparison or accounting check fails.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import signal
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path
from typing import Any

from ada.llm import SimulatedBackend
from ada.llm.simulated.behaviour import ServerBehaviour
from ada.llm.simulated.server import DROP, HoldingServer

ROOT = Path(__file__).resolve().parents[1]
RUN_ADA = "import sys; from ada.cli import main; sys.argv[0] = 'ada'; main()"
BLOCKED_RUN_ADA = (
    "import socket, sys\n"
    "def refuse(*a, **k):\n"
    "    raise OSError('network blocked by benchmarks/llm_concurrency.py')\n"
    "socket.socket.connect = refuse\n"
    "socket.create_connection = refuse\n"
    "from ada.cli import main\n"
    "sys.argv[0] = 'ada'\n"
    "main()\n"
)
SOURCE_FIELDS = {"config.json": ("llm", "setup.llm", "simulated"), "summary.json": ("llm.source",)}
"""Fields of a run directory that name the LLM source: they differ between runs asked with different
``--llm`` specs (the spec string is stored so that ``--resume`` can rebuild the LLM)."""


# ----------------------------------------------------------------------------- the endpoint


class MeasuredServer(HoldingServer):
    """The simulated endpoint (a test double; holding a batch on ``arm``, see ``HoldingServer``),
    also recording when each request was answered, which (kind, iteration) it belonged to and how
    long each answer took."""

    def __init__(self, *a: Any, **k: Any):
        super().__init__(*a, **k)
        self._spans: dict[tuple[str, str], list[float]] = {}
        self._intervals: list[tuple[float, float]] = []
        self._answer_s: list[float] = []

    def reset_counters(self) -> None:
        super().reset_counters()
        self._spans = {}
        self._intervals = []
        self._answer_s = []

    def respond(self, body: dict[str, Any]):
        meta = body.get("metadata") or {}
        batch = (str(meta.get("ada_kind", "")), str(meta.get("ada_iteration", "")))
        t0 = time.perf_counter()
        answer = super().respond(body)
        t1 = time.perf_counter()
        if answer is not DROP:  # (a held request is dropped: its wait is no answering)
            with self._lock:
                span = self._spans.setdefault(batch, [t0, t1])
                span[0], span[1] = min(span[0], t0), max(span[1], t1)
                self._intervals.append((t0, t1))
                if answer is not None and answer[0] == 200:
                    self._answer_s.append(t1 - t0)
        return answer

    def counts(self) -> dict:
        with self._lock:
            return {"requests": self.requests_seen, "statuses": dict(self.statuses),
                    "answers": dict(self.answers_by_key), "requests_by_key": dict(self.requests_by_key),
                    "max_in_flight": self.max_in_flight, "llm_s": busy_seconds(self._intervals),
                    "batches": len(self._spans),
                    "answer_median_s": statistics.median(self._answer_s) if self._answer_s else 0.0}


def busy_seconds(intervals: list[tuple[float, float]]) -> float:
    """Seconds during which the endpoint was answering at least one request (the union of the
    intervals: overlapping batches, e.g. decompositions and goals asked together, count once)."""
    total, end = 0.0, float("-inf")
    for t0, t1 in sorted(intervals):
        if t1 > end:
            total += t1 - max(t0, end)
            end = t1
    return total


# ----------------------------------------------------------------------------- runs and comparisons


def ada(args: list[str], *, blocked: bool = False) -> subprocess.Popen:
    env = dict(os.environ)
    env.pop("OPENAI_API_KEY", None)
    env.pop("ADA_OPENAI_API_KEY", None)
    return subprocess.Popen([sys.executable, "-c", BLOCKED_RUN_ADA if blocked else RUN_ADA, *args], cwd=ROOT,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def child_cpu() -> float:
    """CPU seconds (user + system) of every waited-for child process so far."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_ada(args: list[str], *, blocked: bool = False) -> tuple[float, str, float]:
    """(wall seconds, output, CPU seconds of the ``ada`` process) of one run (must succeed)."""
    cpu0, t0 = child_cpu(), time.perf_counter()
    proc = ada(args, blocked=blocked)
    out, _ = proc.communicate()
    wall, cpu = time.perf_counter() - t0, child_cpu() - cpu0
    if proc.returncode != 0:
        raise SystemExit(f"ada {' '.join(args)} failed ({proc.returncode}):\n{out[-3000:]}")
    return wall, out, cpu


def _get(d: Any, dotted: str) -> Any:
    for part in dotted.split("."):
        d = d.get(part) if isinstance(d, dict) else None
    return d


def _drop(d: dict, dotted: str) -> None:
    *head, last = dotted.split(".")
    for part in head:
        d = d.get(part, {})
    d.pop(last, None)


def compare(a: Path, b: Path) -> dict:
    """``diff -r`` of two run directories (bytes of every file), and for files that differ only in
    the LLM-source fields, which of those fields differ."""
    from ada.experiments.store import differing_files, file_tree

    fa, fb = file_tree(a), file_tree(b)
    differing = differing_files(fa, fb)
    source_only, fields = True, []
    for name in differing:
        if name not in SOURCE_FIELDS or name not in fa or name not in fb:
            source_only = False
            continue
        ja, jb = json.loads(fa[name]), json.loads(fb[name])
        fields += [f"{name}:{f}" for f in SOURCE_FIELDS[name] if _get(ja, f) != _get(jb, f)]
        for f in SOURCE_FIELDS[name]:
            _drop(ja, f)
            _drop(jb, f)
        source_only &= ja == jb
    return {"identical": not differing, "files": len(fa), "differing": differing,
            "identical_but_source": source_only, "source_fields": fields}


def run_calls(d: Path) -> tuple[int, int]:
    """(calls the run recorded in summary.json, answers in its LLM cache file)."""
    summary = json.loads((d / "summary.json").read_text())
    with sqlite3.connect(d / "llm-cache.sqlite") as con:
        rows = con.execute("SELECT COUNT(*) FROM completions").fetchone()[0]
    return sum(i["llm_calls"] for i in summary["iterations"]), rows


def load() -> str:
    try:
        return "load average %.2f %.2f %.2f" % os.getloadavg() + f" on {os.cpu_count()} CPUs"
    except OSError:  # pragma: no cover
        return "load average unknown"


def accounting_line(c: dict, d: Path) -> tuple[bool, str]:
    st = c["statuses"]
    ok200, r429, refused = st.get(200, 0), st.get(429, 0), st.get(400, 0)
    calls, rows = run_calls(d)
    once = all(v == 1 for v in c["answers"].values())
    ok = (c["requests"] == ok200 + r429 + refused and ok200 == rows == len(c["answers"]) and once
          and not set(st) - {200, 429, 400})
    return ok, (f"endpoint: {c['requests']} HTTP requests = {ok200} answered + {r429} x 429 + {refused} refused "
                f"(n > 1); "
                f"{len(c['answers'])} (request, sample) answered, each once: {once} | run: {calls} calls recorded "
                f"(summary.json), {rows} answers in its cache, {calls - rows} repeats of an identical prompt answered "
                f"from the cache | all calls accounted for: {ok}")


# ----------------------------------------------------------------------------- the benchmark


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--limit", type=int, default=None, help="tasks of the benchmark (default 20; 3 with --quick)")
    ap.add_argument("--full", action="store_true", help="all 100 generated Mining tasks")
    ap.add_argument("--quick", action="store_true", help="3 tasks, 40 ± 10 ms: a smoke run")
    ap.add_argument("--latency", type=float, default=None, help="seconds per answer (default 0.3; 0.04 with --quick)")
    ap.add_argument("--jitter", type=float, default=None, help="± seconds (default 0.1; 0.01 with --quick)")
    ap.add_argument("--levels", default="1,8,32", help="concurrency levels, comma-separated (first = reference)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="runs per concurrency level (levels interleaved; medians printed; default 1)")
    ap.add_argument("--keep", type=Path, default=None, help="write the run directories here (default: a temp dir)")
    args = ap.parse_args(argv)
    limit = None if args.full else (args.limit or (3 if args.quick else 20))
    latency = args.latency if args.latency is not None else (0.04 if args.quick else 0.3)
    jitter = args.jitter if args.jitter is not None else (0.01 if args.quick else 0.1)
    retry_after = 0.2 if args.quick else 1.0
    levels = [int(x) for x in args.levels.split(",")]
    main_level = 8 if 8 in levels else levels[-1]

    from ada.envs.registry import oracle_for
    from ada.runs.learning import resolve_setup

    setup = resolve_setup("mining", llm="simulated", source="generated", limit=limit)
    n_tasks = len(setup.tasks)
    print("ada learn mining against the SIMULATED endpoint (a test double, not a language model)")
    print(f"tasks: {n_tasks} of the generated Mining tasks"
          + ("" if limit is None else f" (--limit {limit}; --full for all 100)")
          + f"; endpoint latency {latency * 1000:.0f} ms ± {jitter * 1000:.0f} ms; {load()}")
    base_behaviour = ServerBehaviour(latency_s=latency, jitter_s=jitter, seed=1)
    backend = SimulatedBackend(oracle_for(setup.benchmark, setup.tasks, setup.check_station), seed=0)
    work_ctx = tempfile.TemporaryDirectory() if args.keep is None else None
    work = Path(work_ctx.name) if work_ctx else args.keep
    work.mkdir(parents=True, exist_ok=True)
    ok = True
    with MeasuredServer(backend, behaviour=base_behaviour) as srv:
        spec = srv.spec()
        common = ["learn", "mining", "--llm", spec] + ([] if limit is None else ["--limit", str(limit)])
        print(f"command: ada {' '.join(common)} --llm-concurrency N --out DIR   (URL: a local port)")

        # 1. concurrency levels (repeats interleaved, so that a change in the machine's load hits every level)
        samples: dict[int, list[dict]] = {level: [] for level in levels}
        tape = work / "recorded.cassette.json"
        ref = levels[0]
        for rep_i in range(args.repeat):
            for level in levels:
                srv.reset_counters()
                extra = ["--record", str(tape)] if level == levels[-1] and rep_i == 0 else []
                out = work / (f"c{level}" if rep_i == 0 else f"c{level}-r{rep_i}")
                wall, _, cpu = run_ada(common + ["--llm-concurrency", str(level), "--out", str(out), *extra])
                samples[level].append({"wall": wall, "cpu": cpu, "dir": out, **srv.counts()})
        med = statistics.median
        runs = {level: {**rs[0], "wall": med(r["wall"] for r in rs), "cpu": med(r["cpu"] for r in rs),
                        "llm_s": med(r["llm_s"] for r in rs), "answer_median_s": med(r["answer_median_s"] for r in rs)}
                for level, rs in samples.items()}
        print(f"\n1. concurrency ({args.repeat} run(s) per level"
              + (", medians" if args.repeat > 1 else "") + f"; load after: {load()})")
        print("   wall = the whole `ada learn` process; CPU = its user+system seconds; LLM = seconds in which the "
              "endpoint was answering at least one request; rest = wall - LLM; kinds = (step, iteration) pairs asked")
        print(f"{'concurrency':>11} {'wall s':>7} {'ratio':>6} {'CPU s':>6} {'LLM s':>6} {'ratio':>6} {'rest s':>6} "
              f"{'answer':>7} {'in flight':>9} {'kinds':>7} {'HTTP reqs':>9} {'answers':>7}  run dir vs c={ref}")
        for level in levels:
            r = runs[level]
            cmps = [compare(work / f"c{ref}", x["dir"]) for x in samples[level]]
            same = all(c["identical"] for c in cmps)
            same_answers = all(x["answers"] == samples[ref][0]["answers"] for x in samples[level])
            ok &= same and same_answers
            differing = sorted({n for c in cmps for n in c["differing"]})
            print(f"{level:>11} {r['wall']:>7.1f} {runs[ref]['wall'] / r['wall']:>5.1f}x {r['cpu']:>6.1f} "
                  f"{r['llm_s']:>6.1f} {runs[ref]['llm_s'] / r['llm_s']:>5.1f}x {r['wall'] - r['llm_s']:>6.1f} "
                  f"{r['answer_median_s'] * 1000:>5.0f}ms {r['max_in_flight']:>9} {r['batches']:>7} "
                  f"{r['requests']:>9} {r['statuses'].get(200, 0):>7}  identical: {same} "
                  f"({cmps[0]['files']} files" + (f" x {len(cmps)} runs" if len(cmps) > 1 else "")
                  + (f"; differ: {', '.join(differing)}" if differing else "")
                  + ("" if same_answers else "; the endpoint answered other (request, sample)s") + ")")
        if 1 in runs and 8 in runs:
            whole, llm = runs[1]["wall"] / runs[8]["wall"], runs[1]["llm_s"] / runs[8]["llm_s"]
            bound = runs[1]["wall"] / max(runs[1]["wall"] - runs[1]["llm_s"], 1e-9)
            print(f"speed-up at 8 vs 1: whole run {whole:.1f}x, LLM waiting {llm:.1f}x (target >= 6x: "
                  f"{'met' if whole >= 6 else 'NOT met'} for the whole run, {'met' if llm >= 6 else 'NOT met'} "
                  f"for the LLM waiting); with infinitely many calls in flight the whole run could be at most "
                  f"{bound:.1f}x faster than at 1 (wall / rest at c=1: start-up and planning are not LLM calls)")
        ok_acct, line = accounting_line(runs[main_level], work / f"c{main_level}")
        ok &= ok_acct
        print(f"accounting at c={main_level}: {line}")
        base_dir = work / f"c{main_level}"

        # 2. scenarios, at the main level
        print(f"\n2. misbehaving endpoint (concurrency {main_level}; compared with the c={main_level} run)")
        scenarios = [
            ("n-refused", ServerBehaviour(latency_s=latency, jitter_s=jitter, seed=1, n_mode="reject"),
             "&sample_mode=batch"),
            ("rate-limited", ServerBehaviour(latency_s=latency, jitter_s=jitter, seed=1, rate_limited=0.1,
                                             retry_after_s=retry_after), ""),
        ]
        for name, behaviour, suffix in scenarios:
            srv.behaviour = behaviour
            srv.reset_counters()
            d = work / name
            args_ = ["learn", "mining", "--llm", spec + suffix] + common[4:]
            wall, _, _ = run_ada(args_ + ["--llm-concurrency", str(main_level), "--out", str(d)])
            c = srv.counts()
            cmp = compare(base_dir, d)
            ok_acct, line = accounting_line(c, d)
            same = cmp["identical"] if not suffix else cmp["identical_but_source"]
            ok &= same and ok_acct
            what = ("" if not suffix else
                    f" apart from the LLM spec (asked with {suffix[1:]}): {cmp['identical_but_source']}; "
                    f"fields that differ: {', '.join(cmp['source_fields']) or 'none'}")
            print(f"{name:>12}: wall {wall:.1f} s, LLM {c['llm_s']:.1f} s | run dir identical: {cmp['identical']}{what}"
                  + (f" (differ: {', '.join(cmp['differing'])})" if cmp["differing"] and not suffix else ""))
            print(f"{'':>12}  {line}")
        srv.behaviour = base_behaviour

        # 3. kill in the middle of a batch, resume
        print(f"\n3. killed (SIGKILL) in the middle of a batch at concurrency {main_level}, then --resume")
        srv.reset_counters()
        killed = work / "killed"
        after = max(2, n_tasks)  # goal answers of iteration 0 before the endpoint holds every request
        srv.arm("goal", after)
        proc = ada(common + ["--llm-concurrency", str(main_level), "--out", str(killed)])
        journal = killed / "llm-cache.sqlite.pending.jsonl"
        deadline = time.monotonic() + 600
        # the decompositions travel in the goals' batch: kill once all of them and ``after`` goals are
        # answered and in the receipt journal, the rest of the batch held
        decompositions = {k for k in runs[main_level]["answers"] if k.startswith("decompose:") and "@0#" in k}
        while time.monotonic() < deadline and proc.poll() is None:
            lines = journal.read_text().count("\n") if journal.exists() else 0
            got = srv.counts()["answers"]
            if srv.only_held_in_flight() and decompositions <= set(got) and lines == sum(got.values()):
                break
            time.sleep(0.05)
        else:
            raise SystemExit(f"the run did not reach the held batch ({proc.poll()=})")
        time.sleep(0.1)  # (only so that the count of requests in flight printed below is complete)
        proc.send_signal(signal.SIGKILL)
        proc.communicate()
        before = srv.counts()
        held = list(srv.held)
        journaled = journal.read_text().count("\n")
        srv.release()
        srv.reset_counters()
        wall, _, _ = run_ada(["learn", "--resume", str(killed), "--llm-concurrency", str(main_level)])
        after_c = srv.counts()
        answered = set(before["answers"])
        again = sorted(k for k in after_c["requests_by_key"] if k in answered)
        total = Counter(before["answers"]) + Counter(after_c["answers"])
        cmp = compare(base_dir, killed)
        base_answers = runs[main_level]["answers"]
        complete = dict(total) == base_answers
        ok &= not again and cmp["identical"] and complete
        print(f"killed with {sum(before['answers'].values())} answers received ({journaled} of this batch in the "
              f"receipt journal) and {len(held)} requests in flight; the resumed run sent "
              f"{after_c['requests']} requests ({wall:.1f} s)")
        print(f"(request, sample) asked again after being answered: {len(again)}"
              + (f" ({', '.join(again[:5])})" if again else "")
              + " | every (request, sample) answered exactly once over both runs, as in the uninterrupted run: "
              f"{complete}"
              f" | run dir identical to the uninterrupted c={main_level} run: {cmp['identical']}"
              + (f" (differ: {', '.join(cmp['differing'])})" if cmp["differing"] else ""))

    # 4. record -> replay with the network blocked
    print(f"\n4. the c={levels[-1]} run's cassette (--record) replayed with every socket connect refused")
    replayed = work / "replayed"
    wall, _, _ = run_ada(["learn", "mining", "--llm", f"cassette:{tape}", *common[4:], "--out", str(replayed)],
                      blocked=True)
    cmp = compare(work / f"c{levels[-1]}", replayed)
    ok &= cmp["identical_but_source"] and set(cmp["differing"]) <= set(SOURCE_FIELDS)
    print(f"replay: wall {wall:.1f} s (no LLM latency: process start-up + planning) | files byte-identical: "
          f"{cmp['files'] - len(cmp['differing'])}/{cmp['files']}; "
          f"differ: {', '.join(cmp['differing']) or 'none'}, only in the LLM-source fields: "
          f"{cmp['identical_but_source']} ({', '.join(cmp['source_fields']) or 'none'})")
    if work_ctx is not None:
        work_ctx.cleanup()
    print("\nresult:", "all comparisons and accounting checks passed" if ok else "DIFFERENCES FOUND")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
