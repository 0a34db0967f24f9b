"""What a cell produces: :class:`CellResult`, a JSON-ready record (no timings: the same inputs give
the same result; wall times are kept in the experiment directory's execution log)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Mapping, Sequence

from ada.llm.accounting import DEFAULT_PRICES, price_for
from ada.llm.types import Usage

REFERENCE_MODEL = "gpt-3.5-turbo-16k"
"""Token counts are priced at this model's 2023 list price (the model of the paper's runs)."""


@dataclass(frozen=True, slots=True)
class IterationPoint:
    """One iteration (Ada) or round (baselines) of a cell; for an evaluation-only cell, one point."""

    iteration: int
    solved: int
    """Tasks solved after this iteration (cumulative)."""
    library_size: int
    proposed: int = 0
    """Candidate operator definitions (Ada) / new skill definitions (Code Policy) this iteration."""
    accepted: int = 0
    rejected_by_reason: tuple[tuple[str, int], ...] = ()
    outputs_rejected_by_reason: tuple[tuple[str, int], ...] = ()
    """LLM outputs dropped before use (goals; subgoal sequences or programs for the baselines)."""
    llm_calls: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0

    @property
    def rejected(self) -> int:
        return sum(n for _, n in self.rejected_by_reason)

    def dollars(self, model: str = REFERENCE_MODEL) -> float:
        price = price_for(DEFAULT_PRICES, model)
        return 0.0 if price is None else price.cost(Usage(self.prompt_tokens, self.completion_tokens))

    def to_dict(self) -> dict:
        d = asdict(self)
        d["rejected_by_reason"] = dict(self.rejected_by_reason)
        d["outputs_rejected_by_reason"] = dict(self.outputs_rejected_by_reason)
        return d

    @staticmethod
    def from_dict(d: Mapping) -> "IterationPoint":
        d = dict(d)
        d["rejected_by_reason"] = tuple(sorted(d.get("rejected_by_reason", {}).items()))
        d["outputs_rejected_by_reason"] = tuple(sorted(d.get("outputs_rejected_by_reason", {}).items()))
        return IterationPoint(**d)


@dataclass(frozen=True, slots=True)
class CellResult:
    cell_id: str
    key: str
    cell: Mapping
    """The cell's settings (``CellSpec.to_dict()``)."""
    status: str
    """``ok`` | ``not-run`` (cannot be run here, with the reason) | ``error`` (with the message)."""
    system: str
    benchmark: str
    dataset: str
    seed: int
    llm_kind: str
    """``published`` | ``simulated`` | ``cassette`` | ``live`` | ``other`` | ``union`` (no LLM)."""
    llm_label: str
    """The backend's own description, e.g. ``published GPT-3.5 outputs (mining run, ...)``."""
    simulated: bool
    n_tasks: int = 0
    solved: int = 0
    solved_ids: tuple[str, ...] = ()
    curve: tuple[IterationPoint, ...] = ()
    library: tuple[str, ...] = ()
    """Operator (Ada) or skill (Code Policy) names at the end."""
    library_file: str | None = None
    """Relative to the experiment directory."""
    check_station: bool | None = None
    tokens_estimated: bool = False
    failures_by_reason: tuple[tuple[str, int], ...] = ()
    """Tasks unsolved at the end, by the failure of their last attempt."""
    reason: str = ""
    derived_from: tuple[str, ...] = ()
    notes: tuple[str, ...] = field(default=())
    non_reproducible: tuple[str, ...] = ()
    """Tasks whose outcome a wall-clock safety net decided (neither solved nor unsolved; reported)."""
    work: Mapping = field(default_factory=dict)
    """Work spent (``ada.core.work.Work.to_dict()``): planner evaluations, grounding, low-level nodes."""
    audit: Mapping = field(default_factory=dict)
    """The learned library against the ground truth (``ada.audit.section.cell_figures``: learned,
    exact, micro precision and recall); empty for systems that learn no operators."""

    @property
    def percent(self) -> float:
        return 100.0 * self.solved / self.n_tasks if self.n_tasks else 0.0

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def prompt_tokens(self) -> int:
        return sum(p.prompt_tokens for p in self.curve)

    @property
    def completion_tokens(self) -> int:
        return sum(p.completion_tokens for p in self.curve)

    @property
    def llm_calls(self) -> int:
        return sum(p.llm_calls for p in self.curve)

    @property
    def accepted(self) -> int:
        return sum(p.accepted for p in self.curve)

    def rejected_by_reason(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for p in self.curve:
            for k, n in p.rejected_by_reason:
                out[k] = out.get(k, 0) + n
        return dict(sorted(out.items()))

    def dollars(self, model: str = REFERENCE_MODEL) -> float:
        return sum(p.dollars(model) for p in self.curve)

    def to_dict(self) -> dict:
        return {
            "cell_id": self.cell_id, "key": self.key, "cell": dict(self.cell), "status": self.status,
            "system": self.system, "benchmark": self.benchmark, "dataset": self.dataset, "seed": self.seed,
            "llm_kind": self.llm_kind, "llm_label": self.llm_label, "simulated": self.simulated,
            "n_tasks": self.n_tasks, "solved": self.solved, "solved_ids": list(self.solved_ids),
            "curve": [p.to_dict() for p in self.curve], "library": list(self.library),
            "library_file": self.library_file, "check_station": self.check_station,
            "tokens_estimated": self.tokens_estimated, "failures_by_reason": dict(self.failures_by_reason),
            "reason": self.reason, "derived_from": list(self.derived_from), "notes": list(self.notes),
            "non_reproducible": list(self.non_reproducible), "work": dict(self.work), "audit": dict(self.audit),
        }

    @staticmethod
    def from_dict(d: Mapping) -> "CellResult":
        return CellResult(
            d["cell_id"], d["key"], d["cell"], d["status"], d["system"], d["benchmark"], d["dataset"], d["seed"],
            d["llm_kind"], d["llm_label"], d["simulated"], d.get("n_tasks", 0), d.get("solved", 0),
            tuple(d.get("solved_ids", ())), tuple(IterationPoint.from_dict(p) for p in d.get("curve", ())),
            tuple(d.get("library", ())), d.get("library_file"), d.get("check_station"),
            d.get("tokens_estimated", False), tuple(sorted(d.get("failures_by_reason", {}).items())),
            d.get("reason", ""), tuple(d.get("derived_from", ())), tuple(d.get("notes", ())),
            tuple(d.get("non_reproducible", ())), dict(d.get("work", {})), dict(d.get("audit") or {}),
        )


def point_from_summary(s) -> IterationPoint:
    """An :class:`IterationPoint` from an ``ada.learner.loop.IterationSummary`` (Ada's or a baseline's)."""
    return IterationPoint(
        iteration=s.iteration, solved=s.solved_after, library_size=s.library_size, proposed=s.n_candidates,
        accepted=len(s.accepted), rejected_by_reason=tuple(sorted(s.rejected_by_reason)),
        outputs_rejected_by_reason=tuple(sorted(s.goals_rejected_by_reason)), llm_calls=s.llm_calls,
        prompt_tokens=s.prompt_tokens, completion_tokens=s.completion_tokens,
    )


def summed(counts: Sequence[tuple[tuple[str, int], ...]]) -> tuple[tuple[str, int], ...]:
    out: dict[str, int] = {}
    for c in counts:
        for k, n in c:
            out[k] = out.get(k, 0) + n
    return tuple(sorted(out.items()))


__all__ = ["CellResult", "IterationPoint", "REFERENCE_MODEL", "point_from_summary", "summed"]
