"""A real OpenAI-compatible server: ``benchmarks/live_server.py`` against llama-cpp-python's server
(run when ``ADA_LLAMA_PYTHON`` and ``ADA_LLAMA_MODEL`` name its interpreter and a GGUF model; skipped
with the reason otherwise), and the two pieces of ``ada`` it exercises, tested here without one:
the concurrency probe of ``ada llm check`` against a server that answers one request at a time and
one that answers them together, and the timeout message naming requests queued inside the server.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import sys
import threading
import time
from http.server import BaseHTTPRequestHandler, HTTPServer, ThreadingHTTPServer
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ada.errors import LLMConnectionError
from ada.llm import ChatRequest, OpenAIBackend, OpenAIConfig, RequestTag, RetryPolicy
from ada.llm.cli import llm_app
from ada.llm.errors import LLMRequestTimeout
from ada.llm.openai_backend import measure_parallelism

ROOT = Path(__file__).resolve().parent.parent
KEY = "sk-test-LIVESECRET99"


def _bench():
    spec = importlib.util.spec_from_file_location("live_server", ROOT / "benchmarks" / "live_server.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["live_server"] = mod  # its dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


def _handler(delay_s: float):
    class H(BaseHTTPRequestHandler):
        def log_message(self, *args):  # quiet
            pass

        def do_POST(self):  # noqa: N802 - http.server's name
            length = int(self.headers.get("content-length") or 0)
            self.rfile.read(length)
            time.sleep(delay_s)
            body = json.dumps({
                "id": "x", "object": "chat.completion", "created": 0, "model": "m",
                "choices": [{"index": 0, "message": {"role": "assistant", "content": "1 2 3"}, "finish_reason": "stop"}],
                "usage": {"prompt_tokens": 5, "completion_tokens": 3, "total_tokens": 8},
            }).encode()
            self.send_response(200)
            self.send_header("content-type", "application/json")
            self.send_header("content-length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

    return H


class _Srv:
    """A chat-completions server answering after ``delay_s``: one request at a time (``serial``, like
    llama.cpp's default) or all at once."""

    def __init__(self, delay_s: float, serial: bool):
        cls = HTTPServer if serial else ThreadingHTTPServer
        self.httpd = cls(("127.0.0.1", 0), _handler(delay_s))
        self.httpd.daemon_threads = True
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"

    def __enter__(self):
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()
        return self

    def __exit__(self, *exc):
        self.httpd.shutdown()
        self.httpd.server_close()


def _backend(url, timeout_s=30.0, attempts=1):
    return OpenAIBackend(OpenAIConfig(base_url=url, api_key=KEY, model="m", timeout_s=timeout_s,
                                      retry=RetryPolicy(max_attempts=attempts, base_s=0.01, cap_s=0.01, jitter=0.0)),
                         sleep=lambda s: None)


@pytest.mark.parametrize("serial,served,recommended", [(True, 1, 1), (False, 4, 8)])
def test_parallelism_probe_tells_one_at_a_time_from_together(serial, served, recommended):
    with _Srv(0.25, serial) as srv:
        rep = measure_parallelism(_backend(srv.url), levels=(1, 2, 4), stream_probe=False)
    assert rep.served_at_once == served and rep.recommended == recommended
    four = rep.levels[-1]
    assert four.k == 4 and not four.errors
    assert (four.wall_s > 0.8) if serial else (four.wall_s < 0.6)


def test_llm_check_prints_recommended_concurrency_without_the_key():
    with _Srv(0.2, True) as srv:
        res = CliRunner().invoke(llm_app, ["check", "--backend", f"openai:m@{srv.url}", "--levels", "1,2"],
                                 env={"OPENAI_API_KEY": KEY})
    assert res.exit_code == 0, res.output
    assert "recommended: --llm-concurrency 1" in res.output and "served at once: 1" in res.output
    assert "LIVESECRET99" not in res.output


def test_timeout_with_requests_queued_names_the_cause_and_the_fix():
    with _Srv(1.0, True) as srv:
        b = _backend(srv.url, timeout_s=0.4)
        errors: list[BaseException] = []

        def ask(i):
            try:
                b.sample(ChatRequest.from_prompt("m", f"q{i}", tag=RequestTag("goal", f"t{i}", 0)), 0)
            except LLMConnectionError as err:
                errors.append(err)

        threads = [threading.Thread(target=ask, args=(i,)) for i in range(3)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    assert errors and all(isinstance(e, LLMRequestTimeout) for e in errors)
    queued = [e for e in errors if e.in_flight > 1]
    assert queued, [str(e) for e in errors]
    msg = str(queued[0])
    assert "--llm-concurrency 1" in msg and "one at a time" in msg and "queue" in msg
    assert "LIVESECRET99" not in msg and "Bearer" not in msg


def test_timeout_alone_blames_the_generation():
    with _Srv(1.0, True) as srv:
        with pytest.raises(LLMRequestTimeout) as info:
            _backend(srv.url, timeout_s=0.3).sample(ChatRequest.from_prompt("m", "q", tag=RequestTag("goal", "t", 0)), 0)
    assert info.value.in_flight == 1 and "--max-tokens" in str(info.value)
    assert "LIVESECRET99" not in str(info.value)


@pytest.mark.slow  # minutes: a server start, a small ada learn, a kill, a resume, a replay
def test_live_server_benchmark(tmp_path):
    bench = _bench()
    python, model = bench.default_python(), os.environ.get("ADA_LLAMA_MODEL")
    why = bench.skip_reason(python, model)
    if why:
        pytest.skip(f"live llama.cpp server not available: {why}")
    res = bench.run(python, model, tmp_path / "live", limit=1, kill_after=1)
    failed = [name for name, ok in bench.verdicts(res) if not ok]
    assert not failed, bench.report(res)


def test_measure_concurrency_sets_what_a_one_at_a_time_server_serves():
    from ada.llm import make_llm, measure_concurrency

    with _Srv(0.25, True) as srv:
        llm = make_llm(f"openai:m@{srv.url}", api_key=KEY)
        note = measure_concurrency(llm, f"openai:m@{srv.url}")
        chosen = make_llm(f"openai:m@{srv.url}?concurrency=3", api_key=KEY)
        kept = measure_concurrency(chosen, f"openai:m@{srv.url}?concurrency=3")
        tagged = make_llm(f"openai:m@{srv.url}?send_tag=1", api_key=KEY)
        untouched = measure_concurrency(tagged, f"openai:m@{srv.url}?send_tag=1")
    assert llm.concurrency == 1 and note is not None and note.startswith("LLM concurrency 1: measured")
    assert "answered 1 request(s) at once" in note and "LIVESECRET99" not in note
    assert kept is None and chosen.concurrency == 3  # the user's choice stands
    assert untouched is None and tagged.concurrency == 8  # the simulated endpoint (a test double) is not probed


def test_measure_concurrency_keeps_the_default_when_the_server_is_down():
    from ada.llm import make_llm, measure_concurrency

    with _Srv(0.0, True) as srv:
        url = srv.url
    llm = make_llm(f"openai:m@{url}?attempts=1", api_key=KEY)
    note = measure_concurrency(llm, f"openai:m@{url}?attempts=1")
    assert llm.concurrency == 8 and note is not None and "failed" in note and "(the default)" in note


def test_ada_learn_picks_the_measured_concurrency_when_none_is_chosen(tmp_path):
    from ada.cli import app

    with _Srv(0.12, True) as srv:
        spec = f"openai:m@{srv.url}"
        picked = CliRunner().invoke(app, ["learn", "mining", "--llm", spec, "--limit", "1", "--iterations", "1",
                                          "--out", str(tmp_path / "a")], env={"OPENAI_API_KEY": KEY})
        chosen = CliRunner().invoke(app, ["learn", "mining", "--llm", spec, "--limit", "1", "--iterations", "1",
                                          "--out", str(tmp_path / "b"), "--llm-concurrency", "2"],
                                    env={"OPENAI_API_KEY": KEY})
    assert picked.exit_code == 0, picked.output
    assert re.search(r"LLM concurrency \d+: measured http://127\.0\.0\.1:\d+/v1", picked.output), picked.output
    assert chosen.exit_code == 0, chosen.output
    assert "LLM concurrency" not in chosen.output
    # the measurement decides only the wall time: both runs asked the same and stored the same
    assert (tmp_path / "a" / "llm-cache.sqlite").read_bytes() == (tmp_path / "b" / "llm-cache.sqlite").read_bytes()


def test_a_timed_out_request_is_abandoned_by_closing_its_connection():
    """What a server can cancel on: when ``--llm-timeout`` expires, the client closes the request's
    connection (servers that watch for it, such as vLLM, then stop generating)."""
    import select
    import socket

    seen: dict[str, float] = {}

    class Slow(BaseHTTPRequestHandler):
        def log_message(self, *args):
            pass

        def do_POST(self):  # noqa: N802
            self.rfile.read(int(self.headers.get("content-length") or 0))
            t0 = time.perf_counter()
            while time.perf_counter() - t0 < 5.0:  # "generating" while watching the client's socket
                ready, _, _ = select.select([self.connection], [], [], 0.05)
                if ready and self.connection.recv(1, socket.MSG_PEEK) == b"":
                    seen["closed_after_s"] = time.perf_counter() - t0
                    return
            seen["never_closed"] = 1.0

    httpd = ThreadingHTTPServer(("127.0.0.1", 0), Slow)
    httpd.daemon_threads = True
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    try:
        b = _backend(f"http://127.0.0.1:{httpd.server_address[1]}/v1", timeout_s=0.3)
        with pytest.raises(LLMRequestTimeout):
            b.sample(ChatRequest.from_prompt("m", "q", tag=RequestTag("goal", "t", 0)), 0)
        deadline = time.perf_counter() + 5.0
        while not seen and time.perf_counter() < deadline:
            time.sleep(0.05)
    finally:
        httpd.shutdown()
        httpd.server_close()
    assert "closed_after_s" in seen, seen  # the server saw the client go away, well before it finished
    assert seen["closed_after_s"] < 3.0
