"""The project's own cassettes: the answers of the simulated model (a TEST DOUBLE, not an LLM) to the
default ``ada learn BENCHMARK`` run, recorded through its local OpenAI-compatible HTTP endpoint with
the real ``openai`` client, as ada cassettes (:mod:`ada.llm.cassettes.format`, gzipped).

They make the default ``ada learn`` run offline with no key, and the regression tests replay them
strictly (``tests/test_cassettes.py``): a changed prompt fails loudly, naming the request. The recorded
model name is ``ada-simulated-test-double`` and every answer's provenance says ``simulated``, so every
run that uses them says so. Beside each cassette, ``<name>.expected.json`` holds what the recorded
run ended with (solved counts per iteration, the library's operator names), which a replay must
reproduce. Re-record with ``ada cassettes record BENCHMARK`` after a prompt or behaviour change.

Only benchmarks whose tasks ada generates itself are shipped: an ALFRED cassette would hold prompts
built from the authors' ALFRED data (``../shared``), which the project never copies; ``ada cassettes
record alfred --out DIR`` records one locally.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import Any

from ada.runs.learning import LLMOptions, default_cassette, learn_benchmark, resolve_setup
from ada.envs.registry import oracle_for
from ada.learner.config import AdaConfig
from ada.llm.client import DEFAULT_CONCURRENCY

SHIPPED = ("mining", "crafting", "crafting-exists", "compositional")
"""Benchmarks with a cassette in ``cassettes/`` (generated tasks: nothing derived from ../shared)."""


def expected_path(cassette: Path) -> Path:
    """``NAME.expected.json`` beside ``NAME.json.gz``."""
    name = cassette.name
    for suffix in (".json.gz", ".json"):
        if name.endswith(suffix):
            name = name[: -len(suffix)]
            break
    return cassette.with_name(name + ".expected.json")


def run_outcome(run_dir: Path) -> dict[str, Any]:
    """What a run ended with, independent of where its answers came from: solved counts per
    iteration, the accepted operators, LLM calls, the planner work (evaluations and calls) per
    iteration, the final library's operator names, the number of tasks."""
    run_dir = Path(run_dir)
    from ada.io.files import read_json

    summary = read_json(run_dir / "summary.json", "run summary")
    its = summary["iterations"]
    work = []
    for i in range(len(its)):
        records = read_json(run_dir / "iterations" / str(i) / "tasks.json", "task records")
        attempts = [a for r in records for a in r.get("attempts", [])]
        work.append({"planner_calls": len(attempts),
                     "evaluations": sum(int(a.get("work", {}).get("evaluations", 0)) for a in attempts)})
    return {
        "tasks": its[0]["n_tasks"] if its else 0,
        "solved_per_iteration": [it["solved_after"] for it in its],
        "accepted_per_iteration": [sorted(it["accepted"]) for it in its],
        "llm_calls_per_iteration": [it["llm_calls"] for it in its],
        "work_per_iteration": work,
        "library": sorted(summary["library"]),
    }


def outcome_mismatch(benchmark: str, expected: dict[str, Any], got: dict[str, Any]) -> str | None:
    """None when a replay ended as recorded; else a message naming what moved and how to re-record."""
    moved = [k for k in sorted(set(expected) | set(got)) if expected.get(k) != got.get(k)]
    if not moved:
        return None
    lines = [f"the {benchmark} cassette's replay did not end as recorded: {', '.join(moved)} moved"]
    for k in moved:
        lines.append(f"  {k}: recorded {json.dumps(expected.get(k))}, now {json.dumps(got.get(k))}")
    lines.append(f"If the change is intended, re-record with `ada cassettes record {benchmark}` (it rewrites "
                 f"the cassette and its .expected.json) and explain in the commit message what moved and why.")
    return "\n".join(lines)


def record_cassette(benchmark: str = "mining", source: str = "generated", *, seed: int = 0,
                    iterations: int | None = None, path: Path | None = None,
                    concurrency: int = DEFAULT_CONCURRENCY,
                    keep_run: Path | None = None) -> Path:
    """Run the default ``ada learn`` against the simulated model's HTTP endpoint, recording every
    answer into ``path`` (default: the project cassette) and the run's outcome beside it
    (``iterations`` None: ``AdaConfig``'s default, as ``ada learn``);
    ``keep_run``: also keep the recorded run's directory there (it must not exist)."""
    if keep_run is not None and Path(keep_run).exists():
        from ada.errors import ConfigError

        raise ConfigError(f"{keep_run} exists: --keep-run needs a new directory")
    from ada.llm import SimulatedBackend, SimulatedServer

    path = Path(path or default_cassette(benchmark, source))
    if iterations is None:
        iterations = AdaConfig().iterations
    setup = resolve_setup(benchmark, llm="simulated", source=source, seed=seed, iterations=iterations)
    backend = SimulatedBackend(oracle_for(setup.benchmark, setup.tasks, setup.check_station), seed=seed)
    with SimulatedServer(backend) as srv, tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run"
        learn_benchmark(benchmark, run, llm=srv.spec(), source=source, seed=seed, iterations=iterations,
                        llm_options=LLMOptions(concurrency=concurrency, record=path, record_mode="replace"))
        outcome = run_outcome(run)
        if keep_run is not None:
            import shutil

            shutil.copytree(run, keep_run)
    expected_path(path).write_text(json.dumps(outcome, indent=1, sort_keys=True) + "\n")
    return path


__all__ = ["SHIPPED", "expected_path", "outcome_mismatch", "record_cassette", "run_outcome"]
