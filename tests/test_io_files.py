"""ada.io.files: reading JSON files into typed errors."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings, strategies as st

from ada.errors import FileFormatError
from ada.io.files import parse_json

DOC = json.dumps({"benchmark": "mining", "ada": {"seed": 0, "llm": "simulated", "plan_around_given": False},
                  "notes": ["a", "b c"]}, indent=1)


def test_a_file_cut_inside_a_string_is_called_truncated_and_names_the_string():
    cut = DOC[: DOC.index("simulated") + 3]
    with pytest.raises(FileFormatError) as e:
        parse_json(cut, "r/config.json", "run configuration")
    msg = str(e.value)
    assert "r/config.json" in msg and "at the end (truncated?)" in msg and "is never closed" in msg
    assert "starting at;" not in msg


@settings(max_examples=200, deadline=None)
@given(st.integers(min_value=1, max_value=len(DOC) - 1))
def test_every_cut_of_a_json_file_is_a_typed_error_that_names_the_file(n):
    text = DOC[:n]
    try:
        json.loads(text)
    except json.JSONDecodeError:
        with pytest.raises(FileFormatError) as e:
            parse_json(text, "r/config.json", "run configuration")
        assert "r/config.json" in str(e.value) and "not valid JSON" in str(e.value)
    else:  # a prefix that is itself a document (not for this one)
        assert parse_json(text, "r/config.json") == json.loads(text)
