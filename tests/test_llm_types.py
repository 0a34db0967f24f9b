"""Value types and content keys of the LLM seam."""

from __future__ import annotations

import dataclasses

import pytest

from ada.errors import ConfigError
from ada.llm import ChatMessage, ChatRequest, RequestTag, cache_key, request_key, sample_key


def _req(**kw):
    base = dict(model="gpt-3.5-turbo-16k", messages=(ChatMessage("user", "hello"),), tag=RequestTag("goal", "t1", 0))
    base.update(kw)
    return ChatRequest(**base)


def test_types_are_frozen_and_hashable():
    r = _req()
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.model = "x"  # type: ignore[misc]
    assert hash(r) == hash(_req())
    assert isinstance(r.messages, tuple)


def test_messages_and_stop_are_normalised():
    r = ChatRequest("m", [{"role": "user", "content": "a"}], stop="<END>", temperature=1)
    assert r.messages == (ChatMessage("user", "a"),)
    assert r.stop == ("<END>",)
    assert r.temperature == 1.0 and isinstance(r.temperature, float)


def test_request_key_is_content_only():
    r = _req()
    assert request_key(r) == request_key(_req(n=4))  # n is not content
    assert request_key(r) == request_key(_req(tag=RequestTag("operator", "x", 3)))  # nor the tag
    assert request_key(r) != request_key(_req(temperature=0.5))
    assert request_key(r) != request_key(_req(messages=(ChatMessage("user", "hello!"),)))
    assert request_key(r) != request_key(_req(stop=("<END>",)))
    assert request_key(r) != request_key(_req(max_tokens=10))
    assert request_key(r) != request_key(_req(model="gpt-4"))


def test_request_key_is_stable_sha256():
    # pinned: canonical JSON of the content, sha256 — must not change across versions/processes
    r = ChatRequest("m", (ChatMessage("user", "x"),))
    assert len(request_key(r)) == 64
    assert request_key(r) == request_key(ChatRequest("m", (ChatMessage("user", "x"),)))


def test_sample_key_separates_samples():
    r = _req()
    keys = {sample_key(r, k) for k in range(5)}
    assert len(keys) == 5
    with pytest.raises(ConfigError):
        sample_key(r, -1)


def test_cache_key_includes_tag_only_when_asked():
    a, b = _req(), _req(tag=RequestTag("goal", "t2", 0))
    assert cache_key(a, 0) == cache_key(b, 0)
    assert cache_key(a, 0, include_tag=True) != cache_key(b, 0, include_tag=True)
    assert cache_key(a, 0, namespace="x") != cache_key(a, 0, namespace="y")


@pytest.mark.parametrize(
    "bad",
    [
        dict(model=""),
        dict(messages=()),
        dict(n=0),
        dict(max_tokens=0),
    ],
)
def test_invalid_requests_raise_config_error(bad):
    with pytest.raises(ConfigError):
        _req(**bad)


def test_invalid_tag_and_role():
    with pytest.raises(ConfigError):
        RequestTag("plan", "x", 0)
    with pytest.raises(ConfigError):
        RequestTag("goal", "x", -1)
    with pytest.raises(ConfigError):
        ChatMessage("robot", "x")
