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
