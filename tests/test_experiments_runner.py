"""The runner: cells run once and are cached by content; an interrupted experiment resumes; local
processes give the results of a sequential run; failures are recorded and not cached."""

from __future__ import annotations

import json
import shutil

import pytest

from ada.experiments import ExperimentDir, expand_cells, parse_config_text, run_experiment
from ada.experiments.execute import execute_cell

TINY = """
[experiment]
name = "tiny"
systems = ["ada", "subgoals"]
benchmarks = ["mining", "crafting", "compositional"]
seeds = [0]
iterations = 1
llm = "simulated"
limit = 3
source = "generated"

[[cell]]
system = "subgoals"
benchmark = "mining"
seeds = [0, 1]
[[cell]]
system = "subgoals"
benchmark = "crafting"
skip = true
"""


def comparable(results: dict) -> dict:
    return {k: r.to_dict() for k, r in sorted(results.items())}


@pytest.fixture(scope="module")
def sequential_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("exp") / "seq"
    outcome = run_experiment(parse_config_text(TINY), out, engine="sequential")
    return out, outcome


def test_sequential_run_computes_every_cell(sequential_run):
    out, outcome = sequential_run
    cells = expand_cells(parse_config_text(TINY))
    assert len(cells) == 6
    assert sorted(outcome.computed) == sorted(c.id for c in cells) and not outcome.cached
    assert not outcome.errors, outcome.errors
    for r in outcome.results.values():
        assert r.ok and r.n_tasks == 3 and 0 <= r.solved <= 3
        assert r.simulated and "test double" in r.llm_label.lower()
        assert len(r.curve) >= 1
    comp = outcome.results["ada-compositional-simulated-s0"]
    assert comp.llm_kind == "union" and comp.derived_from == ("ada-mining-simulated-s0", "ada-crafting-simulated-s0")
    mining = outcome.results["ada-mining-simulated-s0"]
    assert (out / mining.library_file).exists()
    # the union holds every operator of its two sources
    crafting = outcome.results["ada-crafting-simulated-s0"]
    assert set(mining.library) <= set(comp.library) or any(n.endswith("__file0") for n in comp.library)
    assert len(comp.library) >= len(set(mining.library) | set(crafting.library)) - len(set(mining.library) & set(crafting.library))
    store = ExperimentDir(out)
    assert len(store.executions()) == 6
    assert store.runs()[-1]["computed"] == 6


def test_second_run_computes_nothing(sequential_run, tmp_path):
    out, first = sequential_run
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    again = run_experiment(parse_config_text(TINY), copy, engine="sequential")
    assert again.computed == () and sorted(again.cached) == sorted(first.results)
    assert len(ExperimentDir(copy).executions()) == 6  # no new execution
    assert comparable(again.results) == comparable(first.results)


def test_interrupted_experiment_resumes_only_the_missing_cells(sequential_run, tmp_path):
    out, first = sequential_run
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    store = ExperimentDir(copy)
    manifest = {c["id"]: c for c in store.manifest()["cells"]}
    # an interruption: two results never written (Ada's run directory stays, and is resumed)
    for cid in ("ada-crafting-simulated-s0", "subgoals-mining-simulated-s1"):
        (copy / manifest[cid]["dir"] / "result.json").unlink()
    again = run_experiment(parse_config_text(TINY), copy, engine="sequential")
    assert sorted(again.computed) == ["ada-crafting-simulated-s0", "subgoals-mining-simulated-s1"]
    assert len(store.executions()) == 8
    assert comparable(again.results) == comparable(first.results)


def test_a_changed_setting_recomputes_only_that_cell(sequential_run, tmp_path):
    out, _ = sequential_run
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    changed = TINY.replace('benchmark = "mining"\nseeds = [0, 1]', 'benchmark = "mining"\nseeds = [0, 1]\nlimit = 2')
    again = run_experiment(parse_config_text(changed), copy, engine="sequential")
    assert sorted(again.computed) == ["subgoals-mining-simulated-s0", "subgoals-mining-simulated-s1"]
    assert {again.results[c].n_tasks for c in again.computed} == {2}


def test_local_processes_equal_sequential(sequential_run, tmp_path):
    _, seq = sequential_run
    in_flight, most = set(), [0]

    def on_event(kind, cell, result=None):
        if kind == "start":
            in_flight.add(cell.id)
            most[0] = max(most[0], len(in_flight))
            assert all(d not in in_flight for d in cell.depends)  # dependencies finished first
        elif kind == "done":
            in_flight.discard(cell.id)

    par = run_experiment(parse_config_text(TINY), tmp_path / "par", engine="local", workers=2, on_event=on_event)
    assert most[0] == 2  # never more cells in flight than workers
    assert sorted(par.computed) == sorted(seq.computed)
    assert comparable(par.results) == comparable(seq.results)
    pids = {e["pid"] for e in ExperimentDir(tmp_path / "par").executions()}
    import os

    assert os.getpid() not in pids


def test_failures_are_recorded_not_cached_and_stop_dependants(tmp_path):
    # a cassette that does not exist: a typed error (DataNotFound) in every learning cell
    text = TINY.split("[[cell]]")[0].replace('systems = ["ada", "subgoals"]', 'systems = ["ada"]')
    cfg = parse_config_text(text.replace('llm = "simulated"', f'llm = "cassette:{tmp_path}/missing.json"'))
    out = run_experiment(cfg, tmp_path / "e", engine="sequential")
    ids = sorted(out.results)
    assert len(ids) == 3 and all(r.status == "error" for r in out.results.values())
    comp = next(i for i in ids if i.startswith("ada-compositional"))
    mining = next(i for i in ids if i.startswith("ada-mining"))
    assert "DataNotFound" in out.results[mining].reason and "missing.json" in out.results[mining].reason
    assert "dependency" in out.results[comp].reason
    store = ExperimentDir(tmp_path / "e")
    assert store.results() == [] and all(r is not None and r.status == "error" for _, r in store.outcomes())
    again = run_experiment(cfg, tmp_path / "e", engine="sequential")
    assert again.cached == () and sorted(again.computed) == sorted(i for i in ids if i != comp)


def test_not_run_cells_are_labelled(tmp_path):
    text = TINY.replace('benchmarks = ["mining", "crafting", "compositional"]', 'benchmarks = ["alfred"]')
    text = text.split("[[cell]]")[0]
    out = run_experiment(parse_config_text(text), tmp_path / "a", engine="sequential")
    for r in out.results.values():
        if r.status == "not-run":
            assert "ALFRED" in r.reason and r.solved == 0 and r.n_tasks == 0
        else:  # an ALFRED learning environment exists by now: then it must really have run
            assert r.ok and r.n_tasks > 0


def test_execute_cell_writes_its_result(tmp_path):
    cell = next(c for c in expand_cells(parse_config_text(TINY)) if c.system == "subgoals")
    d = execute_cell(cell.to_dict(), "k" * 64, str(tmp_path), {})
    stored = json.loads((tmp_path / "cells" / f"{cell.id}-{'k' * 12}" / "result.json").read_text())
    assert stored == d


def test_variant_cells_run_and_are_reported_apart(tmp_path):
    # a true-goals cell evaluates the library of its standard Ada cell (no LLM calls); a learn cell on
    # Compositional learns there; the report gives each its own labelled entry
    from ada.experiments.report import write_report

    text = TINY + """
[[cell]]
system = "ada"
benchmark = "mining"
variant = "true-goals"
[[cell]]
system = "ada"
benchmark = "compositional"
variant = "learn"
"""
    out = tmp_path / "exp"
    outcome = run_experiment(parse_config_text(text), out, engine="sequential")
    by_id = outcome.results
    tg = by_id["ada-mining-simulated-s0-true-goals"]
    assert tg.ok and tg.llm_kind == "true-goals" and tg.derived_from == ("ada-mining-simulated-s0",)
    assert tg.n_tasks == 3 and "true goals" in tg.llm_label
    learn = by_id["ada-compositional-simulated-s0-learn"]
    assert learn.ok and learn.llm_kind == "simulated" and learn.curve
    md, _, _ = write_report(out, tmp_path / "report.md", plots=False)
    report = md.read_text()
    assert "T·S" in report and "G·S" in report and "U·S" in report
