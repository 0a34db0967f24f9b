"""``ada experiment run`` and ``ada report``. The main CLI mounts them with
``app.add_typer(experiment_app, name="experiment")`` and ``app.command("report")(report_command)``.

    ada experiment run experiments/table1-offline.toml [--out DIR] [--workers N] [--engine local|dask|sequential]
    ada experiment run experiments/table1-live.toml --llm openai:gpt-4o-mini --dry-run   # cells, requests, tokens, $, time
    ada experiment cells experiments/table1-offline.toml        # list the cells and whether they are cached
    ada experiment compare DIR_A DIR_B                          # the cells two runs share: byte-identical?
    ada report runs/experiments/table1-offline --out docs/table1.md
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Optional

import typer

from ada.errors import AdaError
from ada.experiments.dry_run import DEFAULT_LATENCY_SECONDS
from ada.io.files import read_text
from ada.llm.client import DEFAULT_CONCURRENCY

experiment_app = typer.Typer(name="experiment", help="Declarative experiments (Table 1) with a cached, parallel runner.",
                             no_args_is_help=True, add_completion=False)


@experiment_app.callback()
def _experiment() -> None:
    """Experiments: systems × benchmarks × seeds × LLM sources, from a TOML file. See docs/experiments.md."""


@experiment_app.command("run")
def run_command(
    config: Path = typer.Argument(..., help="Experiment TOML file (e.g. experiments/table1-offline.toml)."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Experiment directory (default runs/experiments/NAME)."),
    workers: Optional[int] = typer.Option(None, "--workers", "-w", help="Parallel workers (default: the config's, 2)."),
    engine: Optional[str] = typer.Option(None, "--engine", "-e", help="local | sequential | dask (default: the config's)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="dask: address of an existing scheduler."),
    report: Optional[Path] = typer.Option(None, "--report", help="Also write the report here (Markdown; HTML and PNGs next to it)."),
    llm: Optional[str] = typer.Option(None, "--llm", help="Every cell asks this LLM spec (e.g. openai:gpt-4o-mini, "
                                                          "openai:MODEL@http://127.0.0.1:8080/v1); refused for a file "
                                                          "whose [[cell]] tables name their own llm. Default --out: "
                                                          "runs/experiments/NAME-<spec slug>."),
    llm_concurrency: Optional[int] = typer.Option(None, "--llm-concurrency", min=1, help="LLM requests in flight per "
                                                  "batch in every cell (default: what a real server is measured to answer "
                                                  f"at once, else {DEFAULT_CONCURRENCY}; the results are the same at any value)."),
    dry_run: bool = typer.Option(False, "--dry-run", help="Print the cells, each one's expected LLM requests, tokens, "
                                                          "dollars and wall time, and stop: no request, nothing written."),
    assume_latency: float = typer.Option(DEFAULT_LATENCY_SECONDS, "--assume-latency", min=0.0,
                                         help="--dry-run: assumed wall seconds per LLM request."),
    prices: Optional[Path] = typer.Option(None, "--prices", help="--dry-run: a price table (JSON/TOML, ada.llm.prices) "
                                                                 "merged over the defaults."),
    estimate_from: Optional[list[Path]] = typer.Option(None, "--estimate-from", help="--dry-run: recorded experiment "
                                                       "directories (or `export-figures` files) whose cells give the "
                                                       "figures (default runs/experiments/table1-offline, else "
                                                       "experiments/table1-offline.figures.json); repeatable, first "
                                                       "match wins."),
) -> None:
    """Run (or resume) an experiment: finished cells come from the cache, the others run in parallel."""
    from ada.experiments.config import load_config
    from ada.experiments.override import apply_llm, out_for
    from ada.experiments.runner import run_experiment

    if dry_run:
        _dry_run(config, llm, out, workers, llm_concurrency, assume_latency, prices, estimate_from)
        return
    t0 = time.perf_counter()

    def on_event(kind, cell, result=None, **_):
        t = time.perf_counter() - t0
        if kind == "cached":
            typer.echo(f"[{t:7.1f}s] cached  {cell.id}: {_describe(result)}")
        elif kind == "start":
            typer.echo(f"[{t:7.1f}s] start   {cell.id}")
        elif kind == "done":
            typer.echo(f"[{t:7.1f}s] done    {cell.id}: {_describe(result)}")

    try:
        cfg = apply_llm(load_config(config), llm)
        outcome = run_experiment(cfg, out if out is not None or llm is None else out_for(cfg, llm), workers=workers,
                                 engine=engine, scheduler=scheduler, config_text=read_text(config, "experiment file"),
                                 on_event=on_event, llm_concurrency=llm_concurrency)
    except AdaError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from None
    typer.echo(f"{cfg.name}: {len(outcome.cells)} cells, {len(outcome.computed)} computed, {len(outcome.cached)} from the "
               f"cache, {len(outcome.errors)} errors; {outcome.seconds:.1f}s wall ({outcome.engine}, "
               f"{outcome.workers} workers) -> {outcome.path}")
    for cid, why in sorted(outcome.errors.items()):
        typer.echo(f"  error {cid}: {why[:300]}")
    if report is not None:
        _write(outcome.path, report, plots=True, inline="auto")
    if outcome.errors:
        raise typer.Exit(1)


def _dry_run(config: Path, llm: Optional[str], out: Optional[Path], workers: Optional[int],
             llm_concurrency: Optional[int], latency: float, prices: Optional[Path],
             estimate_from: Optional[list[Path]]) -> None:
    """``--dry-run``: the estimate (``ada.experiments.dry_run``); builds no backend, writes nothing."""
    from ada.experiments.cells import expand_cells
    from ada.experiments.config import load_config
    from ada.experiments.dry_run import plan_dry_run
    from ada.experiments.estimate import DEFAULT_RECORDED, load_recorded
    from ada.experiments.override import apply_llm, out_for

    try:
        cfg = apply_llm(load_config(config), llm)
        cells = expand_cells(cfg)
        dirs = list(estimate_from) if estimate_from else list(DEFAULT_RECORDED)
        recorded = [r for r in (load_recorded(d) for d in dirs) if r is not None]
        if estimate_from and len(recorded) < len(dirs):
            bad = [str(d) for d in dirs if load_recorded(d) is None]
            typer.echo(f"error: --estimate-from: no experiment directory or figures file at {', '.join(bad)}", err=True)
            raise typer.Exit(2)
        if not estimate_from:
            recorded = recorded[:1]  # the local run if there is one, else the exported figures
        spec = ", ".join(dict.fromkeys(c.llm for c in cells))
        plan = plan_dry_run(cfg.name, spec, cells, out if out is not None else out_for(cfg, llm), recorded,
                            prices=prices, concurrency=llm_concurrency, latency=latency,
                            workers=workers or cfg.workers)
    except AdaError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from None
    typer.echo(plan.render())


@experiment_app.command("export-figures")
def export_figures_command(
    run_dir: Path = typer.Argument(..., help="Experiment directory (written by `ada experiment run`)."),
    out: Path = typer.Option(..., "--out", "-o", help="JSON file (e.g. experiments/table1-offline.figures.json)."),
) -> None:
    """Write the per-cell LLM calls, tokens and wall seconds of an experiment's finished cells — what
    `ada experiment run --dry-run` estimates from — to a JSON file that stands in for the directory."""
    from ada.experiments.estimate import export_recorded, load_recorded
    from ada.experiments.store import ExperimentDir, dump_json

    run = load_recorded(run_dir) if run_dir.is_dir() else None
    if run is None:
        typer.echo(f"error: no experiment directory at {run_dir}", err=True)
        raise typer.Exit(2)
    code = ExperimentDir(run_dir).manifest().get("code_version", "")
    dump_json(out, export_recorded(run, code_version=code))
    typer.echo(f"wrote {out}: {len(run.results)} finished cells of {run.name} (code {code})")


@experiment_app.command("check-report")
def check_report_command(
    report: list[Path] = typer.Argument(..., help="Reports written by `ada report` (e.g. docs/table1.md)."),
) -> None:
    """Exit 1 when a report's cells were computed by other code than this (its stamped code version
    differs): the report is stale and must be regenerated."""
    from ada.experiments.version import report_staleness

    stale = False
    for path in report:
        if not path.is_file():
            typer.echo(f"error: report not found: {path}", err=True)
            raise typer.Exit(2)
        why = report_staleness(path)
        if why:
            stale = True
            typer.echo(f"STALE: {why}")
        else:
            typer.echo(f"fresh: {path} matches this code")
    if stale:
        raise typer.Exit(1)


@experiment_app.command("compare")
def compare_command(
    a: Path = typer.Argument(..., help="Experiment directory (written by `ada experiment run`)."),
    b: Path = typer.Argument(..., help="Another experiment directory of the same experiment."),
    by_id: bool = typer.Option(False, "--by-id", help="Pair cells by id alone, so runs at two code versions "
                               "compare (a regeneration against a copy of the previous one): the cache key, "
                               "which holds the code version, is left out of result.json."),
) -> None:
    """Compare the finished cells two experiment directories share (same id and cache key): their
    result.json and every file of their run directories, byte for byte. Wall time is not part of a
    cell's result (it is logged in executions.jsonl), so two runs of the same code — idle and
    loaded, on two machines — must agree. Exit 1 if any shared cell differs."""
    from ada.experiments.store import RESULT, ExperimentDir, differing_files, file_tree

    try:
        da, db = ExperimentDir(a), ExperimentDir(b)
        ka = {c["id"]: c["key"] for c in da.manifest()["cells"]}
        kb = {c["id"]: c["key"] for c in db.manifest()["cells"]}
    except AdaError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from None
    shared = sorted(i for i in ka.keys() & kb.keys() if by_id or ka[i] == kb[i])
    differ = same = 0
    for cid in shared:
        xa, xb = da.cell_dir(cid, ka[cid]), db.cell_dir(cid, kb[cid])
        if not (xa / RESULT).exists() or not (xb / RESULT).exists():
            typer.echo(f"{cid:42s} not finished in both")
            continue
        fa, fb = file_tree(xa), file_tree(xb)
        if by_id:
            fa[RESULT], fb[RESULT] = _without_key(fa[RESULT]), _without_key(fb[RESULT])
        bad = differing_files(fa, fb)
        if bad:
            differ += 1
            typer.echo(f"{cid:42s} DIFFERENT: {', '.join(bad[:8])}{' ...' if len(bad) > 8 else ''}")
        else:
            same += 1
            typer.echo(f"{cid:42s} identical ({len(fa)} files)")
    only = len(ka.keys() | kb.keys()) - len(shared)
    typer.echo(f"{same} cell(s) identical, {differ} different, {only} in only one of the two"
               + ("" if by_id else " (or at another cache key: --by-id pairs by id)"))
    if differ:
        raise typer.Exit(1)


def _without_key(result: bytes) -> bytes:
    """A cell's result.json without its cache key (``--by-id``): the rest, canonically dumped, with
    the keys' short forms in cell paths (``cells/ID-KEY12/run/library.pddl``, its own or a
    dependency's) written as ``KEY``."""
    import json
    import re

    data = json.loads(result)
    data.pop("key", None)
    return re.sub(r"(cells/[^/\"]+)-[0-9a-f]{12}/", r"\1-KEY/", json.dumps(data, sort_keys=True)).encode()


@experiment_app.command("cells")
def cells_command(
    config: Path = typer.Argument(..., help="Experiment TOML file."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Experiment directory (default runs/experiments/NAME)."),
    llm: Optional[str] = typer.Option(None, "--llm", help="Every cell asks this LLM spec (as for `ada experiment run`)."),
) -> None:
    """List the experiment's cells, their cache keys and whether a result is cached."""
    from ada.experiments.cells import cell_keys, expand_cells
    from ada.experiments.config import load_config
    from ada.experiments.override import apply_llm, out_for
    from ada.experiments.store import ExperimentDir
    from ada.experiments.version import code_version

    try:
        cfg = apply_llm(load_config(config), llm)
        cells = expand_cells(cfg)
    except AdaError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from None
    keys = cell_keys(cells, code_version())
    store = ExperimentDir(out if out is not None else out_for(cfg, llm))
    for c in cells:
        r = store.load_result(c.id, keys[c.id])
        state = "cached" if r is not None else "to run"
        deps = f"  (uses {', '.join(c.depends)})" if c.depends else ""
        typer.echo(f"{c.id:42s} {keys[c.id][:12]}  {state:7s} llm={c.llm_spec or 'project cassette'} "
                   f"dataset={c.dataset} iterations={c.iterations} limit={c.limit}{deps}")


def report_command(
    run_dir: Path = typer.Argument(..., help="Experiment directory (written by `ada experiment run`)."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Markdown file (default RUN_DIR/report.md); the HTML "
                                                                 "goes next to it, the PNGs into its stem folder."),
    plots: bool = typer.Option(True, "--plots/--no-plots", help="Learning-curve PNGs (needs matplotlib)."),
    inline_libraries: str = typer.Option("auto", "--inline-libraries", help="auto (not those derived from the published "
                                                                            "data) | all | none"),
) -> None:
    """Write the Table 1 report (Markdown + HTML + PNG learning curves) of an experiment directory."""
    _write(run_dir, out, plots=plots, inline=inline_libraries)


def _write(run_dir: Path, out: Optional[Path], *, plots: bool, inline: str) -> None:
    from ada.experiments.report import write_report

    try:
        md, html, pngs = write_report(run_dir, out, plots=plots, inline_libraries=inline)
    except (AdaError, ValueError) as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from None
    typer.echo(f"wrote {md}, {html}" + (f" and {len(pngs)} plots in {pngs[0].parent}" if pngs else ""))


def _describe(result) -> str:
    if result is None:
        return ""
    if result.status == "ok":
        return f"{result.solved}/{result.n_tasks} solved ({result.percent:.0f}%) [{result.llm_kind}]"
    return f"{result.status}: {result.reason[:160]}"


__all__ = ["experiment_app", "report_command", "run_command"]
