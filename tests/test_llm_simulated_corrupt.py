"""The mode-application helpers of ``ada.llm.simulated.corrupt`` shared by the simulated model's goal,
plan and operator answers and by the baselines' test double."""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from ada.llm.simulated.corrupt import apply_modes, truncate, truncate_if_wanted


def _recorder(calls, name, ok=True):
    def fn(value, rng, *args):
        calls.append((name, value, args, rng.random()))
        return value + [name], ok
    return fn


def test_apply_modes_follows_wanted_order_and_skips_modes_without_a_function():
    calls = []
    fns = {"a": _recorder(calls, "a"), "b": _recorder(calls, "b", ok=False), "c": _recorder(calls, "c")}
    rng = random.Random(7)
    value, applied = apply_modes(fns, [], ["c", "x", "b", "a"], rng, "extra")
    assert [c[0] for c in calls] == ["c", "b", "a"]
    assert all(c[2] == ("extra",) for c in calls)
    assert applied == ["c", "a"]  # a mode that changed nothing is not reported
    assert value == ["c", "b", "a"]  # each function gets the previous one's value
    ref = random.Random(7)
    assert [c[3] for c in calls] == [ref.random() for _ in range(3)]  # one shared rng, in call order


def test_apply_modes_with_nothing_wanted_is_the_identity_and_draws_nothing():
    rng = random.Random(1)
    state = rng.getstate()
    assert apply_modes({"a": _recorder([], "a")}, ["v"], [], rng) == (["v"], [])
    assert rng.getstate() == state


@settings(max_examples=80, deadline=None)
@given(text=st.text(max_size=40), seed=st.integers(0, 2**32), wanted=st.booleans())
def test_truncate_if_wanted_is_truncate_when_wanted_and_untouched_otherwise(text, seed, wanted):
    rng, ref = random.Random(seed), random.Random(seed)
    out, finish, cut = truncate_if_wanted(text, ["a", "truncated"] if wanted else ["a"], rng)
    if not wanted:
        assert (out, finish, cut) == (text, "stop", ())
        assert rng.getstate() == ref.getstate()
        return
    exp, ok = truncate(text, ref)
    assert out == exp and rng.getstate() == ref.getstate()
    assert (finish, cut) == (("length", ("truncated",)) if ok else ("stop", ()))
    assert ok == (len(text) >= 4) and (not ok or len(out) < len(text))
