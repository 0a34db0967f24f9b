"""The audit's typed results: per operator, summaries over operators, per library — and their JSON.

Everything here is a frozen value; summaries are computed from the operator audits (never stored
separately), so ``LibraryAudit.from_json(a.to_json()) == a``. JSON holds no time or machine
information: the audit of a run directory is the same bytes on every machine.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Sequence

from ada.audit.labels import label
from ada.audit.metrics import MacroScores, OperatorScores, macro, micro
from ada.audit.taxonomy import KINDS, OperatorError, kind_order

SCHEMA = "ada.audit/1"

STATUSES = ("library", "given", "accepted", "rejected", "proposed", "definition")
"""``library``: an operator of the audited library; ``given``: one the learner started with (not
scored as learned); ``accepted``/``rejected``/``proposed``: a candidate and the loop's verdict;
``definition``: one definition read outside a run (a published completion)."""


@dataclass(frozen=True, slots=True)
class OperatorAudit:
    """One learned operator against its ground-truth counterpart (``truth=None``: it has none)."""

    name: str
    base: str
    status: str
    truth: str | None
    basis: str
    mapping: tuple[tuple[str, str], ...]
    scores: OperatorScores
    errors: tuple[OperatorError, ...] = ()
    iteration: int | None = None
    reason: str = ""
    exhaustive: bool = True
    source: str = ""
    """Where the definition came from (a published file and sample, a run's candidate)."""

    @property
    def aligned(self) -> bool:
        return self.truth is not None

    @property
    def exact(self) -> bool:
        """The audited operator equals its counterpart up to renaming (repaired errors allowed)."""
        return self.aligned and self.scores.perfect and not any(not e.repaired for e in self.errors)

    @property
    def as_written(self) -> bool:
        """Exact, and repair had nothing to remove either."""
        return self.exact and not self.errors

    @property
    def verdict(self) -> str:
        """The loop's verdict category (``accepted``, ``failing``, ``unused``, ``repair``...)."""
        return self.reason.split(":", 1)[0].strip() if self.reason else self.status

    def kinds(self, *, repaired: bool | None = False) -> tuple[str, ...]:
        """Distinct error kinds (default: those the audited operator still has)."""
        return tuple(dict.fromkeys(e.kind for e in self.errors if repaired is None or e.repaired == repaired))

    def to_json(self) -> dict:
        return {
            "name": self.name, "base": self.base, "status": self.status, "iteration": self.iteration,
            "reason": self.reason, "source": self.source, "truth": self.truth, "basis": self.basis,
            "mapping": [list(p) for p in self.mapping], "scores": self.scores.to_json(),
            "errors": [e.to_json() for e in self.errors], "exact": self.exact, "as_written": self.as_written,
            "exhaustive": self.exhaustive,
        }

    @staticmethod
    def from_json(d: Mapping) -> "OperatorAudit":
        return OperatorAudit(
            d["name"], d["base"], d["status"], d["truth"], d["basis"], tuple(tuple(p) for p in d["mapping"]),
            OperatorScores.from_json(d["scores"]), tuple(OperatorError.from_json(e) for e in d["errors"]),
            d.get("iteration"), d.get("reason", ""), bool(d.get("exhaustive", True)), d.get("source", ""),
        )


@dataclass(frozen=True, slots=True)
class KindCount:
    """How often one error kind occurs: operators with it (not repaired), occurrences, and operators
    where repair had removed it."""

    kind: str
    operators: int
    occurrences: int
    repaired: int

    def to_json(self) -> dict:
        return {"kind": self.kind, "operators": self.operators, "occurrences": self.occurrences,
                "repaired": self.repaired}


@dataclass(frozen=True, slots=True)
class Summary:
    """Figures over a set of operator audits. Precision and recall (micro and macro) are over the
    *aligned* operators; ``n - n_aligned`` operators have no counterpart."""

    n: int
    n_aligned: int
    n_exact: int
    n_as_written: int
    micro: OperatorScores
    macro: MacroScores
    errors: tuple[KindCount, ...]
    covered: tuple[str, ...]
    """Ground-truth operators some audited operator is aligned with."""

    def count(self, kind: str) -> int:
        return next((c.operators for c in self.errors if c.kind == kind), 0)

    def to_json(self) -> dict:
        return {"n": self.n, "n_aligned": self.n_aligned, "n_exact": self.n_exact, "n_as_written": self.n_as_written,
                "micro": self.micro.to_json(), "micro_all": self.micro.overall.to_json(), "macro": self.macro.to_json(),
                "errors": [c.to_json() for c in self.errors], "covered": list(self.covered)}


def summarize(audits: Iterable[OperatorAudit]) -> Summary:
    """Counts, micro/macro precision and recall, and errors by kind over ``audits``."""
    audits = list(audits)
    aligned = [a for a in audits if a.aligned]
    ops: Counter = Counter()
    occ: Counter = Counter()
    rep: Counter = Counter()
    for a in audits:
        for kind in a.kinds(repaired=False):
            ops[kind] += 1
        for kind in a.kinds(repaired=True):
            rep[kind] += 1
        for e in a.errors:
            if not e.repaired:
                occ[e.kind] += 1
    kinds = sorted(set(ops) | set(rep), key=kind_order)
    return Summary(
        n=len(audits), n_aligned=len(aligned), n_exact=sum(a.exact for a in audits),
        n_as_written=sum(a.as_written for a in audits),
        micro=micro(a.scores for a in aligned), macro=macro([a.scores for a in aligned]),
        errors=tuple(KindCount(k, ops[k], occ[k], rep[k]) for k in kinds),
        covered=tuple(sorted({a.truth for a in aligned if a.truth is not None})),
    )


VERDICTS = ("accepted", "failing", "unused")
"""The loop's verdicts on candidates that reached scoring (``ada.learner.acceptance``)."""


@dataclass(frozen=True, slots=True)
class TruthComparison:
    """The candidates standing for one ground-truth operator, by the loop's verdict: did scoring
    keep the better definitions? (F1 pooled over preconditions and effects; ``unused`` candidates
    were never tried, so scoring did not judge them.)"""

    truth: str
    accepted: tuple[str, ...]
    failing: tuple[str, ...]
    unused: tuple[str, ...]
    best_accepted_f1: float | None
    best_failing_f1: float | None
    exact_accepted: bool
    exact_failing: bool
    exact_unused: bool

    @property
    def kept_better(self) -> bool | None:
        """True if an accepted candidate is at least as good as every failing one; None if there is
        no accepted or no failing candidate."""
        if self.best_accepted_f1 is None or self.best_failing_f1 is None:
            return None
        return self.best_accepted_f1 >= self.best_failing_f1

    def to_json(self) -> dict:
        return {"truth": self.truth, "accepted": list(self.accepted), "failing": list(self.failing),
                "unused": list(self.unused), "best_accepted_f1": self.best_accepted_f1,
                "best_failing_f1": self.best_failing_f1, "exact_accepted": self.exact_accepted,
                "exact_failing": self.exact_failing, "exact_unused": self.exact_unused,
                "kept_better": self.kept_better}


def compare_by_truth(candidates: Sequence[OperatorAudit], order: Sequence[str] = ()) -> tuple[TruthComparison, ...]:
    """Per ground-truth operator, its accepted candidates against its failing and unused ones."""
    by: dict[str, list[OperatorAudit]] = {}
    for c in candidates:
        if c.truth is not None:
            by.setdefault(c.truth, []).append(c)
    keys = [t for t in order if t in by] + sorted(t for t in by if t not in order)
    out = []
    for t in keys:
        groups = {v: [c for c in by[t] if c.verdict == v] for v in VERDICTS}
        f1 = lambda cs: round(max(c.scores.overall.f1 for c in cs), 6) if cs else None  # noqa: E731
        out.append(TruthComparison(
            t, *(tuple(c.name for c in groups[v]) for v in VERDICTS), f1(groups["accepted"]), f1(groups["failing"]),
            *(any(c.exact for c in groups[v]) for v in VERDICTS)))
    return tuple(out)


@dataclass(frozen=True, slots=True)
class LibraryAudit:
    """The audit of a learned library and of the candidates it was chosen from.

    ``library``: every operator of the library (those the learner started with have status
    ``given`` and are left out of ``library_summary``); ``candidates``: every proposed definition that has an operator (accepted and
    rejected alike); ``unaudited``: proposals without one (repair or parsing rejected them), with
    the reason; ``semantic``: the optional checks on benchmark tasks (``ada.audit.predictive``);
    ``iteration``: the run's last completed iteration (-1: before the first; None: not a run)."""

    subject: str
    against: str
    family: str
    truth_operators: tuple[str, ...]
    library: tuple[OperatorAudit, ...] = ()
    candidates: tuple[OperatorAudit, ...] = ()
    given: tuple[str, ...] = ()
    unaudited: tuple[tuple[str, str], ...] = ()
    benchmark: str | None = None
    iteration: int | None = None
    semantic: object | None = None
    notes: tuple[str, ...] = field(default=())

    @property
    def learned(self) -> tuple[OperatorAudit, ...]:
        """The library's learned operators (not the given ones)."""
        return tuple(a for a in self.library if a.status != "given")

    @property
    def library_summary(self) -> Summary:
        """Figures over the learned operators of the library (given ones left out)."""
        return summarize(self.learned)

    @property
    def candidate_summary(self) -> Summary:
        return summarize(self.candidates)

    def by_verdict(self) -> tuple[tuple[str, Summary], ...]:
        """Candidate figures per verdict (accepted, failing, unused, other)."""
        groups: dict[str, list[OperatorAudit]] = {}
        for c in self.candidates:
            v = c.verdict if c.verdict in VERDICTS else "other"
            groups.setdefault(v, []).append(c)
        return tuple((v, summarize(groups[v])) for v in (*VERDICTS, "other") if v in groups)

    def by_truth(self) -> tuple[TruthComparison, ...]:
        return compare_by_truth(self.candidates, self.truth_operators)

    @property
    def uncovered(self) -> tuple[str, ...]:
        """Ground-truth operators neither given nor stood for by a library operator."""
        covered = set(self.library_summary.covered) | set(self.given)
        return tuple(t for t in self.truth_operators if t not in covered)

    @property
    def missed(self) -> tuple[str, ...]:
        """Ground-truth operators some candidate stands for but no library operator (nor a given one):
        what the loop tried to learn and did not keep."""
        tried = set(self.candidate_summary.covered)
        return tuple(t for t in self.uncovered if t in tried)

    def label(self, kind: str) -> str:
        return label(kind, self.family)

    def to_json(self) -> dict:
        from ada.audit.predictive import SemanticAudit

        out = {
            "schema": SCHEMA, "subject": self.subject, "against": self.against, "family": self.family,
            "benchmark": self.benchmark, "iteration": self.iteration, "truth_operators": list(self.truth_operators),
            "given": list(self.given), "notes": list(self.notes),
            "labels": {k: label(k, self.family) for k in KINDS},
            "library_summary": self.library_summary.to_json(),
            "candidate_summary": self.candidate_summary.to_json(),
            "candidates_by_verdict": {v: s.to_json() for v, s in self.by_verdict()},
            "by_truth": [n.to_json() for n in self.by_truth()],
            "uncovered": list(self.uncovered), "missed": list(self.missed),
            "library": [a.to_json() for a in self.library],
            "candidates": [a.to_json() for a in self.candidates],
            "unaudited": [list(u) for u in self.unaudited],
            "semantic": self.semantic.to_json() if isinstance(self.semantic, SemanticAudit) else None,
        }
        return out

    @staticmethod
    def from_json(d: Mapping) -> "LibraryAudit":
        from ada.audit.predictive import SemanticAudit

        if d.get("schema") != SCHEMA:
            from ada.errors import ConfigError

            raise ConfigError(f"not an audit ({SCHEMA}) record: schema {d.get('schema')!r}")
        return LibraryAudit(
            d["subject"], d["against"], d["family"], tuple(d["truth_operators"]),
            tuple(OperatorAudit.from_json(a) for a in d["library"]),
            tuple(OperatorAudit.from_json(a) for a in d["candidates"]),
            tuple(d["given"]), tuple(tuple(u) for u in d["unaudited"]), d.get("benchmark"), d.get("iteration"),
            SemanticAudit.from_json(d["semantic"]) if d.get("semantic") else None, tuple(d.get("notes", ())),
        )


__all__ = ["KindCount", "LibraryAudit", "OperatorAudit", "SCHEMA", "STATUSES", "Summary", "TruthComparison",
           "compare_by_truth", "summarize"]
