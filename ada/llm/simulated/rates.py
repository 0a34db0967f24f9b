"""Error modes of the simulated model, each with a rate (probability per completion).

The modes mimic what the Ada paper and its published GPT-3.5 runs show. Which request kinds a mode
can affect (a mode that does not apply to a kind, or finds nothing to change, is not applied):

=========================  ======  ==========  ========  =========================================
mode (default rate)        goal    decompose   operator  what it does
=========================  ======  ==========  ========  =========================================
invented_predicate 0.15    yes     --          yes       adds an atom over a predicate not in P
wrong_arg_types 0.10       yes     yes         yes       goal/plan: permutes an atom's/step's args;
                                                         operator: a parameter gets another type
missing_precondition 0.20  --      yes         yes       operator: drops a precondition;
                                                         plan: drops a step (a missing prerequisite)
wrong_tool_or_station 0.15 --      --          yes       swaps a type constant for a sibling
redundant_variant 0.20     yes     yes         yes       same meaning, other surface: goal
                                                         duplicate conjunct; plan duplicate step;
                                                         operator renamed variables + a repeated
                                                         precondition
truncated 0.10             yes     yes         yes       output cut short, no ``<END>``,
                                                         finish_reason ``length``
ambiguous_goal_object 0.25 yes     --          --        goal uses a sibling constant
=========================  ======  ==========  ========  =========================================

These defaults are guesses in the range the paper's qualitative observations suggest; they are not
measured from any LLM. The simulated model is a test double: its outputs are never an LLM's.
"""

from __future__ import annotations

import random
from dataclasses import asdict, dataclass, fields
from typing import Mapping, TypeVar

from ada.errors import ConfigError

R = TypeVar("R", bound="RateTable")

MODES: tuple[str, ...] = (
    "missing_precondition",
    "wrong_arg_types",
    "wrong_tool_or_station",
    "ambiguous_goal_object",
    "invented_predicate",
    "redundant_variant",
    "truncated",
)
"""Error modes in the fixed order they are drawn and applied: removals first (so a later addition is
never undone), truncation last."""

APPLIES: dict[str, frozenset[str]] = {
    "invented_predicate": frozenset({"goal", "operator"}),
    "wrong_arg_types": frozenset({"goal", "decompose", "operator"}),
    "missing_precondition": frozenset({"decompose", "operator"}),
    "wrong_tool_or_station": frozenset({"operator"}),
    "redundant_variant": frozenset({"goal", "decompose", "operator"}),
    "ambiguous_goal_object": frozenset({"goal"}),
    "truncated": frozenset({"goal", "decompose", "operator"}),
}


class RateTable:
    """Mixin for a frozen dataclass of error-mode rates, one float field per mode, each the
    probability per completion (in [0, 1], checked on construction). Shared by the simulated model's
    :class:`ErrorRates` and the baselines' test double (``ada.baselines.simulated``)."""

    __slots__ = ()

    def __post_init__(self) -> None:
        for f in fields(self):  # type: ignore[arg-type]
            v = getattr(self, f.name)
            if not isinstance(v, (int, float)) or not 0.0 <= float(v) <= 1.0:
                raise ConfigError(f"{type(self).__name__}.{f.name} must be in [0, 1], got {v!r}")

    @classmethod
    def none(cls: type[R]) -> R:
        """All rates 0: every completion is the ground truth."""
        return cls(**{f.name: 0.0 for f in fields(cls)})  # type: ignore[arg-type]

    def as_dict(self) -> dict[str, float]:
        """Mode -> rate, in field order."""
        return {k: float(v) for k, v in asdict(self).items()}  # type: ignore[call-overload]


def draw_modes(rng: random.Random, rates: Mapping[str, float]) -> list[str]:
    """The modes drawn for one completion: one ``rng.random() < rate`` per mode, in ``rates``' order
    (every mode consumes one draw, drawn or not)."""
    drawn = {m: rng.random() < r for m, r in rates.items()}
    return [m for m in rates if drawn[m]]


@dataclass(frozen=True, slots=True)
class ErrorRates(RateTable):
    """Per-completion probability of each error mode (see the module table). All in [0, 1]."""

    invented_predicate: float = 0.15
    wrong_arg_types: float = 0.10
    missing_precondition: float = 0.20
    wrong_tool_or_station: float = 0.15
    redundant_variant: float = 0.20
    ambiguous_goal_object: float = 0.25
    truncated: float = 0.10
