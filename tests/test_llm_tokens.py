"""``ada.llm.tokens``: counts by the model's own tokenizer where one is at hand offline, else the
labelled ``len/4`` estimate."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from ada.llm import ChatRequest
from ada.llm.accounting import approx_usage
from ada.llm.tokens import MESSAGE_FRAMING, REPLY_PRIMING, count_usage, tokenizer_for
from ada.llm.types import ChatMessage as Message


def test_gpt35_is_counted_by_cl100k_base_with_openais_chat_framing():
    assert tokenizer_for("gpt-3.5-turbo-16k") == "cl100k_base" and tokenizer_for("gpt-4") == "cl100k_base"
    u = count_usage(ChatRequest.from_prompt("gpt-3.5-turbo-16k", "Hello"), "Hi there")
    # OpenAI's API reports 8 prompt tokens for one user message "Hello" (3 framing + "user" + "Hello" + 3)
    assert (u.prompt_tokens, u.completion_tokens, u.estimated) == (8, 2, False)
    assert count_usage(ChatRequest.from_prompt("gpt-3.5-turbo-16k", "Hello"), "").completion_tokens == 0


def test_models_without_an_offline_tokenizer_keep_the_labelled_estimate():
    for model in ("gpt-4o-mini", "smollm2-135m", "simulated"):  # o200k_base is not bundled; not OpenAI's
        assert tokenizer_for(model) is None
        req = ChatRequest.from_prompt(model, "(:action pick-up :parameters (?x))")
        assert count_usage(req, "ok") == approx_usage(req, "ok") and count_usage(req, "ok").estimated


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(["system", "user", "assistant"]), st.text(max_size=200)), min_size=1,
                max_size=4), st.text(max_size=200))
def test_counts_are_additive_over_messages_and_never_fail_on_special_text(messages, answer):
    req = ChatRequest("gpt-3.5-turbo", tuple(Message(r, c) for r, c in messages))
    u = count_usage(req, answer + "<|endoftext|>")  # special-token text is counted as text, never refused
    parts = [count_usage(ChatRequest("gpt-3.5-turbo", (m,)), "").prompt_tokens - REPLY_PRIMING for m in req.messages]
    assert u.prompt_tokens == REPLY_PRIMING + sum(parts)
    assert all(p >= MESSAGE_FRAMING + 1 for p in parts) and u.completion_tokens >= 1 and not u.estimated
