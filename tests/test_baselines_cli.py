from __future__ import annotations

import json

from typer.testing import CliRunner

from ada.baselines.cli import baseline_app


def test_run_writes_result_and_labels_the_test_double(tmp_path):
    out = tmp_path / "r.json"
    r = CliRunner().invoke(baseline_app, ["run", "saycan", "mining", "--llm", "simulated:0", "--limit", "2",
                                          "--iterations", "1", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert "subgoals on mining:" in r.output and "SIMULATED test double" in r.output
    data = json.loads(out.read_text())
    assert data["name"] == "subgoals" and data["n_tasks"] == 2 and len(data["iterations"]) == 1


def test_unknown_baseline_exits_with_an_error():
    r = CliRunner().invoke(baseline_app, ["run", "nope", "mining"])
    assert r.exit_code == 1 and "unknown baseline" in r.output


def test_published_crafting_loads_the_task_set_the_published_run_was_made_on(shared_data):
    """The authors' Crafting run was made on the crafting-exists tasks: a baseline replaying it on the
    plain crafting tasks found almost no answers (1/100, 291 'no-proposal' rejections)."""
    r = CliRunner().invoke(baseline_app, ["run", "lowlevel-only", "crafting", "--llm", "published",
                                          "--limit", "4", "--iterations", "1"])
    assert r.exit_code == 0, r.output
    assert "lowlevel-only on crafting-exists:" in r.output
    assert "no-proposal" not in r.output.split("round 0:", 1)[1].splitlines()[0]
