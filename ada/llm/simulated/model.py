"""The simulated model: a deterministic, seeded TEST DOUBLE that answers from ground truth.

It is not a language model and its numbers are never an LLM's. Every answer carries
``Provenance(backend="simulated", simulated=True)`` and names the injected error modes.

Selection is by ``request.tag`` (kind, key, iteration); the prompt text is ignored. Randomness for
sample ``k`` is ``random.Random(int(sha256(canonical_json([seed, kind, key, iteration, k]))[:16], 16))``
— stable across processes (Python's ``hash()`` is never used). Error modes are drawn in the fixed
order of :data:`~ada.llm.simulated.rates.MODES`, one ``rng.random() < rate`` each, then applied.
"""

from __future__ import annotations

import hashlib
import random
from dataclasses import dataclass

from ada.errors import ConfigError, LLMError
from ada.llm.accounting import approx_usage
from ada.llm.backend import BaseBackend
from ada.llm.simulated import corrupt
from ada.llm.simulated.formats import (
    END,
    GOAL_PREFIXES,
    PARAMETER_REASONING,
    format_goal,
    format_operator,
    format_plan,
    goal_formula,
    parse_operator,
)
from ada.llm.simulated.oracle import GroundTruthOracle
from ada.llm.simulated.rates import APPLIES, MODES, ErrorRates, draw_modes
from ada.llm.types import ChatRequest, Completion, Provenance, RequestTag, SampleReply, canonical_json

GOAL_CORRUPTIONS = {
    "invented_predicate": corrupt.goal_invented_predicate,
    "wrong_arg_types": corrupt.goal_wrong_arg_types,
    "redundant_variant": corrupt.goal_redundant_variant,
    "ambiguous_goal_object": corrupt.goal_ambiguous_object,
}
PLAN_CORRUPTIONS = {
    "wrong_arg_types": corrupt.plan_wrong_arg_types,
    "missing_precondition": corrupt.plan_missing_step,
    "redundant_variant": corrupt.plan_redundant_step,
}
OPERATOR_CORRUPTIONS = {
    "invented_predicate": corrupt.op_invented_predicate,
    "wrong_arg_types": corrupt.op_wrong_arg_types,
    "missing_precondition": corrupt.op_missing_precondition,
    "wrong_tool_or_station": corrupt.op_wrong_tool_or_station,
    "redundant_variant": corrupt.op_redundant_variant,
}
"""Per request kind, the corruption function of each error mode that applies to it (``truncated``
applies to every kind and is handled last, on the text)."""

OTHER_TEXT = ";; simulated model (test double): requests of kind 'other' get this fixed answer.\nOK\n" + END


@dataclass(frozen=True, slots=True)
class SimAnswer:
    """One simulated completion and the error modes actually applied to it."""

    text: str
    finish_reason: str
    errors: tuple[str, ...]
    note: str = ""


def simulated_reply(request: ChatRequest, k: int, ans: SimAnswer, label: str) -> SampleReply:
    """Sample ``k`` of ``request`` answered by a test double: provenance ``simulated`` with source
    ``"<label> <tag>#k errors=[...]"`` (plus ``" (<note>)"`` when the answer has a note)."""
    tag = request.tag.describe() if request.tag else "untagged"
    src = f"{label} {tag}#{k} errors=[{','.join(ans.errors)}]"
    if ans.note:
        src += f" ({ans.note})"
    return SampleReply(
        completion=Completion(ans.text, k, ans.finish_reason),
        usage=approx_usage(request, ans.text),
        provenance=Provenance(backend="simulated", source=src, simulated=True),
        latency_s=0.0,
    )


def stable_rng(seed: int, kind: str, key: str, iteration: int, k: int) -> random.Random:
    """The sample's private RNG, derived with sha256 (identical in every process)."""
    digest = hashlib.sha256(canonical_json([seed, kind, key, iteration, k]).encode("utf-8")).hexdigest()
    return random.Random(int(digest[:16], 16))


class SimulatedBackend(BaseBackend):
    """Answers goal / decompose / operator requests from a :class:`GroundTruthOracle`, corrupted at
    :class:`ErrorRates`. ``oracle`` may be None for probes (kind ``other`` only)."""

    name = "simulated"
    keyed_by_tag = True
    simulated = True

    def __init__(self, oracle: GroundTruthOracle | None = None, *, seed: int = 0, rates: ErrorRates | None = None):
        self.oracle = oracle
        self.seed = int(seed)
        self.rates = rates if rates is not None else ErrorRates()
        oracle_name = getattr(oracle, "name", type(oracle).__name__) if oracle is not None else "none"
        rates_digest = hashlib.sha256(canonical_json(self.rates.as_dict()).encode()).hexdigest()[:12]
        self.cache_namespace = f"simulated:seed={self.seed}:rates={rates_digest}:oracle={oracle_name}"

    def describe(self) -> str:
        return f"simulated (TEST DOUBLE, not an LLM) seed={self.seed}"

    # -- the pure part ---------------------------------------------------------------------------

    def answer(self, tag: RequestTag | None, k: int) -> SimAnswer:
        """The completion for sample ``k`` of the request tagged ``tag`` (pure, deterministic)."""
        if tag is None or tag.kind == "other":
            return SimAnswer(OTHER_TEXT, "stop", ())
        if self.oracle is None:
            raise ConfigError(
                f"the simulated model needs a GroundTruthOracle to answer {tag.describe()} (pass oracle=...)"
            )
        rng = stable_rng(self.seed, tag.kind, tag.key, tag.iteration, k)
        rates = self.rates.as_dict()
        wanted = [m for m in draw_modes(rng, {m: rates[m] for m in MODES}) if tag.kind in APPLIES[m]]
        if tag.kind == "goal":
            text, applied, note = self._goal(tag, rng, wanted)
        elif tag.kind == "decompose":
            text, applied, note = self._plan(tag, rng, wanted)
        else:
            text, applied, note = self._operator(tag, rng, wanted)
        text, finish, cut = corrupt.truncate_if_wanted(text, wanted, rng)
        return SimAnswer(text, finish, tuple(applied) + cut, note)

    def _goal(self, tag: RequestTag, rng: random.Random, wanted: list[str]) -> tuple[str, list[str], str]:
        assert self.oracle is not None
        truth = self.oracle.goal_pddl(tag.key)
        if truth is None:
            raise LLMError(f"simulated model: the oracle has no goal for task {tag.key!r}")
        formula, applied = corrupt.apply_modes(GOAL_CORRUPTIONS, goal_formula(truth), wanted, rng, self.oracle)
        prefix = rng.choice(GOAL_PREFIXES)
        return format_goal(formula, prefix), applied, ""

    def _plan(self, tag: RequestTag, rng: random.Random, wanted: list[str]) -> tuple[str, list[str], str]:
        assert self.oracle is not None
        truth = self.oracle.plan_sketch(tag.key)
        if truth is None:
            raise LLMError(f"simulated model: the oracle has no plan sketch for task {tag.key!r}")
        steps: corrupt.Steps = [(str(op), tuple(str(a) for a in args)) for op, args in truth]
        steps, applied = corrupt.apply_modes(PLAN_CORRUPTIONS, steps, wanted, rng)
        return format_plan(steps), applied, ""

    def _operator(self, tag: RequestTag, rng: random.Random, wanted: list[str]) -> tuple[str, list[str], str]:
        assert self.oracle is not None
        truth = self.oracle.operator_pddl(tag.key)
        note = ""
        if truth is None:
            op = corrupt.hallucinated_operator(tag.key, rng, self.oracle)
            note = "unknown operator: made-up definition"
        else:
            try:
                op = parse_operator(truth)
            except ValueError:
                # a definition the mini-parser cannot read is passed through verbatim
                text = f"{PARAMETER_REASONING}\n{truth.strip()}\n\n{END}"
                return text, [], "ground truth passed through unparsed"
            op.name = tag.key
        op, applied = corrupt.apply_modes(OPERATOR_CORRUPTIONS, op, wanted, rng, self.oracle)
        return format_operator(op), applied, note

    # -- the Backend protocol --------------------------------------------------------------------

    def sample(self, request: ChatRequest, k: int) -> SampleReply:
        return simulated_reply(request, k, self.answer(request.tag, k), f"seed={self.seed}")
