"""The facade the rest of ada uses: ``LLM(backend, cache, budget, accountant)``.

Order of a sample's life: cache lookup (a hit is free and re-asks nothing) -> budget check (raises
:class:`~ada.errors.BudgetExceeded` *before* a call that would exceed it) -> backend -> accounting ->
cache store. :meth:`LLM.complete` asks samples ``0..n-1``; each is addressable on its own with
:meth:`LLM.sample`, so "4 samples of this prompt" replay exactly however a backend delivers them.
"""

from __future__ import annotations

import logging
from typing import Sequence

from ada.llm.accounting import Accountant, Budget, UsageSummary
from ada.llm.backend import Backend
from ada.llm.cache import SqliteCache
from ada.llm.types import (
    ChatMessage,
    ChatRequest,
    ChatResponse,
    Completion,
    Provenance,
    RequestTag,
    SampleReply,
    Usage,
    cache_key,
    request_key,
)

log = logging.getLogger("ada.llm")


class LLM:
    """Cached, budgeted, accounted access to one :class:`~ada.llm.backend.Backend`."""

    def __init__(
        self,
        backend: Backend,
        cache: SqliteCache | None = None,
        budget: Budget | None = None,
        accountant: Accountant | None = None,
    ):
        self.backend = backend
        self.cache = cache
        self.budget = budget
        self.accountant = accountant if accountant is not None else Accountant()

    def __repr__(self) -> str:
        return f"LLM({self.backend.describe()}, cache={self.cache!r}, budget={self.budget!r})"

    @property
    def model(self) -> str:
        """The backend's default model name (use it when building requests)."""
        return getattr(self.backend, "default_model", "gpt-3.5-turbo-16k")

    @property
    def simulated(self) -> bool:
        return bool(getattr(self.backend, "simulated", False))

    def request(
        self,
        messages: str | Sequence[ChatMessage],
        *,
        tag: RequestTag | None = None,
        n: int = 1,
        temperature: float = 1.0,
        max_tokens: int | None = None,
        stop: Sequence[str] = (),
        model: str | None = None,
    ) -> ChatRequest:
        """Build a request for this LLM's model (a string becomes one ``user`` message)."""
        msgs = (ChatMessage("user", messages),) if isinstance(messages, str) else tuple(messages)
        return ChatRequest(
            model=model or self.model, messages=msgs, temperature=temperature,
            max_tokens=max_tokens, n=n, stop=tuple(stop), tag=tag,
        )

    # -- sampling --------------------------------------------------------------------------------

    def _key(self, request: ChatRequest, k: int) -> str:
        return cache_key(
            request, k,
            namespace=getattr(self.backend, "cache_namespace", "llm"),
            include_tag=bool(getattr(self.backend, "keyed_by_tag", False)),
        )

    def _cached(self, request: ChatRequest, rkey: str, k: int) -> SampleReply | None:
        if self.cache is None:
            return None
        hit = self.cache.get(self._key(request, k))
        if hit is None:
            return None
        p = hit.provenance
        reply = SampleReply(hit.completion, hit.usage, Provenance(p.backend, p.source, p.simulated, True), 0.0)
        self.accountant.record(request, rkey, k, reply.usage, 0.0, reply.provenance, cached=True)
        return reply

    def _ask(self, request: ChatRequest, rkey: str, ks: list[int]) -> list[SampleReply]:
        if self.budget is not None:
            self.budget.check(request, self.accountant, k=ks[0], samples=len(ks))
        replies = self.backend.samples(request, ks)
        for k, reply in zip(ks, replies):
            self.accountant.record(request, rkey, k, reply.usage, reply.latency_s, reply.provenance, cached=False)
            if self.cache is not None:
                self.cache.put(self._key(request, k), request, reply)
            log.debug("llm %s sample %d <- %s", request.tag.describe() if request.tag else "-", k, reply.provenance.label())
        return replies

    def sample_reply(self, request: ChatRequest, k: int) -> SampleReply:
        """Sample ``k`` with its usage and provenance."""
        rkey = request_key(request)
        hit = self._cached(request, rkey, k)
        return hit if hit is not None else self._ask(request, rkey, [k])[0]

    def sample(self, request: ChatRequest, k: int) -> Completion:
        """Sample ``k`` of ``request`` (0-based; independent of ``request.n``)."""
        return self.sample_reply(request, k).completion

    def complete(self, request: ChatRequest) -> ChatResponse:
        """Samples ``0..request.n-1``, from the cache where possible."""
        rkey = request_key(request)
        replies: dict[int, SampleReply] = {}
        missing: list[int] = []
        for k in range(request.n):
            hit = self._cached(request, rkey, k)
            if hit is None:
                missing.append(k)
            else:
                replies[k] = hit
        if missing:
            if getattr(self.backend, "batches", False):
                batches = [missing]
            else:
                batches = [[k] for k in missing]
            for ks in batches:
                for k, reply in zip(ks, self._ask(request, rkey, ks)):
                    replies[k] = reply
        ordered = [replies[k] for k in range(request.n)]
        return ChatResponse(
            request_key=rkey,
            completions=tuple(r.completion for r in ordered),
            usage=sum((r.usage for r in ordered), Usage()),
            latency_s=sum(r.latency_s for r in ordered),
            provenance=_combined(ordered),
            sample_provenance=tuple(r.provenance for r in ordered),
        )

    # -- reporting -------------------------------------------------------------------------------

    def usage(self) -> UsageSummary:
        """Token / dollar totals so far (see :mod:`ada.llm.accounting`)."""
        return self.accountant.summary()

    def describe(self) -> str:
        label = " [SIMULATED test double]" if self.simulated else ""
        return f"{self.backend.describe()}{label}"

    def close(self) -> None:
        if self.cache is not None:
            self.cache.close()


def _combined(replies: Sequence[SampleReply]) -> Provenance:
    provs = [r.provenance for r in replies]
    backends = sorted({p.backend for p in provs})
    sources = list(dict.fromkeys(p.source for p in provs))
    cached = all(p.cached for p in provs)
    n_cached = sum(p.cached for p in provs)
    source = sources[0] if len(sources) == 1 else f"{len(sources)} sources: " + " | ".join(sources[:4])
    if 0 < n_cached < len(provs):
        source += f" ({n_cached}/{len(provs)} from cache)"
    return Provenance("+".join(backends), source, any(p.simulated for p in provs), cached)
