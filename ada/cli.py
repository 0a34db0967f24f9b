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


def _register_subcommands() -> None:
    """Sub-apps of other packages, registered when present."""
    try:
        from ada.llm.cli import llm_app
    except ImportError:
        pass
    else:
        app.add_typer(llm_app, name="llm", help="Check and use LLM backends.")


_register_subcommands()


def main() -> None:
    app()


if __name__ == "__main__":
    main()
