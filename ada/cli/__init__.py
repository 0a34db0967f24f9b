"""The ``ada`` command.

Start-up (issue #35): a command pays only for what it uses. The commands whose definition needs
heavy imports are registered as stand-ins that hold only their name and one-line help, and are
built when they are used (:class:`LazyGroup`): ``plan``, ``learn`` and ``evaluate`` (their
defaults and help texts come from the planning budget, the configuration and the LLM client: their
functions are made on first use, ``plan_cmd`` by ``_plan_command()``, ...) and the sub-commands
of other packages (``report``, ``audit``, ``experiment``, ``llm``, ``baseline``: their modules are
imported on first use). ``ada --version``, ``ada --help`` and the top level's shell completion
import none of them; ``ada plan`` imports what planning needs and nothing of the other commands.
A stand-in's module must exist (checked at import, without importing it); its one-line help must
be the real command's (tests/test_cli_startup.py checks both, and that every entry imports)."""

from __future__ import annotations

import functools
import json
import sys
from pathlib import Path
from typing import Optional

import typer

from ada import __version__
from ada.errors import AdaError


class LazyGroup(typer.core.TyperGroup):
    """``ada``'s group: a command registered by :func:`_lazy` is a stand-in (its name and one-line
    help) until it is resolved — invoked, asked for its own help, completed into — when it is
    replaced by the real command, built by typer exactly as an eager registration would be.
    Listing the commands (``ada --help``, shell completion of a command name) uses the stand-ins."""

    def __init__(self, **attrs) -> None:
        super().__init__(**attrs)
        self._listing = False

    def get_command(self, ctx, cmd_name: str):
        cmd = super().get_command(ctx, cmd_name)
        if getattr(cmd, "stand_in", False) and not self._listing:
            cmd = self.commands[cmd_name] = _load(cmd_name)
        return cmd

    def _listed(self, method, *args):
        listing, self._listing = self._listing, True
        try:
            return method(*args)
        finally:
            self._listing = listing

    def format_help(self, ctx, formatter) -> None:
        return self._listed(super().format_help, ctx, formatter)

    def shell_complete(self, ctx, incomplete: str):
        return self._listed(super().shell_complete, ctx, incomplete)


class _Unloaded(typer.core.TyperCommand):
    """A lazy command's stand-in."""

    stand_in = True  # an attribute, not the class, marks it: ``importlib.reload(ada.cli)`` makes new classes


class _UnloadedGroup(typer.core.TyperGroup):
    """A lazy group's stand-in."""

    stand_in = True


def _not_loaded() -> None:
    raise RuntimeError("a lazy ada command was invoked before it was loaded (ada.cli.LazyGroup loads it)")


app = typer.Typer(
    name="ada",
    help="Learn planning operator libraries from natural language (Ada, Wong et al., ICLR 2024).",
    no_args_is_help=True,
    add_completion=False,
    cls=LazyGroup,
)

LAZY: dict[str, tuple[str, str, str]] = {}
"""Every lazy command and group: name -> (module, attribute: the command's function or the group's
``typer.Typer``, its one-line help: for a command its docstring's first paragraph, for a group its
help). Filled by :func:`_lazy`, in ``ada --help``'s order."""


def _lazy(name: str, module: str, attribute: str, help: str, *, group: bool = False) -> None:
    """Register ``name`` as a stand-in for ``module.attribute`` (a group if ``group``); ``module``
    must exist (an ``ImportError`` now, as an import would raise, if it does not)."""
    _require(module)
    LAZY[name] = (module, attribute, help)
    if group:
        app.add_typer(typer.Typer(), name=name, help=help, cls=_UnloadedGroup)
    else:
        app.command(name, help=help, cls=_Unloaded)(_not_loaded)


def _load(name: str):
    """The real command or group ``name`` of :data:`LAZY`: its module imported, converted by typer
    as ``app.command(name)(function)`` or ``app.add_typer(sub_app, name=name, help=help)`` would."""
    import importlib

    module, attribute, help = LAZY[name]
    target = getattr(importlib.import_module(module), attribute)
    holder = typer.Typer(add_completion=False, rich_markup_mode=app.rich_markup_mode,
                         pretty_exceptions_short=app.pretty_exceptions_short)
    if isinstance(target, typer.Typer):
        holder.add_typer(target, name=name, help=help)
        return typer.main.get_command(holder).commands[name]
    holder.command(name)(target)
    return typer.main.get_command(holder)


_MISSING = object()


def _require(module: str) -> None:
    """Raise ``ModuleNotFoundError`` if ``module`` cannot be imported because it (or a package on
    its path) is missing or blocked in ``sys.modules``, found as the import system would find it —
    without importing it or its packages."""
    path = None
    parts = module.split(".")
    for i in range(1, len(parts) + 1):
        name = ".".join(parts[:i])
        loaded = sys.modules.get(name, _MISSING)
        if loaded is None:
            raise ModuleNotFoundError(f"import of {name} halted; None in sys.modules", name=name)
        if loaded is not _MISSING:
            path = getattr(loaded, "__path__", None)
        else:
            spec = None
            for finder in sys.meta_path:
                find_spec = getattr(finder, "find_spec", None)
                spec = find_spec(name, path) if find_spec is not None else None
                if spec is not None:
                    break
            if spec is None:
                raise ModuleNotFoundError(f"No module named {name!r}", name=name)
            path = spec.submodule_search_locations
        if path is None and i < len(parts):
            raise ModuleNotFoundError(f"No module named {module!r}; {name!r} is not a package", name=module)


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
    from importlib import resources

    base = resources.files("ada").joinpath("examples/workshop")
    return Path(str(base.joinpath("domain.pddl"))), Path(str(base.joinpath("problem.pddl")))


def _read(path: Path, what: str) -> str:
    """File text; ``DATASET.json#ID`` reads record ``problem_id == ID``'s ``problem_pddl``. Every
    failure (missing, unreadable, not UTF-8, not JSON, no such record) is an ``AdaError`` naming the file."""
    from ada.errors import DataNotFound
    from ada.io.files import read_json, read_text

    name = str(path)
    if "#" in name and name.split("#", 1)[0].endswith(".json"):
        file, pid = name.split("#", 1)
        data = read_json(file, f"{what} dataset")
        records = [r for v in data.values() if isinstance(v, list) for r in v] if isinstance(data, dict) else \
            (data if isinstance(data, list) else [])
        for r in records:
            if isinstance(r, dict) and r.get("problem_id") == pid and "problem_pddl" in r:
                return r["problem_pddl"]
        raise DataNotFound(f"no record with problem_id {pid!r} in {file}")
    return read_text(path, f"{what} file")


_PLAN_HELP = (
    "Plan for DOMAIN and PROBLEM, validate the plan on the symbolic model and print it. The\n"
    "domain is checked against itself (every action's predicates, arities, parameter types and\n"
    "constants) and the problem against the domain (declared predicates, objects, types, arities)\n"
    "first, whichever planner is asked; a problem naming another domain gets a warning (planners\n"
    "ignore the name, and published datasets often disagree with their domain files).")
"""``ada plan``'s help: the stand-in's and the command's own (its docstring), written once."""
_lazy("plan", __name__, "plan_cmd", _PLAN_HELP)


def _plan_command():
    """``ada plan``'s function; its defaults are the planning budget's, imported on first use."""
    from ada.planning.budget import DEFAULT_MAX_EVALUATIONS, DEFAULT_MAX_GROUNDING, DEFAULT_SAFETY_SECONDS

    def plan_cmd(
        domain: Optional[Path] = typer.Argument(None, help="PDDL domain file."),
        problem: Optional[Path] = typer.Argument(None, help="PDDL problem file, or DATASET.json#PROBLEM_ID."),
        example: bool = typer.Option(False, "--example", help="Use the bundled workshop example."),
        planner: str = typer.Option("auto", "--planner", "-p", help="auto (default: Fast Downward when the estimated grounding is small, else ada's lifted planner; the answer names the one used) | fd | fast-downward:ALIAS | up[:ENGINE] | lifted"),
        timeout: float = typer.Option(DEFAULT_SAFETY_SECONDS, "--timeout", "-t", min=0.001, help="Wall-clock safety net in seconds (a hit is reported as non-reproducible)."),
        max_evaluations: int = typer.Option(DEFAULT_MAX_EVALUATIONS, "--max-evaluations", min=1, help="Lifted planner work budget: state evaluations."),
        max_grounding: int = typer.Option(DEFAULT_MAX_GROUNDING, "--max-grounding", min=1, help="Lifted planner work budget: grounding steps."),
        as_json: bool = typer.Option(False, "--json", help="Print the result as JSON."),
        strict: bool = typer.Option(False, "--strict", help="First check DOMAIN and PROBLEM as standard PDDL with tarski and unified-planning (errors stop; warnings are printed)."),
    ) -> None:
        from ada.pddl import parse_domain, parse_problem
        from ada.planning import make_planner, validate_plan

        if example or (domain is None and problem is None):
            domain, problem = example_paths()
        elif domain is None or problem is None:
            raise typer.BadParameter("give both DOMAIN and PROBLEM, or --example")
        try:
            from ada.pddl.check import require_valid_problem

            dtext, ptext = _read(domain, "domain"), _read(problem, "problem")
            if strict:
                from ada.pddl.strict import check_all

                report = check_all(dtext, ptext, source=str(domain), problem_source=str(problem))
                typer.echo(report.message(), err=True)
                for line in report.lines():
                    typer.echo(line, err=True)
                if not report.ok:
                    raise typer.Exit(2)
            dom = parse_domain(dtext, source=str(domain))
            from ada.pddl.names import canonical_problem  # PDDL names are case-insensitive

            prob = canonical_problem(dom, parse_problem(ptext, source=str(problem)))
            for issue in require_valid_problem(dom, prob, source=str(problem), domain_source=str(domain)):  # every planner
                typer.echo(f"warning: {issue}", err=True)
            from ada.pddl.costs import COST_NOTE, mentions_action_costs

            if mentions_action_costs(dtext):
                typer.echo(f"note: {COST_NOTE}", err=True)
            from ada.planning.budget import PlanningBudget

            budget = PlanningBudget(max_evaluations=max_evaluations, max_grounding=max_grounding, safety_seconds=timeout)
            result = make_planner(planner, budget).plan(dom, prob, timeout)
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
            if result.evaluated is not None:
                typer.echo(f";; work: {result.evaluated:,} evaluations, {result.expanded or 0:,} expansions, "
                           f"{result.grounding or 0:,} grounding steps")
            if result.message:
                typer.echo(f";; {result.message}")
            if result.non_reproducible:
                typer.echo(";; NON-REPRODUCIBLE: the wall-clock safety net ended the call; its outcome depends on this machine")
            if result.plan is not None:
                typer.echo(result.plan.to_pddl())
                if report.valid:
                    typer.echo(f";; plan valid: {len(result.plan)} steps reach the goal")
                else:
                    step = "" if report.failing_step is None else f" at step {report.failing_step + 1}"
                    typer.echo(f";; plan INVALID{step}: {report.reason}")
        if not result.solved or (report is not None and not report.valid):
            raise typer.Exit(1)

    plan_cmd.__doc__ = _PLAN_HELP
    return plan_cmd


@functools.cache
def _ada_defaults():
    """The configuration's own defaults (each defined once, on its field, ``ada.learner.config``): what help
    texts and ``LEARN_DEFAULTS`` show (also ``ada.cli._ADA_DEFAULTS``)."""
    from ada.learner.config import AdaConfig

    return AdaConfig()


def _learn_defaults() -> dict:
    """``LEARN_DEFAULTS``: what ``ada learn`` uses for an option not given (a resumed run uses its
    stored settings instead)."""
    _ADA_DEFAULTS = _ada_defaults()
    return {"benchmark": "mining", "iterations": _ADA_DEFAULTS.iterations, "seed": _ADA_DEFAULTS.seed,
            "source": "generated", "strict_replay": False}


def _completion_defaults() -> str:
    from ada.learner.config import CompletionLimits

    return CompletionLimits().to_spec()


_LEARN_HELP = "Learn an operator library for BENCHMARK from natural-language tasks (Ada)."
_lazy("learn", __name__, "learn_cmd", _LEARN_HELP)


def _learn_command():
    """``ada learn``'s function; its help texts show the LLM client's, the budget's and the
    configuration's defaults, imported on first use."""
    from ada.llm.client import DEFAULT_CONCURRENCY, DEFAULT_TIMEOUT_S
    from ada.planning.budget import DEFAULT_MAX_EVALUATIONS, DEFAULT_MAX_GROUNDING, DEFAULT_SAFETY_SECONDS

    _ADA_DEFAULTS = _ada_defaults()

    def learn_cmd(
        benchmark: Optional[str] = typer.Argument(None, help="mining (default) | crafting | crafting-exists | compositional | alfred (= alfred-223) | alfred-clean | alfred-cot-250 | any registered benchmark (ada learn --list)."),
        llm: Optional[str] = typer.Option(None, "--llm", help="LLM source: published | simulated[:SEED] | openai:MODEL[@URL] | cassette:PATH. Default: the project's cassette (simulated model)."),
        iterations: Optional[int] = typer.Option(None, "--iterations", "-m", min=1, help=f"Learning iterations (default {_ADA_DEFAULTS.iterations}; with --resume: the run's own, or more to extend it)."),
        seed: Optional[int] = typer.Option(None, "--seed", "-s", min=0, help=f"Seed (default {_ADA_DEFAULTS.seed})."),
        out: Optional[Path] = typer.Option(None, "--out", "-o", help="Run directory (default runs/BENCHMARK-LLM-SOURCE-sSEED)."),
        resume: Optional[Path] = typer.Option(None, "--resume", help="Continue the run in this directory with its stored settings; re-asks nothing."),
        source: Optional[str] = typer.Option(None, "--source", help="Tasks: generated (ours, no data needed; default) | reference (the authors' datasets)."),
        check_station: Optional[bool] = typer.Option(None, "--check-station/--no-check-station", help="Whether crafting checks the station type (default: yes; the published crafting replay: no)."),
        planner: Optional[str] = typer.Option(None, "--planner", help="High-level planner: lifted (default, work-budgeted) | fd | up[:ENGINE]."),
        limit: Optional[int] = typer.Option(None, "--limit", min=1, help="Use only the first N tasks."),
        strict_replay: Optional[bool] = typer.Option(None, "--strict-replay", help="Published replay: answer only from the asked iteration's files."),
        data: Optional[Path] = typer.Option(None, "--data", help="Benchmark data root (default ../shared/data or $ADA_DATA)."),
        learning_execution: Optional[str] = typer.Option(None, "--learning-execution", help="While learning: direct (a step counts only if the action it names achieves its effects; default for Mini Minecraft and PDDL worlds, as the authors' runs) | search (the low-level search may reach them; ALFRED's default)."),
        learning_budget: Optional[int] = typer.Option(None, "--learning-budget", min=1, help="Low-level search nodes per step when learning by search (default: the environment's: 1 for Mini Minecraft, 50 for ALFRED)."),
        max_evaluations: Optional[int] = typer.Option(None, "--max-evaluations", min=1, help=f"Work budget: states the lifted planner may evaluate per call (default {DEFAULT_MAX_EVALUATIONS:,})."),
        max_grounding: Optional[int] = typer.Option(None, "--max-grounding", min=1, help=f"Work budget: lifted grounding steps per call (default {DEFAULT_MAX_GROUNDING:,})."),
        safety_seconds: Optional[float] = typer.Option(None, "--safety-seconds", min=0.001, help=f"Wall-clock safety net per planner call (default {DEFAULT_SAFETY_SECONDS:g} s); a hit is recorded as non-reproducible, never as unsolved."),
        llm_concurrency: Optional[int] = typer.Option(None, "--llm-concurrency", min=1, help=f"LLM requests in flight per step (default: what a real server is measured to answer at once, else {DEFAULT_CONCURRENCY}; results are identical at any value)."),
        llm_timeout: Optional[float] = typer.Option(None, "--llm-timeout", min=0.001, help=f"Seconds per HTTP request to the LLM (default {DEFAULT_TIMEOUT_S:g}); a timeout is retried, then fails the step."),
        max_tokens: Optional[str] = typer.Option(None, "--max-tokens", help=f"Completion limits per LLM step, per item asked (goal, plan, definition): STEP=N,... or none (default {_completion_defaults()}); a cut completion is recorded as cut."),
        record: Optional[Path] = typer.Option(None, "--record", help="Record every answer to this ada cassette (replay it later with --llm cassette:PATH)."),
        workers: Optional[int] = typer.Option(None, "--workers", "-w", min=1, help="Processes that plan independent tasks at once (default: $ADA_WORKERS or the cores available; results are identical at any value)."),
        domain: Optional[Path] = typer.Option(None, "--domain", help="Learn on your own PDDL domain (its actions are the primitive actions); with --problems."),
        problems: Optional[str] = typer.Option(None, "--problems", help="With --domain: a folder or glob of problem files."),
        given: Optional[list[str]] = typer.Option(None, "--given", help="With --domain: an operator the learner is given (repeatable); the others are learned."),
        language: Optional[Path] = typer.Option(None, "--language", help="With --domain: a TOML file of predicate templates for the task descriptions."),
        distinct_parameters: Optional[bool] = typer.Option(None, "--distinct-parameters/--plain-parameters", help="With --domain: plan with pairwise different objects for an action's parameters, or with plain PDDL semantics (default: decided from the domain's own plans: plain when some problem is solved only with coinciding parameters)."),
    ) -> None:
        from ada.cli.learn import LearnRequest, run_learn

        asked = {k: v for k, v in dict(
            benchmark=benchmark, llm=llm, iterations=iterations, seed=seed, source=source, check_station=check_station,
            planner=planner, limit=limit, strict_replay=strict_replay, data_root=str(data) if data else None,
            learning_budget=learning_budget, learning_execution=learning_execution, max_evaluations=max_evaluations,
            max_grounding=max_grounding,
            safety_seconds=safety_seconds, domain=str(domain) if domain else None, problems=problems,
            given=list(given) if given else None, language=str(language) if language else None,
            distinct_parameters=distinct_parameters, max_tokens=max_tokens).items() if v is not None}
        code = run_learn(LearnRequest(asked, out=out, resume=resume, llm_concurrency=llm_concurrency,
                                      llm_timeout=llm_timeout, record=record, workers=workers))
        if code:
            raise typer.Exit(code)

    learn_cmd.__doc__ = _LEARN_HELP
    return learn_cmd


_EVALUATE_HELP = "Solve BENCHMARK (or your --domain/--problems) with a fixed library and the tasks' true goals (no learning)."
_lazy("evaluate", __name__, "evaluate_cmd", _EVALUATE_HELP)


def _evaluate_command():
    """``ada evaluate``'s function; its defaults are the budget's and the configuration's, imported
    on first use."""
    from ada.planning.budget import DEFAULT_MAX_EVALUATIONS, DEFAULT_MAX_GROUNDING, DEFAULT_SAFETY_SECONDS

    _ADA_DEFAULTS = _ada_defaults()

    def evaluate_cmd(
        benchmark: Optional[str] = typer.Argument(None, help="mining | crafting | crafting-exists | compositional | compositional-23 | alfred | alfred-clean | alfred-cot-250 | any registered benchmark; omit with --domain."),
        library: Optional[list[Path]] = typer.Option(None, "--library", "-l", help="Library file(s) (PDDL); several are merged."),
        run: Optional[list[Path]] = typer.Option(None, "--run", "-r", help="Run directory(ies): their libraries and learned low-level policies, merged."),
        source: str = typer.Option("reference", "--source", help="reference | generated"),
        seed: int = typer.Option(0, "--seed", help="With --source generated: the generator's seed (which task set)."),
        split: Optional[list[str]] = typer.Option(None, "--split", help="Only these splits (default: all)."),
        check_station: bool = typer.Option(True, "--check-station/--no-check-station"),
        planner: Optional[str] = typer.Option(None, "--planner", help="Default: the benchmark's (ada's work-budgeted lifted planner for Mini Minecraft, ALFRED and PDDL worlds)."),
        limit: Optional[int] = typer.Option(None, "--limit"),
        data: Optional[Path] = typer.Option(None, "--data"),
        as_json: bool = typer.Option(False, "--json"),
        retries: int = typer.Option(_ADA_DEFAULTS.operator_retries, "--retries", help="Per task, plan again without a learned operator whose step failed, this many times."),
        distinct: Optional[bool] = typer.Option(None, "--distinct-parameters/--plain-parameters", help="Plan with pairwise different objects for an operator's parameters, or with plain PDDL semantics (default: the benchmark's: pairwise different for Mini Minecraft and the built-in worlds; your --domain's is decided from its own plans)."),
        task: Optional[list[str]] = typer.Option(None, "--task", help="Evaluate only this task id (repeatable), e.g. --task train_17."),
        max_evaluations: Optional[int] = typer.Option(None, "--max-evaluations", min=1, help=f"Work budget: states the lifted planner may evaluate per call (default: the benchmark's; {DEFAULT_MAX_EVALUATIONS:,} for most)."),
        max_grounding: Optional[int] = typer.Option(None, "--max-grounding", min=1, help=f"Work budget: lifted grounding steps per call (default {DEFAULT_MAX_GROUNDING:,})."),
        safety_seconds: Optional[float] = typer.Option(None, "--safety-seconds", min=0.001, help=f"Wall-clock safety net per planner call (default {DEFAULT_SAFETY_SECONDS:g} s); a hit is reported as non-reproducible, never as unsolved."),
        domain: Optional[Path] = typer.Option(None, "--domain", help="Your own PDDL domain (as for ada learn --domain); with --problems."),
        problems: Optional[str] = typer.Option(None, "--problems", help="With --domain: a folder or glob of problem files."),
        given: Optional[list[str]] = typer.Option(None, "--given", help="With --domain: an operator of the domain that is given (repeatable)."),
        language: Optional[Path] = typer.Option(None, "--language", help="With --domain: a TOML file of predicate templates."),
        around: Optional[bool] = typer.Option(None, "--plan-around-given/--given-failure-ends", help="After a given operator's step failed, plan the goal again with that ground step forbidden, or end the goal (the authors' rule). Default: the --run directories' rule (the published replays: the authors'), else plan around."),
    ) -> None:
        from ada.runs.learning import evaluate_library, load_libraries, load_runs, runs_plan_around_given
        from ada.learner.config import AdaConfig

        if not library and not run:
            raise typer.BadParameter("give --library FILE or --run RUN_DIR (several are merged)")
        try:
            from ada.envs.pddl.options import command_benchmark

            benchmark = command_benchmark(benchmark, domain, problems, given, language)
            from ada.envs.registry import split_suffix

            benchmark, suffix = split_suffix(benchmark)
            if suffix:
                split = list(dict.fromkeys([*(split or ()), *suffix]))
            lib, policy = load_runs(run) if run else (None, None)
            if library:
                extra = load_libraries(library)
                lib = extra if lib is None else lib.with_operators(o for o in extra if o.name not in lib)
            from ada.envs.registry import default_budget

            budget = default_budget(benchmark).with_limits(max_evaluations=max_evaluations, max_grounding=max_grounding,
                                                           safety_seconds=safety_seconds)
            res = evaluate_library(lib, benchmark, source=source, seed=seed, splits=split, check_station=check_station,
                                   planner=planner, data_root=str(data) if data else None, limit=limit, policy=policy,
                                   config=AdaConfig(operator_retries=retries, planning=budget,
                                                    plan_around_given=(around if around is not None else
                                                                       runs_plan_around_given(run or ()))),
                                   distinct_parameters=distinct, task_ids=task)
        except (AdaError, OSError) as e:
            typer.echo(f"error: {e}", err=True)
            raise typer.Exit(2) from None
        nonrep = set(res.non_reproducible)
        if as_json:
            typer.echo(json.dumps({
                "benchmark": res.benchmark, "n_tasks": res.n_tasks, "solved": len(res.solved), "rate": res.rate,
                "solved_ids": list(res.solved), "non_reproducible": sorted(nonrep),
                "failures": [list(f) for f in res.failures], "work": res.work.to_dict(),
                "budget": {"max_evaluations": budget.max_evaluations, "max_grounding": budget.max_grounding,
                           "safety_seconds": budget.safety_seconds},
                "tasks": [t.to_dict() for t in res.tasks]}, indent=1))
        else:
            typer.echo(f"{benchmark}: solved {len(res.solved)}/{res.n_tasks} ({100 * res.rate:.1f}%) with "
                       f"{len(lib)} operators from {', '.join(map(str, [*(run or []), *(library or [])]))}"
                       + (" and their learned low-level policies" if run else ""))
            w = res.work
            typer.echo(f"work: {w.evaluations:,} planner evaluations, {w.expansions:,} expansions, "
                       f"{w.grounding:,} grounding steps, {w.lowlevel_nodes:,} low-level nodes, "
                       f"{w.planner_calls} planner calls (budget per call: {budget.max_evaluations:,} evaluations, "
                       f"{budget.max_grounding:,} grounding steps)")
            for t in res.tasks:
                if not t.solved and not t.non_reproducible:
                    typer.echo(f"  unsolved {t.task_id}: {t.failure[:160]}  [{t.work.evaluations:,} evaluations]")
            if nonrep:
                typer.echo(f"NON-REPRODUCIBLE: {len(nonrep)} task(s) hit the {budget.safety_seconds:g} s wall-clock "
                           f"safety net, so their outcome depends on this machine (neither solved nor unsolved): "
                           f"{', '.join(sorted(nonrep))}. Rerun them with --task ID (and a larger --safety-seconds).")

    evaluate_cmd.__doc__ = _EVALUATE_HELP
    return evaluate_cmd


def export_file_names(task_ids) -> list[str]:
    """The problem files ``ada export`` writes for ``task_ids``: each id with the characters a file
    name cannot hold replaced by ``_`` (ALFRED ids hold ``/``); two ids that would share a name get
    ``-2``, ``-3``, ... so no problem overwrites another."""
    import re

    names, used = [], set()
    for tid in task_ids:
        stem = re.sub(r"[^A-Za-z0-9_.-]+", "_", tid).strip("_")
        name, k = f"{stem}.pddl", 1
        while name in used:
            k += 1
            name = f"{stem}-{k}.pddl"
        used.add(name)
        names.append(name)
    return names


EXPORT_FILES = frozenset({"domain.pddl", "problems", "tasks.json"})


def _prepare_export_folder(out: Path) -> None:
    """``ada export --out`` writes into a new or empty folder, or over an earlier export (only
    ``domain.pddl``, ``problems/`` of ``.pddl`` files and ``tasks.json``); anything else is refused,
    so no file of the user's is replaced; an earlier export's problems are removed."""
    from ada.errors import ConfigError

    if not out.exists():
        return
    if not out.is_dir():
        raise ConfigError(f"{out} is a file: give --out a new or empty directory")
    held = {p.name for p in out.iterdir()}
    problems = out / "problems"
    earlier = held <= EXPORT_FILES and (not problems.exists() or (problems.is_dir() and all(
        q.suffix == ".pddl" and q.is_file() for q in problems.iterdir())))
    if held and not earlier:
        shown = ", ".join(sorted(held)[:5]) + (f" and {len(held) - 5} more" if len(held) > 5 else "")
        raise ConfigError(f"{out} is not empty and is not an earlier ada export ({shown}): exporting there could "
                          f"replace those files; give --out a new or empty directory")
    if problems.is_dir():  # an earlier export is replaced whole: none of its problems outlives its tasks.json
        for q in problems.iterdir():
            q.unlink()


@app.command("export")
def export_cmd(
    benchmark: Optional[str] = typer.Argument(None, help="mining | crafting | crafting-exists | compositional | alfred | ... (any registered benchmark); omit with --domain."),
    out: Path = typer.Option(..., "--out", "-o", help="Directory for domain.pddl, problems/*.pddl and tasks.json."),
    task: Optional[list[str]] = typer.Option(None, "--task", help="Only this task id (repeatable), e.g. --task train_0."),
    source: str = typer.Option("reference", "--source", help="reference | generated"),
    split: Optional[list[str]] = typer.Option(None, "--split", help="Only these splits (default: all)."),
    seed: int = typer.Option(0, "--seed", help="With --source generated: the generator's seed."),
    limit: Optional[int] = typer.Option(None, "--limit", help="Only the first N tasks."),
    data: Optional[Path] = typer.Option(None, "--data", help="Benchmark data root (default: ../shared/data or $ADA_DATA)."),
    domain: Optional[Path] = typer.Option(None, "--domain", help="Your own PDDL domain (as for ada learn --domain); with --problems."),
    problems: Optional[str] = typer.Option(None, "--problems", help="With --domain: a folder or glob of problem files."),
    language: Optional[Path] = typer.Option(None, "--language", help="With --domain: a TOML file of predicate templates (the instructions in tasks.json)."),
) -> None:
    """Write BENCHMARK's (or your --domain's) ground-truth domain and its tasks' problems as standard
    PDDL files — to plan them with `ada plan` or any other planner. tasks.json maps each task id to
    its file and its natural-language instruction (for your domain: as ada learn would phrase it)."""
    from dataclasses import replace

    from ada.core.domain import Domain
    from ada.envs.registry import environment_for, load_tasks, select_tasks

    root = str(data) if data else None
    try:
        from ada.envs.pddl.options import command_benchmark

        benchmark = command_benchmark(benchmark, domain, problems, None, language)
        env = environment_for(benchmark, data_root=root)
        tasks = select_tasks(load_tasks(benchmark, source=source, splits=split, seed=seed, data_root=root),
                             task, f"{benchmark} ({source})")
    except (AdaError, OSError) as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from None
    tasks = tasks[:limit] if limit is not None else tasks
    try:
        _prepare_export_folder(out)
        (out / "problems").mkdir(parents=True, exist_ok=True)
    except (AdaError, OSError) as e:
        typer.echo(f"error: {e}" if isinstance(e, AdaError) else f"error: cannot write {out}: {e.strerror or e}", err=True)
        raise typer.Exit(2) from None
    (out / "domain.pddl").write_text(Domain(env.vocabulary, env.ground_truth_library).to_pddl())
    index = []
    for t, name in zip(tasks, export_file_names([t.id for t in tasks])):
        # the problem names the exported domain (the authors' files name an older domain version)
        (out / "problems" / name).write_text(replace(t.problem, domain_name=env.vocabulary.name).to_pddl())
        index.append({"id": t.id, "file": f"problems/{name}", "split": t.split, "instruction": t.language})
    (out / "tasks.json").write_text(json.dumps(index, indent=1) + "\n")
    typer.echo(f"wrote {out / 'domain.pddl'} ({len(env.ground_truth_library)} ground-truth operators) and "
               f"{len(index)} problem(s) under {out / 'problems'}; plan one with: ada plan {out / 'domain.pddl'} "
               f"{out / index[0]['file'] if index else 'PROBLEM'}")


cassettes_app = typer.Typer(help="The project's cassettes (simulated-model answers, a test double).", no_args_is_help=True)
app.add_typer(cassettes_app, name="cassettes")


@cassettes_app.command("record")
def cassettes_record(
    benchmark: str = typer.Argument("mining"),
    source: str = typer.Option("generated", "--source"),
    seed: Optional[int] = typer.Option(None, "--seed", help="The learner's seed (default: AdaConfig's, as ada learn)."),
    iterations: Optional[int] = typer.Option(None, "--iterations", help="Iterations (default: AdaConfig's, as ada learn)."),
    out: Optional[Path] = typer.Option(None, "--out", help="Cassette file (default: the project cassette, cassettes/BENCH-SOURCE-simulated.json.gz)."),
    keep_run: Optional[Path] = typer.Option(None, "--keep-run", help="Also keep the recorded run's directory here (a new directory), e.g. for benchmarks/learning_cost.py --run."),
) -> None:
    """Re-record the default run's cassette of BENCHMARK through the simulated model's local HTTP
    endpoint (a TEST DOUBLE, not an LLM)."""
    from ada.learner.config import AdaConfig
    from ada.runs.cassettes import expected_path, record_cassette

    defaults = AdaConfig()
    seed = defaults.seed if seed is None else seed
    iterations = defaults.iterations if iterations is None else iterations
    try:
        path = record_cassette(benchmark, source, seed=seed, iterations=iterations, path=out, keep_run=keep_run)
    except AdaError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from None
    typer.echo(f"recorded {path} ({path.stat().st_size // 1024} KiB) and {expected_path(path).name}; "
               f"SIMULATED model, a test double — not an LLM")


docs_app = typer.Typer(help="The figures of docs/ and the commands that print them.", no_args_is_help=True)
app.add_typer(docs_app, name="docs")


@docs_app.command("check")
def docs_check(
    paths: Optional[list[Path]] = typer.Argument(None, help="Markdown files or folders (default: docs/ and README.md)."),
    run_all: bool = typer.Option(False, "--all", help="Also re-run the figures whose command costs more than a minute (those with expect: lines)."),
    only: Optional[str] = typer.Option(None, "--only", help="Only the annotations whose command contains this text."),
    timeout: float = typer.Option(120.0, "--timeout", min=1.0, help="Seconds a cheap check may take."),
) -> None:
    """Re-run every cheap figure of the docs (an HTML comment 'check' beside it names its command and
    what its output must say), check each generated report's code stamp, and list the expensive
    figures with their last verification (ada/experiments/docs_check.py). Exit 1 if any differs."""
    from ada.experiments.docs_check import check_docs

    root = Path.cwd()
    targets = list(paths) if paths else [p for p in (root / "docs", root / "README.md") if p.exists()]

    def show(o) -> None:
        mark = "ok  " if o.ok else "FAIL"
        what = o.figure.command if o.figure.kind != "report" else f"report {o.figure.command}"
        typer.echo(f"{mark} {o.figure.where}  {what}  ({o.seconds:.1f} s)")
        for m in o.missing:
            typer.echo(f"       missing: {m!r}")
        if not o.ok and o.detail:
            typer.echo(f"       {o.detail}")

    try:
        report = check_docs(targets, root, run_all=run_all, timeout=timeout, only=only, on_result=show)
    except AdaError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from None
    if report.listed:
        typer.echo("not re-run here (a command over a minute; --all runs those with expect: lines):")
        for f in report.listed:
            extra = "; ".join(x for x in (f"cost {f.cost}" if f.cost else "", f"verified {f.verified}" if f.verified else "") if x)
            typer.echo(f"     {f.where}  {f.command}" + (f"  ({extra})" if extra else ""))
    bad = sum(not o.ok for o in report.checked)
    typer.echo(f"{len(report.checked)} re-run, {bad} differ; {len(report.listed)} listed")
    if bad:
        raise typer.Exit(1)


# The sub-commands that live in other packages. They are part of ada: a missing module is a bug and
# fails here (and in CI), never a silently missing command; their modules are imported when used.
_lazy("report", "ada.experiments.cli", "report_command",
      "Write the Table 1 report (Markdown + HTML + PNG learning curves) of an experiment directory.")
_lazy("audit", "ada.audit.cli", "audit_command",
      "Audit a learned operator library against ground truth: alignment, precision/recall, errors by kind.")
_lazy("experiment", "ada.experiments.cli", "experiment_app",
      "Declarative experiments (Table 1): cached, parallel runner.", group=True)
_lazy("llm", "ada.llm.cli", "llm_app", "Check and use LLM backends.", group=True)
_lazy("baseline", "ada.baselines.cli", "baseline_app", "The paper's comparison systems.", group=True)

_MADE_ON_USE = {"plan_cmd": _plan_command, "learn_cmd": _learn_command, "evaluate_cmd": _evaluate_command,
                "_ADA_DEFAULTS": _ada_defaults, "LEARN_DEFAULTS": _learn_defaults}


def __getattr__(name: str):
    """The attributes made on first use: the lazy commands' functions and the configuration's defaults."""
    make = _MADE_ON_USE.get(name)
    if make is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = globals()[name] = make()
    return value


def main() -> None:
    app()


if __name__ == "__main__":
    main()
