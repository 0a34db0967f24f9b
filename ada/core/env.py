"""What every environment offers the planners and the learning loop.

An environment is a low-level simulator over hashable states with primitive actions, the abstraction
Φ (state -> atoms over the domain vocabulary) and a hidden goal check. Invalid actions are results,
not exceptions: ``step`` returns ``StepOutcome(ok=False, reason=...)`` and the state unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Generic, Hashable, Mapping, Protocol, Sequence, TypeVar

from ada.core.formula import Atom, Formula
from ada.core.problem import PlanStep, Problem

S = TypeVar("S", bound=Hashable)


@dataclass(frozen=True, slots=True)
class StepOutcome(Generic[S]):
    ok: bool
    state: S
    reason: str = ""


class Simulator(Protocol[S]):
    """A deterministic low-level simulator. All methods are pure."""

    def initial_state(self) -> S: ...

    def actions(self, state: S) -> Sequence[PlanStep]:
        """Candidate primitive actions in ``state``, in a deterministic order."""

    def step(self, state: S, action: PlanStep) -> StepOutcome[S]:
        """Apply one primitive action; invalid actions give ok=False and the same state."""

    def abstract(self, state: S) -> frozenset[Atom]:
        """Φ: the atoms over the domain vocabulary that hold in ``state``."""

    def objects(self, state: S) -> Mapping[str, str]:
        """Object name -> type for quantifier evaluation."""


@dataclass(frozen=True, slots=True)
class Task:
    """One benchmark task. The agent sees ``language`` and the initial state; ``problem.goal`` is hidden."""

    id: str
    language: str
    problem: Problem
    split: str = "train"
    benchmark: str = ""
    metadata: tuple[tuple[str, str], ...] = field(default=())

    @property
    def hidden_goal(self) -> Formula:
        return self.problem.goal
