"""What the simulated model knows: an environment's ground truth, behind a small protocol.

An environment package implements :class:`GroundTruthOracle` (or fills a :class:`DictOracle`); the
simulated model then answers goal, decomposition and operator requests from it, corrupted at the
configured :class:`~ada.llm.simulated.rates.ErrorRates`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Protocol, Sequence, runtime_checkable

PlanSketch = Sequence[tuple[str, Sequence[str]]]


@runtime_checkable
class GroundTruthOracle(Protocol):
    """Ground truth of one environment, as the simulated model needs it.

    - ``goal_pddl(task_id)``: the true goal formula, e.g. ``(and (inventory-holding i3 o17)
      (object-of-type o17 Potato))`` (a ``(:goal ...)`` wrapper is accepted too); None if unknown.
    - ``plan_sketch(task_id)``: the true high-level plan as (operator name, args); None if unknown.
    - ``operator_pddl(name)``: the true ``(:action name ...)`` block; None for a name the truth
      does not have (the simulated model then makes up a plausible wrong definition).
    - ``predicates()``: predicate name -> argument types (the fixed vocabulary P).
    - ``constants()``: constant -> type (e.g. ``Potato -> object-type``); constants of the same
      type are the "siblings" used for wrong-tool/station and ambiguous-goal errors.
    """

    def goal_pddl(self, task_id: str) -> str | None: ...

    def plan_sketch(self, task_id: str) -> PlanSketch | None: ...

    def operator_pddl(self, name: str) -> str | None: ...

    def predicates(self) -> Mapping[str, Sequence[str]]: ...

    def constants(self) -> Mapping[str, str]: ...


@dataclass(frozen=True)
class DictOracle:
    """A :class:`GroundTruthOracle` over plain mappings (handy for environments and tests)."""

    goals: Mapping[str, str] = field(default_factory=dict)
    plans: Mapping[str, PlanSketch] = field(default_factory=dict)
    operators: Mapping[str, str] = field(default_factory=dict)
    predicate_types: Mapping[str, Sequence[str]] = field(default_factory=dict)
    constant_types: Mapping[str, str] = field(default_factory=dict)
    name: str = "dict-oracle"

    def goal_pddl(self, task_id: str) -> str | None:
        return self.goals.get(task_id)

    def plan_sketch(self, task_id: str) -> PlanSketch | None:
        return self.plans.get(task_id)

    def operator_pddl(self, name: str) -> str | None:
        return self.operators.get(name)

    def predicates(self) -> Mapping[str, Sequence[str]]:
        return self.predicate_types

    def constants(self) -> Mapping[str, str]:
        return self.constant_types


def siblings(oracle: GroundTruthOracle, constant: str) -> list[str]:
    """Other constants of ``constant``'s type, sorted (an oracle may override with ``siblings()``)."""
    custom = getattr(oracle, "siblings", None)
    if callable(custom):
        return sorted(c for c in custom(constant) if c != constant)
    consts = oracle.constants()
    t = consts.get(constant)
    if t is None:
        return []
    return sorted(c for c, ct in consts.items() if ct == t and c != constant)


def vocabulary_types(oracle: GroundTruthOracle) -> list[str]:
    """All types named by predicates and constants, sorted."""
    types = {t for args in oracle.predicates().values() for t in args}
    types |= set(oracle.constants().values())
    return sorted(types)
