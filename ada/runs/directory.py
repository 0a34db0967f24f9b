"""Run directories: what a learning run writes, and how a stopped run resumes.

Layout of ``RUN_DIR``::

    config.json              what was asked: benchmark, task source, LLM spec, seed, loop settings
    llm-cache.sqlite         every completion, keyed by content + sample index (resuming re-asks nothing)
    oracle-plans.json        PDDL worlds with the simulated model (a test double): the ground-truth
                             plans its answers come from, kept so a resume does not search again
    iterations/<i>/
        library.pddl         the library after iteration i, as a PDDL domain
        candidates.json      every proposed operator: definition, provenance, repairs, b, s, verdict
        tasks.json           per task: sketches, candidate goals, attempts, solved?
        summary.json         counts: solved, accepted/rejected by reason, LLM calls and tokens, work
        audit.json           the library and every candidate so far audited against the ground truth
                             (precision/recall, error kinds; ada.audit, no LLM, no planner)
        state.json           the learner state after iteration i (resume starts from the last one)
    library.pddl             the latest library
    summary.json             all iteration summaries, and the labels of the LLM source

Nothing time-dependent is written, so the same inputs, seed and cassettes give byte-identical
run directories (timings are printed, not stored). Writes go through a temporary file and a rename,
so a run stopped at any moment leaves complete files only.
"""

from __future__ import annotations

import os
from dataclasses import asdict
from pathlib import Path

from ada import __version__
from ada.core.domain import Domain, Library
from ada.core.problem import PlanStep
from ada.core.work import Work
from ada.errors import AdaError, ConfigError, DataNotFound, FileFormatError
from ada.io.files import read_json, read_model, read_text, validate, write_json, write_text
from ada.runs.schema import (
    RUN_FORMAT,
    CandidateRecord,
    RunConfigRecord,
    RunSummaryRecord,
    StateRecord,
    SummaryRecord,
    TaskRecordFile,
)
from ada.learner.config import AdaConfig
from ada.learner.state import Candidate, IterationReport, IterationSummary, LearnerState, SolvedTask
from ada.lowlevel.policy import Policy
from ada.pddl import parse_formula, parse_operator
from ada.core.domain import Vocabulary

CONFIG = "config.json"
CACHE = "llm-cache.sqlite"
AUDIT = "audit.json"
ORACLE = "oracle-plans.json"


_dump = write_json
_write_text = write_text


# ----------------------------------------------------------------------------- (de)serialisation


def candidate_to_json(c: Candidate) -> dict:
    return {
        "name": c.name, "base": c.base, "iteration": c.iteration, "status": c.status, "reason": c.reason,
        "b": c.b, "s": c.s, "repairs": list(c.repairs), "source": c.source,
        "pddl": None if c.operator is None else c.operator.to_pddl(indent=""),
    }


def candidate_from_json(d: dict | CandidateRecord) -> Candidate:
    r = d if isinstance(d, CandidateRecord) else CandidateRecord.model_validate(d)
    op = None if r.pddl is None else parse_operator(r.pddl)
    return Candidate(r.name, r.base, r.iteration, op, r.status, r.reason, r.b, r.s, tuple(r.repairs), r.source)


def summary_to_json(s: IterationSummary) -> dict:
    d = asdict(s)
    d["rejected_by_reason"] = dict(s.rejected_by_reason)
    d["goals_rejected_by_reason"] = dict(s.goals_rejected_by_reason)
    return d


def summary_from_json(d: dict) -> IterationSummary:
    d = dict(d)
    d["rejected_by_reason"] = tuple(sorted(d["rejected_by_reason"].items()))
    d["goals_rejected_by_reason"] = tuple(sorted(d["goals_rejected_by_reason"].items()))
    d["names_proposed"] = tuple(d["names_proposed"])
    d["accepted"] = tuple(d["accepted"])
    d["non_reproducible"] = tuple(d.get("non_reproducible", ()))
    d["work"] = Work.from_dict(d.get("work", {}))
    return IterationSummary(**d)


def state_to_json(st: LearnerState) -> dict:
    return {
        "iteration": st.iteration,
        "library": [o.to_pddl(indent="") for o in st.library],
        "candidates": [candidate_to_json(c) for c in st.candidates],
        "policy": st.policy.to_dict(),
        "solved": [
            {"task_id": s.task_id, "iteration": s.iteration, "language": s.language, "goal": s.goal.to_pddl(),
             "plan": [[p.action, *p.args] for p in s.plan]}
            for s in st.solved
        ],
        "history": [summary_to_json(h) for h in st.history],
    }


def state_from_json(d: dict | StateRecord, source: str = "state.json") -> LearnerState:
    """The learner state of a ``state.json`` (validated; a bad value names the file and field)."""
    r = d if isinstance(d, StateRecord) else validate(d, StateRecord, source, "learner state")

    def parsed(key: str, fn, text: str):
        try:
            return fn(text)
        except AdaError as e:
            raise FileFormatError(source, f"unreadable PDDL: {e}", key=key) from None

    try:
        policy = Policy.from_dict(r.policy)
    except (KeyError, TypeError, ValueError, AdaError) as e:
        raise FileFormatError(source, f"not a learned policy: {type(e).__name__}: {e}", key="policy") from None
    try:
        library = Library(tuple(parsed(f"library[{i}]", parse_operator, t) for i, t in enumerate(r.library)))
    except ValueError as e:  # duplicate operator names
        raise FileFormatError(source, str(e), key="library") from None
    return LearnerState(
        iteration=r.iteration,
        library=library,
        candidates=tuple(
            Candidate(c.name, c.base, c.iteration,
                      None if c.pddl is None else parsed(f"candidates[{i}].pddl", parse_operator, c.pddl),
                      c.status, c.reason, c.b, c.s, tuple(c.repairs), c.source)
            for i, c in enumerate(r.candidates)),
        policy=policy,
        solved=tuple(
            SolvedTask(s.task_id, s.iteration, s.language, parsed(f"solved[{i}].goal", parse_formula, s.goal),
                       tuple(PlanStep(p[0], tuple(p[1:])) for p in s.plan if p))
            for i, s in enumerate(r.solved)
        ),
        history=tuple(summary_from_json(h.model_dump()) for h in r.history),
    )


def task_record_to_json(r) -> dict:
    return {
        "task_id": r.task_id, "iteration": r.iteration, "solved": r.solved, "goals": list(r.goals),
        "goal_rejections": list(r.goal_rejections), "sketches": [list(s) for s in r.sketches],
        "attempts": [
            {"goal": a.goal, "success": a.success, "failure": a.failure, "message": a.message,
             "plan": list(a.plan), "failed_step": a.failed_step, "nodes_expanded": a.nodes_expanded,
             "excluded": list(a.excluded), "work": a.work.to_dict()}
            for a in r.attempts
        ],
        "non_reproducible": r.non_reproducible,
        "work": r.work.to_dict(),
    }


# ----------------------------------------------------------------------------- the directory


def _read_library(path: Path) -> str:
    """A run's ``library.pddl``, read as PDDL operators (a cut or damaged file is a
    ``FileFormatError`` naming it); its text."""
    from ada.errors import ParseError
    from ada.pddl import parse_operators

    text = read_text(path, "library")
    try:
        parse_operators(text, source=str(path))
    except ParseError as e:
        raise FileFormatError(path, f"not a readable operator library ({e})") from None
    return text


def read_audit(path: str | os.PathLike):
    """An iteration's ``audit.json`` as a ``LibraryAudit`` (a damaged file is a ``FileFormatError``
    naming it)."""
    from ada.audit.report import LibraryAudit

    data = read_json(path, "operator audit")
    try:
        return LibraryAudit.from_json(data)
    except (ConfigError, KeyError, TypeError, ValueError, AttributeError) as e:
        raise FileFormatError(path, f"not an operator audit ({e})") from None


def _cache_rows(path: Path) -> int:
    """Rows of an LLM cache, read only (-1 when it is not a readable cache: opening it says why)."""
    import sqlite3

    try:
        conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        try:
            return int(conn.execute("SELECT COUNT(*) FROM completions").fetchone()[0])
        finally:
            conn.close()
    except sqlite3.DatabaseError:
        return -1


class RunDirectory:
    """One learning run on disk (see the module docstring)."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)

    @property
    def cache_path(self) -> Path:
        return self.path / CACHE

    @property
    def oracle_path(self) -> Path:
        """Where the simulated model's oracle keeps the plans it had to search for (PDDL worlds)."""
        return self.path / ORACLE

    def exists(self) -> bool:
        return (self.path / CONFIG).exists()

    def create(self, config: dict, *, overwrite: bool = False) -> "RunDirectory":
        """Start a run here. Refused when the path already holds a run (resume it instead), is a file,
        or is a directory with anything in it: a run writes ``library.pddl``, ``summary.json`` and
        ``iterations/``, and would replace files of those names that are not its own."""
        if self.exists() and not overwrite:
            raise ConfigError(f"{self.path} already holds a run; use --resume {self.path} or another --out")
        if self.path.exists() and not self.path.is_dir():
            raise ConfigError(f"{self.path} is a file, not a directory: give --out a new or empty directory")
        if self.path.is_dir() and not overwrite:
            held = sorted(p.name for p in self.path.iterdir())
            if held:
                shown = ", ".join(held[:5]) + (f" and {len(held) - 5} more" if len(held) > 5 else "")
                raise ConfigError(f"{self.path} is not empty and holds no ada run ({shown}): a run there could "
                                  f"replace those files; give --out a new or empty directory")
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            # claim the directory: of two runs started into it at once, one gets config.json
            fd = os.open(self.path / CONFIG, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            raise ConfigError(f"{self.path}: another ada learn started a run here at the same moment; "
                              f"use --resume {self.path} or another --out") from None
        except OSError as e:
            raise ConfigError(f"cannot create the run directory {self.path}: {e.strerror or e}") from None
        os.close(fd)
        _dump(self.path / CONFIG, {**config, "ada_version": __version__})
        from ada.llm.cache import SqliteCache

        SqliteCache(self.cache_path).close()  # a run always has its cache (check_cache)
        return self

    def remove_if_unstarted(self, drop: tuple[str, ...] = ()) -> bool:
        """Delete a run directory that holds only what ``create`` and an empty cache wrote (a start
        that failed before any answer), and the files named in ``drop``; anything else is left alone.
        True if it was removed. A receipt journal (``llm-cache.sqlite.pending.jsonl``) holds answers
        received, so its run is kept."""
        if not self.path.is_dir():
            return False
        allowed = {CONFIG, CACHE, CACHE + "-journal", *drop}
        names = {p.name for p in self.path.iterdir()}
        if not names <= allowed:
            return False
        for n in names:
            (self.path / n).unlink()
        self.path.rmdir()
        return True

    def config(self) -> dict:
        """``config.json``, validated (a truncated or foreign file is a ``FileFormatError`` naming it)."""
        f = self.path / CONFIG
        if not f.exists():
            raise DataNotFound(f"no run at {self.path} (missing {CONFIG})")
        rec = read_model(f, RunConfigRecord, "run configuration")
        if rec.format != RUN_FORMAT:
            raise FileFormatError(f, f"run format {rec.format}, this ada reads format {RUN_FORMAT}", key="format")
        return {**rec.model_dump(), "setup": rec.setup.model_dump(exclude_unset=True)}  # the options as given

    def ada_config(self) -> AdaConfig:
        return AdaConfig.from_dict(self.config()["ada"], source=str(self.path / CONFIG))

    def check(self) -> None:
        """Validate every file of the run (config, each iteration's files, the top-level summary) —
        what ``--resume`` does before it continues, so a corrupt file stops it with the file's name
        before anything is overwritten."""
        cfg = self.path / CONFIG
        self.ada_config()
        root = self.path / "iterations"
        done = sorted(int(p.name) for p in root.iterdir() if p.name.isdigit()) if root.exists() else []
        last_library: tuple[Path, str] | None = None  # the last completed iteration's folder and library
        for i in done:
            d = self.iteration_dir(i)
            if not (d / "state.json").exists():
                continue  # an iteration that never completed: it is redone
            for name, model, what in (("candidates.json", list[CandidateRecord], "candidate list"),
                                      ("tasks.json", list[TaskRecordFile], "task records"),
                                      ("summary.json", SummaryRecord, "iteration summary")):
                read_model(d / name, model, what)
            state_from_json(read_json(d / "state.json", "learner state"), str(d / "state.json"))
            last_library = (d, _read_library(d / "library.pddl"))
            if (d / AUDIT).exists():
                read_audit(d / AUDIT)
        if last_library is not None:
            # written before the last state.json (write_iteration), so a completed iteration implies them
            d, text = last_library
            for name, what in (("library.pddl", "library"), ("summary.json", "run summary")):
                if not (self.path / name).exists():
                    raise FileFormatError(self.path / name, f"is missing, though iteration {d.name} completed "
                                                            f"(the {what} is written before its state.json)")
            if _read_library(self.path / "library.pddl") != text:
                raise FileFormatError(self.path / "library.pddl", f"differs from {d / 'library.pddl'}, the library "
                                                                  f"of the last completed iteration it is a copy of")
            read_model(self.path / "summary.json", RunSummaryRecord, "run summary")
        del cfg

    def check_cache(self) -> None:
        """Before a resume: the run's LLM cache must be there and hold answers if the run used any.
        ``create`` is followed at once by the cache's creation (a valid sqlite file is never empty),
        so a missing or 0-byte cache is damage, and an empty one beside completed iterations that
        used answers is too: resuming would ask every answer again, and a live model would be paid
        twice. Refused with what to do."""
        cache = self.cache_path
        used = 0
        root = self.path / "iterations"
        for d in sorted(root.iterdir()) if root.exists() else ():
            f = d / "summary.json"
            if d.name.isdigit() and (d / "state.json").exists() and f.exists():
                used += int(read_json(f, "iteration summary").get("llm_calls", 0) or 0)
        if not cache.exists() or cache.stat().st_size == 0:
            what = "is missing" if not cache.exists() else "is empty (0 bytes)"
        elif used and _cache_rows(cache) == 0:
            what = "holds no answer"
        else:
            return
        spent = f"; the run's completed iterations used {used:,} LLM answers" if used else ""
        raise FileFormatError(cache, f"{what}{spent}: resuming would ask every answer again (a live model is paid "
                                     f"twice); to ask them again on purpose, start a new run")

    def iteration_dir(self, i: int) -> Path:
        return self.path / "iterations" / str(i)

    def write_iteration(self, state: LearnerState, report: IterationReport, vocabulary: Vocabulary, labels: dict,
                        audit: dict | None = None) -> None:
        i = report.summary.iteration
        d = self.iteration_dir(i)
        library_text = Domain(vocabulary, state.library).to_pddl()
        _write_text(d / "library.pddl", library_text)
        _dump(d / "candidates.json", [candidate_to_json(c) for c in report.candidates])
        _dump(d / "tasks.json", [task_record_to_json(r) for r in report.tasks])
        _dump(d / "summary.json", summary_to_json(report.summary))
        if audit is not None:
            _dump(d / AUDIT, audit)
        _write_text(self.path / "library.pddl", library_text)
        _dump(self.path / "summary.json", {
            "llm": labels, "iterations": [summary_to_json(h) for h in state.history],
            "solved": len(state.solved), "library": list(state.library.names()),
            "non_reproducible": sorted({t for h in state.history for t in h.non_reproducible}),
        })
        # last: marks the iteration complete (a run killed before it redoes the iteration and rewrites
        # every file above, the top-level ones included)
        _dump(d / "state.json", state_to_json(state))

    def last_state(self) -> LearnerState | None:
        """The state after the last complete iteration, or None if no iteration completed."""
        root = self.path / "iterations"
        if not root.exists():
            return None
        done = sorted((int(p.name) for p in root.iterdir() if p.name.isdigit() and (p / "state.json").exists()))
        if not done:
            return None
        f = root / str(done[-1]) / "state.json"
        return state_from_json(read_json(f, "learner state"), str(f))
