"""How the simulated endpoint misbehaves like a real server: latency, 429s, dropped connections, ``n``.

All randomness is seeded: the fate of attempt ``a`` of request ``rid`` (the endpoint's request
identifier, see :func:`request_id`) is drawn from ``sha256(seed, what, rid, a)``, so a test run
against the endpoint misbehaves the same way every time, whatever the order requests arrive in.
Seeded failures (429 or a dropped connection) hit at most ``failures_per_request`` attempts of one
request, so a client that retries always gets its answer.

This is a test fixture for the seam (it is part of the simulated model's endpoint, a test double),
not a model of any real server's timing.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Any, Mapping

from ada.errors import ConfigError
from ada.llm.types import canonical_json

N_MODES = ("ok", "ignore", "reject")


def request_id(body: Mapping[str, Any]) -> str:
    """``goal:t-stick@0#2`` for a tagged body (``x4`` appended when ``n=4``); otherwise
    ``untagged:<sha256 of the body>[:16]``."""
    meta = body.get("metadata") or {}
    n = int(body.get("n") or 1)
    if meta.get("ada_kind"):
        sample = meta.get("ada_sample", body.get("seed", 0))
        rid = f"{meta.get('ada_kind')}:{meta.get('ada_key', '')}@{meta.get('ada_iteration', 0)}#{sample}"
    else:
        rid = "untagged:" + hashlib.sha256(canonical_json(dict(body)).encode("utf-8")).hexdigest()[:16]
    return rid + (f"x{n}" if n > 1 else "")


def unit(seed: int, what: str, rid: str, attempt: int) -> float:
    """A number in [0, 1) for (seed, what, request, attempt): the same in every process."""
    h = hashlib.sha256(canonical_json([seed, what, rid, attempt]).encode("utf-8")).digest()
    return int.from_bytes(h[:8], "big") / 2**64


@dataclass(frozen=True, slots=True)
class Fate:
    """What the endpoint does with one attempt: ``answer`` (after ``latency_s``), ``429`` or ``drop``."""

    action: str
    latency_s: float = 0.0


@dataclass(frozen=True, slots=True)
class ServerBehaviour:
    """Realistic misbehaviour of :class:`~ada.llm.simulated.server.SimulatedServer`.

    Attributes:
        latency_s, jitter_s: each answer takes ``latency_s ± jitter_s`` (uniform, seeded) seconds.
        rate_limited: fraction of attempts answered ``429`` with ``Retry-After: retry_after_s``
            (no header if ``retry_after_s`` is None).
        dropped: fraction of attempts whose connection is closed without an answer.
        failures_per_request: most seeded failures (429 + drops) one request gets.
        n_mode: ``ok`` (n choices), ``ignore`` (one choice whatever ``n``, like Ollama's OpenAI
            endpoint) or ``reject`` (``n > 1`` answered ``n_reject_status`` "Only one completion
            choice is allowed", like llama.cpp's server).
        context_tokens: if set, a prompt (len/4 estimate) plus ``max_tokens`` above it is answered
            400 with a vLLM-style "maximum context length" message.
        seed: seeds every draw.
    """

    latency_s: float = 0.0
    jitter_s: float = 0.0
    rate_limited: float = 0.0
    retry_after_s: float | None = 1.0
    dropped: float = 0.0
    failures_per_request: int = 1
    n_mode: str = "ok"
    n_reject_status: int = 400
    context_tokens: int | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        if self.latency_s < 0 or self.jitter_s < 0:
            raise ConfigError("latency and jitter must be >= 0")
        if not (0 <= self.rate_limited <= 1 and 0 <= self.dropped <= 1):
            raise ConfigError("rate_limited and dropped are fractions in [0, 1]")
        if self.n_mode not in N_MODES:
            raise ConfigError(f"n_mode must be one of {N_MODES}, got {self.n_mode!r}")
        if self.failures_per_request < 0:
            raise ConfigError("failures_per_request must be >= 0")

    def fate(self, rid: str, attempt: int, failures_so_far: int) -> Fate:
        """The seeded fate of attempt ``attempt`` (0-based) of request ``rid``."""
        if failures_so_far < self.failures_per_request:
            if self.dropped and unit(self.seed, "drop", rid, attempt) < self.dropped:
                return Fate("drop")
            if self.rate_limited and unit(self.seed, "429", rid, attempt) < self.rate_limited:
                return Fate("429")
        latency = self.latency_s
        if self.jitter_s:
            latency += self.jitter_s * (2 * unit(self.seed, "latency", rid, attempt) - 1)
        return Fate("answer", max(0.0, latency))
