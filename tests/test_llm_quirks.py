"""Recognising real servers' quirks from their error texts (messages as the servers word them)."""

from __future__ import annotations

import pytest

from ada.llm.quirks import endpoint_label, is_context_length_error, looks_truncated, refuses_n, safe_url


@pytest.mark.parametrize("status,message", [
    (500, '{"error":{"code":500,"message":"Only one completion choice is allowed","type":"server_error"}}'),  # llama.cpp (older)
    (400, "Illegal param: only one completion choice is allowed"),  # llama.cpp (newer)
    (400, "n must be 1 when using greedy sampling"),
    (400, "Unsupported parameter: 'n' is not supported with this model."),
    (422, "n > 1 is not supported"),
])
def test_n_refusals_are_recognised(status, message):
    assert refuses_n(status, message)


@pytest.mark.parametrize("status,message", [
    (400, "Invalid 'messages': empty array"),
    (401, "Only one completion choice is allowed"),  # an auth error is never an n refusal
    (500, "internal server error"),
    (400, "This model's maximum context length is 4096 tokens"),
])
def test_other_errors_are_not_n_refusals(status, message):
    assert not refuses_n(status, message)


@pytest.mark.parametrize("message", [
    # OpenAI (code context_length_exceeded)
    "This model's maximum context length is 16385 tokens. However, your messages resulted in 17000 tokens.",
    # vLLM
    "This model's maximum context length is 2048 tokens. However, you requested 2100 tokens (2000 in the "
    "messages, 100 in the completion). Please reduce the length of the messages or completion.",
    "'max_tokens' or 'max_completion_tokens' is too large: 8000. This model's maximum context length is 4096 tokens",
    # llama.cpp
    '{"code":400,"message":"request (4476 tokens) exceeds the available context size (4096 tokens)",'
    '"type":"exceed_context_size_error"}',
    "context_length_exceeded",
])
def test_context_length_errors_are_recognised(message):
    assert is_context_length_error(400, message)
    assert not is_context_length_error(429, message) and not is_context_length_error(500, message)


def test_not_context_errors():
    assert not is_context_length_error(400, "Invalid value for 'temperature'")


def test_endpoint_label_drops_port_credentials_and_query():
    assert endpoint_label("http://127.0.0.1:38851/v1") == "http://localhost/v1"
    assert endpoint_label("http://localhost:11434/v1/") == "http://localhost/v1"
    assert endpoint_label("https://api.openai.com/v1") == "https://api.openai.com/v1"
    assert endpoint_label("http://user:pw@gpu-box:8000/v1?api-key=sk-x") == "http://gpu-box/v1"


def test_silent_truncation_heuristic():
    assert looks_truncated(2048, 6000)  # Ollama's default num_ctx cut a 6000-token prompt
    assert not looks_truncated(5900, 6000) and not looks_truncated(100, 300) and not looks_truncated(0, 6000)


def test_safe_url_keeps_host_and_port_for_messages_but_no_credentials():
    assert safe_url("http://user:sk-secret1234@gpu-box:8000/v1?api-key=sk-other5678") == "http://gpu-box:8000/v1"
    assert safe_url("http://127.0.0.1:38851/v1/") == "http://127.0.0.1:38851/v1"
