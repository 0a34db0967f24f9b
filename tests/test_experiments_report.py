"""The report, rendered from a small fake experiment directory (no cell is run here)."""

from __future__ import annotations

import re

import pytest

from ada.experiments.cells import CellSpec, cell_keys
from ada.experiments.report import aggregate, write_report
from ada.experiments.render import Bullets, Details, Document, Para, Table, inline_html, to_html, to_markdown
from ada.experiments.results import CellResult, IterationPoint
from ada.experiments.store import ExperimentDir

PDDL_SECRET = "(:action mine-published-thing_0"


def _cell(system, bench, llm, seed, dataset=None, depends=()):
    return CellSpec(system, bench, dataset or {"crafting": "crafting-exists"}.get(bench, bench), seed, llm, 2,
                    depends=tuple(depends))


def _result(c: CellSpec, key: str, solved, n=100, *, kind=None, status="ok", curve=None, library=(), library_file=None,
            reason="", simulated=None):
    kind = kind or c.llm_kind
    return CellResult(
        c.id, key, c.to_dict(), status, c.system, c.benchmark, c.dataset, c.seed, kind,
        {"published": "published GPT-3.5 outputs (mining run)", "simulated": f"simulated:{c.seed} (SIMULATED test double)",
         "union": "no LLM calls: the union"}.get(kind, kind),
        kind == "simulated" if simulated is None else simulated, n_tasks=n if status == "ok" else 0,
        solved=solved if status == "ok" else 0,
        curve=curve if curve is not None else ((IterationPoint(0, solved, 3, 4, 1, (("unused", 3),), (), 10, 1000, 200),)
                                               if status == "ok" else ()),
        library=tuple(library), library_file=library_file, reason=reason)


@pytest.fixture
def fake_experiment(tmp_path):
    exp = tmp_path / "exp"
    cells = [
        _cell("ada", "mining", "published", 0), _cell("ada", "crafting", "published", 0),
        _cell("ada", "compositional", "published", 0, depends=("ada-mining-published-s0", "ada-crafting-published-s0")),
        *[_cell("lowlevel", "mining", "simulated", s) for s in (0, 1, 2)],
        _cell("subgoals", "alfred", "simulated", 0),
        *[_cell("codepolicy", "crafting", "simulated", s) for s in (0, 1)],
    ]
    keys = cell_keys(cells, "test")
    store = ExperimentDir(exp)
    store.write_manifest({"name": "fake", "description": "A fake experiment."}, cells, keys, "test",
                         config_text='[experiment]\nname = "fake"\n')
    by = {c.id: c for c in cells}

    def put(cid, *a, **kw):
        c = by[cid]
        r = _result(c, keys[cid], *a, **kw)
        store.write_result(r)
        store.log_execution({"cell_id": cid, "key": keys[cid], "status": r.status, "seconds": 10.0})
        return r

    lib = store.cell_dir("ada-mining-published-s0", keys["ada-mining-published-s0"]) / "run" / "library.pddl"
    lib.parent.mkdir(parents=True)
    lib.write_text(f"(define (domain d)\n  {PDDL_SECRET}\n  :parameters ()))\n")
    rel = lib.relative_to(exp).as_posix()
    put("ada-mining-published-s0", 100, curve=(IterationPoint(0, 5, 5, 6, 1, (("unused", 5),), (), 100, 50000, 9000),
                                                IterationPoint(1, 100, 9, 6, 4, (("failing", 2),), (), 80, 40000, 8000)),
        library=("move-to", "mine-published-thing_0"), library_file=rel)
    put("ada-crafting-published-s0", 99)
    put("ada-compositional-published-s0", 97, kind="union", simulated=False,
        curve=(IterationPoint(0, 97, 20),))
    for s, solved in zip((0, 1, 2), (80, 90, 85)):
        put(f"lowlevel-mining-simulated-s{s}", solved)
    put("subgoals-alfred-simulated-s0", 0, status="not-run",
        reason="not run (no ALFRED learning environment yet: ada.envs.registry has none for 'alfred')")
    skills = store.cell_dir("codepolicy-crafting-simulated-s0", keys["codepolicy-crafting-simulated-s0"]) / "skills.py"
    skills.parent.mkdir(parents=True)
    skills.write_text("def craft_stick(x):\n    return x\n")
    put("codepolicy-crafting-simulated-s0", 40, library=("craft_stick",), library_file=skills.relative_to(exp).as_posix())
    # seed 1 failed: an error result (error.json), not a result
    put("codepolicy-crafting-simulated-s1", 0, status="error", reason="LLMError: boom")
    store.log_run({"started": "2024-01-01T00:00:00", "seconds": 123.4, "engine": "local", "workers": 2,
                   "computed": 9, "cached": 0, "cells": 9, "errors": 1, "cpus": 2})
    return exp


def _table1_row(md: str, title: str) -> list[str]:
    line = next(l for l in md.splitlines() if l.startswith(f"| {title} |"))
    return [c.strip() for c in line.strip("|").split("|")]


def test_table1_layout_with_means_sd_sources_and_paper(fake_experiment, tmp_path):
    md_path, html_path, pngs = write_report(fake_experiment, tmp_path / "docs" / "table1.md")
    md = md_path.read_text()
    header = next(l for l in md.splitlines() if l.startswith("| System |"))
    assert "Mining: ours" in header and "ALFRED: ours" in header
    ada = _table1_row(md, "Ada")
    assert ada[1:3] == ["100.0 (n=1, P)", "100"]
    assert ada[3:5] == ["99.0 (n=1, P)", "100"]
    assert ada[5:7] == ["97.0 (n=1, U·P)", "100"]
    assert ada[7:9] == ["—", "79"]
    low = _table1_row(md, "Low-level Planning Only")
    assert low[1:3] == ["85.0 ± 5.0 (n=3, S)", "31"]  # mean and sample sd of 80, 90, 85
    sub = _table1_row(md, "Subgoal Prediction")
    assert sub[7:9] == ["not run¹", "2"]
    code = _table1_row(md, "Code Policy Prediction")
    assert code[3] == "40.0 (n=1, S, 1 failed)"
    assert "&lt;br&gt;" not in html_path.read_text()
    assert "¹ not run (no ALFRED learning environment yet" in md
    assert "TEST DOUBLE" in md and "published gpt-3.5-turbo-16k completions" in md
    # per-iteration curve and the rejection reasons reach the details table
    assert "5 → 100" in md and "failing 2, unused 5" in md
    assert "$ at gpt-3.5-turbo-16k" in md
    # wall time from the run log
    assert "| local | 2 | 9 | 9 | 0 | 1 | 123 | 2 |" in md
    # HTML twin
    html = html_path.read_text()
    assert html.startswith("<!DOCTYPE html>") and "<table>" in html and "85.0 ± 5.0 (n=3, S)" in html


def test_published_libraries_are_linked_not_inlined(fake_experiment, tmp_path):
    md = write_report(fake_experiment, tmp_path / "r.md", plots=False)[0].read_text()
    assert PDDL_SECRET not in md
    assert "cells/ada-mining-published-s0-" in md and "never copied into the repository" in md
    assert "def craft_stick(x):" in md  # a test double's skills are inlined
    md_all = write_report(fake_experiment, tmp_path / "all.md", plots=False, inline_libraries="all")[0].read_text()
    assert PDDL_SECRET in md_all
    md_none = write_report(fake_experiment, tmp_path / "none.md", plots=False, inline_libraries="none")[0].read_text()
    assert "def craft_stick" not in md_none
    with pytest.raises(ValueError):
        write_report(fake_experiment, tmp_path / "bad.md", inline_libraries="some")


def test_plots_are_written_next_to_the_report_and_reproducible(fake_experiment, tmp_path):
    pytest.importorskip("matplotlib")
    md_path, _, pngs = write_report(fake_experiment, tmp_path / "docs" / "table1.md")
    assert pngs and all(p.parent == tmp_path / "docs" / "table1" and p.suffix == ".png" for p in pngs)
    assert {p.name for p in pngs} >= {"solved.png", "library.png", "llm.png"}
    md = md_path.read_text()
    for p in pngs:
        assert f"](table1/{p.name})" in md
        assert p.read_bytes().startswith(b"\x89PNG")
    first = {p.name: p.read_bytes() for p in pngs}
    write_report(fake_experiment, tmp_path / "docs" / "table1.md")
    assert {p.name: p.read_bytes() for p in pngs} == first


def test_aggregate_groups_by_system_benchmark_and_source(fake_experiment):
    groups = aggregate(ExperimentDir(fake_experiment).outcomes())
    keys = [(g.system, g.benchmark, g.llm) for g in groups]
    assert keys == [("ada", "mining", "published"), ("ada", "crafting", "published"),
                    ("ada", "compositional", "published"), ("lowlevel", "mining", "simulated"),
                    ("subgoals", "alfred", "simulated"), ("codepolicy", "crafting", "simulated")]
    low = groups[3]
    assert low.mean == pytest.approx(85.0) and low.sd == pytest.approx(5.0) and low.paper == 31
    assert groups[2].derived and groups[2].marker == "U·P"
    assert groups[4].not_run_reason and not groups[4].ok


def test_markdown_and_html_rendering():
    doc = Document("T <1>").add(
        Para("a **b** `c<d>` [e](f.png) <x>"), Bullets(("one",)),
        Table(("h|1", "h2"), (("a|b", "c\nd"),), ("l", "r")), Details("s", "```\ncode\n```"))
    md = to_markdown(doc)
    assert "| h\\|1 | h2 |" in md and "| a\\|b | c<br>d |" in md and "|---|---:|" in md
    assert "````\n```\ncode\n```\n````" in md
    html = to_html(doc)
    assert "<title>T &lt;1&gt;</title>" in html
    assert "<h1>A <code>b</code></h1>" in to_html(Document("A `b`")) and "<title>A b</title>" in to_html(Document("A `b`"))
    assert inline_html("a **b** `c<d>` [e](f.png) <x>") == \
        'a <strong>b</strong> <code>c&lt;d&gt;</code> <a href="f.png">e</a> &lt;x&gt;'
    assert re.search(r'<td class="r">c<br>d</td>', html)


# ----------------------------------------------------------------------------- benchmarks without paper numbers


def _store(tmp_path, benchmarks, cells, results):
    exp = tmp_path / "exp"
    keys = cell_keys(cells, "test")
    store = ExperimentDir(exp)
    store.write_manifest({"name": "worlds", "benchmarks": list(benchmarks)}, cells, keys, "test")
    for c in cells:
        if c.id in results:
            store.write_result(_result(c, keys[c.id], results[c.id], n=20))
    return exp


def test_benchmarks_without_paper_numbers_get_no_paper_column(tmp_path):
    cells = [_cell(s, b, "simulated", 0) for s in ("ada", "lowlevel") for b in ("blocksworld", "gripper")]
    exp = _store(tmp_path, ("blocksworld", "gripper"), cells,
                 {"ada-blocksworld-simulated-s0": 20, "ada-gripper-simulated-s0": 19, "lowlevel-blocksworld-simulated-s0": 12})
    md = write_report(exp, tmp_path / "r.md", plots=False)[0].read_text()
    header = next(l for l in md.splitlines() if l.startswith("| System |"))
    assert [c.strip() for c in header.strip("|").split("|")] == ["System", "Blocksworld: ours", "Gripper: ours"]
    assert "paper" not in header and "Mining" not in header and "ALFRED: not in this experiment" not in md
    assert _table1_row(md, "Ada") == ["Ada", "100.0 (n=1, S)", "95.0 (n=1, S)"]
    assert _table1_row(md, "Low-level Planning Only")[1:] == ["60.0 (n=1, S)", "not computed yet"]
    assert _table1_row(md, "Subgoal Prediction")[1:] == ["—", "—"]
    # every entry is a test double: said above the table, and per entry (S)
    assert "Every entry of this table comes from a TEST DOUBLE" in md
    assert "Blocksworld, Gripper: not in the paper" in md and "paper = the paper's Table 1" not in md
    assert md.startswith("# Table 1-style results")
    # the cells table: no paper number either ("—", never "None")
    row = next(l for l in md.splitlines() if l.startswith("| Ada | Blocksworld (blocksworld) |"))
    assert row.rstrip().endswith("| — |") and "None" not in md


def test_a_mixed_table_keeps_the_paper_columns_and_adds_the_others(tmp_path):
    cells = [_cell("ada", "mining", "published", 0), _cell("ada", "logistics", "simulated", 0)]
    exp = _store(tmp_path, ("mining", "logistics"), cells,
                 {"ada-mining-published-s0": 20, "ada-logistics-simulated-s0": 20})
    md = write_report(exp, tmp_path / "r.md", plots=False)[0].read_text()
    header = [c.strip() for c in next(l for l in md.splitlines() if l.startswith("| System |")).strip("|").split("|")]
    assert header == ["System", "Mining: ours", "paper", "Crafting: ours", "paper", "Compositional: ours", "paper",
                      "ALFRED: ours", "paper", "Logistics: ours"]
    ada = _table1_row(md, "Ada")
    assert ada[1:3] == ["100.0 (n=1, P)", "100"] and ada[9] == "100.0 (n=1, S)"
    assert "Entries marked **S** or **C** come from a TEST DOUBLE" in md
    groups = aggregate(ExperimentDir(exp).outcomes(), ("mining", "logistics"))
    assert [g.benchmark for g in groups] == ["mining", "logistics"]
    assert groups[1].paper is None and groups[1].test_double and not groups[0].test_double


def test_the_legend_says_where_no_same_source_comparison_with_ada_exists(fake_experiment, tmp_path):
    md = write_report(fake_experiment, tmp_path / "docs" / "table1.md")[0].read_text()
    # Mining: Ada from published outputs, Low-level Planning Only from the test double only
    assert ("No same-source comparison with Ada: Mining: Low-level Planning Only (S) against Ada (P); "
            "Crafting: Code Policy Prediction (S) against Ada (P).") in md
    assert "stronger test double than the one Ada's cells use" in md
