"""The facade the rest of ada uses: ``LLM(backend, cache, budget, accountant, concurrency=8)``.

A sample's life: cache lookup (a hit is free and never reaches the backend) -> budget reservation
(:class:`~ada.errors.BudgetExceeded` *before* a call that could exceed it) -> backend -> receipt
(journaled in the cache at once) -> commit (accounting, cache, recorder) in deterministic order.

:meth:`LLM.answer_all` answers a batch — e.g. one request per task of a step — with up to
``concurrency`` backend calls in flight (network backends only; in-process backends are answered
sequentially) and returns the responses in request order. Whatever the concurrency and whatever
order answers arrive in, the commit is in request order, then sample index: the accountant's
records, the sqlite cache file and a recorded cassette are the same bytes at concurrency 1, 8 or 32.
If a call fails after its retries (or the budget refuses one), no further call is sent, the calls in
flight are waited for, every answer received stays in the cache (journaled: a ``--resume`` asks
nothing twice), and the first failure in request order is raised — its own type (``LLMError``
subclass), its message naming the request.

:meth:`LLM.complete` (samples ``0..n-1`` of one request) and :meth:`LLM.sample` (sample ``k``) are
one-request batches; each sample is addressable on its own, so "4 samples of this prompt" replay
exactly however a backend delivers them.
"""

from __future__ import annotations

import contextlib
import logging
from dataclasses import dataclass
from typing import Callable, Sequence

from ada.errors import ConfigError, LLMError
from ada.llm.accounting import Accountant, Budget, UsageSummary
from ada.llm.backend import Backend
from ada.llm.budget_gate import BudgetGate, Reservation
from ada.llm.cache import SqliteCache
from ada.llm.concurrency import run_bounded
from ada.llm.errors import describe_call, naming_request
from ada.llm.cassettes.record import Recorder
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

DEFAULT_CONCURRENCY = 8
"""Backend calls in flight per batch when nothing else is configured (``--llm-concurrency``)."""
DEFAULT_TIMEOUT_S = 120.0
"""Seconds per HTTP request to a network backend when nothing else is configured (``--llm-timeout``)."""


@dataclass(frozen=True, slots=True)
class _Hit:
    reply: SampleReply  # as stored (provenance not marked cached)
    staged: bool


@dataclass(frozen=True, slots=True)
class _Live:
    unit: int
    pos: int


@dataclass(frozen=True, slots=True)
class _Dup:
    ask: int
    pos: int


def _as_cached(reply: SampleReply) -> SampleReply:
    p = reply.provenance
    return SampleReply(reply.completion, reply.usage, Provenance(p.backend, p.source, p.simulated, True), 0.0)


class LLM:
    """Cached, budgeted, accounted access to one :class:`~ada.llm.backend.Backend`."""

    def __init__(
        self,
        backend: Backend,
        cache: SqliteCache | None = None,
        budget: Budget | None = None,
        accountant: Accountant | None = None,
        *,
        concurrency: int = DEFAULT_CONCURRENCY,
        recorder: Recorder | None = None,
    ):
        if not isinstance(concurrency, int) or concurrency < 1:
            raise ConfigError(f"LLM concurrency must be an integer >= 1, got {concurrency!r}")
        self.backend = backend
        self.cache = cache
        self.accountant = accountant if accountant is not None else Accountant()
        self._gate = BudgetGate(budget, self.accountant)
        self.concurrency = concurrency
        self.recorder = recorder
        self.on_answers: Callable[[int, int, int], None] | None = None
        """Progress within a batch, for a display (never part of a result): ``(calls answered, calls in
        the batch, completion tokens received)`` — ``(0, N, 0)`` when a batch that must call the
        backend N times starts, then after each answer; called in the caller's thread."""

    @property
    def budget(self) -> Budget | None:
        return self._gate.budget

    @budget.setter
    def budget(self, value: Budget | None) -> None:
        self._gate.budget = value

    def __repr__(self) -> str:
        return (f"LLM({self.backend.describe()}, cache={self.cache!r}, budget={self.budget!r}, "
                f"concurrency={self.concurrency})")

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

    # -- answering -------------------------------------------------------------------------------

    def _key(self, request: ChatRequest, k: int) -> str:
        return cache_key(
            request, k,
            namespace=getattr(self.backend, "cache_namespace", "llm"),
            include_tag=bool(getattr(self.backend, "keyed_by_tag", False)),
        )

    def effective_concurrency(self, concurrency: int | None = None) -> int:
        """Calls in flight a batch will use: ``concurrency`` (default: this LLM's), or 1 for a
        backend that is not ``concurrent`` (in-process replay, the simulated model, vcrpy cassettes)."""
        n = self.concurrency if concurrency is None else concurrency
        if not isinstance(n, int) or n < 1:
            raise ConfigError(f"concurrency must be an integer >= 1, got {n!r}")
        return n if getattr(self.backend, "concurrent", False) else 1

    def answer_all(self, requests: Sequence[ChatRequest], *, concurrency: int | None = None) -> tuple[ChatResponse, ...]:
        """Samples ``0..n-1`` of every request, with up to ``concurrency`` backend calls in flight;
        responses in request order, each identical to what :meth:`complete` returns for it."""
        requests = tuple(requests)
        for r in requests:
            if not isinstance(r, ChatRequest):
                raise ConfigError(f"answer_all takes ChatRequests, got {type(r).__name__}")
        replies = self._answer([(r, tuple(range(r.n))) for r in requests], concurrency)
        return tuple(self._response(r, rs) for r, rs in zip(requests, replies))

    def sample_reply(self, request: ChatRequest, k: int) -> SampleReply:
        """Sample ``k`` with its usage and provenance."""
        return self._answer([(request, (int(k),))], None)[0][0]

    def sample(self, request: ChatRequest, k: int) -> Completion:
        """Sample ``k`` of ``request`` (0-based; independent of ``request.n``)."""
        return self.sample_reply(request, k).completion

    def complete(self, request: ChatRequest) -> ChatResponse:
        """Samples ``0..request.n-1``, from the cache where possible."""
        return self.answer_all([request])[0]

    def _plan(self, asks):
        """Cache hits (sqlite or journal), repeats within the batch, and the backend calls ("units"):
        one per missing sample, or one per request for a ``batches`` backend. Units follow request order."""
        cache = self.cache
        keys = [[self._key(req, k) for k in ks] for req, ks in asks]
        slots: list[list[object]] = []
        first: dict[str, tuple[int, int]] = {}
        missing: dict[int, list[int]] = {}
        for a, (req, ks) in enumerate(asks):
            row: list[object] = []
            for j in range(len(ks)):
                key = keys[a][j]
                found = cache.lookup(key) if cache is not None else None
                if found is not None:
                    row.append(_Hit(found[0], found[1]))
                elif key in first:
                    row.append(_Dup(*first[key]))
                else:
                    first[key] = (a, j)
                    row.append(None)
                    missing.setdefault(a, []).append(j)
            slots.append(row)
        units: list[tuple[int, tuple[int, ...]]] = []
        batches = bool(getattr(self.backend, "batches", False))
        for a in sorted(missing):
            js = missing[a]
            for group in ([tuple(js)] if batches else [(j,) for j in js]):
                for pos, j in enumerate(group):
                    slots[a][j] = _Live(len(units), pos)
                units.append((a, group))
        return keys, slots, units

    def _answer(self, asks: list[tuple[ChatRequest, tuple[int, ...]]], concurrency: int | None) -> list[list[SampleReply]]:
        """Plan, run, commit (see the module docstring); replies per ask, in sample order."""
        conc = self.effective_concurrency(concurrency)
        cache = self.cache
        keys, slots, units = self._plan(asks)

        # 2. run: reservations, calls, receipts (journaled at once)
        held: dict[int, Reservation] = {}

        def unit_call(u: int) -> list[SampleReply]:  # the only code that runs in worker threads
            a, js = units[u]
            req, ks = asks[a]
            want = [ks[j] for j in js]
            got = list(self.backend.samples(req, want))
            if len(got) != len(want):
                raise LLMError(f"{self.backend.describe()} returned {len(got)} answer(s) for {len(want)} sample(s) "
                               f"of {describe_call(req, want[0])}")
            return got

        def admit(u: int) -> None:
            a, js = units[u]
            req, ks = asks[a]
            held[u] = self._gate.reserve(req, [ks[j] for j in js])

        progress = self.on_answers
        counts = [0, 0]  # calls answered, completion tokens received

        def received(u: int, replies: list[SampleReply]) -> None:
            a, js = units[u]
            req, ks = asks[a]
            if u in held:
                self._gate.settle(held[u], [r.usage for r in replies])
            if cache is not None:
                for j, reply in zip(js, replies):
                    cache.stage(keys[a][j], req, reply)
            if progress is not None:
                counts[0] += 1
                counts[1] += sum(r.usage.completion_tokens for r in replies)
                progress(counts[0], len(units), counts[1])

        def failed(u: int, _err: BaseException) -> None:
            if u in held:
                self._gate.release(held.pop(u))

        if progress is not None and units:
            progress(0, len(units), 0)
        try:
            outcome = run_bounded(len(units), unit_call, concurrency=conc, admit=admit, received=received, failed=failed)
        except BaseException:  # interrupted: what arrived is journaled; nothing stays held
            for res in held.values():
                self._gate.release(res)
            raise

        # 3. commit, in request order then sample index (one sqlite transaction per batch)
        answered: list[list[SampleReply | None]] = [[None] * len(ks) for _, ks in asks]
        committed: list[str] = []
        writes = cache is not None and outcome.ok and bool(units or any(isinstance(x, _Hit) and x.staged
                                                                        for row in slots for x in row))
        done = False
        try:
            with (cache.transaction() if writes else contextlib.nullcontext()):  # type: ignore[union-attr]
                self._commit(asks, keys, slots, outcome, answered, committed)
            done = True
        finally:
            for res in held.values():
                self._gate.release(res)
            if done and committed and cache is not None:
                cache.discard_staged(committed)  # only once the sqlite transaction is in
            if self.recorder is not None:
                self.recorder.flush()

        if not outcome.ok:
            raise self._batch_error(asks, units, outcome, answered)
        return [[r if isinstance(slots[a][j], _Live) else _as_cached(r) for j, r in enumerate(row)]  # type: ignore[arg-type]
                for a, row in enumerate(answered)]

    def _commit(self, asks, keys, slots, outcome, answered, committed) -> None:
        """Accounting, cache writes (only if the whole batch succeeded) and recording, in request
        order then sample index."""
        cache = self.cache
        for a, (req, ks) in enumerate(asks):
            rkey = request_key(req)
            for j, k in enumerate(ks):
                slot = slots[a][j]
                reply: SampleReply | None = None
                cached = True
                if isinstance(slot, _Hit):
                    reply = slot.reply
                    if slot.staged and outcome.ok and cache is not None:
                        cache.commit_staged(keys[a][j])
                        committed.append(keys[a][j])
                elif isinstance(slot, _Live):
                    got = outcome.results.get(slot.unit)
                    if got is not None:
                        reply, cached = got[slot.pos], False
                        if outcome.ok and cache is not None:
                            cache.put(keys[a][j], req, reply)
                            committed.append(keys[a][j])
                elif isinstance(slot, _Dup):
                    src = answered[slot.ask][slot.pos]
                    reply = None if src is None else SampleReply(
                        Completion(src.completion.text, k, src.completion.finish_reason), src.usage, src.provenance)
                if reply is None:
                    continue
                answered[a][j] = reply
                self.accountant.record(req, rkey, k, reply.usage, 0.0 if cached else reply.latency_s,
                                       _as_cached(reply).provenance if cached else reply.provenance, cached=cached)
                if self.recorder is not None:
                    self.recorder.add(req, k, reply)
                log.debug("llm %s <- %s%s", describe_call(req, k), reply.provenance.label(), " [cached]" if cached else "")

    def _batch_error(self, asks, units, outcome, answered) -> BaseException:
        """The first failure in request order (unit indices follow request order), naming its request."""
        failures = sorted(outcome.errors.items())
        u, err = failures[0]
        a, js = units[u]
        req, ks = asks[a]
        k = ks[js[0]]
        complete = sum(all(r is not None for r in row) for row in answered)
        note = ""
        if len(asks) > 1:
            where = ("kept in the cache (journaled until the batch completes)" if self.cache is not None
                     else "NOT kept: this LLM has no cache")
            note = f"batch of {len(asks)} requests: {complete} answered in full; every answer received is {where}"
            if len(failures) > 1:
                others = ", ".join(describe_call(asks[units[v][0]][0], asks[units[v][0]][1][units[v][1][0]])
                                   for v, _ in failures[1:4])
                note += f"; {len(failures) - 1} more call(s) failed ({others}{', ...' if len(failures) > 4 else ''})"
            if outcome.not_sent:
                note += f"; {len(outcome.not_sent)} call(s) not sent"
        named = naming_request(err, req, k, note, request_tag=req.tag, sample=k,
                               batch_size=len(asks), batch_answered=complete)
        if named is not err:
            named.__cause__ = err
        return named

    def _response(self, request: ChatRequest, ordered: Sequence[SampleReply]) -> ChatResponse:
        return ChatResponse(
            request_key=request_key(request),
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
        """Write the recorded cassette (if recording) and close the cache."""
        if self.recorder is not None:
            self.recorder.close()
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
