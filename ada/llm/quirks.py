"""How OpenAI-compatible servers say what they cannot do: ``n > 1`` refused, prompts too long.

Recognised from the HTTP status and the error text (as of the servers' sources and docs that could
be checked here, see ``docs/llm.md``):

- ``n > 1``: llama.cpp's server throws "Only one completion choice is allowed" (HTTP 500 in older
  builds, 400 "Illegal param: only one completion choice is allowed" in newer ones); Ollama's
  OpenAI endpoint ignores ``n`` and returns one choice (detected by counting choices, not here).
- context length: OpenAI answers 400 with code ``context_length_exceeded`` ("This model's maximum
  context length is ... tokens"); vLLM 400 "This model's maximum context length is N tokens. However,
  you requested M tokens ..." or "'max_tokens' ... is too large"; llama.cpp 400
  ``exceed_context_size_error`` "request (N tokens) exceeds the available context size (M tokens)".
  Ollama truncates the prompt to its ``num_ctx`` silently (see :func:`looks_truncated`).

A false positive costs little: a batch wrongly judged "n unsupported" is re-asked one sample per
call, and any real error then surfaces from those calls.
"""

from __future__ import annotations

import re
from urllib.parse import urlparse

_N_REFUSED = re.compile(
    r"only one (completion )?choice"
    r"|\bn\b\W{0,3}\s*(must|should|has to|can only)\s+be\s+1"
    r"|\bn\s*(>|!=)\s*1"
    r"|(parameter|argument|field|param)[:\s]+['\"`]?n['\"`]?\b"
    r"|['\"`]n['\"`]\s+(is\s+)?(not supported|unsupported|must)"
    r"|multiple (choices|completions)",
    re.IGNORECASE,
)
_CONTEXT = re.compile(
    r"context[ _-]?length|context[ _-]window|context size|maximum context|exceed_context_size"
    r"|too many tokens|prompt is too long|input is too long|reduce the length"
    r"|max_tokens'? (or '?max_completion_tokens'? )?(is )?too large",
    re.IGNORECASE,
)
N_STATUSES = frozenset({400, 422, 500, 501})
CONTEXT_STATUSES = frozenset({400, 413, 422})


def refuses_n(status: int, message: str) -> bool:
    """True if an HTTP error to a request with ``n > 1`` says the server cannot give several choices."""
    return status in N_STATUSES and bool(_N_REFUSED.search(message or ""))


def is_context_length_error(status: int, message: str) -> bool:
    """True if an HTTP error says prompt + ``max_tokens`` exceed the model's context."""
    return status in CONTEXT_STATUSES and bool(_CONTEXT.search(message or ""))


def looks_truncated(reported_prompt_tokens: int, estimated_prompt_tokens: int) -> bool:
    """True if a server counted far fewer prompt tokens than the prompt has (``len/4`` estimate):
    the sign of a server that cuts prompts to its context silently (Ollama's ``num_ctx``)."""
    return estimated_prompt_tokens >= 1000 and 0 < reported_prompt_tokens * 2 < estimated_prompt_tokens


def endpoint_label(url: str) -> str:
    """An endpoint as it may appear in provenance, cassettes and run directories: no port, no
    credentials, no query; a local host is ``localhost`` (a test server's random port never shows)."""
    p = urlparse(url)
    host = p.hostname or ""
    if host in {"localhost", "::1"} or host.startswith("127."):
        host = "localhost"
    return f"{p.scheme or 'http'}://{host}{p.path.rstrip('/')}"


def safe_url(url: str) -> str:
    """``url`` for messages and logs: host and port kept, credentials, query and fragment removed
    (an ``?api-key=`` or ``user:key@`` never reaches a log)."""
    p = urlparse(url)
    host = p.hostname or ""
    if ":" in host:  # IPv6
        host = f"[{host}]"
    port = f":{p.port}" if p.port else ""
    return f"{p.scheme or 'http'}://{host}{port}{p.path.rstrip('/')}"
