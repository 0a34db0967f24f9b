"""Split selection (``ada.envs.registry.load_tasks``, ``split_suffix``): a filter that leaves no task
is an error naming what exists, never a silent "0/0"."""

from __future__ import annotations

import pytest

from ada.envs.registry import load_tasks, split_suffix
from ada.errors import ConfigError


def test_split_suffix():
    assert split_suffix("alfred-clean:valid_seen") == ("alfred-clean", ("valid_seen",))
    assert split_suffix("mining") == ("mining", ())
    with pytest.raises(ConfigError):
        split_suffix("mining:")


def test_a_split_that_leaves_no_task_names_the_splits_that_exist():
    with pytest.raises(ConfigError, match=r"no task in split\(s\) nope.*train \d+"):
        load_tasks("mining", source="generated", splits=("nope",))


def test_alfred_splits_load_the_task_set_of_that_split(shared_data):
    if not (shared_data / "alfred" / "json_2.1.1").exists():
        pytest.skip(f"shared ALFRED scenes not found at {shared_data / 'alfred'}")
    seen = load_tasks("alfred-clean", splits=("valid_seen",))
    assert seen and {t.split for t in seen} == {"valid_seen"}
    with pytest.raises(ConfigError, match="valid_unseen has 155 records but no task"):
        load_tasks("alfred-clean", splits=("valid_unseen",))


def test_evaluate_accepts_the_split_suffix_and_fails_clearly_on_an_empty_split(shared_data, tmp_path):
    from typer.testing import CliRunner

    from ada.cli import app

    if not (shared_data / "alfred" / "json_2.1.1").exists():
        pytest.skip(f"shared ALFRED scenes not found at {shared_data / 'alfred'}")
    lib = tmp_path / "empty.pddl"
    lib.write_text("(define (domain x))")
    r = CliRunner().invoke(app, ["evaluate", "alfred-clean:valid_unseen", "--library", str(lib)])
    assert r.exit_code == 2 and "no task" in r.output and "0/0" not in r.output
