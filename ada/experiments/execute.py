"""Running one cell: ``run_cell(cell, key, cell_dir, dependencies) -> CellResult``.

The only side effects are the cell's own folder (Ada's run directory, the baseline's full result)
and the LLM backend the cell names. A cell that cannot run here (no learning environment for its
benchmark yet) is a ``not-run`` result with the reason, never a made-up number.

- **Ada** on Mining / Crafting: ``ada.runs.learning.learn_benchmark`` writing ``cell_dir/run`` (an
  interrupted cell resumes that run directory);
- **Ada** on Compositional: the union of the libraries (and learned low-level policies) of the
  cell's Mining and Crafting cells, evaluated with the tasks' true goals and no further learning
  (``ada.runs.learning.load_runs`` + ``evaluate_library``); the station type is checked only if both
  source runs checked it;
- **baselines**: ``ada.baselines.run_baseline`` with ``make_baseline_llm``; published cells take
  the published run's replay settings (``ada.runs.replay.replay_setting``), as ``ada baseline run
  --llm published`` does.
"""

from __future__ import annotations

import os
import socket
import time
from pathlib import Path
from typing import Mapping

from ada.core.work import total_work
from ada.errors import AdaError, ConfigError
from ada.experiments.cells import CellSpec
from ada.experiments.results import CellResult, IterationPoint, point_from_summary
from ada.experiments.store import RESULT, ExperimentDir, dump_json
from ada.io.files import read_json

from ada.baselines.systems import BASELINE_NAMES  # noqa: E402  (the one table of system names)

NO_ENVIRONMENT = "not run (no {bench} learning environment yet: ada.envs.registry has none for {dataset!r})"


def environment_available(dataset: str) -> str | None:
    """None if a learning environment for ``dataset`` is registered (``ada.envs.registry``); else why not."""
    from ada.envs.registry import benchmark

    try:
        benchmark(dataset)
    except ConfigError as e:
        return str(e)
    return None


def _base(cell: CellSpec, key: str, **kw) -> CellResult:
    return CellResult(cell_id=cell.id, key=key, cell=cell.to_dict(), system=cell.system, benchmark=cell.benchmark,
                      dataset=cell.dataset, seed=cell.seed, **kw)


def run_cell(cell: CellSpec, key: str, cell_dir: str | os.PathLike,
             dependencies: Mapping[str, str | os.PathLike] | None = None, *,
             llm_concurrency: int | None = None) -> CellResult:
    """Compute one cell's result (writes only inside ``cell_dir``). ``dependencies``: id -> folder
    of each cell in ``cell.depends`` (with its ``result.json``). ``llm_concurrency``: LLM requests
    in flight per batch (None: the client's default); it changes no answer, so no result."""
    cell_dir = Path(cell_dir)
    cell_dir.mkdir(parents=True, exist_ok=True)
    why = environment_available(cell.dataset)
    if why is not None:
        bench = "ALFRED" if cell.benchmark == "alfred" else cell.benchmark
        return _base(cell, key, status="not-run", llm_kind=cell.llm_kind, llm_label=cell.llm, simulated=False,
                     reason=NO_ENVIRONMENT.format(bench=bench, dataset=cell.dataset), notes=(why,))
    if cell.variant == "true-goals":
        return _run_true_goals(cell, key, cell_dir, dict(dependencies or {}))
    if cell.is_derived:
        return _run_union(cell, key, cell_dir, dict(dependencies or {}))
    if cell.system == "ada":
        return _run_ada(cell, key, cell_dir, llm_concurrency)
    return _run_baseline(cell, key, cell_dir, llm_concurrency)


def _estimated(kind: str) -> bool:
    """Whether a cell's token counts are the len/4 estimate: the in-process simulated model's are;
    the published replay's are gpt-3.5-turbo's tokenizer's where it is at hand (``ada.llm.tokens``)."""
    if kind == "published":
        from ada.llm.published import PublishedRunBackend
        from ada.llm.tokens import tokenizer_for

        return tokenizer_for(PublishedRunBackend.default_model) is None
    return kind == "simulated"


def _run_ada(cell: CellSpec, key: str, cell_dir: Path, llm_concurrency: int | None = None) -> CellResult:
    from ada.runs.learning import LLMOptions, learn_benchmark
    from ada.runs.directory import RunDirectory

    run_path = cell_dir / "run"
    resume = RunDirectory(run_path).exists()
    kwargs = {} if resume else dict(
        llm=cell.llm_spec, source=cell.source, seed=cell.seed, iterations=cell.iterations, limit=cell.limit,
        check_station=cell.check_station, max_evaluations=cell.max_evaluations, max_grounding=cell.max_grounding,
        safety_seconds=cell.safety_seconds)
    if resume:
        kwargs["iterations"] = cell.iterations
    # one process per cell: the experiment's engine already runs cells side by side
    state, setup = learn_benchmark(cell.dataset, run_path, resume=resume, workers=1,
                                   llm_options=LLMOptions(concurrency=llm_concurrency), **kwargs)
    curve = tuple(point_from_summary(s) for s in state.history)
    return _base(
        cell, key, status="ok", llm_kind=cell.llm_kind, llm_label=setup.llm_label, simulated=setup.simulated,
        n_tasks=len(setup.tasks), solved=len(state.solved), solved_ids=tuple(sorted(state.solved_ids)), curve=curve,
        library=tuple(state.library.names()), library_file=_rel(cell_dir, run_path / "library.pddl"),
        check_station=setup.check_station, tokens_estimated=_estimated(cell.llm_kind),
        failures_by_reason=_ada_failures(run_path, state.solved_ids), notes=tuple(setup.env.notes),
        non_reproducible=tuple(sorted({t for h in state.history for t in h.non_reproducible})),
        work=total_work(h.work for h in state.history).to_dict(),
        audit=_audit_figures(run_path),
    )


def _audit_figures(run_path: Path) -> dict:
    from ada.audit.section import cell_figures

    return cell_figures(run_path) or {}


def _rel(cell_dir: Path, path: Path) -> str:
    """``cells/<dir>/...``: relative to the experiment directory."""
    return (Path("cells") / cell_dir.name / path.relative_to(cell_dir)).as_posix()


def _ada_failures(run_path: Path, solved: frozenset[str]) -> tuple[tuple[str, int], ...]:
    root = run_path / "iterations"
    its = sorted((int(p.name) for p in root.iterdir() if p.name.isdigit() and (p / "tasks.json").exists())) if root.exists() else []
    if not its:
        return ()
    counts: dict[str, int] = {}
    for r in read_json(root / str(its[-1]) / "tasks.json", "task records"):
        if r["task_id"] in solved:
            continue
        why = r["attempts"][-1]["failure"] if r["attempts"] else "no-candidate"
        counts[why or "unknown"] = counts.get(why or "unknown", 0) + 1
    return tuple(sorted(counts.items()))


def _dependency_results(cell: CellSpec, deps: dict[str, str | os.PathLike]) -> list[tuple[str, Path, CellResult]]:
    sources = []
    for dep_id in cell.depends:
        if dep_id not in deps:
            raise ConfigError(f"{cell.id}: the folder of dependency {dep_id} was not given")
        d = Path(deps[dep_id])
        f = d / RESULT
        if not f.exists():
            raise ConfigError(f"{cell.id}: dependency {dep_id} has no result at {f}")
        sources.append((dep_id, d, CellResult.from_dict(read_json(f, "cell result"))))
    bad = [i for i, _, r in sources if not r.ok]
    if bad:
        raise ConfigError(f"{cell.id}: dependencies without a result: {', '.join(bad)}")
    return sources


def _failure_counts(res) -> tuple[tuple[str, int], ...]:
    counts: dict[str, int] = {}
    for _, why in res.failures:
        k = why.split(":")[0] or "unknown"
        counts[k] = counts.get(k, 0) + 1
    return tuple(sorted(counts.items()))


def _run_true_goals(cell: CellSpec, key: str, cell_dir: Path, deps: dict[str, str | os.PathLike]) -> CellResult:
    """The library (and low-level policy) learned in the standard Ada cell of this benchmark, LLM
    source and seed, evaluated with the tasks' true goals: ``ada evaluate BENCH --run RUN``."""
    from ada.runs.learning import evaluate_library, load_runs, runs_plan_around_given
    from ada.learner.config import AdaConfig

    [(dep_id, d, r)] = _dependency_results(cell, deps)
    library, policy = load_runs([d / "run"])
    station = cell.check_station if cell.check_station is not None else r.check_station is not False
    around = runs_plan_around_given([d / "run"])  # the published replays keep the authors' rule
    res = evaluate_library(library, cell.dataset, source=cell.source, check_station=station, limit=cell.limit,
                           policy=policy, config=AdaConfig(planning=cell.planning, plan_around_given=around))
    label = f"no LLM calls: the library learned in {dep_id} [{r.llm_label}], evaluated with the true goals"
    return _base(
        cell, key, status="ok", llm_kind="true-goals", llm_label=label, simulated=r.simulated,
        n_tasks=res.n_tasks, solved=len(res.solved), solved_ids=tuple(sorted(res.solved)),
        curve=(IterationPoint(0, len(res.solved), len(library)),), library=tuple(library.names()),
        library_file=r.library_file, check_station=station, failures_by_reason=_failure_counts(res),
        derived_from=(dep_id,), notes=(f"learned-library source: {r.llm_kind}",),
        non_reproducible=res.non_reproducible, work=res.work.to_dict(), audit=dict(r.audit or {}),
    )


def _run_union(cell: CellSpec, key: str, cell_dir: Path, deps: dict[str, str | os.PathLike]) -> CellResult:
    from ada.runs.learning import evaluate_library, load_runs
    from ada.learner.config import AdaConfig

    sources = _dependency_results(cell, deps)
    library, policy = load_runs([d / "run" for _, d, _ in sources])
    station = cell.check_station
    if station is None:
        station = all(r.check_station is not False for _, _, r in sources)
    res = evaluate_library(library, cell.dataset, source=cell.source, splits=("train",), check_station=station,
                           limit=cell.limit, policy=policy,
                           config=AdaConfig(planning=cell.planning))
    lib_file = cell_dir / "library.pddl"
    lib_file.write_text("\n\n".join(o.to_pddl() for o in library) + "\n")
    kinds = sorted({r.llm_kind for _, _, r in sources})
    label = ("no LLM calls: the union of the libraries learned in " +
             " and ".join(f"{i} [{r.llm_label}]" for i, _, r in sources) + ", evaluated with the true goals")
    return _base(
        cell, key, status="ok", llm_kind="union", llm_label=label, simulated=any(r.simulated for _, _, r in sources),
        n_tasks=res.n_tasks, solved=len(res.solved), solved_ids=tuple(sorted(res.solved)),
        curve=(IterationPoint(0, len(res.solved), len(library)),), library=tuple(library.names()),
        library_file=_rel(cell_dir, lib_file), check_station=station, failures_by_reason=_failure_counts(res),
        derived_from=tuple(i for i, _, _ in sources),
        notes=(f"learned-library sources: {', '.join(kinds)}", "tasks: the training split"),
        non_reproducible=res.non_reproducible, work=res.work.to_dict(),
        audit=_union_audit(library, cell.dataset),
    )


def _union_audit(library, dataset: str) -> dict:
    """The union library against the benchmark's ground truth (the figures ``cell_figures`` gives)."""
    from ada.audit import audit_library
    from ada.audit.truth import ground_truth
    from ada.envs.registry import environment_for

    given = environment_for(dataset).initial_library.names()
    s = audit_library(library, ground_truth(dataset), given=given).library_summary
    m = s.micro.overall
    return {"learned": s.n, "exact": s.n_exact, "precision": round(m.precision, 4), "recall": round(m.recall, 4)}


def baseline_config(cell: CellSpec, replay_config=None):
    """A baseline cell's settings: Ada's for the same cell (``BaselineConfig.from_ada``: the same
    iterations, seed, goal samples and supervision — like for like), from the published replay's
    setting when the cell replays published outputs."""
    from ada.baselines import BaselineConfig
    from ada.learner.config import AdaConfig

    ada = replay_config if replay_config is not None else AdaConfig()
    return BaselineConfig.from_ada(ada, iterations=cell.iterations, seed=cell.seed)


def _run_baseline(cell: CellSpec, key: str, cell_dir: Path, llm_concurrency: int | None = None) -> CellResult:
    from ada.baselines import make_baseline_llm, run_baseline
    from ada.envs.registry import environment_for, load_tasks

    tasks = load_tasks(cell.dataset, source=cell.source, seed=cell.seed)
    spec = cell.llm_spec
    station = cell.check_station
    replay_notes: tuple[str, ...] = ()
    rs = None
    if cell.llm_kind == "published":
        from ada.runs.replay import replay_setting

        rs = replay_setting(cell.dataset, tasks, check_station=station)
        spec, station = rs.llm_spec, rs.check_station
        replay_notes = tuple(rs.notes)
    config = baseline_config(cell, rs.config if rs is not None else None)
    if spec is None:
        raise ConfigError(f"{cell.id}: the baselines have no project cassette; give an llm")
    station = True if station is None else station
    run_tasks = tasks[: cell.limit] if cell.limit else tasks
    env = environment_for(cell.dataset, check_station=station)
    llm = make_baseline_llm(spec, run_tasks, check_station=station,
                            **({} if llm_concurrency is None else {"concurrency": llm_concurrency}))
    try:
        result = run_baseline(BASELINE_NAMES[cell.system], run_tasks, env, llm, config)
    finally:
        llm.close()
    dump_json(cell_dir / "baseline.json", result.to_dict())
    lib_file = None
    if result.skills:
        f = cell_dir / "skills.py"
        f.write_text("\n\n".join(f"# {s.name}: verified in round {s.iteration} on {s.task_id}\n{s.source.rstrip()}"
                                 for s in sorted(result.skills, key=lambda s: s.name)) + "\n")
        lib_file = _rel(cell_dir, f)
    curve = tuple(point_from_summary(it.summary) for it in result.iterations)
    label = result.llm or llm.describe()
    if cell.llm_kind == "published":
        label = f"published GPT-3.5 goal proposals ({spec})"
        if spec.startswith("published:alfred-dev"):
            label += ("; alfred-dev = ONE development iteration, not the paper's final run; "
                      + next((n.split(";")[0] for n in replay_notes if " tasks have published " in n), ""))
    return _base(
        cell, key, status="ok", llm_kind=cell.llm_kind, llm_label=label, simulated=llm.simulated,
        n_tasks=result.n_tasks, solved=result.solved_count, solved_ids=tuple(sorted(result.solved_ids)), curve=curve,
        library=tuple(sorted(s.name for s in result.skills)), library_file=lib_file, check_station=station,
        tokens_estimated=_estimated(cell.llm_kind),
        failures_by_reason=tuple(sorted(result.iterations[-1].failures_by_reason)) if result.iterations else (),
        notes=tuple(env.notes) + replay_notes,
        non_reproducible=tuple(sorted({t for it in result.iterations for t in it.summary.non_reproducible})),
        work=total_work(it.summary.work for it in result.iterations).to_dict(),
    )


# ----------------------------------------------------------------------------- the engines' entry point


def execute_cell(cell: dict, key: str, exp_dir: str, dependencies: dict[str, str],
                 llm_concurrency: int | None = None) -> dict:
    """Run a cell in a worker (local process, Dask worker or in-process) and store its result in the
    experiment directory; returns ``CellResult.to_dict()``. Failures become ``error`` results (not
    cached: the next run tries again); the run goes on."""
    spec = CellSpec.from_dict(cell)
    store = ExperimentDir(exp_dir)
    d = store.cell_dir(spec.id, key)
    t0 = time.perf_counter()
    try:
        result = run_cell(spec, key, d, {k: store.path / v for k, v in dependencies.items()},
                          llm_concurrency=llm_concurrency)
    except (AdaError, OSError, ValueError, KeyError, RuntimeError) as e:
        result = _base(spec, key, status="error", llm_kind=spec.llm_kind, llm_label=spec.llm, simulated=False,
                       reason=f"{type(e).__name__}: {e}")
    seconds = time.perf_counter() - t0
    store.write_result(result)
    store.log_execution({"cell_id": spec.id, "key": key, "status": result.status, "seconds": round(seconds, 2),
                         "pid": os.getpid(), "host": socket.gethostname(), "solved": result.solved,
                         "n_tasks": result.n_tasks, "at": time.strftime("%Y-%m-%dT%H:%M:%S")})
    return result.to_dict()


__all__ = ["BASELINE_NAMES", "baseline_config", "environment_available", "execute_cell", "run_cell"]
