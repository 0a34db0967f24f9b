"""What a cell will ask of its LLM, from what an earlier run of the same cell measured.

``estimate_cells(cells, recorded)`` gives every cell its expected LLM requests, prompt and
completion tokens and compute seconds, taken from a recorded experiment directory
(:func:`load_recorded`; by default the offline Table 1 at ``runs/experiments/table1-offline``):
the result of a cell with the same system, benchmark, variant, task set, task limit and task
source — the LLM figures its ``curve`` keeps per iteration (``IterationPoint.llm_calls``,
``prompt_tokens``, ``completion_tokens``: what the report's "LLM calls" and "tokens" columns sum),
cut to the iterations the new cell runs, and its wall seconds from ``executions.jsonl``. Nothing is
invented: a cell with no such record is *unknown*, and every figure names its source.

Which recorded cell, when several fit: one that asked the very same LLM spec, then any live model,
then the published GPT-3.5 replay (real answers), then the simulated test double — except where the
published outputs answer only a part of the tasks (ALFRED: alfred-dev answers 23 of 223, the
others' completions are empty), where the simulated model's figures come first; then the same
seed, then the lowest. Token counts of the published replay are gpt-3.5-turbo's tokenizer's
(``ada.llm.tokens``); the in-process simulated model's are the documented len/4 estimates
(``ada.llm.accounting.approx_tokens``), flagged ``~``. Either way they are the source model's
tokens: another model's tokenizer counts the same text differently.

Cells that ask no LLM (Ada Compositional's union, ``true-goals``) need no record: 0 requests.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

from ada.errors import AdaError
from ada.experiments.cells import CellSpec, llm_kind
from ada.experiments.results import CellResult
from ada.experiments.store import ExperimentDir
from ada.io.files import read_json
from ada.io.paths import PROJECT_ROOT

DEFAULT_RECORDED = (PROJECT_ROOT / "runs" / "experiments" / "table1-offline",
                    PROJECT_ROOT / "experiments" / "table1-offline.figures.json")
"""Where the estimate looks by default, first match wins: the offline Table 1 as this machine ran it
(``experiments/table1-offline.toml``), else the figures exported from the run ``docs/table1.md``
reports (``ada experiment export-figures``; kept in the repository)."""

PARTIAL_PUBLISHED = frozenset({"alfred"})
"""Benchmarks whose published outputs answer only some tasks (alfred-dev: 23 of 223): their
completions say little about a model that answers every task, so the simulated cell is preferred."""


@dataclass(frozen=True, slots=True)
class RecordedRun:
    """The finished cells of an experiment directory, and each one's wall seconds."""

    name: str
    path: Path
    results: tuple[CellResult, ...]
    seconds: Mapping[str, float]
    """Wall seconds of the last successful execution, by cell key (``executions.jsonl``)."""
    origin: str = ""
    """For an exported figures file: the directory and code version it was exported from."""

    def describe(self) -> str:
        p = self.path.absolute()
        shown = p.relative_to(Path.cwd()).as_posix() if p.is_relative_to(Path.cwd()) else str(p)
        return f"{self.name} ({shown}{', ' + self.origin if self.origin else ''}, {len(self.results)} finished cells)"


FIGURES_FORMAT = "ada-experiment-llm-figures/1"

_KEPT = ("cell_id", "key", "cell", "status", "system", "benchmark", "dataset", "seed", "llm_kind", "llm_label",
         "simulated", "n_tasks", "solved", "tokens_estimated")
_POINT = ("iteration", "solved", "library_size", "llm_calls", "prompt_tokens", "completion_tokens")


def export_recorded(run: RecordedRun, *, code_version: str = "") -> dict:
    """The figures of ``run`` the estimate reads, as JSON-ready data (``ada experiment export-figures``):
    per finished cell its settings, its per-iteration LLM calls and tokens, and its wall seconds.
    A file of them stands in for the experiment directory (``runs/`` is not in the repository)."""
    cells = []
    for r in run.results:
        d = r.to_dict()
        cells.append({**{k: d[k] for k in _KEPT}, "curve": [{k: p[k] for k in _POINT} for p in d["curve"]],
                      "seconds": run.seconds.get(r.key)})
    path = run.path.resolve()
    where = path.relative_to(PROJECT_ROOT).as_posix() if path.is_relative_to(PROJECT_ROOT) else str(path)
    return {"format": FIGURES_FORMAT, "name": run.name, "exported_from": where, "code_version": code_version,
            "cells": cells}


def _load_figures(path: Path) -> RecordedRun | None:
    try:
        data = read_json(path, "experiment figures")
        if data.get("format") != FIGURES_FORMAT:
            return None
        results = tuple(CellResult.from_dict(c) for c in data["cells"])
        seconds = {c["key"]: float(c["seconds"]) for c in data["cells"] if isinstance(c.get("seconds"), (int, float))}
    except (AdaError, OSError, ValueError, KeyError, TypeError, AttributeError):
        return None
    origin = f"exported from {data.get('exported_from', '?')} at code {data.get('code_version') or '?'}"
    return RecordedRun(str(data.get("name") or path.stem), path, results, seconds, origin)


def load_recorded(path: str | os.PathLike) -> RecordedRun | None:
    """The recorded experiment at ``path`` — an experiment directory, or a file written by
    :func:`export_recorded`; None if there is none (or it cannot be read)."""
    if Path(path).is_file():
        return _load_figures(Path(path))
    d = ExperimentDir(path)
    try:
        manifest = d.manifest()
        results = tuple(r for r in d.results() if r.ok)
        runs = d.executions()
    except (AdaError, OSError, ValueError, KeyError):
        return None
    seconds = {e["key"]: float(e["seconds"]) for e in runs
               if e.get("status") == "ok" and isinstance(e.get("seconds"), (int, float)) and "key" in e}
    name = str(manifest.get("config", {}).get("name") or d.path.name)
    return RecordedRun(name, d.path, results, seconds)


@dataclass(frozen=True, slots=True)
class Figures:
    """A cell's expected LLM use and compute time, with where the numbers come from."""

    requests: int
    prompt_tokens: int
    completion_tokens: int
    tokens_estimated: bool
    """The source's token counts are len/4 estimates (the in-process test double; module docstring)."""
    compute_seconds: float | None
    """The source cell's wall time (its LLM answered in-process: mostly planning); None if not logged."""
    source: str
    lower_bound: bool = False
    """The source ran fewer iterations than this cell will: its figures are a lower bound."""


@dataclass(frozen=True, slots=True)
class CellEstimate:
    cell: CellSpec
    figures: Figures | None
    """None: unknown (no recorded run of this cell)."""
    why_unknown: str = ""

    @property
    def label(self) -> str:
        """The cell without its LLM: ``ada-mining-s0``, ``ada-alfred-s0-true-goals``."""
        c = self.cell
        return f"{c.system}-{c.benchmark}-s{c.seed}" + ("" if c.variant == "standard" else f"-{c.variant}")


def _variant(r: CellResult) -> str:
    return r.cell.get("variant", "standard")


def _fits(c: CellSpec, r: CellResult) -> bool:
    return (r.system == c.system and r.benchmark == c.benchmark and _variant(r) == c.variant
            and r.dataset == c.dataset and r.cell.get("limit") == c.limit and r.cell.get("source") == c.source)


def _rank(c: CellSpec, r: CellResult) -> tuple:
    kind = llm_kind(r.cell.get("llm", ""))
    if r.cell.get("llm") == c.llm:
        order = 0
    elif kind == "live":
        order = 1
    elif kind == "published":
        order = 4 if c.benchmark in PARTIAL_PUBLISHED else 2
    elif kind in ("simulated", "cassette"):
        order = 3
    else:
        order = 5
    return (order, r.seed != c.seed, r.seed)


def _source_kind(r: CellResult) -> str:
    kind = llm_kind(r.cell.get("llm", ""))
    return {"published": "published GPT-3.5", "simulated": "simulated test double", "cassette": "project cassette",
            "live": f"live {r.cell.get('llm')}"}.get(kind, str(r.cell.get("llm")))


def _from_result(c: CellSpec, r: CellResult, run: RecordedRun) -> Figures:
    points = [p for p in r.curve if p.iteration < c.iterations]
    ran = len(r.curve)
    asked = int(r.cell.get("iterations", ran))
    where = f"from {run.name}'s {_source_kind(r)} cell {r.cell_id}"
    if asked > c.iterations and ran > c.iterations:
        span = f"iterations 1-{c.iterations} of its {ran}"
    elif ran < min(asked, c.iterations):
        span = f"stopped after {ran} of {asked} iteration(s): every task solved"
    else:
        span = f"{ran} iteration(s)"
    lower = ran < c.iterations and ran == asked
    if lower:
        span += f", fewer than the {c.iterations} asked: a lower bound"
    return Figures(
        requests=sum(p.llm_calls for p in points), prompt_tokens=sum(p.prompt_tokens for p in points),
        completion_tokens=sum(p.completion_tokens for p in points), tokens_estimated=r.tokens_estimated,
        compute_seconds=run.seconds.get(r.key), source=f"{where} ({span})", lower_bound=lower,
    )


def estimate_cell(cell: CellSpec, recorded: Sequence[RecordedRun]) -> CellEstimate:
    """The cell's figures from the first recorded run that has the same cell (see the module docstring)."""
    if cell.is_derived:
        seconds = None
        where = ""
        for run in recorded:
            same = [r for r in run.results if _fits(cell, r) and r.key in run.seconds
                    and r.llm_kind in ("union", "true-goals")]
            if same:
                r = min(same, key=lambda r: (r.seed != cell.seed, r.seed))
                seconds, where = run.seconds[r.key], f"; compute time from {run.name}'s cell {r.cell_id}"
                break
        what = "the union of the libraries of" if cell.is_union else "the library of"
        return CellEstimate(cell, Figures(0, 0, 0, False, seconds,
                                          f"no LLM calls: evaluates {what} {', '.join(cell.depends)}{where}"))
    for run in recorded:
        candidates = [r for r in run.results if _fits(cell, r) and r.llm_kind not in ("union", "true-goals")]
        if candidates:
            return CellEstimate(cell, _from_result(cell, min(candidates, key=lambda r: _rank(cell, r)), run))
    searched = ", ".join(str(r.path) for r in recorded) or "no recorded experiment"
    return CellEstimate(cell, None, f"unknown: no recorded run of {cell.system} on {cell.dataset} "
                                    f"(variant {cell.variant}, limit {cell.limit}, source {cell.source}) in {searched}")


def estimate_cells(cells: Sequence[CellSpec], recorded: Sequence[RecordedRun]) -> tuple[CellEstimate, ...]:
    return tuple(estimate_cell(c, recorded) for c in cells)


__all__ = ["DEFAULT_RECORDED", "FIGURES_FORMAT", "PARTIAL_PUBLISHED", "CellEstimate", "Figures", "RecordedRun",
           "estimate_cell", "estimate_cells", "export_recorded", "load_recorded"]
