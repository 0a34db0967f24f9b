"""Retry schedule for transient backend failures: exponential backoff with deterministic jitter.

``delay(attempt) = min(cap_s, base_s * 2**attempt) * (1 + jitter * u)`` where ``u`` in [0, 1) is
derived from ``sha256(jitter_key, attempt)`` — no global randomness, so a run's timing behaviour is
reproducible. ``jitter=0`` disables jitter. A server's ``Retry-After`` (seconds) is honoured up to
``cap_s``. The sleep function is injectable (tests pass ``lambda s: None``).
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass
from typing import Callable

from ada.errors import ConfigError

Sleep = Callable[[float], None]


@dataclass(frozen=True, slots=True)
class RetryPolicy:
    """``max_attempts`` total tries (1 = no retry); delays as in the module docstring."""

    max_attempts: int = 5
    base_s: float = 1.0
    cap_s: float = 30.0
    jitter: float = 0.25

    def __post_init__(self) -> None:
        if self.max_attempts < 1:
            raise ConfigError("RetryPolicy max_attempts must be >= 1")
        if self.base_s < 0 or self.cap_s < 0 or not 0 <= self.jitter <= 1:
            raise ConfigError("RetryPolicy delays must be >= 0 and jitter in [0, 1]")

    def delay(self, attempt: int, *, jitter_key: str = "", retry_after: float | None = None) -> float:
        """Seconds to wait after failed attempt ``attempt`` (0-based)."""
        if retry_after is not None and retry_after >= 0:
            return min(self.cap_s, retry_after)
        d = min(self.cap_s, self.base_s * (2**attempt))
        if self.jitter:
            h = hashlib.sha256(f"{jitter_key}|{attempt}".encode()).digest()
            u = int.from_bytes(h[:8], "big") / 2**64
            d = min(self.cap_s, d * (1 + self.jitter * u))
        return d


def default_sleep(seconds: float) -> None:
    if seconds > 0:
        time.sleep(seconds)
