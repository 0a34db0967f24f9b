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

Transient failures (HTTP 408/409/429/5xx, timeouts, dropped connections) are retried here, with
:class:`~ada.llm.retry.RetryPolicy` (``Retry-After`` / ``retry-after-ms`` honoured up to the cap);
the ``openai`` client's own retries are off (``max_retries=0``), so nothing is retried twice. After
the last try an :class:`~ada.errors.LLMConnectionError` names the endpoint, the attempts and the last
error (never the key). A prompt that does not fit the model's context raises
:class:`~ada.llm.errors.ContextLengthExceeded` (prompt size and model named); other HTTP errors raise
:class:`~ada.errors.LLMError` at once. ``timeout_s`` (``--llm-timeout``) bounds each HTTP request; a
timeout is a retry trigger, then a failure of the step — never a planning result. When every attempt
timed out the error is an :class:`~ada.llm.errors.LLMRequestTimeout` whose message names the likely
cause: with more than one request of this backend in flight, requests queued inside a server that
answers one at a time (llama.cpp's default), so the timeout also counted the wait — use
``--llm-concurrency 1`` or what ``ada llm check`` measures (:func:`measure_parallelism`); with one in
flight, a long generation or a stalled server. Requests are not streamed (docs/llm.md, "Real
servers", says why), so "no first byte yet" and "stalled mid-answer" are told apart only by
``ada llm check``'s streamed probe, not per request.

Servers that cannot give ``n > 1`` choices (Ollama's OpenAI endpoint ignores ``n``; llama.cpp's
server refuses it) are detected in ``sample_mode="batch"`` — fewer choices than asked, or an error
about ``n`` — and the backend falls back, for the rest of its life, to one call per sample with
``seed = seed_base + k`` (:attr:`OpenAIBackend.n_unsupported`).

Provenance names the endpoint without port (:func:`~ada.llm.quirks.endpoint_label`), so run
directories do not depend on the port a server happened to get.
"""

from __future__ import annotations

import logging
import os
import threading
import time
from dataclasses import dataclass, field, replace
from typing import Any, Mapping, Sequence
from urllib.parse import urlparse

import openai

from ada.errors import ConfigError, LLMConnectionError, LLMError
from ada.llm import quirks
from ada.llm.accounting import approx_prompt_tokens, approx_tokens
from ada.llm.backend import BaseBackend
from ada.llm.client import DEFAULT_TIMEOUT_S
from ada.llm.errors import ContextLengthExceeded, LLMRequestTimeout, describe_call, timeout_advice
from ada.llm.retry import RetryPolicy, Sleep, default_sleep
from ada.llm.secrets import known_secrets, scrub
from ada.llm.tokens import count_usage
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
    timeout_s: float = DEFAULT_TIMEOUT_S
    retry: RetryPolicy = field(default_factory=RetryPolicy)
    send_tag: bool = False
    sample_mode: str = "per_call"
    seed_base: int = 0
    require_key: bool = True

    def __post_init__(self) -> None:
        if self.sample_mode not in ("per_call", "batch"):
            raise ConfigError(f"sample_mode must be 'per_call' or 'batch', got {self.sample_mode!r}")
        if not self.timeout_s > 0:
            raise ConfigError(f"the LLM request timeout must be > 0 seconds, got {self.timeout_s!r}")

    def __repr__(self) -> str:
        return (
            f"OpenAIConfig(model={self.model!r}, base_url={quirks.safe_url(self.endpoint)!r}, api_key={mask(self.api_key)}, "
            f"send_tag={self.send_tag}, sample_mode={self.sample_mode!r}, timeout_s={self.timeout_s}, "
            f"retry={self.retry!r})"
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
    """Seconds the server asked to wait (``retry-after-ms`` or ``retry-after`` in seconds), if any."""
    resp = getattr(err, "response", None)
    headers = getattr(resp, "headers", None)
    if not headers:
        return None
    for name, scale in (("retry-after-ms", 1000.0), ("retry-after", 1.0)):
        value = headers.get(name)
        if value is None:
            continue
        try:
            return max(0.0, float(value) / scale)
        except ValueError:
            continue
    return None


class OpenAIBackend(BaseBackend):
    """The live HTTP adapter. ``sleep`` is injectable; ``http_client`` may be an ``httpx2.Client``."""

    name = "openai"
    keyed_by_tag = False
    cache_namespace = "llm"
    simulated = False
    concurrent = True
    remote = True

    def __init__(self, config: OpenAIConfig | None = None, *, sleep: Sleep | None = None, http_client: Any = None):
        config = config or OpenAIConfig.from_env()
        if not config.api_key:
            if config.require_key and not is_local_url(config.base_url):
                raise ConfigError(
                    f"no API key for {quirks.safe_url(config.endpoint)}: set ADA_OPENAI_API_KEY or OPENAI_API_KEY "
                    "(or use a local endpoint / a cassette)"
                )
            config = replace(config, api_key=PLACEHOLDER_KEY)
        self.config = config
        self.default_model = config.model
        self._sleep = sleep or default_sleep
        self._lock = threading.Lock()
        self._n_unsupported = False
        self._warned_truncation = False
        self._in_flight = 0  # HTTP requests of this backend now waiting for the endpoint (any thread)
        self._client = openai.OpenAI(
            api_key=config.api_key,
            base_url=config.endpoint,  # the real URL; messages and logs use self.where
            timeout=config.timeout_s,
            max_retries=0,  # retries are ours: deterministic, logged, typed
            http_client=http_client,
        )

    @property
    def batches(self) -> bool:  # type: ignore[override]
        return self.config.sample_mode == "batch" and not self._n_unsupported

    @property
    def n_unsupported(self) -> bool:
        """True once the server was seen to ignore or refuse ``n > 1`` (one call per sample from then on)."""
        return self._n_unsupported

    @property
    def endpoint_label(self) -> str:
        """The endpoint without port or credentials (what provenance shows)."""
        return quirks.endpoint_label(self.config.endpoint)

    @property
    def where(self) -> str:
        """The endpoint as messages and logs show it (no credentials, no query)."""
        return quirks.safe_url(self.config.endpoint)

    @property
    def api_key(self) -> str:
        return self.config.api_key or ""

    def describe(self) -> str:
        return f"openai model={self.config.model} endpoint={self.where}"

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
        return scrub(text, known_secrets(self.config.api_key))

    def _remember_n_unsupported(self, why: str) -> None:
        with self._lock:
            first = not self._n_unsupported
            self._n_unsupported = True
        if first:
            log.warning("%s does not give n > 1 choices (%s); asking one sample per call (seed = seed_base + k) "
                        "from now on", self.where, why)

    def _singles(self, request: ChatRequest, ks: Sequence[int]) -> list[SampleReply]:
        return [self._call(request, [k])[0] for k in ks]

    def _context_error(self, request: ChatRequest, ks: list[int], status: int, message: str) -> ContextLengthExceeded:
        approx = approx_prompt_tokens(request)
        mt = request.max_tokens
        return ContextLengthExceeded(
            f"{self.where} refused {describe_call(request, ks[0])} (HTTP {status}): the prompt "
            f"(~{approx} tokens, len/4 estimate) plus max_tokens={mt if mt is not None else 'unset'} does not fit "
            f"the context of model {request.model}. Shorten the prompt (fewer examples), lower max_tokens, or "
            f"serve the model with a longer context (vLLM --max-model-len; llama.cpp -c, which --parallel "
            f"divides among slots; Ollama num_ctx / OLLAMA_CONTEXT_LENGTH). Server said: {message[:400]}",
            model=request.model, prompt_tokens=approx, max_tokens=mt,
            endpoint=self.endpoint_label, server_message=message[:2000],
        )

    def _create(self, kwargs: dict[str, Any]) -> Any:
        """One HTTP request, counted in :attr:`_in_flight`. A timeout carries ``ada_in_flight``: the
        most requests of this backend that were in flight while it waited (itself included), which
        is what tells "queued behind the others" from "slow on its own" (:func:`timeout_advice`)."""
        with self._lock:
            self._in_flight += 1
            at_send = self._in_flight
        try:
            return self._client.chat.completions.create(**kwargs)
        except openai.APITimeoutError as err:
            with self._lock:
                err.ada_in_flight = max(at_send, self._in_flight)  # type: ignore[attr-defined]
            raise
        finally:
            with self._lock:
                self._in_flight -= 1

    def _call(self, request: ChatRequest, ks: list[int]) -> list[SampleReply]:
        if len(ks) > 1 and self._n_unsupported:
            return self._singles(request, ks)
        kwargs = self.body(request, ks)
        policy = self.config.retry
        what = describe_call(request, ks[0]) + (f" (+{len(ks) - 1} more samples, n={len(ks)})" if len(ks) > 1 else "")
        last: str = ""
        timed_out = 0  # attempts that ended by the request timeout
        crowd = 1  # the most requests in flight to the endpoint seen by a timed-out attempt
        for attempt in range(policy.max_attempts):
            t0 = time.perf_counter()
            try:
                resp = self._create(kwargs)
            except openai.APIStatusError as err:
                status = err.status_code
                message = self._scrub(str(err))
                if quirks.is_context_length_error(status, message):
                    raise self._context_error(request, ks, status, message) from None
                if len(ks) > 1 and quirks.refuses_n(status, message):
                    self._remember_n_unsupported(f"HTTP {status}: {message[:200]}")
                    return self._singles(request, ks)
                if status not in RETRY_STATUS:
                    raise LLMError(f"{self.where} answered HTTP {status} for {what}: {message}") from None
                last = f"HTTP {status}: {message}"
                retry_after = _retry_after(err)
            except (openai.APITimeoutError, openai.APIConnectionError) as err:
                cause = err.__cause__
                last = f"{type(err).__name__}: {self._scrub(str(err))}" + (
                    f" ({type(cause).__name__}: {self._scrub(str(cause))})" if cause else ""
                )
                if isinstance(err, openai.APITimeoutError):
                    last += f" [timeout {self.config.timeout_s:g}s]"
                    timed_out += 1
                    crowd = max(crowd, int(getattr(err, "ada_in_flight", 1)))
                retry_after = None
            except openai.APIError as err:  # e.g. a response that is not a chat completion
                raise LLMError(f"{self.where} gave an unusable answer for {what}: "
                               f"{type(err).__name__}: {self._scrub(str(err))}") from None
            else:
                latency = time.perf_counter() - t0
                choices = list(resp.choices or [])
                if len(ks) > 1 and 0 < len(choices) < len(ks):
                    self._remember_n_unsupported(f"{len(choices)} choice(s) for n={len(ks)}")
                    got = self._replies(request, ks[: len(choices)], resp, latency)
                    return got + self._singles(request, ks[len(choices):])
                return self._replies(request, ks, resp, latency)
            if attempt + 1 < policy.max_attempts:
                delay = policy.delay(attempt, jitter_key=f"{request.model}|{ks[0]}", retry_after=retry_after)
                log.warning(
                    "%s: attempt %d/%d for %s failed (%s); retrying in %.2fs",
                    self.where, attempt + 1, policy.max_attempts, what, last, delay,
                )
                self._sleep(delay)
        message = f"{self.where} failed {policy.max_attempts} attempt(s) for {what}; last error: {last}"
        if timed_out:
            raise LLMRequestTimeout(
                f"{message} ({timed_out} of {policy.max_attempts} attempt(s) timed out; "
                f"{timeout_advice(self.config.timeout_s, crowd)})",
                timeout_s=self.config.timeout_s, attempts=policy.max_attempts, in_flight=crowd,
                endpoint=self.endpoint_label,
            )
        raise LLMConnectionError(message)

    def _replies(self, request: ChatRequest, ks: list[int], resp: Any, latency: float) -> list[SampleReply]:
        choices = sorted(resp.choices or [], key=lambda c: c.index)
        if len(choices) < len(ks):
            raise LLMError(
                f"{self.where} returned {len(choices)} choice(s) for {len(ks)} requested sample(s)"
            )
        simulated = getattr(resp, "system_fingerprint", None) == SIMULATED_FINGERPRINT
        prov = Provenance(
            backend="simulated" if simulated else self.name,
            source=self.endpoint_label + (" (simulated endpoint)" if simulated else ""),
            simulated=simulated,
        )
        texts = [(c.message.content or "") if c.message is not None else "" for c in choices[: len(ks)]]
        usage = getattr(resp, "usage", None)
        usages: list[Usage]
        if usage is None:
            usages = [count_usage(request, t) for t in texts]  # the model's tokenizer if at hand
            if len(ks) > 1:
                usages = [usages[0]] + [Usage(0, u.completion_tokens, u.estimated) for u in usages[1:]]
        elif len(ks) == 1:
            usages = [Usage(int(usage.prompt_tokens or 0), int(usage.completion_tokens or 0))]
            self._check_truncation(request, usages[0].prompt_tokens)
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

    def _check_truncation(self, request: ChatRequest, reported: int) -> None:
        if self._warned_truncation or not quirks.looks_truncated(reported, approx_prompt_tokens(request)):
            return
        self._warned_truncation = True
        log.warning(
            "%s counted %d prompt tokens for a prompt of ~%d (len/4): the server may be cutting prompts to its "
            "context silently (Ollama: raise num_ctx / OLLAMA_CONTEXT_LENGTH)", self.where, reported,
            approx_prompt_tokens(request),
        )


# -- how many requests does the endpoint serve at once? (``ada llm check``) -------------------------

PARALLEL_PROBE_PROMPT = "Count from 1 to 50, separated by spaces."
MIN_PROBE_S = 0.05
"""Below this latency of one request alone the probe cannot tell queueing from overhead (and a
queue of such answers cannot cost a timeout): every level counts as served at once."""


@dataclass(frozen=True, slots=True)
class ParallelLevel:
    """``k`` identical short requests sent at the same instant: ``wall_s`` until the last answer,
    ``latencies_s`` per request (sorted), ``completion_tokens`` in total, ``errors`` (scrubbed)."""

    k: int
    wall_s: float
    latencies_s: tuple[float, ...]
    completion_tokens: int
    errors: tuple[str, ...] = ()

    @property
    def per_answer_s(self) -> float:
        return self.wall_s / self.k


@dataclass(frozen=True, slots=True)
class ParallelismReport:
    """What :func:`measure_parallelism` saw. ``served_at_once``: the largest estimate over the levels
    of ``k * t1 / wall_k`` (``t1`` the latency of one request alone), rounded and capped at ``k`` —
    1 for a server that answers one request at a time, ``k`` for one that serves them together.
    ``recommended``: the ``--llm-concurrency`` to use (``served_at_once``; the default 8 when every
    tested level was served at once). ``first_token_s`` / ``stream_total_s``: one streamed request
    alone (None if the server does not stream): the time to the first token vs the whole answer."""

    levels: tuple[ParallelLevel, ...]
    single_s: float
    served_at_once: int
    recommended: int
    first_token_s: float | None = None
    stream_total_s: float | None = None

    def estimate(self, level: ParallelLevel) -> float:
        return level.k * self.single_s / level.wall_s if level.wall_s > 0 else float(level.k)


def _parallel_request(backend: "OpenAIBackend", model: str, max_tokens: int, i: int) -> dict[str, Any]:
    return {
        "model": model,
        "messages": [{"role": "user", "content": PARALLEL_PROBE_PROMPT}],
        "temperature": 0.0,
        "max_tokens": max_tokens,
        "seed": backend.config.seed_base + i,
    }


def _timed(backend: "OpenAIBackend", kwargs: dict[str, Any]) -> tuple[float, int, str]:
    t0 = time.perf_counter()
    try:
        resp = backend._client.chat.completions.create(**kwargs)
    except openai.APIError as err:
        return time.perf_counter() - t0, 0, f"{type(err).__name__}: {backend._scrub(str(err))[:200]}"
    dt = time.perf_counter() - t0
    usage = getattr(resp, "usage", None)
    toks = int(getattr(usage, "completion_tokens", 0) or 0) if usage is not None else 0
    return dt, toks, ""


def _streamed(backend: "OpenAIBackend", kwargs: dict[str, Any]) -> tuple[float | None, float | None]:
    """Time to the first content token and to the end of one streamed answer (None, None if the
    server refuses to stream). Only ever one request at a time: llama-cpp-python's server cuts a
    streamed answer short when another request arrives (``interrupt_requests``, on by default)."""
    t0 = time.perf_counter()
    first = None
    try:
        stream = backend._client.chat.completions.create(stream=True, **kwargs)
        for chunk in stream:
            delta = chunk.choices[0].delta.content if chunk.choices and chunk.choices[0].delta else None
            if first is None and delta:
                first = time.perf_counter() - t0
    except (openai.APIError, AttributeError, IndexError):
        return None, None
    return first, time.perf_counter() - t0


def measure_parallelism(backend: "OpenAIBackend", *, model: str | None = None, levels: Sequence[int] = (1, 2, 4),
                        max_tokens: int = 24, stream_probe: bool = True) -> ParallelismReport:
    """Send ``k`` short requests at once for each ``k`` in ``levels`` (after one warm-up request) and
    estimate how many the server answers at the same time (see :class:`ParallelismReport`). These
    requests bypass the cache, the budget and any recording: they are a measurement, not answers."""
    model = model or backend.default_model
    levels = sorted({int(k) for k in levels if int(k) >= 1}) or [1]
    _timed(backend, _parallel_request(backend, model, max_tokens, 0))  # warm-up: load, prompt cache
    singles = [_timed(backend, _parallel_request(backend, model, max_tokens, 0))[0] for _ in range(2)]
    single = sorted(singles)[0]
    measured: list[ParallelLevel] = []
    for k in levels:
        barrier = threading.Barrier(k)
        out: list[tuple[float, float, int, str]] = [(0.0, 0.0, 0, "")] * k

        def one(i: int) -> None:
            kwargs = _parallel_request(backend, model, max_tokens, 0)
            barrier.wait()
            t0 = time.perf_counter()
            dt, toks, err = _timed(backend, kwargs)
            out[i] = (t0, t0 + dt, toks, err)

        threads = [threading.Thread(target=one, args=(i,), daemon=True) for i in range(k)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        wall = max(o[1] for o in out) - min(o[0] for o in out)
        measured.append(ParallelLevel(k, wall, tuple(sorted(o[1] - o[0] for o in out)), sum(o[2] for o in out),
                                      tuple(o[3] for o in out if o[3])))
    report = ParallelismReport(tuple(measured), single, 1, 1)
    served = 1
    for lv in measured:
        if not lv.errors:
            served = max(served, min(lv.k, int(round(report.estimate(lv)))))
    top = max(lv.k for lv in measured)
    if single < MIN_PROBE_S:  # too fast to tell queueing from overhead; and queueing cannot cost a timeout
        served = top
    recommended = served if served < top else max(top, 8)  # 8: ada's default concurrency
    first = total = None
    if stream_probe:
        first, total = _streamed(backend, _parallel_request(backend, model, max_tokens, 0))
    return ParallelismReport(tuple(measured), single, served, recommended, first, total)


AUTO_PROBE_LEVELS = (1, 2, 4)
"""The levels ``ada learn`` measures when the user did not choose ``--llm-concurrency``."""


def probes_concurrency(backend: "OpenAIBackend") -> bool:
    """Whether ``ada learn`` measures this backend's server before choosing how many requests to keep
    in flight: any OpenAI-compatible server except OpenAI's own API (concurrent by design, and a
    probe there costs money) and the simulated endpoint (``send_tag``, a test double)."""
    host = (urlparse(backend.config.endpoint).hostname or "").lower()
    return not backend.config.send_tag and not (host == "openai.com" or host.endswith(".openai.com"))


def pick_concurrency(backend: "OpenAIBackend", default: int) -> tuple[int, str]:
    """The number of requests to keep in flight against ``backend``'s server, and a line saying why:
    what :func:`measure_parallelism` recommends (levels :data:`AUTO_PROBE_LEVELS`, short answers, no
    streamed probe; a few seconds on a small local model), or ``default`` when the probe failed.
    The measurement decides only the wall time: answers and run directories are the same at any
    concurrency (``ada.llm.client``)."""
    where = quirks.safe_url(backend.config.endpoint)
    key = (backend.config.endpoint, backend.default_model)
    if key in _PICKED:  # one measurement per server and model in a process (an experiment's many cells)
        return _PICKED[key]
    def failed(why: str) -> tuple[int, str]:
        return default, f"LLM concurrency {default} (the default): measuring {where} failed ({why}); --llm-concurrency N chooses"

    try:
        report = measure_parallelism(backend, levels=AUTO_PROBE_LEVELS, max_tokens=16, stream_probe=False)
    except Exception as e:  # the measurement must never be what stops a run: the first real request reports
        return failed(f"{type(e).__name__}: {backend._scrub(str(e))[:160]}")
    errors = [err for lv in report.levels for err in lv.errors]
    if errors:
        return failed(str(errors[0]))
    _PICKED[key] = report.recommended, (
        f"LLM concurrency {report.recommended}: measured {where}, which answered {report.served_at_once} "
        f"request(s) at once (one alone {report.single_s:.2f} s; `ada llm check` shows the levels); "
        f"--llm-concurrency N chooses")
    return _PICKED[key]


_PICKED: dict[tuple[str, str], tuple[int, str]] = {}
