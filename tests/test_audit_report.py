"""Rendering, the report section, Table 1's cell text and the figure."""

from __future__ import annotations

import json

import pytest

from ada.audit import audit_library
from ada.audit.render import format_audit, md_by_truth, md_errors, md_overview
from ada.audit.section import cell_figures, cell_text, report_section
from ada.audit.truth import ground_truth


def test_text_and_markdown_of_the_ground_truth():
    truth = ground_truth("crafting")
    audit = audit_library(truth.library, truth, subject="gt")
    text = format_audit(audit)
    assert "29 operators, 29 aligned, 29 exact" in text
    assert md_overview([("gt", audit.library_summary)]).count("\n") == 2
    assert "| none |" in md_errors(audit.library, audit.family)
    assert "| craft-bed | 1 | 1 |" in md_by_truth(audit.library, audit.truth_operators)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    from ada.runs.learning import learn_benchmark

    out = tmp_path_factory.mktemp("audit-report") / "run"
    learn_benchmark("mining", out, llm="simulated:0", limit=4, iterations=1, source="generated")
    return out


def test_report_section_and_cell(run_dir, tmp_path):
    from ada.audit.plots import available

    md = report_section([("sim", run_dir)], figure=tmp_path / "audit.png")
    assert "| sim | 0 |" in md and "Operator audit" in md
    if available():
        assert (tmp_path / "audit.png").read_bytes()[:4] == b"\x89PNG" and "![operator audit" in md
    f = cell_figures(run_dir)
    assert set(f) == {"learned", "exact", "precision", "recall"} and 0.0 <= f["precision"] <= 1.0
    assert cell_text(f).startswith("P ") and cell_text(None) == ""
    json.dumps(f)


def test_figure_is_deterministic(run_dir, tmp_path):
    from ada.audit.api import read_iteration_audits
    from ada.audit.plots import available, plot_audit

    if not available():
        pytest.skip("matplotlib not installed (the optional extra 'plots')")
    audits = read_iteration_audits(run_dir)
    a = plot_audit([("sim", audits)], tmp_path / "a.png")
    b = plot_audit([("sim", audits)], tmp_path / "b.png")
    assert a.read_bytes() == b.read_bytes()
