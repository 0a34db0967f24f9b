"""The Python API behind ``ada learn`` and ``ada evaluate``.

``learn_benchmark`` builds the environment, tasks and LLM for a benchmark, runs the loop and writes
the run directory (resuming it when asked); ``evaluate_library`` solves a benchmark with a fixed
library and no learning. LLM sources (``llm=``):

- ``None`` — the project's own cassette for the benchmark (answers of the *simulated* model, a test
  double, recorded through its local HTTP endpoint): no key, no network;
- ``"published"`` — the authors' published GPT-3.5 outputs, in the setting they ran (``ada.runs.replay``);
- ``"simulated[:SEED]"`` — the simulated model (test double) live, answering from the ground truth;
- any other ``make_llm`` spec (``openai:MODEL@URL``, ``cassette:PATH``, ...).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Sequence

from ada.core.domain import Library
from ada.core.env import Task
from ada.core.work import NON_REPRODUCIBLE, Work, total_work
from ada.envs.base import LearningEnvironment
from ada.envs.registry import environment_for, load_tasks, oracle_for, select_tasks
from ada.envs.registry import benchmark as benchmark_spec
from ada.envs.registry import default_budget
from ada.errors import ConfigError, DataNotFound
from ada.io.files import read_text
from ada.lowlevel.policy import Policy, PolicyRecord
from ada.llm import LLM, make_llm
from ada.learner.config import AdaConfig, CompletionLimits
from ada.learner.loop import learn
from ada.learner.state import IterationReport, LearnerState, initial_state
from ada.steps import attempt_goal
from ada.io.paths import PROJECT_ROOT
from ada.planning.budget import PlanningBudget
from ada.runs.replay import published_task_set, replay_setting
from ada.runs.directory import RunDirectory

CASSETTE_DIR = PROJECT_ROOT / "cassettes"


def default_cassette(benchmark: str, source: str) -> Path:
    """The project cassette of the default run of ``benchmark`` (an ada cassette, gzipped)."""
    return CASSETTE_DIR / f"{benchmark}-{source}-simulated.json.gz"


@dataclass(frozen=True)
class LearnSetup:
    benchmark: str
    source: str
    tasks: tuple[Task, ...]
    env: LearningEnvironment
    llm_spec: str
    llm_label: str
    simulated: bool
    config: AdaConfig
    check_station: bool
    planner: str | None = None
    """The high-level planner asked for (None: the benchmark's default); a PDDL world's simulated
    model plans its sketches with it too."""


def _env_kwargs(check_station: bool, planner: str | None, data_root) -> dict:
    """Keywords for ``environment_for``: the planner only when asked (None: the benchmark's default,
    the work-budgeted lifted planner), the data root."""
    kw: dict = {"check_station": check_station, "data_root": data_root}
    if planner is not None:
        kw["planner"] = planner
    return kw


def resolve_setup(
    benchmark: str, *, llm: str | None = None, source: str = "reference", seed: int = 0,
    iterations: int | None = None, check_station: bool | None = None, planner: str | None = None,
    data_root: str | os.PathLike | None = None, config: AdaConfig | None = None, limit: int | None = None,
    strict_replay: bool = False, learning_budget: int | None = None, learning_execution: str | None = None,
    max_evaluations: int | None = None,
    max_grounding: int | None = None, safety_seconds: float | None = None, domain: str | None = None,
    problems: str | None = None, given: Sequence[str] | None = None, language: str | None = None,
    distinct_parameters: bool | None = None, max_tokens: str | None = None,
    oracle_store: str | os.PathLike | None = None, on_event: Callable | None = None, decide_semantics: bool = True,
) -> LearnSetup:
    """Everything a learning run needs, from the user's choices. Unless a ``config`` is given, the
    benchmark's own setting defaults apply (``BenchmarkSpec.config_defaults``: ALFRED repairs with
    ``balance="off"``, its reference operators delete atoms their preconditions do not require).
    ``learning_budget``: the low-level node budget per step while learning (default: the
    environment's — direct execution, 1, for Mini Minecraft; ``AdaConfig.learning_budget``).
    ``max_evaluations`` / ``max_grounding`` / ``safety_seconds``: the planner's work budget and
    safety net (``ada.planning.budget``; default: the benchmark's, ``ada.envs.registry.default_budget``). ``domain`` / ``problems`` /
    ``given`` / ``language``: learn on a PDDL world built from these files (``ada.envs.pddl``);
    ``distinct_parameters`` its parameter semantics (None: decided from the domain's own plans,
    ``register_pddl_world``). ``max_tokens``: the LLM steps' completion limits as
    ``goal=N,decompose=N,operator=N`` or ``none`` (``AdaConfig.completion``; None: the defaults).
    A PDDL world whose parameter semantics are not given is decided from its own plans
    (``ada.envs.pddl.learning.parameter_semantics``): with ``oracle_store`` (the run's
    ``oracle-plans.json``) they are kept there, and ``on_event(stage, iteration=0, done=, total=)``
    reports progress; ``decide_semantics=False`` defers that (the setup names the run only)."""
    if domain is not None:  # the user's own PDDL world (registered again on resume from these files)
        from ada.envs.pddl import world_from_files

        progress = None if on_event is None else (
            lambda stage, done, total: on_event(f"parameter semantics: {stage}", iteration=0, done=done, total=total))
        benchmark = world_from_files(domain, problems, given=tuple(given or ()), language=language,
                                     distinct_parameters=distinct_parameters, planner=planner,
                                     semantics_store=oracle_store, on_progress=progress,
                                     decide=decide_semantics).name
    elif distinct_parameters is not None:
        raise ConfigError("--distinct-parameters/--plain-parameters go with --domain DOMAIN.pddl (your own PDDL world)")
    base = (config if config is not None else AdaConfig()).updated(seed=seed)
    if iterations is not None:  # None: the given config's (or AdaConfig's default)
        base = base.updated(iterations=iterations)
    # the benchmark's own work budget (ALFRED's) unless a configuration is given; the limits set win
    planning = default_budget(benchmark) if config is None else base.planning
    base = base.updated(planning=planning.with_limits(max_evaluations=max_evaluations, max_grounding=max_grounding,
                                                      safety_seconds=safety_seconds))
    if learning_budget is not None:
        if learning_budget < 1:
            raise ConfigError(f"learning budget must be at least 1 node, got {learning_budget}")
        base = base.updated(learning_budget=learning_budget)
    if learning_execution is not None:
        base = base.updated(learning_execution=learning_execution)
    if max_tokens is not None:
        base = base.updated(completion=CompletionLimits.from_spec(max_tokens))
    if config is None:
        base = base.updated(**benchmark_spec(benchmark).config_defaults)
    if llm == "published" or (llm or "").startswith("published-strict"):
        bench = published_task_set(benchmark)
        tasks = load_tasks(bench, source="reference", data_root=data_root)[:limit]
        rs = replay_setting(bench, tasks, strict=strict_replay or llm == "published-strict",
                            check_station=check_station, config=base, data_root=data_root)
        env = environment_for(bench, **_env_kwargs(rs.check_station, planner, data_root))
        if rs.notes:
            env = replace(env, notes=tuple(env.notes) + tuple(rs.notes))
        if rs.run == "alfred-dev":
            label = (f"published GPT-3.5 outputs (alfred-dev: ONE development iteration covering 51 cot-250 training "
                     f"tasks, not the paper's final run; {_covered(rs.notes)})")
        else:
            label = f"published GPT-3.5 outputs ({rs.run} run, {'strict' if strict_replay else 'nearest'} iterations)"
        return LearnSetup(bench, "reference", tasks, env, rs.llm_spec, label, False, rs.config, rs.check_station,
                          planner)
    station = True if check_station is None else check_station
    sources = benchmark_spec(benchmark).sources
    if source not in sources:  # e.g. ALFRED has only the authors' task lists (on the real scenes)
        source = sources[0]
    tasks = load_tasks(benchmark, source=source, data_root=data_root, seed=seed)[:limit]
    env = environment_for(benchmark, **_env_kwargs(station, planner, data_root))
    if llm is None:
        path = default_cassette(benchmark, source)
        if not path.exists():
            raise ConfigError(f"no project cassette for {benchmark} ({source}) at {path}; pass --llm")
        spec = f"cassette:{path}"
        label = f"project cassette {path.name} (SIMULATED model, a test double — not an LLM)"
        return LearnSetup(benchmark, source, tasks, env, spec, label, True, base, station, planner)
    simulated = spec_is_simulated(llm)
    label = f"{llm} (SIMULATED model, a test double — not an LLM)" if simulated else llm
    return LearnSetup(benchmark, source, tasks, env, llm, label, simulated, base, station, planner)


def spec_is_simulated(spec: str) -> bool:
    """True when the answers of ``spec`` come from the simulated model (a test double): the
    in-process model, or an ada cassette recorded from it. (An HTTP endpoint is known only once it
    answers: ``learn_benchmark`` labels the run from the answers' provenance then.)"""
    if spec.startswith("simulated"):
        return True
    if _is_ada_cassette_spec(spec):
        from ada.llm.cassettes.format import read_cassette

        return read_cassette(_cassette_path(spec)).simulated
    return False


def _audit(state: LearnerState, env: LearningEnvironment) -> dict | None:
    """The iteration's operator audit against the environment's ground truth (``ada.audit``; cheap:
    no LLM, no planner), or None when the environment has no ground truth."""
    if env.ground_truth_library is None:
        return None
    from ada.audit import audit_state

    return audit_state(state, env).to_json()


def _covered(notes: Sequence[str]) -> str:
    """The coverage sentence of a replay's notes ("23 of 223 tasks have published ...")."""
    for n in notes:
        if " tasks have published " in n:
            return n.split(";")[0]
    return ""


@dataclass(frozen=True)
class LLMOptions:
    """How the LLM is reached — never part of a run's results, so not stored in ``config.json``:
    ``concurrency`` (requests in flight per batch; None: what a real server is measured to answer at
    once, ``ada.llm.spec.measure_concurrency``, else 8), ``timeout`` (seconds per HTTP request),
    ``record`` (write an ada cassette of every answer), ``record_mode`` (None: ``append`` on a resume,
    else ``fresh``, which refuses an existing file; ``ada.llm.cassettes.record``), ``endpoint`` (on a
    resume: the spec of the same model at another URL, ``ada.llm.spec.same_model_elsewhere``; the
    run's stored spec is kept)."""

    concurrency: int | None = None
    timeout: float | None = None
    record: str | os.PathLike | None = None
    record_mode: str | None = None
    endpoint: str | None = None


def make_setup_llm(setup: LearnSetup, cache_path: Path | None = None, options: LLMOptions = LLMOptions(),
                   *, resume: bool = False, oracle_store: Path | None = None,
                   on_event: Callable = lambda *a, **k: None) -> LLM:
    """The run's LLM. A simulated model (or a vcrpy cassette) needs the benchmark's oracle first;
    preparing it reports ``on_event("simulated model: ground-truth plans", iteration=0, done, total)`` and,
    with ``oracle_store``, keeps its work there (``ada.envs.pddl.oracle``). The cache is opened
    first, so a run interrupted while the oracle is prepared is a run ``--resume`` accepts."""
    cache = None
    if cache_path is not None:
        from ada.llm import SqliteCache

        cache = SqliteCache(cache_path)
    try:
        return _make_llm(setup, cache, options, resume, oracle_store, on_event)
    except BaseException:
        if cache is not None:
            cache.close()
        raise


def _make_llm(setup: LearnSetup, cache, options: LLMOptions, resume: bool, oracle_store: Path | None,
              on_event: Callable) -> LLM:
    kwargs = {}
    if setup.llm_spec.startswith("simulated") or (setup.llm_spec.startswith("cassette:")
                                                  and not _is_ada_cassette_spec(setup.llm_spec)):
        # the in-process test double (or a vcrpy cassette of it) answers from the oracle
        kwargs["oracle"] = oracle_for(
            setup.benchmark, setup.tasks, setup.check_station, store=oracle_store, planner=setup.planner,
            on_progress=lambda done, total: on_event("simulated model: ground-truth plans", iteration=0, done=done,
                                                     total=total))
    spec = setup.llm_spec
    if options.endpoint is not None:
        from ada.llm.spec import same_model_elsewhere

        if not same_model_elsewhere(spec, options.endpoint):
            raise ConfigError(f"--llm {options.endpoint!r} is not the run's model ({spec!r}) at another endpoint")
        spec = options.endpoint
    llm = make_llm(spec, cache=cache, concurrency=options.concurrency, timeout=options.timeout,
                   record=options.record, record_mode=options.record_mode or ("append" if resume else "fresh"), **kwargs)
    if options.concurrency is None:  # a real server the user chose no concurrency for: measured (#31)
        from ada.llm.spec import measure_concurrency

        note = measure_concurrency(llm, spec)
        if note is not None:
            on_event("LLM concurrency", iteration=0, done=0, total=0, message=note)
    return llm


def _cassette_path(spec: str) -> str:
    """The file of a ``cassette:PATH[?OPTIONS]`` spec."""
    return spec[len("cassette:"):].split("?", 1)[0]


def _is_ada_cassette_spec(spec: str) -> bool:
    """Whether ``spec`` replays an ada cassette (not a vcrpy recording, not another backend)."""
    from ada.llm.cassettes.format import is_ada_cassette

    return spec.startswith("cassette:") and is_ada_cassette(_cassette_path(spec))


def learn_benchmark(
    benchmark: str, out: str | os.PathLike, *, resume: bool = False, on_event: Callable = lambda *a, **k: None,
    on_iteration: Callable[[LearnerState, IterationReport], None] | None = None,
    llm_options: LLMOptions = LLMOptions(), workers: int | None = None, **setup_kwargs,
) -> tuple[LearnerState, LearnSetup]:
    """Run (or resume) Ada on ``benchmark``, writing the run directory ``out``. A resumed run
    continues with its stored settings (``iterations`` may extend it). A run that fails before its
    first answer leaves no run directory behind (the same command can simply be retried).
    ``workers``: processes for planning independent tasks (None: ``ADA_WORKERS`` or the cores
    available); never part of the results, so not stored in ``config.json``."""
    run = RunDirectory(out)
    # a user's PDDL world decides its parameter semantics by planning its problems (minutes on large
    # ones): that happens once the run directory exists, through its oracle store, so that progress is
    # shown, Ctrl-C keeps the plans found, and a resume reads them back instead of planning again
    decide = {"oracle_store": run.oracle_path, "on_event": on_event}
    if resume:
        run.check()  # every file readable and valid, before anything is overwritten
        run.check_cache()  # answers already paid for are not asked again
        cfg = run.config()
        setup = resolve_setup(cfg["benchmark_asked"], **cfg["setup"], **decide)
        if "iterations" in setup_kwargs:  # allow extending a finished run
            setup = replace(setup, config=setup.config.updated(iterations=setup_kwargs["iterations"]))
        state = run.last_state() or initial_state(setup.env)
    else:
        undecided = setup_kwargs.get("domain") is not None and setup_kwargs.get("distinct_parameters") is None
        setup = resolve_setup(benchmark, **setup_kwargs, decide_semantics=not undecided)
        run.create({
            "benchmark_asked": benchmark if benchmark is not None else setup.benchmark,  # resumable from Python too
            "benchmark": setup.benchmark, "source": setup.source,
            "llm": setup.llm_label, "simulated": setup.simulated, "check_station": setup.check_station,
            "n_tasks": len(setup.tasks), "ada": setup.config.to_dict(),
            "setup": {k: (str(v) if isinstance(v, Path) else v) for k, v in setup_kwargs.items() if k != "config"},
        })
    fresh = not resume
    try:
        if fresh:
            if undecided:  # decided through the run's oracle store, with progress (ada.envs.pddl.learning)
                setup = resolve_setup(benchmark, **setup_kwargs, **decide)
            state = initial_state(setup.env)
        llm = make_setup_llm(setup, run.cache_path, llm_options, resume=resume, oracle_store=run.oracle_path,
                             on_event=on_event)
    except BaseException as e:
        if fresh:
            _abandon_start(run, e)
        raise
    now = [state.iteration]  # the iteration the LLM's answers are for (progress display only)
    llm.on_answers = lambda done, total, tokens: on_event("LLM answers", iteration=now[0], done=done, total=total,
                                                          tokens=tokens)
    try:
        if resume and llm.cache is not None:  # killed after the last state.json, before the cache's rewrite
            llm.cache.canonicalize()
        started = [not fresh]  # an iteration of this run is on disk (a failed start leaves nothing behind)

        def written(state: LearnerState, report: IterationReport) -> None:
            # the answers themselves say whether a test double gave them (e.g. a local HTTP endpoint)
            simulated = setup.simulated or llm.usage().simulated
            labels = {"source": setup.llm_label + ("" if setup.simulated or not simulated else
                                                   " (answers from the SIMULATED model, a test double)"),
                      "simulated": simulated}
            run.write_iteration(state, report, setup.env.vocabulary, labels, audit=_audit(state, setup.env))
            if llm.cache is not None:  # its bytes then depend only on its rows (resume, concurrency)
                llm.cache.canonicalize()
            started[0] = True
            now[0] = state.iteration
            if on_iteration is not None:
                on_iteration(state, report)

        state = learn(setup.tasks, setup.env, llm, setup.config, state, on_iteration=written, on_event=on_event,
                      workers=workers)
    except BaseException as e:
        unanswered = not started[0] and (llm.cache is None or len(llm.cache) == 0)
        llm.close()
        if unanswered:
            _abandon_start(run, e)
        raise
    llm.close()
    return state, setup


def _abandon_start(run: RunDirectory, e: BaseException) -> None:
    """A start that got no answer leaves no half-made run behind, so the same command can simply be
    retried, unless it was interrupted (Ctrl-C) after the oracle kept plans: then ``--resume``
    continues from them."""
    if not (isinstance(e, KeyboardInterrupt) and run.oracle_path.exists()):
        run.remove_if_unstarted(drop=(run.oracle_path.name,))


# ----------------------------------------------------------------------------- evaluation


@dataclass(frozen=True)
class TaskEvaluation:
    """One task of an evaluation: solved?, why not, the work spent (deterministic counts)."""

    task_id: str
    solved: bool
    failure: str
    work: Work
    attempts: int

    @property
    def non_reproducible(self) -> bool:
        return self.failure.startswith(NON_REPRODUCIBLE)

    def to_dict(self) -> dict:
        return {"task_id": self.task_id, "solved": self.solved, "failure": self.failure,
                "non_reproducible": self.non_reproducible, "attempts": self.attempts, "work": self.work.to_dict()}


@dataclass(frozen=True)
class EvaluationResult:
    benchmark: str
    n_tasks: int
    solved: tuple[str, ...]
    failures: tuple[tuple[str, str], ...]
    tasks: tuple[TaskEvaluation, ...] = ()
    budget: PlanningBudget = PlanningBudget()

    @property
    def rate(self) -> float:
        return len(self.solved) / self.n_tasks if self.n_tasks else 0.0

    @property
    def non_reproducible(self) -> tuple[str, ...]:
        """Tasks whose planner call hit the wall-clock safety net: neither solved nor unsolved."""
        return tuple(t.task_id for t in self.tasks if t.non_reproducible)

    @property
    def work(self) -> Work:
        return total_work(t.work for t in self.tasks)


def load_libraries(paths: Sequence[str | os.PathLike]) -> Library:
    """The union of the operators of several library files (PDDL domains or bare action lists).
    An operator whose name is already taken by a *different* definition is renamed ``name__fileN``."""
    from ada.pddl import parse_operators

    ops: dict[str, object] = {}
    for n, p in enumerate(paths):
        text = read_text(p, "library file")
        for op in parse_operators(text, source=str(p)):
            if op.name in ops and ops[op.name] != op:
                op = op.renamed(f"{op.name}__file{n}")
            ops.setdefault(op.name, op)
    return Library(tuple(ops.values()))


def merge_policies(policies: Sequence[Policy]) -> Policy | None:
    """One policy holding every trajectory of ``policies`` (success counts added)."""
    if not policies:
        return None
    out = policies[0]
    for p in policies[1:]:
        out = Policy(out.table, out.constants | p.constants)
        out = out.updated([PolicyRecord(k, t) for k in p.keys() for t in p.trajectories(k)], max_per_key=8)
    return out


def load_runs(paths: Sequence[str | os.PathLike]) -> tuple[Library, Policy | None]:
    """Libraries and learned low-level policies of run directories, merged."""
    libs = [Path(p) / "library.pddl" for p in paths]
    for f in libs:
        if not f.exists():
            raise DataNotFound(f"no library at {f}")
    policies = []
    for p in paths:
        st = RunDirectory(p).last_state()
        if st is not None:
            policies.append(st.policy)
    return load_libraries(libs), merge_policies(policies)


def runs_plan_around_given(paths: Sequence[str | os.PathLike]) -> bool:
    """The retry rule the runs' libraries were learned with (``AdaConfig.plan_around_given``): False
    when every run directory kept the authors' rule (the replays of their published runs), else
    True (the default). ``ada evaluate --run`` and the true-goals cells evaluate with it."""
    rules = {RunDirectory(p).ada_config().plan_around_given for p in paths}
    return rules != {False}


def evaluate_library(
    library: Library, benchmark: str, *, source: str = "reference", splits: Sequence[str] | None = None,
    check_station: bool = True, planner: str | None = None, data_root=None, limit: int | None = None,
    config: AdaConfig = AdaConfig(), on_task: Callable = lambda *a, **k: None,
    policy: Policy | None = None, distinct_parameters: bool | None = None, task_ids: Sequence[str] | None = None,
    seed: int = 0,
) -> EvaluationResult:
    """Solve every task with a fixed library (and, if given, a learned low-level policy) and the
    tasks' true goals: no LLM, no learning of operators. The low-level policy keeps being updated
    from task to task, as during learning. ``distinct_parameters`` True plans with injective
    parameter semantics (``ada.planning.distinct``: a learned recipe naming one object for two
    ingredients is then not applicable), False with plain PDDL's; None (default): the benchmark's
    (injective for Mini Minecraft and the built-in worlds; a user's world decides from its domain's
    own plans, ``ada.envs.pddl.learning.register_pddl_world``). ``task_ids``: only these tasks (in the benchmark's
    order; an unknown id is a ``ConfigError``). ``seed``: which generated task set (with
    ``source="generated"``; the reference lists have one). The planner's work budget is ``config.planning``;
    a task whose planner call hits the wall-clock safety net is reported as non-reproducible."""
    tasks = load_tasks(benchmark, source=source, data_root=data_root, splits=splits, seed=seed)
    tasks = select_tasks(tasks, task_ids, benchmark)
    tasks = tasks[:limit]
    chosen = {} if distinct_parameters is None else {"distinct_parameters": distinct_parameters}
    env = environment_for(benchmark, **chosen, **_env_kwargs(check_station, planner, data_root))
    env = replace(env, initial_library=Library(tuple(o for o in library if o.name in env.initial_library)))
    planner_ = env.planner(config.planning)
    policy = policy if policy is not None else initial_state(env).policy
    solved, failures, records = [], [], []
    for i, t in enumerate(tasks):
        result, policy, attempts = attempt_goal(t, t.problem.goal, library, env, planner_, policy, config)
        work = total_work(a.work for a in attempts)
        why = "" if result.success else f"{attempts[-1].failure}: {attempts[-1].message}"
        if result.success:
            solved.append(t.id)
        else:
            failures.append((t.id, why))
        records.append(TaskEvaluation(t.id, result.success, why, work, len(attempts)))
        on_task(i + 1, len(tasks), t.id, result.success)
    return EvaluationResult(benchmark, len(tasks), tuple(solved), tuple(failures), tuple(records), config.planning)
