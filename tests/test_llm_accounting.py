"""Token / cost accounting and the budget that stops a run before it overspends."""

from __future__ import annotations

import pytest

from ada.errors import BudgetExceeded
from ada.llm import LLM, Accountant, Budget, ChatRequest, Price, RequestTag, SimulatedBackend, SqliteCache
from ada.llm.accounting import approx_prompt_tokens, approx_tokens
from ada.llm.simulated.toy import toy_oracle


def _req(key="t-stick", max_tokens=100, n=1):
    return ChatRequest.from_prompt("gpt-3.5-turbo-16k", "x" * 400, tag=RequestTag("goal", key, 0), max_tokens=max_tokens, n=n)


def test_approximation_is_len_over_4():
    assert approx_tokens("") == 0 and approx_tokens("abcd") == 1 and approx_tokens("abcde") == 2
    assert approx_prompt_tokens(_req()) == 100 + 4


def test_budget_stops_before_exceeding_tokens():
    backend = SimulatedBackend(toy_oracle(), seed=0)
    llm = LLM(backend, budget=Budget(max_tokens=500))
    done = 0
    with pytest.raises(BudgetExceeded) as info:
        for k in range(100):
            llm.sample(_req(), k)
            done += 1
    # each call: ~104 prompt + <=~25 completion tokens; the estimate is 104 + 100 (max_tokens)
    spent = llm.usage().prompt_tokens + llm.usage().completion_tokens
    assert spent <= 500
    assert done >= 2
    assert "stopping before the call" in str(info.value)
    assert len(llm.accountant.records) == done  # the refused call never happened


def test_budget_dollars_and_price_table():
    prices = {"gpt-3.5-turbo-16k": Price(1.0, 2.0)}  # $/1k tokens, inflated for the test
    llm = LLM(SimulatedBackend(toy_oracle()), budget=Budget(max_dollars=0.5), accountant=Accountant(prices))
    with pytest.raises(BudgetExceeded, match="dollar budget"):
        for k in range(100):
            llm.sample(_req(), k)
    assert llm.usage().dollars <= 0.5
    rec = llm.accountant.records[0]
    assert rec.dollars == pytest.approx(rec.usage.prompt_tokens / 1000 * 1.0 + rec.usage.completion_tokens / 1000 * 2.0)


def test_cache_hits_are_free(tmp_path):
    cache = SqliteCache(tmp_path / "c.sqlite")
    LLM(SimulatedBackend(toy_oracle()), cache=cache).complete(_req(n=4))
    llm = LLM(SimulatedBackend(toy_oracle()), cache=cache, budget=Budget(max_tokens=1))
    resp = llm.complete(_req(n=4))  # all cached: the budget is never consulted
    assert len(resp.completions) == 4 and llm.usage().cached_calls == 4


def test_summary_by_kind_and_unpriced_models():
    acct = Accountant({"gpt-4": Price(0.03, 0.06)})
    llm = LLM(SimulatedBackend(toy_oracle()), accountant=acct)
    llm.complete(_req(n=2))
    llm.sample(ChatRequest.from_prompt("gpt-3.5-turbo-16k", "p", tag=RequestTag("operator", "craft-stick", 0)), 0)
    s = llm.usage()
    assert s.calls == 3 and s.estimated and s.simulated
    assert dict((k, c) for k, c, _, _ in s.by_kind) == {"goal": 2, "operator": 1}
    assert s.unpriced_models == ("gpt-3.5-turbo-16k",) and s.dollars == 0
    text = s.render()
    assert "SIMULATED" in text and "estimated" in text


def test_default_prices_cover_the_papers_model():
    acct = Accountant()
    from ada.llm import Usage

    assert acct.cost("gpt-3.5-turbo-16k", Usage(1000, 1000)) == pytest.approx(0.007)
    assert acct.cost("gpt-3.5-turbo-16k-0613", Usage(1000, 0)) == pytest.approx(0.003)  # prefix match
