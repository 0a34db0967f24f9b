"""BudgetGate: holds for calls in flight count as spent; settle and release."""

from __future__ import annotations

import pytest

from ada.errors import BudgetExceeded
from ada.llm import Accountant, Budget, ChatRequest, Price, Provenance, RequestTag, Usage
from ada.llm.budget_gate import BudgetGate


def _req(key="t", max_tokens=100):
    # 400 characters -> 100 + 4 prompt tokens; the pre-call estimate is 104 + max_tokens = 204
    return ChatRequest.from_prompt("gpt-3.5-turbo-16k", "x" * 400, tag=RequestTag("goal", key, 0), max_tokens=max_tokens)


def test_holds_count_as_spent_until_released():
    gate = BudgetGate(Budget(max_tokens=500), Accountant())
    a = gate.reserve(_req(), [0])
    b = gate.reserve(_req(), [1])
    assert gate.held()[0] == 408
    with pytest.raises(BudgetExceeded, match="held by calls in flight"):
        gate.reserve(_req(), [2])  # 408 held + 204 > 500: refused, nothing held for it
    gate.settle(a, [Usage(104, 10)])  # the answer was short: 114 + 204 held
    assert gate.held()[0] == 318
    with pytest.raises(BudgetExceeded):
        gate.reserve(_req(), [2])  # 318 + 204 > 500
    gate.release(b)
    gate.reserve(_req(), [2])  # 114 + 204 <= 500
    assert gate.held()[0] == 318


def test_spent_plus_held_and_no_budget_is_free():
    acct = Accountant()
    gate = BudgetGate(Budget(max_tokens=400), acct)
    r = gate.reserve(_req(), [0])
    gate.settle(r, [Usage(104, 20)])
    acct.record(_req(), "rk", 0, Usage(104, 20), 0.0, Provenance("x", "y"), cached=False)  # the commit ...
    gate.release(r)  # ... then the hold goes
    assert gate.held() == (0, 0.0) and acct.spent_tokens() == 124
    gate.reserve(_req(), [1])  # 124 + 204 <= 400
    with pytest.raises(BudgetExceeded, match=r"328 spent \(incl. 204 held"):
        gate.reserve(_req(), [2])  # 124 + 204 held + 204 > 400
    free = BudgetGate(None, acct)
    for k in range(100):
        free.reserve(_req(), [k])
    assert free.held() == (0, 0.0)


def test_dollar_holds():
    acct = Accountant({"gpt-3.5-turbo-16k": Price(1.0, 1.0)})
    gate = BudgetGate(Budget(max_dollars=0.5), acct)
    gate.reserve(_req(), [0])  # ~$0.204 held
    gate.reserve(_req(), [1])  # ~$0.408 held
    with pytest.raises(BudgetExceeded, match="dollar budget"):
        gate.reserve(_req(), [2])


def test_a_batched_call_reserves_all_its_samples():
    gate = BudgetGate(Budget(max_tokens=1000), Accountant())
    gate.reserve(_req(), [0, 1, 2, 3])  # 4 x 204
    assert gate.held()[0] == 816
