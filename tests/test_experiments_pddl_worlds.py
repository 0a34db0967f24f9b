"""experiments/pddl-worlds.toml — Ada and the three baselines on the built-in PDDL worlds with the
simulated model (a TEST DOUBLE) — is a valid experiment, and a tiny subset of it runs end to end
through the runner and the report (no paper numbers, every entry labelled as a test double)."""

from __future__ import annotations

import tomllib

from ada.experiments import expand_cells, load_config, parse_config, run_experiment
from ada.experiments.report import write_report
from ada.io.paths import PROJECT_ROOT

TOML = PROJECT_ROOT / "experiments" / "pddl-worlds.toml"


def test_the_experiment_file_is_the_full_grid_with_the_test_double():
    cfg = load_config(TOML)
    cells = expand_cells(cfg)
    assert cfg.benchmarks == ("blocksworld", "gripper", "logistics") and cfg.source == "generated"
    assert len(cells) == 4 * 3 * 3  # systems x worlds x replications
    assert {c.system for c in cells} == {"ada", "lowlevel", "subgoals", "codepolicy"}
    assert {c.llm_spec for c in cells} == {"simulated:0", "simulated:1", "simulated:2"}
    assert all(c.limit is None and c.iterations == 2 for c in cells)  # every training problem, 2 iterations
    assert "TEST DOUBLE" in TOML.read_text()


def test_a_tiny_subset_runs_and_reports_without_paper_numbers(tmp_path):
    data = tomllib.loads(TOML.read_text())
    data["experiment"].update(limit=2, seeds=[0], iterations=1, engine="sequential")
    cfg = parse_config(data)
    outcome = run_experiment(cfg, tmp_path / "exp")
    assert not outcome.errors and len(outcome.computed) == 12
    md = write_report(outcome.path, tmp_path / "report.md", plots=False)[0].read_text()
    header = next(l for l in md.splitlines() if l.startswith("| System |"))
    assert [c.strip() for c in header.strip("|").split("|")] == [
        "System", "Blocksworld: ours", "Gripper: ours", "Logistics: ours"]
    assert "paper" not in header and "None" not in md
    ada = next(l for l in md.splitlines() if l.startswith("| Ada |"))
    assert ada.count("(n=1, S)") == 3 and ada.count(" · P ") == 3  # labelled; the audit's P / R shown
    assert "Every entry of this table comes from a TEST DOUBLE" in md
    assert "not in the paper" in md and "| yes |" in md  # the labels table: test double? yes
