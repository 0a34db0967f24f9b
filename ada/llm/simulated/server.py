"""The simulated model behind a local OpenAI-compatible endpoint (stdlib ``http.server`` in a thread).

``POST /v1/chat/completions`` with an OpenAI chat body; the request's tag is read from
``metadata`` (``ada_kind``, ``ada_key``, ``ada_iteration``, ``ada_sample``) as sent by
``OpenAIBackend(send_tag=True)``; the sample index falls back to the body's ``seed``. With ``n > 1``
the choices are samples ``k, k+1, ...``. Responses are deterministic (``created=0``, id from the
sample key) and labelled ``system_fingerprint="ada-simulated"`` plus an ``X-Ada-Simulated: 1``
header, so recorded cassettes stay marked as simulated.

``failures`` makes the server answer the first requests with those HTTP status codes (e.g.
``[429, 500]``) — for retry tests. ``behaviour`` (:class:`ServerBehaviour`, or its fields as keyword
arguments) makes it behave like a real server under load: seeded latency and jitter, 429s with
``Retry-After``, dropped connections, ``n > 1`` ignored or refused, a context limit. Counters for
tests: :attr:`requests_seen`, :attr:`requests_by_key` / :attr:`answers_by_key` (by
:func:`~ada.llm.simulated.behaviour.request_id`, e.g. ``goal:t-stick@0#2``), :attr:`statuses`,
:attr:`max_in_flight`. Binds 127.0.0.1 only.
"""

from __future__ import annotations

import json
import socket
import threading
import time
from collections import Counter
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any, Sequence

from ada.errors import AdaError
from ada.llm.accounting import approx_prompt_tokens
from ada.llm.simulated.behaviour import ServerBehaviour, request_id
from ada.llm.simulated.model import SimulatedBackend
from ada.llm.types import SIMULATED_FINGERPRINT, SIMULATED_MODEL, ChatRequest, RequestTag, sample_key

DROP = None
"""What :meth:`SimulatedServer.respond` returns for a connection to be closed without an answer."""


class _Server(ThreadingHTTPServer):
    daemon_threads = True
    request_queue_size = 256  # listen backlog: many clients connect at once under concurrency


def _tag_and_sample(body: dict[str, Any]) -> tuple[RequestTag | None, int]:
    meta = body.get("metadata") or {}
    k = meta.get("ada_sample", body.get("seed", 0))
    tag = None
    if meta.get("ada_kind"):
        tag = RequestTag(str(meta["ada_kind"]), str(meta.get("ada_key", "")), int(meta.get("ada_iteration", 0)))
    return tag, int(k or 0)


class SimulatedServer:
    """``with SimulatedServer(backend) as srv: OpenAIConfig(base_url=srv.base_url, send_tag=True)``."""

    def __init__(self, backend: SimulatedBackend, *, host: str = "127.0.0.1", port: int = 0,
                 failures: Sequence[int] = (), behaviour: ServerBehaviour | None = None, **behaviour_fields: Any):
        self.backend = backend
        self.failures = list(failures)
        if behaviour is not None and behaviour_fields:
            raise TypeError("pass either behaviour= or its fields, not both")
        self.behaviour = behaviour if behaviour is not None else ServerBehaviour(**behaviour_fields)
        self._lock = threading.Lock()
        self.reset_counters()
        self._httpd = _Server((host, port), self._handler())
        self._thread: threading.Thread | None = None

    def reset_counters(self) -> None:
        """Zero every counter (requests, answers, statuses, concurrency)."""
        with self._lock:
            self.requests_seen = 0
            self.requests_by_key: Counter[str] = Counter()
            self.answers_by_key: Counter[str] = Counter()
            self.statuses: Counter[int | str] = Counter()
            self._failed_by_key: Counter[str] = Counter()
            self.in_flight = 0
            self.max_in_flight = 0

    @property
    def base_url(self) -> str:
        host, port = self._httpd.server_address[:2]
        return f"http://{host}:{port}/v1"

    def openai_config(self, model: str = "gpt-3.5-turbo-16k", **kwargs: Any) -> Any:
        """An ``OpenAIConfig`` for this endpoint with tags on (the endpoint answers from them)."""
        from ada.llm.openai_backend import OpenAIConfig

        return OpenAIConfig(model=model, base_url=self.base_url, send_tag=True, **kwargs)

    def spec(self, model: str = SIMULATED_MODEL) -> str:
        """The ``--llm`` spec for this endpoint: ``openai:MODEL@URL?send_tag=1``."""
        return f"openai:{model}@{self.base_url}?send_tag=1"

    def start(self) -> "SimulatedServer":
        if self._thread is None:
            self._thread = threading.Thread(
                target=self._httpd.serve_forever, kwargs={"poll_interval": 0.05}, name="ada-simulated-llm", daemon=True
            )
            self._thread.start()
        return self

    def stop(self) -> None:
        if self._thread is not None:
            self._httpd.shutdown()
            self._thread.join(timeout=5)
            self._thread = None
        self._httpd.server_close()

    def __enter__(self) -> "SimulatedServer":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # -- request handling ------------------------------------------------------------------------

    def _count(self, status: int | str, rid: str | None = None) -> None:
        with self._lock:
            self.statuses[status] += 1
            if status == 200 and rid is not None:
                self.answers_by_key[rid] += 1

    def respond(self, body: dict[str, Any]) -> tuple[int, dict[str, Any], dict[str, str]] | None:
        """The (status, JSON, extra headers) answer to one chat-completions body, or :data:`DROP`
        (close the connection without answering). Sleeps for the answer's seeded latency."""
        b = self.behaviour
        rid = request_id(body)
        with self._lock:
            self.requests_seen += 1
            attempt = self.requests_by_key[rid]
            self.requests_by_key[rid] += 1
            failed = self._failed_by_key[rid]
            listed = self.failures.pop(0) if self.failures else None
        if listed is not None:
            self._count(listed)
            return listed, {"error": {"message": f"simulated failure {listed}", "type": "simulated"}}, {}
        fate = b.fate(rid, attempt, failed)
        if fate.action in ("drop", "429"):
            with self._lock:
                self._failed_by_key[rid] += 1
        if fate.action == "drop":
            self._count("dropped")
            return DROP
        if fate.action == "429":
            self._count(429)
            headers = {} if b.retry_after_s is None else {"Retry-After": f"{b.retry_after_s:g}"}
            return 429, {"error": {"message": "Rate limit reached for requests (simulated)", "type": "requests",
                                   "code": "rate_limit_exceeded"}}, headers
        n = int(body.get("n") or 1)
        if n > 1 and b.n_mode == "reject":
            self._count(b.n_reject_status)
            return b.n_reject_status, {"error": {"code": b.n_reject_status, "message": "Only one completion choice is allowed",
                                                 "type": "invalid_request_error"}}, {}
        if b.n_mode == "ignore":
            n = 1
        try:
            tag, k0 = _tag_and_sample(body)
            req = ChatRequest(
                model=body.get("model") or "simulated",
                messages=tuple(body.get("messages") or ()),
                temperature=body.get("temperature", 1.0) if body.get("temperature") is not None else 1.0,
                max_tokens=body.get("max_tokens"),
                stop=tuple(body.get("stop") or ()) if not isinstance(body.get("stop"), str) else (body["stop"],),
                tag=tag,
            )
            if b.context_tokens is not None:
                asked = approx_prompt_tokens(req) + (req.max_tokens or 0)
                if asked > b.context_tokens:
                    self._count(400)
                    return 400, {"error": {
                        "message": (f"This model's maximum context length is {b.context_tokens} tokens. However, you "
                                    f"requested {asked} tokens ({approx_prompt_tokens(req)} in the messages, "
                                    f"{req.max_tokens or 0} in the completion). Please reduce the length of the "
                                    "messages or completion."),
                        "type": "BadRequestError", "param": None, "code": 400}}, {}
            replies = [self.backend.sample(req, k0 + i) for i in range(n)]
        except (AdaError, KeyError, TypeError, ValueError) as err:
            self._count(400)
            return 400, {"error": {"message": f"simulated model: {err}", "type": "invalid_request_error"}}, {}
        if fate.latency_s > 0:
            time.sleep(fate.latency_s)
        prompt_tokens = replies[0].usage.prompt_tokens
        completion_tokens = sum(r.usage.completion_tokens for r in replies)
        self._count(200, rid)
        return 200, {
            "id": "chatcmpl-sim-" + sample_key(req, k0)[:24],
            "object": "chat.completion",
            "created": 0,
            "model": req.model,
            "system_fingerprint": SIMULATED_FINGERPRINT,
            "choices": [
                {
                    "index": i,
                    "message": {"role": "assistant", "content": r.completion.text},
                    "finish_reason": r.completion.finish_reason,
                    "logprobs": None,
                }
                for i, r in enumerate(replies)
            ],
            "usage": {
                "prompt_tokens": prompt_tokens,
                "completion_tokens": completion_tokens,
                "total_tokens": prompt_tokens + completion_tokens,
            },
        }, {}

    def _enter(self) -> None:
        with self._lock:
            self.in_flight += 1
            self.max_in_flight = max(self.max_in_flight, self.in_flight)

    def _leave(self) -> None:
        with self._lock:
            self.in_flight -= 1

    def _handler(self) -> type[BaseHTTPRequestHandler]:
        server = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"

            def setup(self) -> None:
                super().setup()
                # headers and body go out in two writes: without NODELAY, Nagle + delayed ACK cost 40 ms
                self.request.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)

            def log_message(self, format: str, *args: Any) -> None:  # quiet
                return

            def _send(self, status: int, payload: dict[str, Any], headers: dict[str, str] | None = None) -> None:
                data = json.dumps(payload, sort_keys=True).encode("utf-8")
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.send_header("X-Ada-Simulated", "1")
                for name, value in (headers or {}).items():
                    self.send_header(name, value)
                try:
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):  # the client gave up (its timeout)
                    self.close_connection = True

            def do_POST(self) -> None:  # noqa: N802
                length = int(self.headers.get("Content-Length") or 0)
                raw = self.rfile.read(length) if length else b""
                if self.path.rstrip("/") not in ("/v1/chat/completions", "/chat/completions"):
                    self._send(404, {"error": {"message": f"no route {self.path}", "type": "not_found"}})
                    return
                try:
                    body = json.loads(raw.decode("utf-8") or "{}")
                except ValueError:
                    self._send(400, {"error": {"message": "body is not JSON", "type": "invalid_request_error"}})
                    return
                server._enter()
                try:
                    answer = server.respond(body)
                finally:
                    server._leave()
                if answer is DROP:
                    self.close_connection = True  # hang up without a response
                    return
                self._send(*answer)

            def do_GET(self) -> None:  # noqa: N802
                if self.path.rstrip("/") in ("/v1/models", "/models"):
                    self._send(200, {"object": "list", "data": [{"id": "simulated", "object": "model"}]})
                else:
                    self._send(404, {"error": {"message": f"no route {self.path}", "type": "not_found"}})

        return Handler


class HoldingServer(SimulatedServer):
    """The simulated endpoint that can hold a batch: after ``arm(kind, after)`` it answers the first
    ``after`` requests of ``kind`` at iteration 0 and holds every later one until ``release()``,
    then hangs up on them (never answered) — so a test can kill a run in the middle of a batch.
    ``held`` lists the request ids held."""

    def __init__(self, *a: Any, **k: Any):
        super().__init__(*a, **k)
        self.held: list[str] = []
        self._gate = threading.Event()
        self._armed: tuple[str, int] | None = None
        self._passed = 0

    def arm(self, kind: str, after: int) -> None:
        self._gate.clear()
        with self._lock:
            self.held, self._passed, self._armed = [], 0, (kind, after)

    def release(self) -> None:
        self._armed = None
        self._gate.set()

    def only_held_in_flight(self) -> bool:
        """Whether requests are held and every request in flight is a held one (nothing is being
        answered that the client could still receive)."""
        with self._lock:
            return bool(self.held) and self.in_flight == len(self.held)

    def respond(self, body: dict[str, Any]) -> tuple[int, dict[str, Any], dict[str, str]] | None:
        meta = body.get("metadata") or {}
        armed = self._armed
        if armed is not None and (str(meta.get("ada_kind", "")), str(meta.get("ada_iteration", ""))) == (armed[0], "0"):
            with self._lock:
                hold = self._passed >= armed[1]
                if hold:
                    self.held.append(request_id(body))
                else:
                    self._passed += 1
            if hold:
                self._gate.wait()
                return DROP  # the client is gone by then
        return super().respond(body)
