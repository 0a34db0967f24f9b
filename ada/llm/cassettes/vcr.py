"""vcrpy cassettes around the OpenAI HTTP backend: record once, replay anywhere, strictly.

Modes:

- ``replay`` (default): no network. A request the cassette does not hold raises
  :class:`~ada.errors.ReplayMismatch` naming the call (kind/key/iteration/sample, model, request
  key) and the closest recorded request (difflib ratio on the body, plus the first differing line),
  or :class:`~ada.errors.ReplayMiss` if the cassette holds nothing to compare with.
- ``record``: live calls are recorded; the cassette is started afresh at the first call of this
  backend (an existing file is replaced). Within a session an identical request is played back.
- ``new_episodes``: recorded requests are played back, new ones are called live and appended.

Matching is on method, **path** and **body** — never host or port — so a cassette recorded against
one server (e.g. the simulated endpoint on a random port) replays against any base URL. vcrpy does
not match on the body by default; here it is explicit.

Before anything is written (client fingerprint headers ``x-stainless-*``/``user-agent`` are dropped
too): the ``authorization``, ``api-key``, ``x-api-key``, ``openai-organization``,
``openai-project`` and cookie headers are removed, as are ``api-key``/``key`` query parameters and any
header containing the key; the key (and the values of ``ADA_OPENAI_API_KEY``/``OPENAI_API_KEY``) is
replaced by ``<REDACTED>`` anywhere in request and response bodies. The same scrubbing is applied to
incoming requests before matching, so matching is unaffected.

Failed responses (non-2xx, e.g. a 429 that was retried) are never recorded.

vcrpy patches the HTTP client process-wide, so cassette calls are serialised with a module lock and
batches through this backend are answered one call at a time. To record at any concurrency, record
an *ada cassette* instead (``make_llm(spec, record=PATH)``, :mod:`ada.llm.cassettes.record`).
The cassette file format follows its suffix: ``.json`` -> JSON, anything else -> YAML.
"""

from __future__ import annotations

import difflib
import json
import os
import threading
from pathlib import Path
from typing import Any, Sequence

import vcr
from vcr.errors import CannotOverwriteExistingCassetteException

from ada.errors import FileFormatError, ConfigError, DataNotFound, ReplayMismatch, ReplayMiss
from ada.llm.backend import BaseBackend
from ada.llm.diff import describe_body as _describe_body
from ada.llm.diff import first_difference as _first_difference
from ada.llm.openai_backend import OpenAIBackend, OpenAIConfig, RetryPolicy
from ada.llm.retry import Sleep
from ada.llm.types import ChatMessage, ChatRequest, Provenance, RequestTag, SampleReply, request_key

MODES = ("replay", "record", "new_episodes")
MATCH_ON = ("method", "path", "body")
SECRET_HEADERS = (
    "authorization",
    "api-key",
    "x-api-key",
    "openai-organization",
    "openai-project",
    "cookie",
    "set-cookie",
)
NOISY_HEADER_PREFIXES = ("x-stainless-", "user-agent")
"""Client fingerprint headers (OS, runtime versions) not worth storing; never matched on anyway."""
SECRET_QUERY = ("api-key", "api_key", "key")
REDACTED = "<REDACTED>"
_VCR_LOCK = threading.RLock()


def _secrets(key: str | None) -> list[str]:
    vals = {key} if key else set()
    for name in ("ADA_OPENAI_API_KEY", "OPENAI_API_KEY"):
        v = os.environ.get(name)
        if v:
            vals.add(v)
    # never "redact" trivially short strings (they would mangle ordinary text)
    return sorted((v for v in vals if len(v) >= 8), key=len, reverse=True)


def _scrub_bytes(data: Any, secrets: Sequence[str]) -> Any:
    if isinstance(data, bytes):
        for s in secrets:
            data = data.replace(s.encode("utf-8"), REDACTED.encode("utf-8"))
        return data
    if isinstance(data, str):
        for s in secrets:
            data = data.replace(s, REDACTED)
        return data
    return data


def _body_text(body: Any) -> str:
    if body is None:
        return ""
    if isinstance(body, bytes):
        return body.decode("utf-8", errors="replace")
    return str(body)


class VcrBackend(BaseBackend):
    """An :class:`OpenAIBackend` whose HTTP traffic goes through a vcrpy cassette at ``path``.

    ``send_tag=None`` means: in ``replay``/``new_episodes`` use tags iff the cassette's bodies carry
    them; in ``record`` off. ``inner`` overrides the wrapped backend entirely.
    """

    name = "cassette"
    keyed_by_tag = False
    cache_namespace = "llm"
    simulated = False

    def __init__(
        self,
        path: str | os.PathLike[str],
        mode: str = "replay",
        *,
        inner: OpenAIBackend | None = None,
        model: str | None = None,
        base_url: str | None = None,
        api_key: str | None = None,
        send_tag: bool | None = None,
        retry: RetryPolicy | None = None,
        sleep: Sleep | None = None,
        timeout_s: float | None = None,
    ):
        if mode not in MODES:
            raise ConfigError(f"cassette mode must be one of {MODES}, got {mode!r}")
        self.path = Path(path)
        self.mode = mode
        if mode == "replay" and not self.path.exists():
            raise DataNotFound(f"cassette not found for strict replay: {self.path}")
        if mode == "replay" and self.path.suffix == ".json":  # a truncated file: one clear error naming it
            from ada.io.files import read_json

            data = read_json(self.path, "cassette")
            if not isinstance(data, dict) or not data.get("interactions"):
                raise FileFormatError(self.path, "the cassette holds no recorded interactions (an empty or "
                                                 "unfinished recording); record it again")
        if send_tag is None:
            send_tag = mode != "record" and self._recorded_bodies_have_tags()
        if inner is None:
            cfg = OpenAIConfig.from_env(
                model=model, base_url=base_url, api_key=api_key, send_tag=send_tag,
                retry=retry if retry is not None else (RetryPolicy(max_attempts=1) if mode == "replay" else None),
                require_key=mode != "replay", timeout_s=timeout_s,
            )
            inner = OpenAIBackend(cfg, sleep=sleep)
        self.inner = inner
        self.remote = mode != "replay"  # concurrent stays False: vcrpy patches the HTTP client process-wide
        self.default_model = inner.default_model
        self._secrets = _secrets(inner.api_key)
        self._fresh = mode == "record"
        self._serializer = "json" if self.path.suffix == ".json" else "yaml"

    @property
    def batches(self) -> bool:  # type: ignore[override]
        return self.inner.batches

    def describe(self) -> str:
        return f"cassette {self.path} mode={self.mode} (inner: {self.inner.describe()})"

    # -- vcr plumbing ----------------------------------------------------------------------------

    def _scrub_request(self, request: Any) -> Any:
        for h in list(request.headers):
            low = h.lower()
            if (
                low in SECRET_HEADERS
                or low.startswith(NOISY_HEADER_PREFIXES)
                or any(s in str(request.headers[h]) for s in self._secrets)
            ):
                del request.headers[h]
        request.body = _scrub_bytes(request.body, self._secrets)
        if any(s in request.uri for s in self._secrets):
            request.uri = _scrub_bytes(request.uri, self._secrets)
        return request

    def _scrub_response(self, response: dict[str, Any]) -> dict[str, Any] | None:
        status = (response.get("status") or {}).get("code", 200)
        if not 200 <= int(status) < 300:
            return None  # never record a failure: replay would serve the 429 instead of the retry's answer
        headers = response.get("headers") or {}
        for h in list(headers):
            if h.lower() in SECRET_HEADERS or any(s in str(headers[h]) for s in self._secrets):
                del headers[h]
        body = response.get("body") or {}
        if "string" in body:
            body["string"] = _scrub_bytes(body["string"], self._secrets)
        return response

    def _vcr_mode(self) -> str:
        return {"replay": "none", "record": "new_episodes", "new_episodes": "new_episodes"}[self.mode]

    def _cassette(self) -> Any:
        return vcr.VCR(
            serializer=self._serializer,
            record_mode=self._vcr_mode(),
            match_on=MATCH_ON,
            filter_headers=SECRET_HEADERS,
            filter_query_parameters=SECRET_QUERY,
            before_record_request=self._scrub_request,
            before_record_response=self._scrub_response,
            decode_compressed_response=True,
        ).use_cassette(str(self.path), allow_playback_repeats=True)

    def recorded_bodies(self) -> list[dict[str, Any]]:
        """The JSON bodies of all recorded requests (empty if the file does not exist)."""
        if not self.path.exists():
            return []
        from vcr.persisters.filesystem import FilesystemPersister
        from vcr.serializers import jsonserializer, yamlserializer

        ser = jsonserializer if self.path.suffix == ".json" else yamlserializer
        try:
            requests, _ = FilesystemPersister.load_cassette(str(self.path), ser)
        except (ValueError, OSError):
            return []
        out = []
        for r in requests:
            try:
                out.append(json.loads(_body_text(r.body) or "{}"))
            except ValueError:
                out.append({"_raw": _body_text(r.body)})
        return out

    def _recorded_bodies_have_tags(self) -> bool:
        return any((b.get("metadata") or {}).get("ada_kind") for b in self.recorded_bodies())

    # -- Backend ---------------------------------------------------------------------------------

    def sample(self, request: ChatRequest, k: int) -> SampleReply:
        return self.samples(request, [k])[0]

    def samples(self, request: ChatRequest, ks: Sequence[int]) -> list[SampleReply]:
        ks = list(ks)
        with _VCR_LOCK:
            if self._fresh:
                if self.path.exists():
                    self.path.unlink()
                self.path.parent.mkdir(parents=True, exist_ok=True)
                self._fresh = False
            try:
                with self._cassette():
                    replies = self.inner.samples(request, ks)
            except CannotOverwriteExistingCassetteException as err:
                raise self._miss(request, ks, err) from None
        return [self._relabel(r) for r in replies]

    def _relabel(self, reply: SampleReply) -> SampleReply:
        sim = reply.provenance.simulated
        prov = Provenance(
            backend="simulated" if sim else self.name,
            source=f"cassette:{self.path} ({self.mode})" + (" recorded from the simulated endpoint" if sim else ""),
            simulated=sim,
        )
        return SampleReply(reply.completion, reply.usage, prov, reply.latency_s)

    def _miss(self, request: ChatRequest, ks: list[int], err: CannotOverwriteExistingCassetteException) -> ReplayMiss:
        tag = request.tag
        call = (
            f"kind={tag.kind} key={tag.key} iteration={tag.iteration}" if tag else "untagged request"
        ) + f" sample={ks[0]} model={request.model} request_key={request_key(request)[:12]}"
        failed = getattr(err, "failed_request", None)
        asked_text = _body_text(_scrub_bytes(getattr(failed, "body", b""), self._secrets))
        try:
            asked = json.loads(asked_text)
        except ValueError:
            asked = {}
        recorded = list(getattr(err.cassette, "requests", []) or [])
        best, best_ratio = None, -1.0
        scored = []
        for r in recorded:
            text = _body_text(r.body)
            sm = difflib.SequenceMatcher(None, asked_text, text, autojunk=False)
            scored.append((sm.quick_ratio(), text))
        scored.sort(key=lambda t: -t[0])
        for _, text in scored[:5]:
            ratio = difflib.SequenceMatcher(None, asked_text, text, autojunk=False).ratio()
            if ratio > best_ratio:
                best, best_ratio = text, ratio
        if best is None:
            e: ReplayMiss = ReplayMiss(f"strict replay: cassette {self.path} holds no request to answer {call}")
            e.call, e.closest = call, None  # type: ignore[attr-defined]
            return e
        try:
            best_body = json.loads(best)
        except ValueError:
            best_body = {}
        closest = f"{_describe_body(best_body)} (similarity {best_ratio:.3f})"
        diff = _first_difference(asked, best_body)
        e = ReplayMismatch(
            f"strict replay: no recorded response for {call} in cassette {self.path}; "
            f"closest recorded: {closest}; first difference: {diff}"
        )
        e.call, e.closest, e.difference = call, closest, diff  # type: ignore[attr-defined]
        return e

    def probe_request(self, model: str | None = None) -> tuple[ChatRequest, int]:
        """The first recorded request (so ``ada llm check`` on a cassette replays something real)."""
        for body in self.recorded_bodies():
            req = request_from_body(body)
            if req is not None:
                meta = body.get("metadata") or {}
                k = int(meta.get("ada_sample", body.get("seed", 0)) or 0) - (
                    0 if "ada_sample" in meta else self.inner.config.seed_base
                )
                return req, max(0, k)
        return super().probe_request(model)


def request_from_body(body: dict[str, Any]) -> ChatRequest | None:
    """Rebuild a :class:`ChatRequest` (with its tag, if recorded) from a recorded chat body."""
    try:
        meta = body.get("metadata") or {}
        tag = None
        if meta.get("ada_kind"):
            tag = RequestTag(str(meta["ada_kind"]), str(meta.get("ada_key", "")), int(meta.get("ada_iteration", 0)))
        stop = body.get("stop") or ()
        return ChatRequest(
            model=body["model"],
            messages=tuple(ChatMessage(m["role"], m["content"]) for m in body["messages"]),
            temperature=body.get("temperature", 1.0) if body.get("temperature") is not None else 1.0,
            max_tokens=body.get("max_tokens"),
            stop=(stop,) if isinstance(stop, str) else tuple(stop),
            tag=tag,
        )
    except (KeyError, TypeError, ValueError, AttributeError):
        return None
