"""``run_experiment(config, out)``: expand the cells, take finished ones from the cache, run the
rest on an engine (dependencies first), store every result in the experiment directory."""

from __future__ import annotations

import os
import socket
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ada.experiments.cells import CellSpec, cell_keys, expand_cells
from ada.experiments.config import ExperimentConfig
from ada.experiments.engines import make_engine
from ada.experiments.execute import execute_cell
from ada.experiments.results import CellResult
from ada.experiments.store import ExperimentDir, cell_dirname
from ada.experiments.version import code_version
from ada.io.paths import PROJECT_ROOT

DEFAULT_ROOT = PROJECT_ROOT / "runs" / "experiments"


@dataclass(frozen=True)
class ExperimentOutcome:
    path: Path
    cells: tuple[CellSpec, ...]
    results: dict[str, CellResult]
    computed: tuple[str, ...]
    """Cells run by this call (the others came from the cache)."""
    cached: tuple[str, ...]
    seconds: float
    engine: str
    workers: int

    @property
    def errors(self) -> dict[str, str]:
        return {i: r.reason for i, r in self.results.items() if r.status == "error"}


def default_out(config: ExperimentConfig) -> Path:
    return DEFAULT_ROOT / config.name


def run_experiment(
    config: ExperimentConfig, out: str | os.PathLike | None = None, *, workers: int | None = None,
    engine: str | None = None, scheduler: str | None = None, config_text: str | None = None,
    on_event: Callable[..., None] = lambda *a, **k: None, llm_concurrency: int | None = None,
) -> ExperimentOutcome:
    """Run (or resume) the experiment. ``on_event(kind, cell=, result=, ...)`` with kinds
    ``cached``, ``start``, ``done``. Engine and workers default to the config's.
    ``llm_concurrency``: LLM requests in flight per batch in every cell (None: the client's
    default, 8); not part of any cell's key (the answers and files are the same at any value)."""
    t0 = time.perf_counter()
    started = time.strftime("%Y-%m-%dT%H:%M:%S")
    engine = engine or config.engine
    workers = workers or config.workers
    scheduler = scheduler or config.scheduler
    cells = expand_cells(config)
    code = code_version()
    keys = cell_keys(cells, code)
    store = ExperimentDir(out if out is not None else default_out(config))
    store.path.mkdir(parents=True, exist_ok=True)
    store.write_manifest(config.to_dict(), cells, keys, code, config_text)

    results: dict[str, CellResult] = {}
    for c in cells:
        r = store.load_result(c.id, keys[c.id])
        if r is not None:
            results[c.id] = r
            on_event("cached", cell=c, result=r)
    cached = tuple(results)
    waiting = [c for c in cells if c.id not in results]
    computed: list[str] = []
    if waiting:
        needed = {d for c in cells for d in c.depends}
        capacity = workers if engine != "sequential" else 1

        def priority(c: CellSpec) -> tuple:
            # cells others wait for, and the cells that waited, go first: they are the critical path
            return (0 if c.id in needed or c.depends else 1, cells.index(c))

        with make_engine(engine, workers, scheduler) as eng:
            pending: dict[object, CellSpec] = {}
            while waiting or pending:
                ready = []
                for c in list(waiting):
                    failed = [d for d in c.depends if d in results and not results[d].ok]
                    if failed:
                        waiting.remove(c)
                        r = CellResult(c.id, keys[c.id], c.to_dict(), "error", c.system, c.benchmark, c.dataset, c.seed,
                                       c.llm_kind, c.llm, False,
                                       reason=f"dependency without a result: {', '.join(failed)}")
                        store.write_result(r)
                        results[c.id] = r
                        on_event("done", cell=c, result=r)
                    elif all(d in results for d in c.depends):
                        ready.append(c)
                # at most `workers` cells in flight: a cell that becomes ready is not queued behind all others
                for c in sorted(ready, key=priority)[: max(0, capacity - len(pending))]:
                    waiting.remove(c)
                    deps = {d: f"cells/{cell_dirname(d, keys[d])}" for d in c.depends}
                    on_event("start", cell=c)
                    pending[eng.submit(execute_cell, c.to_dict(), keys[c.id], str(store.path), deps,
                                       llm_concurrency)] = c
                if not pending:
                    if waiting:  # cannot happen for expand_cells' output (dependencies are cells too)
                        raise RuntimeError(f"cells with unknown dependencies: {', '.join(c.id for c in waiting)}")
                    break
                for h in eng.wait_any(list(pending)):
                    c = pending.pop(h)
                    try:
                        r = CellResult.from_dict(eng.result(h))
                    except Exception as e:  # the worker died (e.g. killed): an error result, the run goes on
                        r = CellResult(c.id, keys[c.id], c.to_dict(), "error", c.system, c.benchmark, c.dataset, c.seed,
                                       c.llm_kind, c.llm, False, reason=f"worker failed: {type(e).__name__}: {e}")
                        store.write_result(r)
                    results[c.id] = r
                    computed.append(c.id)
                    on_event("done", cell=c, result=r)
    seconds = time.perf_counter() - t0
    store.log_run({"started": started, "seconds": round(seconds, 1), "engine": engine, "workers": workers,
                   "computed": len(computed), "cached": len(cached), "cells": len(cells),
                   "errors": sum(1 for r in results.values() if r.status == "error"),
                   "host": socket.gethostname(), "cpus": os.cpu_count(), "code_version": code})
    return ExperimentOutcome(store.path, cells, results, tuple(computed), cached, seconds, engine, workers)


__all__ = ["DEFAULT_ROOT", "ExperimentOutcome", "default_out", "run_experiment"]
