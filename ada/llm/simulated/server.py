"""The simulated model behind a local OpenAI-compatible endpoint (stdlib ``http.server`` in a thread).

``POST /v1/chat/completions`` with an OpenAI chat body; the request's tag is read from
``metadata`` (``ada_kind``, ``ada_key``, ``ada_iteration``, ``ada_sample``) as sent by
``OpenAIBackend(send_tag=True)``; the sample index falls back to the body's ``seed``. With ``n > 1``
the choices are samples ``k, k+1, ...``. Responses are deterministic (``created=0``, id from the
sample key) and labelled ``system_fingerprint="ada-simulated"`` plus an ``X-Ada-Simulated: 1``
header, so recorded cassettes stay marked as simulated.

``failures`` makes the server answer the first requests with those HTTP status codes (e.g.
``[429, 500]``) — for retry tests. Binds 127.0.0.1 only.
"""

from __future__ import annotations

import json
import socket
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any, Sequence

from ada.errors import AdaError
from ada.llm.simulated.model import SimulatedBackend
from ada.llm.types import SIMULATED_FINGERPRINT, ChatRequest, RequestTag, sample_key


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
                 failures: Sequence[int] = ()):
        self.backend = backend
        self.failures = list(failures)
        self.requests_seen = 0
        self._lock = threading.Lock()
        self._httpd = ThreadingHTTPServer((host, port), self._handler())
        self._httpd.daemon_threads = True
        self._thread: threading.Thread | None = None

    @property
    def base_url(self) -> str:
        host, port = self._httpd.server_address[:2]
        return f"http://{host}:{port}/v1"

    def openai_config(self, model: str = "gpt-3.5-turbo-16k", **kwargs: Any) -> Any:
        """An ``OpenAIConfig`` for this endpoint with tags on (the endpoint answers from them)."""
        from ada.llm.openai_backend import OpenAIConfig

        return OpenAIConfig(model=model, base_url=self.base_url, send_tag=True, **kwargs)

    def spec(self, model: str = "gpt-3.5-turbo-16k") -> str:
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

    def respond(self, body: dict[str, Any]) -> tuple[int, dict[str, Any]]:
        """The (status, JSON) answer to one chat-completions body (pure apart from ``failures``)."""
        with self._lock:
            self.requests_seen += 1
            if self.failures:
                status = self.failures.pop(0)
                return status, {"error": {"message": f"simulated failure {status}", "type": "simulated"}}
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
            n = int(body.get("n") or 1)
            replies = [self.backend.sample(req, k0 + i) for i in range(n)]
        except (AdaError, KeyError, TypeError, ValueError) as err:
            return 400, {"error": {"message": f"simulated model: {err}", "type": "invalid_request_error"}}
        prompt_tokens = replies[0].usage.prompt_tokens
        completion_tokens = sum(r.usage.completion_tokens for r in replies)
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
        }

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

            def _send(self, status: int, payload: dict[str, Any]) -> None:
                data = json.dumps(payload, sort_keys=True).encode("utf-8")
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.send_header("X-Ada-Simulated", "1")
                self.end_headers()
                self.wfile.write(data)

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
                status, payload = server.respond(body)
                self._send(status, payload)

            def do_GET(self) -> None:  # noqa: N802
                if self.path.rstrip("/") in ("/v1/models", "/models"):
                    self._send(200, {"object": "list", "data": [{"id": "simulated", "object": "model"}]})
                else:
                    self._send(404, {"error": {"message": f"no route {self.path}", "type": "not_found"}})

        return Handler
