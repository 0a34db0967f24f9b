"""ada docs check: annotations parsed, a figure that differs caught, and the project's own docs
re-run (every cheap figure equal; the expensive ones listed)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from ada.errors import ConfigError
from ada.experiments.docs_check import check_docs, collect, parse_figures, run_check

ROOT = Path(__file__).resolve().parents[1]
PY = sys.executable


def test_annotations_are_parsed_with_their_lines():
    text = ("# t\n\n<!-- check\necho solved 3/3\nexpect: solved 3/3\n-->\n"
            "<!-- figure\nslow thing\ncost: 2 h\nverified: abc123\n-->\n<!-- report docs/table1.md -->\n")
    a, b, c = parse_figures(text, Path("x.md"))
    assert (a.kind, a.line, a.command, a.expect) == ("check", 3, "echo solved 3/3", ("solved 3/3",))
    assert (b.kind, b.cost, b.verified) == ("figure", "2 h", "abc123")
    assert (c.kind, c.command) == ("report", "docs/table1.md")


@pytest.mark.parametrize("text, why", [
    ("<!-- check\necho hi\n-->", "checks nothing"),
    ("<!-- check\necho hi\nexpcet: hi\n-->", "unknown line"),
    ("<!-- check -->", "without a command"),
])
def test_a_malformed_annotation_is_an_error_naming_its_place(text, why):
    with pytest.raises(ConfigError, match=why):
        parse_figures(text, Path("x.md"))


def test_a_figure_that_differs_is_caught_and_one_that_holds_passes(tmp_path):
    doc = tmp_path / "d.md"
    doc.write_text(f"<!-- check\n{PY} -c \"print('solved   7/10 tasks')\"\nexpect: solved 7/10 tasks\n-->\n"
                   f"<!-- check\n{PY} -c \"print('solved 6/10 tasks')\"\nexpect: solved 7/10 tasks\n-->\n"
                   f"<!-- figure\n{PY} -c \"print(1)\"\ncost: 1 h\n-->\n")
    report = check_docs([doc], tmp_path)
    assert [o.ok for o in report.checked] == [True, False]
    assert report.checked[1].missing == ("solved 7/10 tasks",)
    assert [f.cost for f in report.listed] == ["1 h"] and not report.ok


def test_tmp_is_a_fresh_folder_per_check(tmp_path):
    fig = parse_figures("<!-- check\ntest -d {tmp} && ls -A {tmp} | wc -l\nexpect: 0\n-->", tmp_path / "d.md")[0]
    assert run_check(fig, tmp_path, 30).ok


DOC_FILES = sorted((ROOT / "docs").glob("*.md")) + [ROOT / "README.md"]


@pytest.mark.shared_data
@pytest.mark.parametrize("doc", DOC_FILES, ids=lambda p: p.name)
def test_the_project_docs_hold_what_their_commands_print(doc):
    """One test per page, so the pages' checks run side by side under xdist."""
    report = check_docs([doc], ROOT)
    differ = [(o.figure.where, o.missing or o.detail) for o in report.checked if not o.ok]
    assert not differ, differ


def test_the_project_docs_check_and_list_figures():
    figures = collect([ROOT / "docs", ROOT / "README.md"])
    kinds = [f.kind for f in figures]
    assert kinds.count("check") >= 10 and kinds.count("figure") >= 5 and kinds.count("report") >= 2, kinds
    assert all(f.cost and f.verified for f in figures if f.kind == "figure"), \
        [f.where for f in figures if f.kind == "figure" and not (f.cost and f.verified)]
