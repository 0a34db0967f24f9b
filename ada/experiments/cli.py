"""``ada experiment run`` and ``ada report``. The main CLI mounts them with
``app.add_typer(experiment_app, name="experiment")`` and ``app.command("report")(report_command)``.

    ada experiment run experiments/table1-offline.toml [--out DIR] [--workers N] [--engine local|dask|sequential]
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
from ada.io import read_text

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
) -> None:
    """Run (or resume) an experiment: finished cells come from the cache, the others run in parallel."""
    from ada.experiments.config import load_config
    from ada.experiments.runner import run_experiment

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
        cfg = load_config(config)
        outcome = run_experiment(cfg, out, workers=workers, engine=engine, scheduler=scheduler,
                                 config_text=read_text(config, "experiment file"), on_event=on_event)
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
) -> None:
    """Compare the finished cells two experiment directories share (same id and cache key): their
    result.json and every file of their run directories, byte for byte. Wall time is not part of a
    cell's result (it is logged in executions.jsonl), so two runs of the same code — idle and
    loaded, on two machines — must agree. Exit 1 if any shared cell differs."""
    from ada.experiments.store import RESULT, ExperimentDir, differing_files, file_tree

    try:
        da, db = ExperimentDir(a), ExperimentDir(b)
        ca = {(c["id"], c["key"]) for c in da.manifest()["cells"]}
        cb = {(c["id"], c["key"]) for c in db.manifest()["cells"]}
    except AdaError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from None
    differ = same = 0
    for cid, key in sorted(ca & cb):
        xa, xb = da.cell_dir(cid, key), db.cell_dir(cid, key)
        if not (xa / RESULT).exists() or not (xb / RESULT).exists():
            typer.echo(f"{cid:42s} not finished in both")
            continue
        fa = file_tree(xa)
        bad = differing_files(fa, file_tree(xb))
        if bad:
            differ += 1
            typer.echo(f"{cid:42s} DIFFERENT: {', '.join(bad[:8])}{' ...' if len(bad) > 8 else ''}")
        else:
            same += 1
            typer.echo(f"{cid:42s} identical ({len(fa)} files)")
    only = len(ca ^ cb)
    typer.echo(f"{same} cell(s) identical, {differ} different, {only} in only one of the two")
    if differ:
        raise typer.Exit(1)


@experiment_app.command("cells")
def cells_command(
    config: Path = typer.Argument(..., help="Experiment TOML file."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Experiment directory (default runs/experiments/NAME)."),
) -> None:
    """List the experiment's cells, their cache keys and whether a result is cached."""
    from ada.experiments.cells import cell_keys, expand_cells
    from ada.experiments.config import load_config
    from ada.experiments.runner import default_out
    from ada.experiments.store import ExperimentDir
    from ada.experiments.version import code_version

    try:
        cfg = load_config(config)
        cells = expand_cells(cfg)
    except AdaError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from None
    keys = cell_keys(cells, code_version())
    store = ExperimentDir(out if out is not None else default_out(cfg))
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
