"""OpenAI-compatible chat completions over HTTP, through the official ``openai`` client.

Configuration (explicit arguments win over the environment; ``ADA_``-prefixed variables win over the
plain ones):

==========================  ==============================================================
``ADA_OPENAI_API_KEY``       API key (else ``OPENAI_API_KEY``). Never logged nor shown in reprs.
``ADA_OPENAI_BASE_URL``      endpoint, e.g. ``http://127.0.0.1:8000/v1`` (else ``OPENAI_BASE_URL``,
                             else ``https://api.openai.com/v1``).
``ADA_OPENAI_MODEL``         default model for probes / :meth:`LLM.request` (else ``OPENAI_MODEL``,
                             else ``gpt-3.5-turbo-16k``).
==========================  ==============================================================

A local endpoint (``localhost`` / ``127.0.0.1``) or a cassette replay needs no key: a placeholder is
sent. Any other endpoint without a key is a :class:`~ada.errors.ConfigError`.

Per-sample addressing (``sample_mode="per_call"``, the default): sample ``k`` is its own call with
``n=1`` and ``seed = seed_base + k`` in the body, so a cassette (which matches on the body) and the
server both see which sample is asked. ``sample_mode="batch"`` asks ``n=len(ks)`` samples in one call
with ``seed = seed_base + ks[0]`` (cheaper prompts; sample ``k`` is then only reproducible as part of
the same batch).

``send_tag=True`` adds ``"metadata": {"ada_kind", "ada_key", "ada_iteration", "ada_sample"}`` to the
body (off by default; on for the simulated endpoint, which answers from the tag).

Transient failures (HTTP 408/409/429/5xx, timeouts, connection errors) are retried with
:class:`~ada.llm.retry.RetryPolicy`; after the last try an :class:`~ada.errors.LLMConnectionError`
names the endpoint, the attempts and the last error (never the key). Other HTTP errors raise
:class:`~ada.errors.LLMError` at once.
"""

from __future__ import annotations

import logging
import os
import time
from dataclasses import dataclass, field, replace
from typing import Any, Mapping, Sequence
from urllib.parse import urlparse

import openai

from ada.errors import ConfigError, LLMConnectionError, LLMError
from ada.llm.accounting import approx_tokens, approx_usage
from ada.llm.backend import BaseBackend
from ada.llm.retry import RetryPolicy, Sleep, default_sleep
from ada.llm.types import SIMULATED_FINGERPRINT, ChatRequest, Completion, Provenance, SampleReply, Usage

log = logging.getLogger("ada.llm.openai")

DEFAULT_BASE_URL = "https://api.openai.com/v1"
DEFAULT_MODEL = "gpt-3.5-turbo-16k"
PLACEHOLDER_KEY = "sk-no-key-needed"
RETRY_STATUS = frozenset({408, 409, 429, 500, 502, 503, 504})


def _first_env(env: Mapping[str, str], *names: str) -> str | None:
    for n in names:
        v = env.get(n)
        if v:
            return v
    return None


def is_local_url(url: str | None) -> bool:
    if not url:
        return False
    host = urlparse(url).hostname or ""
    return host in {"localhost", "127.0.0.1", "::1"} or host.startswith("127.")


def mask(secret: str | None) -> str:
    """How a key appears in reprs and messages."""
    return "None" if not secret else "'***'"


@dataclass(frozen=True, slots=True)
class OpenAIConfig:
    """Settings of :class:`OpenAIBackend` (the key is masked in ``repr``)."""

    model: str = DEFAULT_MODEL
    base_url: str | None = None
    api_key: str | None = field(default=None, repr=False)
    timeout_s: float = 120.0
    retry: RetryPolicy = field(default_factory=RetryPolicy)
    send_tag: bool = False
    sample_mode: str = "per_call"
    seed_base: int = 0
    require_key: bool = True

    def __post_init__(self) -> None:
        if self.sample_mode not in ("per_call", "batch"):
            raise ConfigError(f"sample_mode must be 'per_call' or 'batch', got {self.sample_mode!r}")

    def __repr__(self) -> str:
        return (
            f"OpenAIConfig(model={self.model!r}, base_url={self.endpoint!r}, api_key={mask(self.api_key)}, "
            f"send_tag={self.send_tag}, sample_mode={self.sample_mode!r}, retry={self.retry!r})"
        )

    @property
    def endpoint(self) -> str:
        return (self.base_url or DEFAULT_BASE_URL).rstrip("/")

    @classmethod
    def from_env(cls, env: Mapping[str, str] | None = None, **overrides: Any) -> "OpenAIConfig":
        """Fill ``model``, ``base_url`` and ``api_key`` from the environment unless given (non-None)."""
        env = os.environ if env is None else env
        given = {k: v for k, v in overrides.items() if v is not None}
        given.setdefault("api_key", _first_env(env, "ADA_OPENAI_API_KEY", "OPENAI_API_KEY"))
        given.setdefault("base_url", _first_env(env, "ADA_OPENAI_BASE_URL", "OPENAI_BASE_URL"))
        given.setdefault("model", _first_env(env, "ADA_OPENAI_MODEL", "OPENAI_MODEL") or DEFAULT_MODEL)
        return cls(**given)


def _retry_after(err: BaseException) -> float | None:
    resp = getattr(err, "response", None)
    headers = getattr(resp, "headers", None)
    if not headers:
        return None
    value = headers.get("retry-after")
    try:
        return float(value) if value is not None else None
    except ValueError:
        return None


class OpenAIBackend(BaseBackend):
    """The live HTTP adapter. ``sleep`` is injectable; ``http_client`` may be an ``httpx2.Client``."""

    name = "openai"
    keyed_by_tag = False
    cache_namespace = "llm"
    simulated = False

    def __init__(self, config: OpenAIConfig | None = None, *, sleep: Sleep | None = None, http_client: Any = None):
        config = config or OpenAIConfig.from_env()
        if not config.api_key:
            if config.require_key and not is_local_url(config.base_url):
                raise ConfigError(
                    f"no API key for {config.endpoint}: set ADA_OPENAI_API_KEY or OPENAI_API_KEY "
                    "(or use a local endpoint / a cassette)"
                )
            config = replace(config, api_key=PLACEHOLDER_KEY)
        self.config = config
        self.default_model = config.model
        self._sleep = sleep or default_sleep
        self._client = openai.OpenAI(
            api_key=config.api_key,
            base_url=config.endpoint,
            timeout=config.timeout_s,
            max_retries=0,  # retries are ours: deterministic, logged, typed
            http_client=http_client,
        )

    @property
    def batches(self) -> bool:  # type: ignore[override]
        return self.config.sample_mode == "batch"

    @property
    def api_key(self) -> str:
        return self.config.api_key or ""

    def describe(self) -> str:
        return f"openai model={self.config.model} endpoint={self.config.endpoint}"

    def body(self, request: ChatRequest, ks: Sequence[int]) -> dict[str, Any]:
        """The keyword arguments sent to ``chat.completions.create`` for samples ``ks``."""
        kwargs: dict[str, Any] = {
            "model": request.model,
            "messages": [m.as_dict() for m in request.messages],
            "temperature": request.temperature,
            "n": len(ks),
            "seed": self.config.seed_base + ks[0],
        }
        if request.max_tokens is not None:
            kwargs["max_tokens"] = request.max_tokens
        if request.stop:
            kwargs["stop"] = list(request.stop)
        if self.config.send_tag and request.tag is not None:
            kwargs["extra_body"] = {
                "metadata": {
                    "ada_kind": request.tag.kind,
                    "ada_key": request.tag.key,
                    "ada_iteration": str(request.tag.iteration),
                    "ada_sample": str(ks[0]),
                }
            }
        return kwargs

    def sample(self, request: ChatRequest, k: int) -> SampleReply:
        return self._call(request, [k])[0]

    def samples(self, request: ChatRequest, ks: Sequence[int]) -> list[SampleReply]:
        ks = list(ks)
        if not ks:
            return []
        if self.config.sample_mode == "batch":
            return self._call(request, ks)
        return [self._call(request, [k])[0] for k in ks]

    # -- internals -------------------------------------------------------------------------------

    def _scrub(self, text: str) -> str:
        key = self.config.api_key
        return text.replace(key, "<REDACTED>") if key else text

    def _call(self, request: ChatRequest, ks: list[int]) -> list[SampleReply]:
        kwargs = self.body(request, ks)
        policy = self.config.retry
        what = f"{request.tag.describe() if request.tag else 'request'} sample {ks[0]}"
        last: str = ""
        for attempt in range(policy.max_attempts):
            t0 = time.perf_counter()
            try:
                resp = self._client.chat.completions.create(**kwargs)
            except openai.APIStatusError as err:
                status = err.status_code
                if status not in RETRY_STATUS:
                    raise LLMError(
                        f"{self.config.endpoint} answered HTTP {status} for {what}: {self._scrub(str(err))}"
                    ) from None
                last = f"HTTP {status}: {self._scrub(str(err))}"
                retry_after = _retry_after(err)
            except (openai.APITimeoutError, openai.APIConnectionError) as err:
                cause = err.__cause__
                last = f"{type(err).__name__}: {self._scrub(str(err))}" + (
                    f" ({type(cause).__name__}: {self._scrub(str(cause))})" if cause else ""
                )
                retry_after = None
            else:
                latency = time.perf_counter() - t0
                return self._replies(request, ks, resp, latency)
            if attempt + 1 < policy.max_attempts:
                delay = policy.delay(attempt, jitter_key=f"{request.model}|{ks[0]}", retry_after=retry_after)
                log.warning(
                    "%s: attempt %d/%d for %s failed (%s); retrying in %.2fs",
                    self.config.endpoint, attempt + 1, policy.max_attempts, what, last, delay,
                )
                self._sleep(delay)
        raise LLMConnectionError(
            f"{self.config.endpoint} failed {policy.max_attempts} attempt(s) for {what}; last error: {last}"
        )

    def _replies(self, request: ChatRequest, ks: list[int], resp: Any, latency: float) -> list[SampleReply]:
        choices = sorted(resp.choices or [], key=lambda c: c.index)
        if len(choices) < len(ks):
            raise LLMError(
                f"{self.config.endpoint} returned {len(choices)} choice(s) for {len(ks)} requested sample(s)"
            )
        simulated = getattr(resp, "system_fingerprint", None) == SIMULATED_FINGERPRINT
        prov = Provenance(
            backend="simulated" if simulated else self.name,
            source=f"{self.config.endpoint}" + (" (simulated endpoint)" if simulated else ""),
            simulated=simulated,
        )
        texts = [(c.message.content or "") if c.message is not None else "" for c in choices[: len(ks)]]
        usage = getattr(resp, "usage", None)
        usages: list[Usage]
        if usage is None:
            usages = [approx_usage(request, t) for t in texts]
            if len(ks) > 1:
                usages = [usages[0]] + [Usage(0, u.completion_tokens, True) for u in usages[1:]]
        elif len(ks) == 1:
            usages = [Usage(int(usage.prompt_tokens or 0), int(usage.completion_tokens or 0))]
        else:
            # one batch call: prompt tokens on the first sample, completion tokens split by length
            total_c = int(usage.completion_tokens or 0)
            weights = [max(1, approx_tokens(t)) for t in texts]
            shares = [total_c * w // sum(weights) for w in weights]
            shares[-1] += total_c - sum(shares)
            usages = [
                Usage(int(usage.prompt_tokens or 0) if i == 0 else 0, shares[i]) for i in range(len(ks))
            ]
        out = []
        for i, k in enumerate(ks):
            c = choices[i]
            out.append(
                SampleReply(
                    completion=Completion(texts[i], k, c.finish_reason or "stop"),
                    usage=usages[i],
                    provenance=prov,
                    latency_s=latency if i == 0 else 0.0,
                )
            )
        return out
