"""``ada experiment run`` / ``ada experiment cells`` / ``ada report`` (the sub-app, as the main CLI mounts it)."""

from __future__ import annotations

import typer
from typer.testing import CliRunner

from ada.experiments.cli import experiment_app, report_command

ONE = """
[experiment]
name = "one"
systems = ["subgoals"]
benchmarks = ["mining"]
seeds = [0]
iterations = 1
limit = 3
source = "generated"
"""


def _app() -> typer.Typer:
    app = typer.Typer()
    app.add_typer(experiment_app, name="experiment")
    app.command("report")(report_command)
    return app


def test_run_then_cells_then_report(tmp_path):
    cfg = tmp_path / "one.toml"
    cfg.write_text(ONE)
    out = tmp_path / "exp"
    runner = CliRunner()
    r = runner.invoke(_app(), ["experiment", "run", str(cfg), "--out", str(out), "--engine", "sequential"])
    assert r.exit_code == 0, r.output
    assert "1 cells, 1 computed, 0 from the cache, 0 errors" in r.output
    r = runner.invoke(_app(), ["experiment", "run", str(cfg), "--out", str(out), "--engine", "sequential"])
    assert r.exit_code == 0 and "0 computed, 1 from the cache" in r.output and "cached  subgoals-mining-simulated-s0" in r.output
    r = runner.invoke(_app(), ["experiment", "cells", str(cfg), "--out", str(out)])
    assert r.exit_code == 0 and "subgoals-mining-simulated-s0" in r.output and "cached" in r.output
    md = tmp_path / "docs" / "t1.md"
    r = runner.invoke(_app(), ["report", str(out), "--out", str(md), "--no-plots"])
    assert r.exit_code == 0, r.output
    text = md.read_text()
    assert "| Subgoal Prediction |" in text and "(n=1, S)" in text and md.with_suffix(".html").exists()


def test_bad_config_exits_with_the_key(tmp_path):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(ONE.replace('systems = ["subgoals"]', 'systems = ["sayken"]'))
    r = CliRunner().invoke(_app(), ["experiment", "run", str(cfg), "--out", str(tmp_path / "x")])
    assert r.exit_code == 2
    assert "experiment.systems[0]" in r.output and "unknown system 'sayken'" in r.output


def test_main_cli_mounts_every_sub_command():
    # a broken import of a sub-command's package must fail here, not hide the command
    from ada.cli import app

    names = {c.name for c in app.registered_commands} | {g.name for g in app.registered_groups}
    assert {"experiment", "report", "llm", "baseline", "audit", "learn", "evaluate", "plan", "cassettes"} <= names


def test_a_broken_sub_command_import_is_an_error(monkeypatch):
    import importlib
    import sys

    import pytest

    import ada.cli

    monkeypatch.setitem(sys.modules, "ada.audit.cli", None)  # importing it now raises ImportError
    with pytest.raises(ImportError):
        importlib.reload(ada.cli)
    monkeypatch.undo()
    importlib.reload(ada.cli)


def test_compare_finds_two_runs_identical_and_names_a_changed_file(tmp_path):
    cfg = tmp_path / "one.toml"
    cfg.write_text(ONE.replace('systems = ["subgoals"]', 'systems = ["ada", "subgoals"]'))
    runner = CliRunner()
    for d in ("a", "b"):
        r = runner.invoke(_app(), ["experiment", "run", str(cfg), "--out", str(tmp_path / d), "--engine", "sequential"])
        assert r.exit_code == 0, r.output
    r = runner.invoke(_app(), ["experiment", "compare", str(tmp_path / "a"), str(tmp_path / "b")])
    assert r.exit_code == 0, r.output
    assert "2 cell(s) identical, 0 different" in r.output and "ada-mining-simulated-s0" in r.output
    library = next((tmp_path / "b" / "cells").glob("ada-mining-simulated-s0-*")) / "run" / "library.pddl"
    library.write_text(library.read_text() + "\n")
    r = runner.invoke(_app(), ["experiment", "compare", str(tmp_path / "a"), str(tmp_path / "b")])
    assert r.exit_code == 1 and "DIFFERENT: run/library.pddl" in r.output
    r = runner.invoke(_app(), ["experiment", "compare", str(tmp_path / "a"), str(tmp_path / "missing")])
    assert r.exit_code == 2


def test_compare_by_id_pairs_cells_across_code_versions_and_ignores_only_the_key(tmp_path):
    import json
    import shutil

    from ada.experiments.store import MANIFEST, ExperimentDir

    cfg = tmp_path / "one.toml"
    cfg.write_text(ONE)
    runner = CliRunner()
    r = runner.invoke(_app(), ["experiment", "run", str(cfg), "--out", str(tmp_path / "a"), "--engine", "sequential"])
    assert r.exit_code == 0, r.output
    shutil.copytree(tmp_path / "a", tmp_path / "b")
    # b as if computed at another code version: another cache key, in the manifest, the folder and result.json
    store = ExperimentDir(tmp_path / "b")
    manifest = json.loads((tmp_path / "b" / MANIFEST).read_text())
    (cell,) = manifest["cells"]
    old_key, new_key = cell["key"], "f" * 64
    old_dir = store.cell_dir(cell["id"], old_key)
    cell["key"] = new_key
    (tmp_path / "b" / MANIFEST).write_text(json.dumps(manifest))
    new_dir = store.cell_dir(cell["id"], new_key)
    old_dir.rename(new_dir)
    result = json.loads((new_dir / "result.json").read_text())
    result["key"] = new_key
    (new_dir / "result.json").write_text(json.dumps(result, indent=1))
    r = runner.invoke(_app(), ["experiment", "compare", str(tmp_path / "a"), str(tmp_path / "b")])
    assert r.exit_code == 0 and "0 cell(s) identical, 0 different, 1 in only one" in r.output and "--by-id" in r.output
    r = runner.invoke(_app(), ["experiment", "compare", str(tmp_path / "a"), str(tmp_path / "b"), "--by-id"])
    assert r.exit_code == 0 and "1 cell(s) identical, 0 different" in r.output, r.output
    result["solved"] = result["solved"] + 1  # a result that moved is still found
    (new_dir / "result.json").write_text(json.dumps(result, indent=1))
    r = runner.invoke(_app(), ["experiment", "compare", str(tmp_path / "a"), str(tmp_path / "b"), "--by-id"])
    assert r.exit_code == 1 and "DIFFERENT: result.json" in r.output
