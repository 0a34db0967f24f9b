"""``ada baseline ...`` commands. The main CLI can mount this with
``app.add_typer(baseline_app, name="baseline")``.

    ada baseline run lowlevel-only mining --llm published           # the published run's replay settings
    ada baseline run subgoals mining --llm simulated:0 --out r.json  # the TEST DOUBLE
    ada baseline run code-policy crafting-exists --llm openai --no-check-station
    ada baseline run subgoals --domain keys.pddl --problems problems/ --given walk   # your own PDDL domain
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer

from ada.baselines.config import BaselineConfig
from ada.errors import AdaError

_DEFAULTS = BaselineConfig()
"""The settings' own defaults (each defined once, on its field): what the options default to."""

baseline_app = typer.Typer(name="baseline", help="Run the paper's comparison systems.", no_args_is_help=True,
                           add_completion=False)


@baseline_app.callback()
def _baseline() -> None:
    """Baselines: lowlevel-only (LLM+P-like), subgoals (SayCan-like), code-policy (Voyager-like). See docs/baselines.md."""


@baseline_app.command("run")
def run(
    name: str = typer.Argument(..., help="lowlevel-only | subgoals | code-policy (or llm+p, saycan, voyager)"),
    benchmark: Optional[str] = typer.Argument(None, help="mining, crafting, crafting-exists, compositional, compositional-23, alfred, any registered benchmark; omit with --domain."),
    llm: str = typer.Option("simulated:0", "--llm", help="LLM spec; 'published' = the benchmark's published run with its replay settings."),
    iterations: int = typer.Option(_DEFAULTS.iterations, "--iterations", help="Rounds over the tasks still unsolved."),
    limit: Optional[int] = typer.Option(None, "--limit", help="Only the first N tasks."),
    check_station: Optional[bool] = typer.Option(None, "--check-station/--no-check-station"),
    seed: int = typer.Option(_DEFAULTS.seed, "--seed", help="Seeds the system's own sampling (prompt examples, goal samples); the simulated test double's seed is --llm simulated:N."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write the full result as JSON."),
    domain: Optional[Path] = typer.Option(None, "--domain", help="Your own PDDL domain (its actions are the primitive actions); with --problems."),
    problems: Optional[str] = typer.Option(None, "--problems", help="With --domain: a folder or glob of problem files."),
    given: Optional[list[str]] = typer.Option(None, "--given", help="With --domain: an operator the system is given (repeatable)."),
    language: Optional[Path] = typer.Option(None, "--language", help="With --domain: a TOML file of predicate templates for the task descriptions."),
) -> None:
    """Run one baseline on a benchmark's training tasks and print the solved counts per round."""
    from ada.baselines.run import baseline_name, run_baseline
    from ada.baselines.simulated import make_baseline_llm
    from ada.envs.registry import environment_for, load_tasks
    from ada.envs.pddl.options import command_benchmark

    try:
        key = baseline_name(name)
        benchmark = command_benchmark(benchmark, domain, problems, given, language)
        if llm == "published":
            from ada.runs.replay import published_task_set

            benchmark = published_task_set(benchmark)
        tasks = load_tasks(benchmark)
        config = BaselineConfig(iterations=iterations, seed=seed)
        spec = llm
        station = check_station
        if llm == "published":
            from ada.runs.replay import replay_setting

            rs = replay_setting(benchmark, tasks, check_station=check_station)
            spec, station = rs.llm_spec, rs.check_station
            config = BaselineConfig.from_ada(rs.config, iterations=iterations, seed=seed)
        station = True if station is None else station
        run_tasks = tasks[:limit] if limit else tasks
        env = environment_for(benchmark, check_station=station)
        model = make_baseline_llm(spec, run_tasks, check_station=station, on_note=lambda m: typer.echo(m, err=True))

        def progress(kind, **kw):
            if kw.get("done") == kw.get("total"):
                typer.echo(f"round {kw['iteration']}: {kw['solved']} solved so far", err=True)

        result = run_baseline(key, run_tasks, env, model, config, on_event=progress)
    except AdaError as err:
        typer.echo(f"error: {type(err).__name__}: {err}", err=True)
        raise typer.Exit(code=1)
    label = " [SIMULATED test double]" if model.simulated else ""
    typer.echo(f"{key} on {benchmark}: {result.solved_count}/{result.n_tasks} solved "
               f"(by round {[result.solved_after(i) for i in range(len(result.iterations))]}){label}")
    for it in result.iterations:
        typer.echo(f"  round {it.summary.iteration}: failures {dict(it.failures_by_reason)}; "
                   f"rejected outputs {dict(it.summary.goals_rejected_by_reason)}")
    if out is not None:
        out.write_text(json.dumps(result.to_dict(), indent=1, sort_keys=True, default=str))
        typer.echo(f"wrote {out}")


__all__ = ["baseline_app"]
