"""ALFRED object ids <-> ALFWorld PDDL names."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from ada.envs.alfred.ids import decode_name, encode_id, id_class, name_class, position, slice_suffix

coord = st.floats(min_value=-20, max_value=20, allow_nan=False).map(lambda x: f"{x:+06.2f}")
cls = st.sampled_from(["Apple", "Sink", "CounterTop", "Mug", "ButterKnife"])


@given(cls, coord, coord, coord, st.sampled_from(["", "|SinkBasin", "|AppleSliced_3"]))
def test_round_trip(c, x, y, z, suffix):
    i = f"{c}|{x}|{y}|{z}{suffix}"
    n = encode_id(i)
    assert "|" not in n and "-" not in n and "." not in n and "+" not in n
    assert decode_name(n) == i
    assert position(n) == (float(x), float(y), float(z))


def test_examples():
    n = "Tomato_bar__plus_00_dot_76_bar__plus_00_dot_95_bar__minus_01_dot_62"
    assert decode_name(n) == "Tomato|+00.76|+00.95|-01.62"
    assert name_class("Sink_bar__minus_01_dot_99_bar__plus_01_dot_14_bar__minus_00_dot_98_bar_SinkBasin") == "SinkBasin"
    assert id_class("Apple|+01.00|+00.90|-00.10|AppleSliced_2") == "AppleSliced"
    assert slice_suffix("Apple|+01.00|+00.90|-00.10|AppleSliced_2") == ("Apple|+01.00|+00.90|-00.10", "AppleSliced", 2)
    assert slice_suffix("Egg|+01.00|+00.90|-00.10|EggCracked_0")[2] == 0
    assert slice_suffix("Sink|+01.00|+00.90|-00.10|SinkBasin") is None
    assert position("loc_bar_1_bar_2") is None
