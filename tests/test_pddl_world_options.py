"""A user's PDDL domain on the command line beyond ``ada learn``: ``ada evaluate`` and ``ada baseline
run`` take ``--domain/--problems/--given/--language`` too (``ada.envs.pddl.options``), as issue #16
asks. The shipped example, ``ada/examples/keys/`` (8 problems)."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from ada.baselines.cli import baseline_app
from ada.cli import app
from ada.envs.pddl.options import command_benchmark
from ada.errors import ConfigError
from ada.io.paths import PROJECT_ROOT

KEYS = PROJECT_ROOT / "ada" / "examples" / "keys"
DOMAIN = ["--domain", str(KEYS / "keys.pddl"), "--problems", str(KEYS / "problems"), "--given", "walk"]


def test_evaluate_takes_a_user_domain():
    # the ground-truth domain file as the library: every problem is solved with the true goals
    r = CliRunner().invoke(app, ["evaluate", *DOMAIN, "--library", str(KEYS / "keys.pddl"), "--json"])
    assert r.exit_code == 0, r.output
    data = json.loads(r.output)
    assert data["benchmark"] == "pddl:keys" and data["n_tasks"] == 8 and data["solved"] == 8


def test_baseline_run_takes_a_user_domain(tmp_path):
    out = tmp_path / "r.json"
    r = CliRunner().invoke(baseline_app, ["run", "subgoals", *DOMAIN, "--llm", "simulated:0", "--iterations", "1",
                                          "--limit", "3", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert "subgoals on pddl:keys:" in r.output and "SIMULATED test double" in r.output
    assert json.loads(out.read_text())["n_tasks"] == 3


@pytest.mark.parametrize("args, words", [
    (["--problems", "x"], "go with --domain"),
    (["--domain", "nope.pddl", "--problems", "x"], "--domain: file not found"),
    (["--domain", str(KEYS / "keys.pddl")], "--domain needs --problems"),
    ([], "give a BENCHMARK, or your own domain"),
])
def test_misuse_names_the_option(args, words):
    r = CliRunner().invoke(baseline_app, ["run", "subgoals", *args])
    assert r.exit_code == 1 and words in r.output, r.output
    r = CliRunner().invoke(app, ["evaluate", *args, "--library", str(KEYS / "keys.pddl")])
    assert r.exit_code == 2 and words in r.output, r.output


def test_command_benchmark():
    assert command_benchmark("mining") == "mining"
    assert command_benchmark(None, KEYS / "keys.pddl", str(KEYS / "problems"), ["walk"]) == "pddl:keys"
    assert command_benchmark("pddl:keys-cli", KEYS / "keys.pddl", str(KEYS / "problems")) == "pddl:keys-cli"
    with pytest.raises(ConfigError, match="taken by"):  # a user world never replaces another family's benchmark
        command_benchmark("mining", KEYS / "keys.pddl", str(KEYS / "problems"))
