"""What ``ada learn`` does between the command line and ``ada.runs.learning.learn_benchmark``: every
option checked before a file is written, a resumed run continued with its stored settings (an
option that contradicts them is an error naming both values), progress that reaches a log file as
well as a terminal, and one clear line (never a traceback) for everything that can go wrong.
"""

from __future__ import annotations

from collections import Counter
import sys
import threading
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from ada.errors import AdaError, ConfigError, FileFormatError, ReplayMiss

DEFAULTS = {"benchmark": "mining", "iterations": 2, "seed": 0, "source": "generated"}
"""What an option not given means for a new run (a resumed run uses its stored settings)."""

SOURCES = ("generated", "reference")


@dataclass(frozen=True)
class LearnRequest:
    """The options the user gave (``asked``: only those given) and where the run goes."""

    asked: dict[str, Any]
    out: Path | None = None
    resume: Path | None = None
    llm_concurrency: int | None = None
    llm_timeout: float | None = None
    record: Path | None = None
    workers: int | None = None  # planning processes (None: ada.io.workers.default_workers); not a result
    stdout_is_terminal: bool | None = field(default=None)


def run_dir_name(setup_kwargs: dict[str, Any], benchmark: str) -> Path:
    """``runs/BENCHMARK-LLM-SOURCE-sSEED`` — the LLM's kind and the task source both in the name, so
    a generated-task and a reference-task run never collide."""
    llm = setup_kwargs.get("llm") or "cassette"
    kind = llm.split(":")[0].split("?")[0]
    safe = benchmark.replace(":", "-").replace("/", "-")
    return Path("runs") / f"{safe}-{kind}-{setup_kwargs.get('source', 'generated')}-s{setup_kwargs.get('seed', 0)}"


CORE = ("llm", "source", "seed", "iterations", "check_station", "planner", "limit", "strict_replay", "data_root",
        "max_tokens")
"""The settings every run stores (None: the benchmark's default), in ``config.json``'s ``setup``."""


def new_run_setup(asked: dict[str, Any]) -> dict[str, Any]:
    """A new run's settings: every core setting (given or default), then the optional ones given."""
    kwargs: dict[str, Any] = {k: asked.get(k, DEFAULTS.get(k, False if k == "strict_replay" else None)) for k in CORE}
    if kwargs["llm"] == "published":
        kwargs["source"] = "reference"  # the authors' runs answer their own tasks
    kwargs.update({k: v for k, v in asked.items() if k not in CORE and k != "benchmark"})
    return kwargs


def check_options(asked: dict[str, Any]) -> None:
    """Everything that can be checked before a file is written (names, files, specs)."""
    from ada.envs.registry import benchmark as spec_of
    from ada.llm.spec import parse_spec
    from ada.planning.registry import make_planner

    if asked.get("domain") is None and any(asked.get(k) is not None for k in ("problems", "given", "language")):
        raise ConfigError("--problems, --given and --language go with --domain DOMAIN.pddl")
    if asked.get("domain") is None and asked.get("distinct_parameters") is not None:
        raise ConfigError("--distinct-parameters/--plain-parameters go with --domain DOMAIN.pddl (your own PDDL world)")
    if asked.get("domain") is not None:
        if asked.get("problems") is None:
            raise ConfigError("--domain needs --problems DIR_OR_GLOB (the problem files)")
        for key in ("domain", "language"):
            if asked.get(key) is not None and not Path(asked[key]).is_file():
                raise ConfigError(f"--{key}: file not found: {asked[key]}")
    elif "benchmark" in asked:
        spec_of(asked["benchmark"])  # unknown: a ConfigError listing the known ones
    if asked.get("source") is not None and asked["source"] not in SOURCES:
        raise ConfigError(f"--source must be one of {', '.join(SOURCES)}, got {asked['source']!r}")
    if asked.get("llm") is not None and asked["llm"] not in ("published",) and not asked["llm"].startswith("published-strict"):
        parse_spec(asked["llm"])
        if asked["llm"].startswith("cassette:"):
            path = Path(asked["llm"][len("cassette:"):].split("?", 1)[0])
            if not path.is_file():
                raise ConfigError(f"--llm cassette: file not found: {path}")
    if asked.get("planner") is not None:
        make_planner(asked["planner"])
    if asked.get("learning_execution") not in (None, "direct", "search"):
        raise ConfigError(f"--learning-execution must be direct or search, got {asked['learning_execution']!r}")
    if asked.get("max_tokens") is not None:
        from ada.learner.config import CompletionLimits

        CompletionLimits.from_spec(asked["max_tokens"])
    if asked.get("data_root") is not None and not Path(asked["data_root"]).is_dir():
        raise ConfigError(f"--data: not a folder: {asked['data_root']}")


def resumed_setup(stored: dict[str, Any], asked: dict[str, Any], run: Path) -> dict[str, Any]:
    """The stored settings, with ``iterations`` raised if asked; any other option that differs from
    the stored value is an error naming both (a resumed run is the run that was started)."""
    conflicts = []
    for k, v in asked.items():
        if k == "benchmark":
            continue
        old = stored.get(k)
        if k == "iterations" and old is not None and v >= old:
            continue
        if v != old:
            conflicts.append(f"--{k.replace('_', '-')} {v!r} (the run was started with {old!r})")
    if "max_tokens" not in stored:  # a run started before completions were bounded asked without limits
        stored = {**stored, "max_tokens": "none"}
    if conflicts:
        raise ConfigError(f"{run} is resumed with its stored settings ({run / 'config.json'}); these options "
                          f"contradict them: {'; '.join(conflicts)}. Start a new run with --out to change them.")
    return {**stored, **({"iterations": asked["iterations"]} if "iterations" in asked else {})}


class Progress:
    """Progress for a terminal (a rich bar) and, when output goes to a file or a pipe, one plain
    line per step and every tenth of a step's tasks — so a long run is never silent. While the LLM
    answers a batch (``LLM answers`` events: calls answered k/N, completion tokens), the bar shows
    k/N and tokens per second; plain output gets a line while a batch waits, so that no more than
    ``HEARTBEAT`` seconds pass without one (counted from the last line printed, whatever it was; a
    batch answered within a quarter of that, a replay or the simulated model, prints nothing). The
    clock here only paces what is printed."""

    HEARTBEAT = 10.0

    def __init__(self, console, terminal: bool):
        self.console = console
        self.terminal = terminal
        self._bar = None
        self._last: tuple = ()
        self._batch: dict | None = None  # the LLM batch being answered: iteration, done, total, tokens, start
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._beat: threading.Thread | None = None
        self._printed_at = time.monotonic()

    def __enter__(self) -> "Progress":
        if self.terminal:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress as Bar, TextColumn, TimeElapsedColumn

            self._bar = Bar(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                            TextColumn("{task.fields[info]}"), TimeElapsedColumn(), console=self.console,
                            transient=True)
            self._bar.__enter__()
            self._task = self._bar.add_task("starting", total=1, info="")
        else:
            self._beat = threading.Thread(target=self._heartbeat, name="ada-progress", daemon=True)
            self._beat.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        if self._beat is not None:
            self._beat.join(timeout=1.0)
        if self._bar is not None:
            self._bar.__exit__(*exc)

    def event(self, kind, iteration, done, total, **info) -> None:
        if kind == "LLM answers":
            self._llm(iteration, done, total, info.get("tokens", 0))
            return
        if "message" in info:  # a line of its own (e.g. the measured LLM concurrency)
            self.print(info["message"])
            return
        extra = f"solved {info['solved']}" if "solved" in info else info.get("name", "")
        if self._bar is not None:
            self._bar.update(self._task, description=f"iteration {iteration}: {kind}", completed=done, total=total,
                             info=extra)
            return
        step = max(1, total // 10)
        if done == total or done % step == 0:
            key = (iteration, kind, done)
            if key != self._last:
                self._last = key
                self.print(f"iteration {iteration}: {kind} {done}/{total}" + (f" ({extra})" if extra else ""))

    def _llm(self, iteration: int, done: int, total: int, tokens: int) -> None:
        now = time.monotonic()
        with self._lock:
            if done == 0 or self._batch is None:
                self._batch = {"iteration": iteration, "start": now, "printed": False}
            b = self._batch
            b.update(done=done, total=total, tokens=tokens)
            line = self._llm_line(b, now)
            finished = done >= total
            if finished:
                self._batch = None
        if self._bar is not None:
            self._bar.update(self._task, description=f"iteration {iteration}: LLM answers", completed=done,
                             total=total, info=self._llm_info(b, now))
        elif finished and b["printed"]:
            self.print(line)

    @staticmethod
    def _llm_info(b: dict, now: float) -> str:
        waited = now - b["start"]
        rate = f", {b['tokens'] / waited:.1f} tokens/s" if waited > 0 and b["tokens"] else ""
        return f"{b['tokens']:,} completion tokens{rate}"

    @classmethod
    def _llm_line(cls, b: dict, now: float) -> str:
        return (f"iteration {b['iteration']}: LLM {b['done']}/{b['total']} answers, {cls._llm_info(b, now)}, "
                f"{now - b['start']:.0f} s")

    def _heartbeat(self) -> None:
        tick = self.HEARTBEAT / 4  # the thread wakes every tick: a line is due a tick before the limit
        while not self._stop.wait(tick):
            now = time.monotonic()
            with self._lock:
                b = self._batch
                due = (b is not None and now - b["start"] >= tick
                       and now - self._printed_at >= self.HEARTBEAT - tick)
                if due:
                    b["printed"] = True
                    line = self._llm_line(b, now) + " (waiting)"
            if due:
                self.print(line)

    def print(self, text: str) -> None:
        self._printed_at = time.monotonic()
        (self._bar.console if self._bar is not None else self.console).print(text, highlight=False)


def iteration_line(s) -> str:
    rej = ", ".join(f"{k} {v}" for k, v in s.rejected_by_reason) or "none"
    return (f"iteration {s.iteration}: solved {s.solved_after}/{s.n_tasks} (+{s.solved_after - s.solved_before})"
            f" | operators accepted {len(s.accepted)}, rejected: {rej} | library {s.library_size}"
            f" | LLM calls {s.llm_calls}, tokens {s.prompt_tokens}+{s.completion_tokens}"
            f" | work: {s.work.evaluations:,} planner evaluations, {s.work.lowlevel_nodes:,} low-level nodes"
            + (f" | NON-REPRODUCIBLE: {len(s.non_reproducible)} task(s)" if s.non_reproducible else ""))


def damaged_file_hint(error: AdaError, run_dir: Path | None) -> str | None:
    """What to do when ``error`` says a file of the run directory is damaged (resuming as it is would
    fail the same way), or None for any other error or a file that is not the run directory's."""
    if run_dir is None or not isinstance(error, FileFormatError):
        return None
    try:
        rel = Path(error.path).resolve().relative_to(Path(run_dir).resolve())
    except ValueError:
        return None
    from ada.runs.directory import ORACLE

    if rel.parts == (ORACLE,):
        return (f"nothing was overwritten. {rel} is damaged: delete it, and ada learn --resume {run_dir} plans the "
                "simulated model's tasks with the ground truth again (the same plans; it only takes time)")
    if len(rel.parts) >= 3 and rel.parts[0] == "iterations" and rel.parts[1].isdigit():
        i = int(rel.parts[1])
        return (f"nothing was overwritten. {rel} is damaged: remove {Path(run_dir) / 'iterations' / str(i)} and "
                f"any later iteration directory, then ada learn --resume {run_dir} computes iteration {i} again "
                "from the kept LLM answers (asking none again)")
    return (f"nothing was overwritten. {rel} is damaged and the run cannot continue without it: restore it "
            f"(e.g. from a copy of {run_dir}), then ada learn --resume {run_dir}")


def _error_line(e: BaseException):
    """``error: MESSAGE``, the label red, the message verbatim (never read as markup)."""
    from rich.text import Text

    return Text.assemble(("error:", "red"), " ", str(e))


def run_learn(req: LearnRequest) -> int:
    """``ada learn``: 0 when the run finished, 2 for an error (one line), 130 when interrupted."""
    from rich.console import Console

    from ada.runs.learning import LLMOptions, learn_benchmark
    from ada.runs.directory import RunDirectory

    # user text (paths, benchmark names like pddl:satellite:, error messages with [brackets]) is
    # printed as it is: no markup, no emoji codes, no highlighting
    console = Console(soft_wrap=True, markup=False, emoji=False, highlight=False)
    terminal = console.is_terminal if req.stdout_is_terminal is None else req.stdout_is_terminal
    asked = dict(req.asked)
    run_dir = req.resume
    try:
        check_options(asked)
        options = LLMOptions(req.llm_concurrency, req.llm_timeout, str(req.record) if req.record else None)
        if req.resume is not None:
            if req.out is not None:
                raise ConfigError("give --resume RUN or --out DIR, not both")
            cfg = RunDirectory(req.resume).config()
            if asked.get("benchmark") not in (None, cfg["benchmark_asked"]):
                raise ConfigError(f"{req.resume} is a {cfg['benchmark_asked']} run, not {asked['benchmark']!r}")
            from ada.llm.spec import same_model_elsewhere

            stored_llm = cfg["setup"].get("llm")
            if stored_llm and asked.get("llm") and same_model_elsewhere(stored_llm, asked["llm"]):
                # the same model at another URL (a local server restarted on another port): reach it
                # there; the run keeps its stored spec, and its cache never held the URL
                options = replace(options, endpoint=asked.pop("llm"))
            kwargs = resumed_setup(cfg["setup"], asked, req.resume)
            benchmark = cfg["benchmark_asked"]
        else:
            benchmark = asked.pop("benchmark", DEFAULTS["benchmark"])
            kwargs = new_run_setup(asked)
            run_dir = req.out or run_dir_name(kwargs, benchmark if "domain" not in kwargs else
                                              f"pddl-{Path(kwargs['domain']).stem}")
            if RunDirectory(run_dir).exists():
                raise ConfigError(f"{run_dir} already holds a run; use --resume {run_dir} or another --out")
    except AdaError as e:
        console.print(_error_line(e))
        if hint := damaged_file_hint(e, run_dir):
            console.print(hint, highlight=False)
        return 2
    t0 = time.perf_counter()
    progress = Progress(console, terminal)
    try:
        with progress:
            def on_iteration(state, report):
                progress.print(iteration_line(report.summary))

            extra = {"iterations": asked["iterations"]} if "iterations" in asked else {}
            if req.resume is not None:
                state, setup = learn_benchmark(benchmark, req.resume, resume=True, on_event=progress.event,
                                               on_iteration=on_iteration, llm_options=options, workers=req.workers,
                                               **extra)
            else:
                state, setup = learn_benchmark(benchmark, run_dir, on_event=progress.event, on_iteration=on_iteration,
                                               llm_options=options, workers=req.workers, **kwargs)
    except KeyboardInterrupt:
        console.print(f"interrupted; every answer so far is kept. Continue with: ada learn --resume {run_dir}"
                      if RunDirectory(run_dir).exists() else "interrupted before the run started; nothing was written",
                      highlight=False)
        return 130
    except AdaError as e:
        console.print(_error_line(e))
        if isinstance(e, ReplayMiss) and asked.get("llm") is None and req.resume is None:
            console.print("hint: the project cassette records the default run of this benchmark (every task, the "
                          "default iterations and seed); other options ask other prompts. For such a run use "
                          "--llm simulated: the same test double, answering live.", highlight=False)
        if damaged := damaged_file_hint(e, run_dir):
            console.print(damaged, highlight=False)
        elif RunDirectory(run_dir).exists():
            console.print(f"the answers received so far are kept; continue with: ada learn --resume {run_dir}",
                          highlight=False)
        return 2
    console.print(f"LLM source: {setup.llm_label}", highlight=False)
    console.print(f"{setup.benchmark}: solved {len(state.solved)}/{len(setup.tasks)} training tasks in "
                  f"{state.iteration} iteration(s); library of {len(state.library)} operators -> {run_dir}/library.pddl "
                  f"({time.perf_counter() - t0:.1f}s)", highlight=False)
    for line in unsolved_lines(Path(run_dir), state.iteration - 1, set(state.solved_ids)):
        console.print(line, highlight=False)
    nonrep = sorted({t for h in state.history for t in h.non_reproducible})
    if nonrep:
        console.print(f"NON-REPRODUCIBLE: {len(nonrep)} task(s) had a planner call that hit the "
                      f"{setup.config.planning.safety_seconds:g} s wall-clock safety net; their records depend on this "
                      f"machine: {', '.join(nonrep[:20])}{' ...' if len(nonrep) > 20 else ''} "
                      f"(listed in {run_dir}/summary.json). Rerun with a larger --safety-seconds.", highlight=False)
    sys.stdout.flush()
    return 0


def unsolved_lines(run_dir: Path, iteration: int, solved: set[str], shown: int = 10) -> list[str]:
    """Why the training tasks left unsolved were not solved, from the last iteration's records (a
    task solved earlier is not tried again, so its last try is there): per task its candidate goals'
    rejections and its plans' failures, counted; then what may help when the planner's budget ran
    out. Nothing for a run that solved every task or completed no iteration."""
    f = run_dir / "iterations" / str(iteration) / "tasks.json"
    if iteration < 0 or not f.exists():
        return []
    from ada.io.files import read_model
    from ada.runs.schema import TaskRecordFile

    records = [r for r in read_model(f, list[TaskRecordFile], "task records") if r.task_id not in solved]
    if not records:
        return []
    lines = [f"unsolved: {len(records)} training task(s); the last try of each (in {f}):"]
    budget = False
    for r in records[:shown]:
        why = Counter(g.split(":", 1)[0] for g in r.goal_rejections)
        tries = Counter(_attempt_reason(a.failure, a.message) for a in r.attempts)
        budget = budget or any("budget" in k for k in tries)
        parts = ([f"{len(r.goals)} candidate goal(s)" if r.goals else "no candidate goal"]
                 + ([f"goals rejected: {', '.join(f'{k} ×{n}' for k, n in sorted(why.items()))}"] if why else [])
                 + ([f"plans: {', '.join(f'{k} ×{n}' for k, n in sorted(tries.items()))}"] if tries else []))
        lines.append(f"  {r.task_id}: " + "; ".join(parts))
    if len(records) > shown:
        lines.append(f"  ... and {len(records) - shown} more")
    if budget:
        lines.append("  the planner's work budget ran out on a candidate goal: a larger --max-evaluations (it counts "
                     "work, so the run stays reproducible) or --planner fd may solve it")
    return lines


def _attempt_reason(failure: str, message: str) -> str:
    """One attempt's failure, short: the planner's own status when it says one (budget-exhausted,
    unsolvable, timeout), else the failure kind."""
    for status in ("budget-exhausted", "unsolvable", "timeout", "grounding"):
        if status in message:
            return f"{failure} ({status})"
    return failure or "failed"


__all__ = ["DEFAULTS", "LearnRequest", "check_options", "resumed_setup", "run_dir_name", "run_learn"]
