"""The ``ada`` command."""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path
from typing import Optional

import typer

from ada import __version__
from ada.errors import AdaError

app = typer.Typer(
    name="ada",
    help="Learn planning operator libraries from natural language (Ada, Wong et al., ICLR 2024).",
    no_args_is_help=True,
    add_completion=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"ada {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Optional[bool] = typer.Option(None, "--version", callback=_version, is_eager=True, help="Print the version and exit."),
) -> None:
    """ada: Action Domain Acquisition."""


def example_paths() -> tuple[Path, Path]:
    base = resources.files("ada").joinpath("examples/workshop")
    return Path(str(base.joinpath("domain.pddl"))), Path(str(base.joinpath("problem.pddl")))


def _read(path: Path, what: str) -> str:
    """File text; ``DATASET.json#ID`` reads record ``problem_id == ID``'s ``problem_pddl``."""
    name = str(path)
    if "#" in name and name.split("#", 1)[0].endswith(".json"):
        file, pid = name.split("#", 1)
        records = _json_records(Path(file), what)
        for r in records:
            if isinstance(r, dict) and r.get("problem_id") == pid and "problem_pddl" in r:
                return r["problem_pddl"]
        raise typer.BadParameter(f"no record with problem_id {pid!r} in {file}")
    try:
        return path.read_text()
    except FileNotFoundError:
        raise typer.BadParameter(f"{what} file not found: {path}") from None
    except OSError as e:
        raise typer.BadParameter(f"cannot read {what} file {path}: {e}") from None


def _json_records(file: Path, what: str) -> list:
    try:
        data = json.loads(file.read_text())
    except FileNotFoundError:
        raise typer.BadParameter(f"{what} dataset not found: {file}") from None
    except ValueError as e:
        raise typer.BadParameter(f"{file} is not valid JSON: {e}") from None
    if isinstance(data, dict):
        return [r for v in data.values() if isinstance(v, list) for r in v]
    return data if isinstance(data, list) else []


@app.command("plan")
def plan_cmd(
    domain: Optional[Path] = typer.Argument(None, help="PDDL domain file."),
    problem: Optional[Path] = typer.Argument(None, help="PDDL problem file, or DATASET.json#PROBLEM_ID."),
    example: bool = typer.Option(False, "--example", help="Use the bundled workshop example."),
    planner: str = typer.Option("fd", "--planner", "-p", help="fd | fast-downward:ALIAS | up[:ENGINE] | lifted"),
    timeout: float = typer.Option(60.0, "--timeout", "-t", help="Planner time limit in seconds."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as JSON."),
) -> None:
    """Plan for DOMAIN and PROBLEM, validate the plan on the symbolic model and print it."""
    from ada.pddl import parse_domain, parse_problem
    from ada.planning import make_planner, validate_plan

    if example or (domain is None and problem is None):
        domain, problem = example_paths()
    elif domain is None or problem is None:
        raise typer.BadParameter("give both DOMAIN and PROBLEM, or --example")
    try:
        dom = parse_domain(_read(domain, "domain"), source=str(domain))
        prob = parse_problem(_read(problem, "problem"), source=str(problem))
        result = make_planner(planner).plan(dom, prob, timeout)
    except AdaError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from None
    report = validate_plan(dom, prob, result.plan) if result.plan is not None else None
    if as_json:
        from ada.planning.cache import result_to_json

        out = result_to_json(result)
        out["valid"] = None if report is None else report.valid
        typer.echo(json.dumps(out, indent=2, sort_keys=True))
    else:
        typer.echo(f";; planner: {result.planner}  status: {result.status.value}  time: {result.total_time:.2f}s")
        if result.message:
            typer.echo(f";; {result.message}")
        if result.plan is not None:
            typer.echo(result.plan.to_pddl())
            if report.valid:
                typer.echo(f";; plan valid: {len(result.plan)} steps reach the goal")
            else:
                step = "" if report.failing_step is None else f" at step {report.failing_step + 1}"
                typer.echo(f";; plan INVALID{step}: {report.reason}")
    if not result.solved or (report is not None and not report.valid):
        raise typer.Exit(1)


@app.command("learn")
def learn_cmd(
    benchmark: str = typer.Argument("mining", help="mining | crafting | crafting-exists | compositional | alfred (= alfred-223) | alfred-clean | alfred-cot-250"),
    llm: Optional[str] = typer.Option(None, "--llm", help="LLM source: published | simulated[:SEED] | openai:MODEL[@URL] | cassette:PATH. Default: the project's cassette (simulated model)."),
    iterations: int = typer.Option(2, "--iterations", "-m", help="Learning iterations."),
    seed: int = typer.Option(0, "--seed", "-s"),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Run directory (default runs/BENCHMARK-LLM-sSEED)."),
    resume: Optional[Path] = typer.Option(None, "--resume", help="Continue the run in this directory."),
    source: str = typer.Option("generated", "--source", help="Tasks: generated (ours, no data needed) | reference (the authors' datasets)."),
    check_station: Optional[bool] = typer.Option(None, "--check-station/--no-check-station", help="Whether crafting checks the station type (default: yes; the published crafting replay: no)."),
    planner: Optional[str] = typer.Option(None, "--planner", help="High-level planner: lifted | fd | up[:ENGINE] (default: lifted for Mini Minecraft, fd for ALFRED)."),
    limit: Optional[int] = typer.Option(None, "--limit", help="Use only the first N tasks."),
    strict_replay: bool = typer.Option(False, "--strict-replay", help="Published replay: answer only from the asked iteration's files."),
    data: Optional[Path] = typer.Option(None, "--data", help="Benchmark data root (default ../shared/data or $ADA_DATA)."),
    learning_budget: Optional[int] = typer.Option(None, "--learning-budget", help="Low-level search nodes per step while learning (default: 1 = direct execution for Mini Minecraft, as the authors' runs; the environment's search budget for ALFRED)."),
) -> None:
    """Learn an operator library for BENCHMARK from natural-language tasks (Ada)."""
    import time

    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

    from ada.learning import learn_benchmark

    console = Console()
    if llm == "published":
        source = "reference"
    run_dir = resume or out or Path("runs") / f"{benchmark}-{(llm or 'cassette').split(':')[0].split('?')[0]}-s{seed}"
    kwargs = dict(llm=llm, source=source, seed=seed, iterations=iterations, check_station=check_station,
                  planner=planner, limit=limit, strict_replay=strict_replay,
                  data_root=str(data) if data else None)
    if learning_budget is not None:
        kwargs["learning_budget"] = learning_budget
    t0 = time.perf_counter()
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TextColumn("{task.fields[info]}"), console=console, transient=True) as progress:
        bar = progress.add_task("starting", total=1, info="")

        def on_event(kind, iteration, done, total, **info):
            extra = f"solved {info['solved']}" if "solved" in info else info.get("name", "")
            progress.update(bar, description=f"iteration {iteration}: {kind}", completed=done, total=total, info=extra)

        def on_iteration(state, report):
            s = report.summary
            rej = ", ".join(f"{k} {v}" for k, v in s.rejected_by_reason) or "none"
            progress.console.print(
                f"iteration {s.iteration}: solved {s.solved_after}/{s.n_tasks} (+{s.solved_after - s.solved_before})"
                f" | operators accepted {len(s.accepted)}, rejected: {rej} | library {s.library_size}"
                f" | LLM calls {s.llm_calls}, tokens {s.prompt_tokens}+{s.completion_tokens}")

        try:
            if resume:
                state, setup = learn_benchmark(benchmark, resume, resume=True, on_event=on_event,
                                               on_iteration=on_iteration, iterations=iterations)
            else:
                state, setup = learn_benchmark(benchmark, run_dir, on_event=on_event, on_iteration=on_iteration, **kwargs)
        except AdaError as e:
            console.print(f"[red]error:[/red] {e}")
            from ada.errors import ReplayMiss

            if llm is None and not resume and isinstance(e, ReplayMiss):
                console.print("hint: the project cassette records the default run (every task, the default "
                              "iterations and seed); other options ask other prompts. For such a run use "
                              "--llm simulated: the same test double, answering live.")
            raise typer.Exit(2) from None
    console.print(f"LLM source: {setup.llm_label}")
    console.print(f"{setup.benchmark}: solved {len(state.solved)}/{len(setup.tasks)} training tasks in "
                  f"{state.iteration} iteration(s); library of {len(state.library)} operators -> {run_dir}/library.pddl "
                  f"({time.perf_counter() - t0:.1f}s)")


@app.command("evaluate")
def evaluate_cmd(
    benchmark: str = typer.Argument(..., help="mining | crafting | crafting-exists | compositional | compositional-23 | alfred | alfred-clean | alfred-cot-250"),
    library: Optional[list[Path]] = typer.Option(None, "--library", "-l", help="Library file(s) (PDDL); several are merged."),
    run: Optional[list[Path]] = typer.Option(None, "--run", "-r", help="Run directory(ies): their libraries and learned low-level policies, merged."),
    source: str = typer.Option("reference", "--source", help="reference | generated"),
    split: Optional[list[str]] = typer.Option(None, "--split", help="Only these splits (default: all)."),
    check_station: bool = typer.Option(True, "--check-station/--no-check-station"),
    planner: Optional[str] = typer.Option(None, "--planner", help="Default: lifted for Mini Minecraft, fd for ALFRED."),
    limit: Optional[int] = typer.Option(None, "--limit"),
    data: Optional[Path] = typer.Option(None, "--data"),
    as_json: bool = typer.Option(False, "--json"),
    retries: int = typer.Option(6, "--retries", help="Per task, plan again without a learned operator whose step failed, this many times."),
    distinct: bool = typer.Option(True, "--distinct-parameters/--plain-parameters", help="Plan with pairwise different objects for an operator's parameters (default) or plain PDDL semantics."),
) -> None:
    """Solve BENCHMARK with a fixed library and the tasks' true goals (no learning)."""
    from ada.learning import evaluate_library, load_libraries, load_runs
    from ada.loop import AdaConfig

    if not library and not run:
        raise typer.BadParameter("give --library FILE or --run RUN_DIR (several are merged)")
    try:
        lib, policy = load_runs(run) if run else (None, None)
        if library:
            extra = load_libraries(library)
            lib = extra if lib is None else lib.with_operators(o for o in extra if o.name not in lib)
        res = evaluate_library(lib, benchmark, source=source, splits=split, check_station=check_station,
                               planner=planner, data_root=str(data) if data else None, limit=limit, policy=policy,
                               config=AdaConfig(operator_retries=retries), distinct_parameters=distinct)
    except (AdaError, OSError) as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from None
    if as_json:
        typer.echo(json.dumps({"benchmark": res.benchmark, "n_tasks": res.n_tasks, "solved": len(res.solved),
                               "rate": res.rate, "failures": [list(f) for f in res.failures]}, indent=1))
    else:
        typer.echo(f"{benchmark}: solved {len(res.solved)}/{res.n_tasks} ({100 * res.rate:.1f}%) with "
                   f"{len(lib)} operators from {', '.join(map(str, [*(run or []), *(library or [])]))}"
                   + (" and their learned low-level policies" if run else ""))
        for tid, why in res.failures:
            typer.echo(f"  unsolved {tid}: {why[:160]}")


cassettes_app = typer.Typer(help="The project's cassettes (simulated-model answers, a test double).", no_args_is_help=True)
app.add_typer(cassettes_app, name="cassettes")


@cassettes_app.command("record")
def cassettes_record(
    benchmark: str = typer.Argument("mining"),
    source: str = typer.Option("generated", "--source"),
    seed: int = typer.Option(0, "--seed"),
    iterations: int = typer.Option(2, "--iterations"),
) -> None:
    """Re-record the default cassette of BENCHMARK through the simulated model's local HTTP endpoint."""
    from ada.cassettes import record_cassette

    path = record_cassette(benchmark, source, seed=seed, iterations=iterations)
    typer.echo(f"recorded {path} ({path.stat().st_size // 1024} KiB; simulated model, a test double)")


def _register_subcommands() -> None:
    """Sub-apps of other packages, registered when present."""
    try:
        from ada.experiments.cli import experiment_app, report_command
    except ImportError:
        pass
    else:
        app.add_typer(experiment_app, name="experiment", help="Declarative experiments (Table 1): cached, parallel runner.")
        app.command("report")(report_command)
    try:
        from ada.llm.cli import llm_app
    except ImportError:
        pass
    else:
        app.add_typer(llm_app, name="llm", help="Check and use LLM backends.")
    try:
        from ada.baselines.cli import baseline_app
    except ImportError:
        pass
    else:
        app.add_typer(baseline_app, name="baseline", help="The paper's comparison systems.")


_register_subcommands()


def main() -> None:
    app()


if __name__ == "__main__":
    main()
