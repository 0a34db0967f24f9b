"""The audit's entry points: one operator, a library with its candidates, a learner state, a run.

All of it is cheap — no LLM, no planner: normalisation, alignment and the literal diff. ``ada learn``
can call :func:`audit_state` at the end of every iteration (``write_iteration_audit`` writes
``iterations/<i>/audit.json``); the semantic checks on benchmark tasks, which do cost planner calls,
are separate (``ada.audit.predictive``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

from ada.audit.align import DEFAULT_MAX_NODES, learned_base, match_normal, truth_index
from ada.audit.metrics import OperatorScores, Score
from ada.audit.normal import SECTIONS, normalize
from ada.audit.report import LibraryAudit, OperatorAudit
from ada.audit.taxonomy import classify, no_counterpart, repair_errors
from ada.audit.truth import Truth, family_of, resolve, truth_for_environment
from ada.core import Library, Operator, Vocabulary
from ada.errors import ConfigError, DataNotFound

AUDIT_FILE = "audit.json"


@dataclass(frozen=True, slots=True)
class AuditConfig:
    """``type_predicates``: predicate names read as static type facts besides the declared type
    names (``ada.audit.normal``); ``injective``: planning reads parameters as different objects
    (then a missing explicit inequality is not an error); ``max_nodes``: alignment search limit."""

    type_predicates: tuple[str, ...] = ()
    injective: bool = True
    max_nodes: int = DEFAULT_MAX_NODES


def audit_operator(
    op: Operator, truth: Library, vocabulary: Vocabulary, *, status: str = "definition", name: str | None = None,
    base: str | None = None, iteration: int | None = None, reason: str = "", repairs: Iterable[str] = (),
    source: str = "", config: AuditConfig = AuditConfig(),
) -> OperatorAudit:
    """Align ``op`` with the operator of ``truth`` it stands for and read the diff as errors.

    ``repairs``: the notes repair recorded for it (``str`` of ``ada.learner.repair.Drop``/``Fix``), read for
    errors repair already removed (an invented predicate, a retyped parameter)."""
    index = truth_index(truth, vocabulary, tuple(sorted(config.type_predicates)))
    learned = normalize(op, vocabulary, type_predicates=config.type_predicates)
    match = match_normal(learned, index, max_nodes=config.max_nodes)
    repaired = repair_errors(repairs, vocabulary, config.type_predicates)
    name = name if name is not None else op.name
    base = base if base is not None else learned_base(name)
    if match.truth is None or match.alignment is None:
        # nothing it claims is true of a counterpart: every item counts as unmatched
        scores = OperatorScores(*(Score(0, len(learned.section(s)), 0) for s in SECTIONS))
        return OperatorAudit(name, base, status, None, "none", (), scores, (no_counterpart(name),) + repaired,
                             iteration, reason, True, source)
    t = index.get(match.truth)
    assert t is not None
    errors = classify(learned, t, match.alignment.as_dict(), vocabulary, injective=config.injective)
    return OperatorAudit(name, base, status, match.truth, match.basis, match.alignment.mapping, match.scores,
                         errors + repaired, iteration, reason, match.alignment.exhaustive, source)


def audit_library(
    library: Library | Sequence[Operator], truth: Truth, *, given: Iterable[str] = (), candidates=(),
    subject: str = "", benchmark: str | None = None, iteration: int | None = None,
    config: AuditConfig | None = None, notes: Sequence[str] = (),
) -> LibraryAudit:
    """Audit a library and its candidates. The ``given`` operators (those the learner started with)
    are audited with status ``given`` and left out of the library's figures.

    ``candidates``: ``ada.learner.loop.Candidate`` values (accepted and rejected; those without an operator
    are listed as unaudited with their reason)."""
    cfg = config if config is not None else AuditConfig(injective=truth.injective)
    given = tuple(given)
    given_set = set(given)
    cands = tuple(candidates)
    by_name = {c.name: c for c in cands}
    lib_audits = []
    for op in library:
        c = by_name.get(op.name)
        lib_audits.append(audit_operator(
            op, truth.library, truth.vocabulary, status="given" if op.name in given_set else "library",
            iteration=None if c is None else c.iteration,
            base=None if c is None else c.base, reason="" if c is None else c.reason,
            repairs=() if c is None else c.repairs, config=cfg))
    cand_audits = []
    unaudited = []
    for c in cands:
        if c.operator is None:
            unaudited.append((c.name, c.reason))
            continue
        cand_audits.append(audit_operator(
            c.operator, truth.library, truth.vocabulary, status=c.status, name=c.name, base=c.base,
            iteration=c.iteration, reason=c.reason, repairs=c.repairs, config=cfg))
    present = [o.name for o in library]
    return LibraryAudit(
        subject=subject, against=truth.label, family=truth.family, truth_operators=truth.library.names(),
        library=tuple(lib_audits), candidates=tuple(cand_audits),
        given=tuple(n for n in given if n in present), unaudited=tuple(unaudited), benchmark=benchmark,
        iteration=iteration, notes=tuple(notes),
    )


def audit_state(state, env, *, against: Truth | Library | None = None, subject: str = "",
                config: AuditConfig | None = None) -> LibraryAudit:
    """The audit of a ``LearnerState`` in ``env``: its library (the operators ``env`` started with
    named as given) and all its candidates so far. Cheap: no LLM, no planner.

    ``against``: a :class:`~ada.audit.truth.Truth`, a bare ``Library`` (read over the environment's
    vocabulary), or None for the environment's ground truth (``ada.audit.truth``)."""
    truth = _as_truth(against, env)
    bench = env.name.split(":", 1)[1] if ":" in env.name else env.name
    return audit_library(state.library, truth, given=env.initial_library.names(), candidates=state.candidates,
                         subject=subject, benchmark=bench, iteration=state.iteration - 1, config=config)


def _as_truth(against, env) -> Truth:
    if against is None:
        return truth_for_environment(env)
    if isinstance(against, Truth):
        return against
    if isinstance(against, Library):
        return Truth(against, env.vocabulary, "given library", family_of(env.name), family_of(env.name) == "minecraft")
    raise ConfigError(f"cannot audit against {type(against).__name__}")


# --------------------------------------------------------------------------- run directories


def run_environment(run_dir: str | os.PathLike, *, benchmark: str | None = None):
    """The ``LearningEnvironment`` a run directory was learned in (its config), and the benchmark."""
    from ada.envs.registry import environment_for
    from ada.runs.directory import RunDirectory

    cfg = RunDirectory(run_dir).config()
    bench = benchmark or cfg.get("benchmark") or cfg.get("benchmark_asked")
    kwargs = {}
    if family_of(bench) == "minecraft" and cfg.get("check_station") is not None:
        kwargs["check_station"] = bool(cfg["check_station"])
    return environment_for(bench, **kwargs), bench


def completed_iterations(run_dir: str | os.PathLike) -> tuple[int, ...]:
    root = Path(run_dir) / "iterations"
    if not root.exists():
        return ()
    return tuple(sorted(int(p.name) for p in root.iterdir() if p.name.isdigit() and (p / "state.json").exists()))


def load_iteration_state(run_dir: str | os.PathLike, iteration: int):
    from ada.runs.directory import state_from_json

    f = Path(run_dir) / "iterations" / str(iteration) / "state.json"
    if not f.exists():
        raise DataNotFound(f"no completed iteration {iteration} in {run_dir} (missing {f})")
    from ada.io.files import read_json

    return state_from_json(read_json(f, "learner state"), str(f))


def audit_run(run_dir: str | os.PathLike, *, iteration: int | None = None, against: str | None = None,
              benchmark: str | None = None, config: AuditConfig | None = None) -> LibraryAudit:
    """The audit of a run directory after ``iteration`` (default: the last completed one)."""
    env, bench = run_environment(run_dir, benchmark=benchmark)
    done = completed_iterations(run_dir)
    if not done:
        raise DataNotFound(f"no completed iteration in {run_dir}")
    it = done[-1] if iteration is None else iteration
    state = load_iteration_state(run_dir, it)
    truth = resolve(against, bench, env.vocabulary) if against else truth_for_environment(env)
    return audit_state(state, env, against=truth, subject=str(run_dir), config=config)


def audit_run_iterations(run_dir: str | os.PathLike, *, against: str | None = None, benchmark: str | None = None,
                         config: AuditConfig | None = None) -> tuple[LibraryAudit, ...]:
    """One audit per completed iteration (the state after it)."""
    env, bench = run_environment(run_dir, benchmark=benchmark)
    truth = resolve(against, bench, env.vocabulary) if against else truth_for_environment(env)
    return tuple(audit_state(load_iteration_state(run_dir, i), env, against=truth, subject=str(run_dir), config=config)
                 for i in completed_iterations(run_dir))


def _dump(path: Path, data) -> None:
    from ada.io.files import write_json

    write_json(path, data)  # the run files' own deterministic JSON, written atomically


def write_iteration_audit(run_dir: str | os.PathLike, state, env, *, against: Truth | Library | None = None) -> Path:
    """Write ``iterations/<i>/audit.json`` for the state after iteration ``i = state.iteration - 1``
    (atomically, as ``ada.runs.directory`` writes). Returns the path. The record names no path (``subject``
    is empty), so equal runs written to different directories stay byte-identical."""
    audit = audit_state(state, env, against=against)
    path = Path(run_dir) / "iterations" / str(state.iteration - 1) / AUDIT_FILE
    _dump(path, audit.to_json())
    return path


def write_run_audits(run_dir: str | os.PathLike, *, against: str | None = None) -> tuple[Path, ...]:
    """(Re)write ``audit.json`` for every completed iteration of a run directory."""
    env, bench = run_environment(run_dir)
    truth = resolve(against, bench, env.vocabulary) if against else truth_for_environment(env)
    out = []
    for i in completed_iterations(run_dir):
        out.append(write_iteration_audit(run_dir, load_iteration_state(run_dir, i), env, against=truth))
    return tuple(out)


def read_iteration_audits(run_dir: str | os.PathLike) -> tuple[LibraryAudit, ...]:
    """The ``audit.json`` of every completed iteration, computed from ``state.json`` where absent."""
    out = []
    env = None
    for i in completed_iterations(run_dir):
        f = Path(run_dir) / "iterations" / str(i) / AUDIT_FILE
        if f.exists():
            from ada.runs.directory import read_audit

            out.append(read_audit(f))
            continue
        if env is None:
            env, _ = run_environment(run_dir)
        out.append(audit_state(load_iteration_state(run_dir, i), env, subject=str(run_dir)))
    return tuple(out)
