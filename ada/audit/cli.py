"""``ada audit``: what did the LLM get right? The main CLI mounts it with
``app.command("audit")(audit_command)``.

    ada audit runs/mining-published                       # per-operator lines, library and candidate figures
    ada audit runs/mining-published --semantic --tasks 10 # + plans checked on 10 benchmark tasks
    ada audit runs/crafting-published --iterations        # the figures after every iteration
    ada audit library.pddl --benchmark crafting --against ground-truth
    ada audit --published crafting                        # every published GPT-3.5 definition, with tables
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer

from ada.errors import AdaError


def audit_command(
    target: Optional[Path] = typer.Argument(None, metavar="RUN_OR_LIBRARY",
                                            help="A run directory (written by `ada learn`) or a PDDL library file."),
    against: str = typer.Option("ground-truth", "--against", help="ground-truth | reference-domain | FILE.pddl"),
    benchmark: Optional[str] = typer.Option(None, "--benchmark", "-b", help="The benchmark (default: the run's; for a "
                                                                            "library file: guessed from its predicates)."),
    as_json: bool = typer.Option(False, "--json", help="Print the audit as JSON (the audit.json record)."),
    semantic: bool = typer.Option(False, "--semantic/--no-semantic", help="Also check plans on benchmark tasks "
                                                                         "(planner calls; see --tasks)."),
    tasks: int = typer.Option(10, "--tasks", "-n", help="Benchmark tasks for the semantic checks (the first N)."),
    source: Optional[str] = typer.Option(None, "--source", help="Tasks for the semantic checks: reference | generated "
                                                                "(default: the run's, else reference)."),
    published: Optional[str] = typer.Option(None, "--published", help="Audit every published GPT-3.5 definition of "
                                                                      "this run: mining | crafting | alfred-dev | all "
                                                                      "(all: the tables only)."),
    iterations: bool = typer.Option(False, "--iterations", help="Run directory: one line of figures per iteration."),
    write: bool = typer.Option(False, "--write", help="Run directory: (re)write iterations/<i>/audit.json."),
    markdown: bool = typer.Option(False, "--markdown", help="Run directory: Markdown tables (by verdict, errors)."),
    candidates: bool = typer.Option(True, "--candidates/--no-candidates", help="List the candidates too."),
    timeout: float = typer.Option(30.0, "--timeout", help="Semantic checks: safety net (s) per planner call."),
    data: Optional[Path] = typer.Option(None, "--data", help="Benchmark data root (default ../shared/data or $ADA_DATA)."),
) -> None:
    """Audit a learned operator library against ground truth: alignment, precision/recall, errors by kind."""
    try:
        if published:
            _published(published, against, as_json, data)
            return
        if target is None:
            raise typer.BadParameter("give a run directory or a library file, or --published RUN")
        if (target / "config.json").exists():
            _run(target, against, benchmark, as_json, semantic, tasks, source, iterations, write, markdown,
                 candidates, timeout, data)
        elif target.is_file():
            _library_file(target, against, benchmark, as_json, semantic, tasks, source, timeout, data)
        else:
            raise typer.BadParameter(f"{target} is neither a run directory (no config.json) nor a file")
    except AdaError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(2) from None


def _published(run: str, against: str, as_json: bool, data: Optional[Path]) -> None:
    from ada.audit.published import PUBLISHED_RUNS, audit_published, published_benchmark
    from ada.audit.render import format_published, md_errors_by_run, md_overview
    from ada.audit.truth import resolve

    runs = PUBLISHED_RUNS if run == "all" else (run,)
    audits = []
    for r in runs:
        truth = resolve(against, published_benchmark(r))
        audits.append(audit_published(r, str(data) if data else None, against=truth))
    if as_json:
        out = [a.to_json() for a in audits]
        typer.echo(json.dumps(out[0] if run != "all" else out, indent=1, sort_keys=True))
        return
    if run == "all":
        typer.echo("### Every published definition, by run\n")
        typer.echo(md_overview([(f"{r} ({a.benchmark})", a.candidate_summary) for r, a in zip(runs, audits)]))
        typer.echo("\n### Errors by kind: definitions with the error (+r: more where repair removed it)\n")
        typer.echo(md_errors_by_run(list(zip(runs, audits))))
        typer.echo("")
    for a in audits:
        typer.echo(format_published(a, lines=run != "all"))


def _tasks_for(bench: str, n: int, source: Optional[str], data: Optional[Path]):
    from ada.envs.registry import load_tasks

    return load_tasks(bench, source=source or "reference", data_root=str(data) if data else None)[:n]


def _semantic(audit, library, truth, bench, tasks, source, timeout, data):
    from dataclasses import replace

    from ada.audit.predictive import semantic_audit_for

    ts = _tasks_for(bench, tasks, source, data)
    typer.echo(f"semantic checks: {len(ts)} {bench} tasks ...", err=True)
    sem = semantic_audit_for(audit, library, truth, ts, timeout=timeout)
    return replace(audit, semantic=sem)


def _run(run_dir, against, benchmark, as_json, semantic, tasks, source, iterations, write, markdown, candidates,
         timeout, data) -> None:
    from ada.audit.api import audit_run, audit_run_iterations, run_environment, write_run_audits
    from ada.audit.render import format_audit, md_errors, md_verdicts, names_lines
    from ada.audit.truth import resolve, truth_for_environment
    from ada.runs.directory import RunDirectory

    against_arg = None if against == "ground-truth" else against
    if write:
        for p in write_run_audits(run_dir, against=against_arg):
            typer.echo(f"wrote {p}")
        return
    if iterations:
        audits = audit_run_iterations(run_dir, against=against_arg, benchmark=benchmark)
        if as_json:
            typer.echo(json.dumps([a.to_json() for a in audits], indent=1, sort_keys=True))
            return
        typer.echo(iteration_table(audits))
        return
    audit = audit_run(run_dir, against=against_arg, benchmark=benchmark)
    if semantic:
        env, bench = run_environment(run_dir, benchmark=benchmark)
        truth = resolve(against_arg, bench, env.vocabulary) if against_arg else truth_for_environment(env)
        cfg = RunDirectory(run_dir).config()
        state = RunDirectory(run_dir).last_state()
        audit = _semantic(audit, state.library, truth, bench, tasks, source or cfg.get("source"), timeout, data)
    if as_json:
        typer.echo(json.dumps(audit.to_json(), indent=1, sort_keys=True))
    elif markdown:
        typer.echo(md_verdicts(audit))
        typer.echo("")
        typer.echo("\n".join(names_lines(audit)))
        typer.echo("")
        typer.echo("Errors of the learned library's operators:\n")
        typer.echo(md_errors(audit.learned, audit.family))
        typer.echo("")
        typer.echo("Errors of all candidates:\n")
        typer.echo(md_errors(audit.candidates, audit.family))
    else:
        typer.echo(format_audit(audit, candidates=candidates), nl=False)


def iteration_table(audits) -> str:
    """One line per iteration: library size, exact, micro P/R per section, errors by kind."""
    from ada.audit.labels import label

    lines = ["iteration  learned  exact  pre P/R    add P/R    del P/R    errors (operators)"]
    for a in audits:
        s = a.library_summary
        m = s.micro
        errs = ", ".join(f"{label(c.kind, a.family)} {c.operators}" for c in s.errors if c.operators) or "none"
        lines.append(f"{a.iteration:>9}  {s.n:>7}  {s.n_exact:>5}  {m.pre.precision:.2f}/{m.pre.recall:.2f}  "
                     f"{m.add.precision:.2f}/{m.add.recall:.2f}  {m.delete.precision:.2f}/{m.delete.recall:.2f}  {errs}")
    return "\n".join(lines)


def guess_benchmark(library) -> str:
    """``mining`` (Mini Minecraft) or ``alfred`` from the predicates a library uses."""
    from ada.envs.alfred.vocabulary import alfred_vocabulary
    from ada.envs.minecraft import vocabulary

    used = {a.predicate for op in library for a in op.precondition.atoms()} | \
        {e.atom.predicate for op in library for e in op.effects}
    mc = {p.name for p in vocabulary().predicates}
    al = {p.name for p in alfred_vocabulary().predicates}
    if len(used & al) > len(used & mc):
        return "alfred"
    if used & mc:
        return "mining"
    raise typer.BadParameter("cannot tell the benchmark from the library's predicates: pass --benchmark")


def _library_file(path, against, benchmark, as_json, semantic, tasks, source, timeout, data) -> None:
    from ada.audit.api import audit_library
    from ada.audit.render import format_audit
    from ada.audit.truth import resolve
    from ada.core import Library
    from ada.errors import ParseError
    from ada.io.files import read_text
    from ada.pddl import parse_operators

    ops = parse_operators(read_text(path, "library file"), source=str(path))
    try:
        library = Library(tuple(ops))
    except ValueError as e:  # duplicate operator names
        raise ParseError(str(e), source=str(path)) from None
    bench = benchmark or guess_benchmark(library)
    truth = resolve(None if against == "ground-truth" else against, bench)
    given = ()
    if benchmark is not None:  # the operators the benchmark's learner starts with are not scored as learned
        from ada.envs.registry import environment_for

        given = tuple(n for n in environment_for(bench).initial_library.names() if n in library)
    audit = audit_library(library, truth, given=given, subject=str(path), benchmark=bench)
    if semantic:
        audit = _semantic(audit, library, truth, bench, tasks, source, timeout, data)
    typer.echo(json.dumps(audit.to_json(), indent=1, sort_keys=True) if as_json else format_audit(audit), nl=as_json)
