"""Frozen value types of the LLM seam and the content keys that address one sample.

A request is addressed by its *content* (model, messages, temperature, max_tokens, stop) — not by
where it goes nor by what it is for — plus an explicit sample index ``k`` (like DSPy's
``rollout_id``): sample ``k`` of a request is one value, whatever backend produced it and whether it
came back alone or in a batch.

The :class:`RequestTag` (what the request is *for*: a task id or an operator name) is used by the
backends that answer by meaning rather than by text (published-run replay, the simulated model). It
is not part of :func:`request_key` nor :func:`sample_key`; it enters :func:`cache_key` only for
backends that declare ``keyed_by_tag`` (see ``ada/llm/cache.py``).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import Any, Literal, Sequence, get_args

from ada.errors import ConfigError

SIMULATED_FINGERPRINT = "ada-simulated"
"""``system_fingerprint`` the simulated endpoint puts in every response (so replays stay labelled)."""

SIMULATED_MODEL = "ada-simulated-test-double"
"""The model name requests to the simulated endpoint carry (and so cassettes recorded from it): never
an LLM's name."""

Kind = Literal["goal", "decompose", "operator", "other"]
KINDS: tuple[str, ...] = get_args(Kind)
Role = Literal["system", "user", "assistant"]
ROLES: tuple[str, ...] = get_args(Role)


@dataclass(frozen=True, slots=True)
class ChatMessage:
    """One chat message (``role`` is ``system``, ``user`` or ``assistant``)."""

    role: str
    content: str

    def __post_init__(self) -> None:
        if self.role not in ROLES:
            raise ConfigError(f"ChatMessage role must be one of {ROLES}, got {self.role!r}")
        if not isinstance(self.content, str):
            raise ConfigError(f"ChatMessage content must be str, got {type(self.content).__name__}")

    def as_dict(self) -> dict[str, str]:
        return {"role": self.role, "content": self.content}


@dataclass(frozen=True, slots=True)
class RequestTag:
    """What a request is for: ``kind`` of step, the task id or operator name ``key``, the ``iteration``."""

    kind: str
    key: str
    iteration: int = 0

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ConfigError(f"RequestTag kind must be one of {KINDS}, got {self.kind!r}")
        if not isinstance(self.key, str):
            raise ConfigError("RequestTag key must be a str")
        if not isinstance(self.iteration, int) or isinstance(self.iteration, bool) or self.iteration < 0:
            raise ConfigError(f"RequestTag iteration must be an int >= 0, got {self.iteration!r}")

    def as_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "key": self.key, "iteration": self.iteration}

    def describe(self) -> str:
        return f"{self.kind}:{self.key}@iter{self.iteration}"


def _messages(value: Sequence[ChatMessage | dict[str, str]]) -> tuple[ChatMessage, ...]:
    out = []
    for m in value:
        if isinstance(m, ChatMessage):
            out.append(m)
        elif isinstance(m, dict):
            out.append(ChatMessage(role=m["role"], content=m["content"]))
        else:
            raise ConfigError(f"not a chat message: {m!r}")
    return tuple(out)


@dataclass(frozen=True, slots=True)
class ChatRequest:
    """A chat-completion request. ``n`` is how many samples :meth:`LLM.complete` takes (k = 0..n-1).

    ``messages`` and ``stop`` are normalised to tuples, so a request is hashable. ``n`` and ``tag``
    are not part of the content key: asking 5 samples after 4 re-uses the first 4.
    """

    model: str
    messages: tuple[ChatMessage, ...]
    temperature: float = 1.0
    max_tokens: int | None = None
    n: int = 1
    stop: tuple[str, ...] = ()
    tag: RequestTag | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "messages", _messages(self.messages))
        if isinstance(self.stop, str):
            object.__setattr__(self, "stop", (self.stop,))
        else:
            object.__setattr__(self, "stop", tuple(self.stop))
        object.__setattr__(self, "temperature", float(self.temperature))
        if not self.model:
            raise ConfigError("ChatRequest needs a model name")
        if not self.messages:
            raise ConfigError("ChatRequest needs at least one message")
        if self.n < 1:
            raise ConfigError(f"ChatRequest n must be >= 1, got {self.n}")
        if self.max_tokens is not None and self.max_tokens < 1:
            raise ConfigError(f"ChatRequest max_tokens must be >= 1 or None, got {self.max_tokens}")
        if self.tag is not None and not isinstance(self.tag, RequestTag):
            raise ConfigError("ChatRequest tag must be a RequestTag or None")

    @classmethod
    def from_prompt(cls, model: str, prompt: str, **kwargs: Any) -> "ChatRequest":
        """A one-message (``user``) request, the shape of the published Codex-style prompts."""
        return cls(model=model, messages=(ChatMessage("user", prompt),), **kwargs)

    def content(self) -> dict[str, Any]:
        """The fields that define the request's content (the input of :func:`request_key`)."""
        return {
            "model": self.model,
            "messages": [m.as_dict() for m in self.messages],
            "temperature": self.temperature,
            "max_tokens": self.max_tokens,
            "stop": list(self.stop),
        }

    def prompt_text(self) -> str:
        """All message contents joined (for token estimates and similarity)."""
        return "\n".join(m.content for m in self.messages)


@dataclass(frozen=True, slots=True)
class Completion:
    """Sample ``sample_index`` of a request. ``finish_reason``: ``stop``, ``length``, ``no_proposal``..."""

    text: str
    sample_index: int
    finish_reason: str = "stop"


@dataclass(frozen=True, slots=True)
class Usage:
    """Token counts. ``estimated`` is True when they are the ``len/4`` approximation, not a backend's count."""

    prompt_tokens: int = 0
    completion_tokens: int = 0
    estimated: bool = False

    @property
    def total_tokens(self) -> int:
        return self.prompt_tokens + self.completion_tokens

    def __add__(self, other: "Usage") -> "Usage":
        return Usage(
            self.prompt_tokens + other.prompt_tokens,
            self.completion_tokens + other.completion_tokens,
            self.estimated or other.estimated,
        )


@dataclass(frozen=True, slots=True)
class Provenance:
    """Where an answer came from. ``simulated=True`` marks the test double: its text is never an LLM's.

    ``backend`` is ``openai``, ``cassette``, ``published``, ``simulated`` (also for a cassette or HTTP
    answer produced by the simulated endpoint); ``source`` says which endpoint / file / run and, for
    the simulated model, which error modes were injected; ``cached`` is True for a cache hit.
    """

    backend: str
    source: str
    simulated: bool = False
    cached: bool = False

    def label(self) -> str:
        flags = " [SIMULATED]" if self.simulated else ""
        flags += " [cached]" if self.cached else ""
        return f"{self.backend}: {self.source}{flags}"


@dataclass(frozen=True, slots=True)
class SampleReply:
    """What a backend returns for one (request, k): the completion, its usage and provenance."""

    completion: Completion
    usage: Usage
    provenance: Provenance
    latency_s: float = 0.0


@dataclass(frozen=True, slots=True)
class ChatResponse:
    """All samples k = 0..n-1 of a request, with summed usage and latency.

    ``provenance`` is the common provenance (``simulated`` if any sample is simulated);
    ``sample_provenance`` holds each sample's own.
    """

    request_key: str
    completions: tuple[Completion, ...]
    usage: Usage
    latency_s: float
    provenance: Provenance
    sample_provenance: tuple[Provenance, ...] = field(default=())

    @property
    def texts(self) -> tuple[str, ...]:
        return tuple(c.text for c in self.completions)


def canonical_json(value: Any) -> str:
    """Deterministic JSON: sorted keys, no whitespace, UTF-8 kept (the input of every content hash)."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)


def sha256_hex(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def request_key(req: ChatRequest) -> str:
    """sha256 of the canonical JSON of (model, messages, temperature, max_tokens, stop)."""
    return sha256_hex(canonical_json(req.content()))


def sample_key(req: ChatRequest, k: int) -> str:
    """The content key of sample ``k`` of ``req``: sha256 of (request_key, k)."""
    if k < 0:
        raise ConfigError(f"sample index must be >= 0, got {k}")
    return sha256_hex(canonical_json({"request": request_key(req), "sample": int(k)}))


def cache_key(req: ChatRequest, k: int, *, namespace: str = "llm", include_tag: bool = False) -> str:
    """The cache key of sample ``k``: (namespace, request content, k) and — only when the backend
    answers by tag (published replay, simulated model) — the tag, since two tasks with the same
    prompt text must not share a published or simulated answer."""
    payload: dict[str, Any] = {"ns": namespace, "request": req.content(), "sample": int(k)}
    if include_tag:
        payload["tag"] = req.tag.as_dict() if req.tag is not None else None
    return sha256_hex(canonical_json(payload))
