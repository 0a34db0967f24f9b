"""Error-rate tables and the per-completion draw shared by the simulated model and the baselines'
test double (``ada.llm.simulated.rates``)."""

from __future__ import annotations

import random
from dataclasses import fields

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ada.baselines.simulated import CodeErrorRates, SubgoalErrorRates
from ada.errors import ConfigError
from ada.llm.simulated.rates import MODES, ErrorRates, RateTable, draw_modes

TABLES = (ErrorRates, SubgoalErrorRates, CodeErrorRates)

_rate = st.floats(min_value=0.0, max_value=1.0, allow_nan=False)
_rates = st.dictionaries(st.text("abcdefgh_", min_size=1, max_size=6), _rate, max_size=9)


@settings(max_examples=80, deadline=None)
@given(rates=_rates, seed=st.integers(0, 2**32))
def test_draw_modes_takes_one_draw_per_mode_in_order(rates, seed):
    rng, ref = random.Random(seed), random.Random(seed)
    wanted = draw_modes(rng, rates)
    draws = [ref.random() for _ in rates]
    assert wanted == [m for m, u in zip(rates, draws) if u < rates[m]]
    assert rng.getstate() == ref.getstate()  # exactly one draw per mode, drawn or not


def test_draw_modes_extremes():
    rng = random.Random(3)
    assert draw_modes(rng, {"a": 1.0, "b": 0.0, "c": 1.0}) == ["a", "c"]
    assert draw_modes(rng, {"a": 0.0}) == []
    assert draw_modes(rng, {}) == []


@pytest.mark.parametrize("table", TABLES)
def test_rate_tables_share_validation_none_and_as_dict(table):
    names = [f.name for f in fields(table)]
    assert issubclass(table, RateTable)
    default = table()
    assert list(default.as_dict()) == names
    assert all(isinstance(v, float) and 0.0 <= v <= 1.0 for v in default.as_dict().values())
    assert table.none() == table(**{n: 0.0 for n in names}) and set(table.none().as_dict().values()) == {0.0}
    with pytest.raises(ConfigError, match=rf"{table.__name__}\.{names[0]} must be in \[0, 1\]"):
        table(**{names[0]: 1.5})
    with pytest.raises(ConfigError):
        table(**{names[-1]: -0.1})
    with pytest.raises(ConfigError):
        table(**{names[-1]: "0.5"})
    assert table(**{names[-1]: 1}).as_dict()[names[-1]] == 1.0
    assert hash(default) == hash(table())  # frozen value type


def test_error_rates_fields_are_the_modes():
    assert {f.name for f in fields(ErrorRates)} == set(MODES)
