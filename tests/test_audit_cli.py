"""``ada audit`` on a library file, a run directory and the published runs."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from ada.cli import app
from ada.envs.minecraft import ground_truth_domain

runner = CliRunner()


@pytest.fixture(scope="module")
def sim_run(tmp_path_factory):
    from ada.runs.learning import learn_benchmark

    out = tmp_path_factory.mktemp("audit-cli") / "run"
    learn_benchmark("mining", out, llm="simulated:0", limit=6, iterations=2, source="generated")
    return out


def test_ground_truth_file_is_exact(tmp_path):
    f = tmp_path / "gt.pddl"
    f.write_text(ground_truth_domain(True).to_pddl())
    r = runner.invoke(app, ["audit", str(f)])
    assert r.exit_code == 0, r.output
    assert "29 operators, 29 aligned, 29 exact" in r.output and "no errors" in r.output
    r = runner.invoke(app, ["audit", str(f), "--json"])
    d = json.loads(r.stdout)
    assert d["library_summary"]["micro_all"]["precision"] == 1.0 and d["library_summary"]["micro_all"]["recall"] == 1.0


def test_station_less_library_against_the_station_checked_truth(tmp_path):
    f = tmp_path / "lib.pddl"
    f.write_text(ground_truth_domain(False).to_pddl())
    r = runner.invoke(app, ["audit", str(f), "--benchmark", "crafting"])
    assert r.exit_code == 0, r.output
    assert "missing precondition: (object-of-type ?station" in r.output
    g = tmp_path / "gt.pddl"
    g.write_text(ground_truth_domain(False).to_pddl())
    r = runner.invoke(app, ["audit", str(f), "--benchmark", "crafting", "--against", str(g)])
    assert r.exit_code == 0 and "no errors" in r.output


def test_run_directory(sim_run):
    r = runner.invoke(app, ["audit", str(sim_run)])
    assert r.exit_code == 0, r.output
    assert "library figures (learned operators)" in r.output and "by verdict:" in r.output
    r = runner.invoke(app, ["audit", str(sim_run), "--iterations"])
    assert r.exit_code == 0 and r.output.count("\n") >= 2
    r = runner.invoke(app, ["audit", str(sim_run), "--write"])
    assert r.exit_code == 0 and (sim_run / "iterations" / "0" / "audit.json").exists()
    r = runner.invoke(app, ["audit", str(sim_run), "--markdown"])
    assert r.exit_code == 0 and "| library (learned) |" in r.output


def test_run_directory_semantic(sim_run):
    r = runner.invoke(app, ["audit", str(sim_run), "--semantic", "--tasks", "2", "--source", "generated",
                            "--no-candidates"])
    assert r.exit_code == 0, r.output
    assert "semantic checks on 2 tasks" in r.output and "ground-truth plans admitted step by step" in r.output


def test_errors_are_clear(tmp_path):
    r = runner.invoke(app, ["audit", str(tmp_path / "nothing")])
    assert r.exit_code != 0 and "neither a run directory" in r.output
    r = runner.invoke(app, ["audit", "--published", "nope"])
    assert r.exit_code == 2 and "no published run" in r.output


def test_published(shared_data):
    r = runner.invoke(app, ["audit", "--published", "mining"])
    assert r.exit_code == 0, r.output
    assert "### Errors by kind" in r.output and "mine-potato@0#0" in r.output
