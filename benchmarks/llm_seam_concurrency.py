"""Concurrency of the LLM seam against the simulated endpoint with real-server latency.

Answers the same batch of requests (default 200, one sample each) through ``LLM.answer_all`` at
concurrency 1, 8 and 32 against the simulated model's local HTTP endpoint (a TEST DOUBLE) that
takes 300 ms ± 100 ms per answer, and prints the wall time of each level, the speed-up over
concurrency 1, and whether responses, the sqlite cache file, the recorded cassette and the
accounting are identical across levels (exit code 1 if not).

Scenarios (``--scenario``): ``base``; ``n-refused`` (the endpoint refuses ``n > 1`` like llama.cpp's
server; requests ask 3 samples in batch mode, so the seam falls back to one call per sample);
``rate-limited`` (10 % of requests answered 429 with ``Retry-After``); ``all``.

    python benchmarks/llm_seam_concurrency.py            # 200 requests, 300 ± 100 ms (about 1.5 min)
    python benchmarks/llm_seam_concurrency.py --quick    # 40 requests, 100 ± 30 ms (a few seconds)
    python benchmarks/llm_seam_concurrency.py --scenario all

The numbers time the seam's concurrency against a simulated server, not a language model.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import logging
import sys
import tempfile
import time
from pathlib import Path

from ada.llm import ChatRequest, RequestTag, SimulatedBackend, SimulatedServer, make_llm
from ada.llm.simulated.toy import toy_oracle

TASKS = ("t-stick", "t-wood", "t-potato")
OPERATORS = ("craft-stick", "chop-wood", "mine-iron")
SCENARIOS = {
    "base": dict(server={}, n=1, sample_mode="per_call"),
    "n-refused": dict(server={"n_mode": "reject"}, n=3, sample_mode="batch"),
    "rate-limited": dict(server={"rate_limited": 0.1, "retry_after_s": 0.5}, n=1, sample_mode="per_call"),
}


def requests(count: int, n: int) -> list[ChatRequest]:
    out = []
    for i in range(count):
        kind = ("goal", "decompose", "operator")[i % 3]
        key = (OPERATORS if kind == "operator" else TASKS)[(i // 3) % 3]
        it = i // 9
        out.append(ChatRequest.from_prompt(
            "gpt-3.5-turbo-16k", f";; {kind} request for {key}, iteration {it}\n;; (prompt #{i})",
            tag=RequestTag(kind, key, it), n=n, temperature=0.7))
    return out


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:12] if path.exists() else "-"


def run_level(srv: SimulatedServer, reqs: list[ChatRequest], level: int, sample_mode: str, work: Path) -> dict:
    d = work / f"c{level}"
    d.mkdir()
    llm = make_llm(srv.spec() + f"&sample_mode={sample_mode}", cache=d / "llm_cache.sqlite", concurrency=level,
                   record=d / "cassette.json", record_mode="fresh")
    srv.reset_counters()
    t0 = time.perf_counter()
    responses = llm.answer_all(reqs)
    wall = time.perf_counter() - t0
    llm.close()
    return {
        "wall": wall,
        "responses": [(r.request_key, r.completions, r.usage, r.provenance, r.sample_provenance) for r in responses],
        "records": [dataclasses.replace(r, latency_s=0.0) for r in llm.accountant.records],
        "usage": llm.usage(),
        "cache": digest(d / "llm_cache.sqlite"),
        "cassette": digest(d / "cassette.json"),
        "seen": srv.requests_seen,
        "statuses": dict(srv.statuses),
        "max_in_flight": srv.max_in_flight,
        "fallback": bool(getattr(llm.backend, "n_unsupported", False)),
    }


def scenario(name: str, count: int, latency: float, jitter: float, levels: list[int]) -> bool:
    cfg = SCENARIOS[name]
    sim = SimulatedBackend(toy_oracle(), seed=0)
    reqs = requests(count, cfg["n"])
    samples = sum(r.n for r in reqs)
    print(f"\n== scenario {name}: {count} requests x {cfg['n']} sample(s), endpoint latency {latency * 1000:.0f} ms "
          f"± {jitter * 1000:.0f} ms {cfg['server'] or ''}")
    results = {}
    with SimulatedServer(sim, latency_s=latency, jitter_s=jitter, seed=1, **cfg["server"]) as srv, \
            tempfile.TemporaryDirectory() as tmp:
        for level in levels:
            results[level] = run_level(srv, reqs, level, cfg["sample_mode"], Path(tmp))
    base = results[levels[0]]
    print(f"{'concurrency':>11} {'wall s':>8} {'speed-up':>9} {'in flight':>9} {'HTTP reqs':>9} {'429s':>5} "
          f"{'refused n':>9} {'calls acct':>10} {'cache':>12} {'cassette':>12}  identical")
    ok = True
    for level in levels:
        r = results[level]
        same = (r["responses"] == base["responses"] and r["records"] == base["records"] and r["usage"] == base["usage"]
                and r["cache"] == base["cache"] and r["cassette"] == base["cassette"])
        accounted = r["usage"].calls == samples and r["statuses"].get(200, 0) + r["statuses"].get(429, 0) \
            + r["statuses"].get(400, 0) == r["seen"]
        ok &= same and accounted
        refused = r["statuses"].get(400, 0)
        print(f"{level:>11} {r['wall']:>8.2f} {base['wall'] / r['wall']:>8.1f}x {r['max_in_flight']:>9} {r['seen']:>9} "
              f"{r['statuses'].get(429, 0):>5} {refused:>9} {r['usage'].calls:>10} {r['cache']:>12} {r['cassette']:>12}  "
              f"{'yes' if same else 'NO'}{'' if accounted else ' (calls NOT all accounted)'}")
    return ok


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--requests", type=int, default=None, help="requests in the batch (default 200; 40 with --quick)")
    ap.add_argument("--latency", type=float, default=None, help="seconds per answer (default 0.3; 0.1 with --quick)")
    ap.add_argument("--jitter", type=float, default=None, help="± seconds (default 0.1; 0.03 with --quick)")
    ap.add_argument("--levels", default="1,8,32", help="concurrency levels, comma-separated (first = reference)")
    ap.add_argument("--scenario", default="base", choices=[*SCENARIOS, "all"])
    ap.add_argument("--quick", action="store_true", help="a small, fast run")
    args = ap.parse_args(argv)
    count = args.requests or (40 if args.quick else 200)
    latency = args.latency if args.latency is not None else (0.1 if args.quick else 0.3)
    jitter = args.jitter if args.jitter is not None else (0.03 if args.quick else 0.1)
    levels = [int(x) for x in args.levels.split(",")]
    logging.getLogger("ada.llm.openai").setLevel(logging.ERROR)  # the 429 retries are expected here
    print("LLM seam concurrency against the SIMULATED endpoint (a test double, not a language model)")
    names = list(SCENARIOS) if args.scenario == "all" else [args.scenario]
    ok = all([scenario(name, count, latency, jitter, levels) for name in names])
    print("\nresult:", "identical responses, cache, cassette and accounting at every level" if ok else "DIFFERENCES FOUND")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
