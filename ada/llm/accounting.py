"""Token and dollar accounting, and a budget that stops a run *before* a call would exceed it.

Token counts come from the backend's ``usage`` when it reports one (OpenAI, cassettes, the simulated
HTTP endpoint). Replay backends without counts (published runs, the in-process simulated model) use
the documented approximation :func:`approx_tokens` = ``ceil(len(text) / 4)`` per text, plus
:data:`MESSAGE_OVERHEAD_TOKENS` per chat message for prompts; such counts are flagged ``estimated``.

Cost = tokens / 1000 × the model's price (see :data:`DEFAULT_PRICES`, USD, the 2023 list prices the
paper's runs paid; override with your own table). A model missing from the table costs 0 and is
listed in :attr:`UsageSummary.unpriced_models`. Price files (JSON/TOML): :mod:`ada.llm.prices`.

The budget is charged for every call that reaches a backend — live or replay, so a replayed run stops
exactly where the live run would — while cache hits are free.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field
from typing import Mapping

from ada.errors import BudgetExceeded, ConfigError
from ada.llm.types import ChatRequest, Provenance, Usage

MESSAGE_OVERHEAD_TOKENS = 4
"""Approximate per-message framing tokens of the chat format (OpenAI's documented ~4)."""

DEFAULT_COMPLETION_ESTIMATE = 512
"""Completion tokens assumed by the budget's pre-call estimate when a request has no ``max_tokens``."""


def approx_tokens(text: str) -> int:
    """The documented approximation: ``ceil(len(text) / 4)`` (about 4 characters per token)."""
    return math.ceil(len(text) / 4)


def approx_prompt_tokens(request: ChatRequest) -> int:
    """Approximate prompt tokens of ``request``: per message ``approx_tokens(content) + 4``."""
    return sum(approx_tokens(m.content) + MESSAGE_OVERHEAD_TOKENS for m in request.messages)


def approx_usage(request: ChatRequest, completion_text: str) -> Usage:
    """Estimated usage for backends that report none."""
    return Usage(approx_prompt_tokens(request), approx_tokens(completion_text), estimated=True)


@dataclass(frozen=True, slots=True)
class Price:
    """USD per 1,000 prompt (``input``) and completion (``output``) tokens."""

    input_per_1k: float
    output_per_1k: float

    def cost(self, usage: Usage) -> float:
        return usage.prompt_tokens / 1000 * self.input_per_1k + usage.completion_tokens / 1000 * self.output_per_1k


DEFAULT_PRICES: Mapping[str, Price] = {
    # OpenAI list prices, USD / 1k tokens, as of mid/late 2023 (the published runs' period).
    "gpt-3.5-turbo-16k": Price(0.003, 0.004),
    "gpt-3.5-turbo": Price(0.0015, 0.002),
    "gpt-4": Price(0.03, 0.06),
    "gpt-4-32k": Price(0.06, 0.12),
    "gpt-4o-mini": Price(0.00015, 0.0006),
}


def price_for(prices: Mapping[str, Price], model: str) -> Price | None:
    """Exact model name first, then the longest table key that prefixes it, then ``"*"``."""
    if model in prices:
        return prices[model]
    best = None
    for name in prices:
        if name != "*" and model.startswith(name) and (best is None or len(name) > len(best)):
            best = name
    if best is not None:
        return prices[best]
    return prices.get("*")


@dataclass(frozen=True, slots=True)
class CallRecord:
    """One sample asked of the LLM facade (a cache hit is a record with ``cached=True`` and cost 0)."""

    request_key: str
    sample: int
    model: str
    kind: str
    key: str
    usage: Usage
    dollars: float
    latency_s: float
    cached: bool
    provenance: Provenance


@dataclass(frozen=True, slots=True)
class UsageSummary:
    """Totals over a run. Token and dollar totals count only calls that reached a backend."""

    calls: int
    cached_calls: int
    prompt_tokens: int
    completion_tokens: int
    dollars: float
    estimated: bool
    simulated: bool
    backends: tuple[str, ...]
    unpriced_models: tuple[str, ...]
    by_kind: tuple[tuple[str, int, int, int], ...] = field(default=())
    """(kind, calls, prompt_tokens, completion_tokens) for each request kind."""
    used_prompt_tokens: int = 0
    used_completion_tokens: int = 0
    """Tokens of every answer used, cache hits included: what the run's requests consumed, the
    same whether a run was interrupted and resumed or not (the totals above count what was paid)."""

    def render(self) -> str:
        lines = []
        if self.simulated:
            lines.append("NOTE: some answers came from the SIMULATED test double; they are not an LLM's outputs.")
        est = " (estimated, len/4)" if self.estimated else ""
        lines.append(
            f"calls={self.calls} cached={self.cached_calls} prompt_tokens={self.prompt_tokens} "
            f"completion_tokens={self.completion_tokens}{est} cost=${self.dollars:.4f}"
        )
        for kind, calls, pt, ct in self.by_kind:
            lines.append(f"  {kind}: calls={calls} prompt_tokens={pt} completion_tokens={ct}")
        if self.unpriced_models:
            lines.append(f"  unpriced models (cost counted as 0): {', '.join(self.unpriced_models)}")
        if self.backends:
            lines.append(f"  backends: {', '.join(self.backends)}")
        return "\n".join(lines)


class Accountant:
    """Collects :class:`CallRecord` s (thread-safe) and prices them with ``prices``."""

    def __init__(self, prices: Mapping[str, Price] | None = None):
        self.prices: Mapping[str, Price] = dict(DEFAULT_PRICES if prices is None else prices)
        self._records: list[CallRecord] = []
        self._spent_tokens = 0
        self._spent_dollars = 0.0
        self._lock = threading.Lock()

    def cost(self, model: str, usage: Usage) -> float:
        price = price_for(self.prices, model)
        return 0.0 if price is None else price.cost(usage)

    def record(
        self,
        request: ChatRequest,
        request_key: str,
        k: int,
        usage: Usage,
        latency_s: float,
        provenance: Provenance,
        cached: bool,
    ) -> CallRecord:
        dollars = 0.0 if cached else self.cost(request.model, usage)
        tag = request.tag
        rec = CallRecord(
            request_key=request_key,
            sample=k,
            model=request.model,
            kind=tag.kind if tag else "other",
            key=tag.key if tag else "",
            usage=usage,
            dollars=dollars,
            latency_s=latency_s,
            cached=cached,
            provenance=provenance,
        )
        with self._lock:
            self._records.append(rec)
            if not cached:
                self._spent_tokens += usage.total_tokens
                self._spent_dollars += dollars
        return rec

    @property
    def records(self) -> tuple[CallRecord, ...]:
        with self._lock:
            return tuple(self._records)

    def spent_tokens(self) -> int:
        """Tokens of all calls that reached a backend (running total)."""
        with self._lock:
            return self._spent_tokens

    def spent_dollars(self) -> float:
        """Dollars of all calls that reached a backend (running total, summed in record order)."""
        with self._lock:
            return self._spent_dollars

    def summary(self) -> UsageSummary:
        recs = self.records
        live = [r for r in recs if not r.cached]
        kinds: dict[str, list[int]] = {}
        for r in live:
            acc = kinds.setdefault(r.kind, [0, 0, 0])
            acc[0] += 1
            acc[1] += r.usage.prompt_tokens
            acc[2] += r.usage.completion_tokens
        unpriced = sorted({r.model for r in live if price_for(self.prices, r.model) is None})
        return UsageSummary(
            calls=len(recs),
            cached_calls=len(recs) - len(live),
            prompt_tokens=sum(r.usage.prompt_tokens for r in live),
            completion_tokens=sum(r.usage.completion_tokens for r in live),
            used_prompt_tokens=sum(r.usage.prompt_tokens for r in recs),
            used_completion_tokens=sum(r.usage.completion_tokens for r in recs),
            dollars=round(sum(r.dollars for r in live), 10),
            estimated=any(r.usage.estimated for r in live),
            simulated=any(r.provenance.simulated for r in recs),
            backends=tuple(sorted({r.provenance.backend for r in recs})),
            unpriced_models=tuple(unpriced),
            by_kind=tuple((k, *v) for k, v in sorted(kinds.items())),
        )


@dataclass(frozen=True, slots=True)
class Budget:
    """Upper limits for a run. ``None`` = unlimited.

    :meth:`check` raises :class:`~ada.errors.BudgetExceeded` before a call whose estimate
    (approximate prompt tokens + ``max_tokens`` or :data:`DEFAULT_COMPLETION_ESTIMATE`) would take the
    spent total over a limit.
    """

    max_tokens: int | None = None
    max_dollars: float | None = None
    default_completion_tokens: int = DEFAULT_COMPLETION_ESTIMATE

    def __post_init__(self) -> None:
        if self.max_tokens is not None and self.max_tokens < 0:
            raise ConfigError("Budget max_tokens must be >= 0")
        if self.max_dollars is not None and self.max_dollars < 0:
            raise ConfigError("Budget max_dollars must be >= 0")

    def estimate(self, request: ChatRequest) -> Usage:
        completion = request.max_tokens if request.max_tokens is not None else self.default_completion_tokens
        return Usage(approx_prompt_tokens(request), completion, estimated=True)

    def check(self, request: ChatRequest, accountant: Accountant, *, k: int = 0, samples: int = 1,
              held_tokens: int = 0, held_dollars: float = 0.0) -> Usage:
        """Raise :class:`BudgetExceeded` if ``samples`` more samples of ``request`` could exceed a limit.

        ``held_*`` are amounts reserved by calls still in flight (see :mod:`ada.llm.budget_gate`);
        they count as spent. Returns the estimate that was checked.
        """
        one = self.estimate(request)
        est = Usage(one.prompt_tokens * samples, one.completion_tokens * samples, True)
        what = f"sample {k} of {request.tag.describe() if request.tag else 'untagged request'}"
        if self.max_tokens is not None:
            spent = accountant.spent_tokens() + held_tokens
            if spent + est.total_tokens > self.max_tokens:
                held = f" (incl. {held_tokens} held by calls in flight)" if held_tokens else ""
                raise BudgetExceeded(
                    f"token budget: {spent} spent{held} + ~{est.total_tokens} estimated for {what} "
                    f"> max_tokens={self.max_tokens}; stopping before the call"
                )
        if self.max_dollars is not None:
            spent_d = accountant.spent_dollars() + held_dollars
            est_d = accountant.cost(request.model, est)
            if spent_d + est_d > self.max_dollars:
                held = f" (incl. ${held_dollars:.4f} held by calls in flight)" if held_dollars else ""
                raise BudgetExceeded(
                    f"dollar budget: ${spent_d:.4f} spent{held} + ~${est_d:.4f} estimated for {what} "
                    f"> max_dollars=${self.max_dollars:.4f}; stopping before the call"
                )
        return est
