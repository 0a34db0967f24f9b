"""The one narrow interface every LLM backend implements.

A backend answers sample ``k`` of a request (:meth:`Backend.sample`) and, as an optimisation, a set of
sample indices at once (:meth:`Backend.samples`). Everything else — caching, budgets, accounting — is
the facade's job (``ada/llm/client.py``), so adapters stay small.
"""

from __future__ import annotations

from typing import Protocol, Sequence, runtime_checkable

from ada.llm.types import ChatMessage, ChatRequest, RequestTag, SampleReply


@runtime_checkable
class Backend(Protocol):
    """What the :class:`~ada.llm.client.LLM` facade needs from a backend.

    Attributes:
        name: short backend name (``openai``, ``cassette``, ``published``, ``simulated``).
        keyed_by_tag: True if answers depend on ``request.tag`` (then the cache key includes it).
        cache_namespace: answers of backends with the same namespace are interchangeable in a cache.
        simulated: True for the simulated test double.

    Optional (``getattr`` with defaults): ``batches`` (False), ``concurrent`` (False), ``remote``
    (False), ``default_model`` — see :class:`BaseBackend`.
    """

    name: str
    keyed_by_tag: bool
    cache_namespace: str
    simulated: bool

    def sample(self, request: ChatRequest, k: int) -> SampleReply:
        """Sample ``k`` of ``request``; deterministic for replay and simulated backends."""
        ...

    def samples(self, request: ChatRequest, ks: Sequence[int]) -> list[SampleReply]:
        """Samples ``ks`` of ``request`` in order (default: one :meth:`sample` per index)."""
        ...

    def describe(self) -> str:
        """One line for logs and ``ada llm check``; never contains a secret."""
        ...

    def probe_request(self, model: str | None = None) -> tuple[ChatRequest, int]:
        """A small (request, sample index) this backend is expected to answer (``ada llm check``)."""
        ...


class BaseBackend:
    """Default :meth:`samples` and :meth:`probe_request` for concrete backends."""

    name = "base"
    keyed_by_tag = False
    cache_namespace = "llm"
    simulated = False
    batches = False
    """True if :meth:`samples` answers several indices in one call (the facade then batches)."""
    concurrent = False
    """True if :meth:`samples` may run in several threads at once and gains from it (network
    backends); in-process backends are answered sequentially by :meth:`LLM.answer_all`."""
    remote = False
    """True if answers cost a network call (they are journaled the moment they arrive)."""
    default_model = "gpt-3.5-turbo-16k"

    def sample(self, request: ChatRequest, k: int) -> SampleReply:  # pragma: no cover - abstract
        raise NotImplementedError

    def samples(self, request: ChatRequest, ks: Sequence[int]) -> list[SampleReply]:
        return [self.sample(request, k) for k in ks]

    def describe(self) -> str:
        return self.name

    def probe_request(self, model: str | None = None) -> tuple[ChatRequest, int]:
        return ChatRequest(
            model=model or self.default_model,
            messages=(ChatMessage("user", "Reply with the single word OK."),),
            temperature=0.0,
            max_tokens=8,
            tag=RequestTag("other", "ada-llm-check", 0),
        ), 0

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.describe()}>"
