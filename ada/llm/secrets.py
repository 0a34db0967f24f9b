"""Keeping API keys out of cassettes, logs and messages.

:func:`scrub` replaces the known secrets — the configured key, the values of the key environment
variables — and anything shaped like an OpenAI-style key (``sk-`` followed by at least 8 key
characters, at a word start: ``desk-lamp`` is left alone) by ``<REDACTED>``.
"""

from __future__ import annotations

import os
import re
from typing import Iterable

REDACTED = "<REDACTED>"
KEY_ENV_VARS = ("ADA_OPENAI_API_KEY", "OPENAI_API_KEY")
KEY_PATTERN = re.compile(r"(?<![A-Za-z0-9_-])sk-[A-Za-z0-9_-]{8,}")
"""OpenAI-style keys (``sk-...``, ``sk-proj-...``); also ada's own placeholder ``sk-no-key-needed``."""
BEARER_PATTERN = re.compile(r"(?i)(bearer\s+)[A-Za-z0-9._~+/=-]{8,}")


def known_secrets(*extra: str | None) -> list[str]:
    """The key values to redact: ``extra`` plus the key environment variables (8+ characters only,
    longest first, so a short value never mangles ordinary text)."""
    vals = {v for v in extra if v}
    for name in KEY_ENV_VARS:
        v = os.environ.get(name)
        if v:
            vals.add(v)
    return sorted((v for v in vals if len(v) >= 8), key=len, reverse=True)


def scrub(text: str, secrets: Iterable[str] = ()) -> str:
    """``text`` with every secret, key-shaped token and bearer token replaced by ``<REDACTED>``."""
    for s in secrets:
        if s:
            text = text.replace(s, REDACTED)
    text = KEY_PATTERN.sub(REDACTED, text)
    return BEARER_PATTERN.sub(lambda m: m.group(1) + REDACTED, text)
