"""The audit's part of ``ada report``: a Markdown section (table + figure) and Table 1's cell text.

Ready to be called by ``ada.experiments.report`` (which another change wires in):

- :func:`report_section` — for a list of (name, run directory): one table row per run and iteration
  (learned operators, exact, micro P / R per section, errors by kind) and, when matplotlib is there,
  the figure of ``ada.audit.plots.plot_audit``;
- :func:`cell_figures` / :func:`cell_text` — the last iteration's library precision / recall of a
  run directory, for Table 1's cells ("100 % · P 0.99 R 0.99").

Each run's per-iteration audits come from ``iterations/<i>/audit.json`` when present and are
computed from ``state.json`` otherwise (cheap: no LLM, no planner), so runs written before
``audit.json`` existed get the section too.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

from ada.audit.api import read_iteration_audits
from ada.audit.labels import label
from ada.audit.report import LibraryAudit


def _pr(s) -> str:
    return f"{s.precision:.2f} / {s.recall:.2f}"


def iteration_rows(name: str, audits: Sequence[LibraryAudit]) -> list[str]:
    rows = []
    for a in audits:
        s = a.library_summary
        m = s.micro
        errs = ", ".join(f"{label(c.kind, a.family)} {c.operators}" for c in s.errors if c.operators) or "none"
        rows.append(f"| {name} | {a.iteration} | {s.n} | {s.n_exact} | {_pr(m.pre)} | {_pr(m.add)} | {_pr(m.delete)} | "
                    f"{_pr(m.overall)} | {errs} |")
    return rows


def report_section(runs: Sequence[tuple[str, str | os.PathLike]], *, figure: str | os.PathLike | None = None,
                   link: str | None = None, heading: str = "##") -> str:
    """The Markdown section for ``runs`` ((name, run directory) pairs). With ``figure`` (a PNG path)
    and matplotlib installed the figure is written and linked (as ``link``, default its file name)."""
    series = [(name, read_iteration_audits(path)) for name, path in runs]
    lines = [f"{heading} Operator audit: what did the LLM get right?", "",
             "Each run's learned operators (those it started with left out) against the ground truth "
             "(`ada audit RUN --iterations`; docs/audit.md): exact = equal to the ground-truth operator up to "
             "renaming; P / R = micro-averaged syntactic precision / recall.", "",
             "| run | iteration | learned | exact | pre P / R | add P / R | del P / R | all P / R | errors (operators) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, audits in series:
        lines.extend(iteration_rows(name, audits))
    if figure is not None:
        from ada.audit.plots import available, plot_audit

        if available():
            out = plot_audit(series, figure)
            if out is not None:
                lines += ["", f"![operator audit per iteration]({link or Path(out).name})"]
        else:
            lines += ["", "(matplotlib is not installed, so no figure.)"]
    return "\n".join(lines) + "\n"


def cell_figures(run_dir: str | os.PathLike) -> dict | None:
    """The last iteration's library figures of a run directory (None if it has no completed
    iteration): learned operators, exact ones, micro precision and recall over all items."""
    audits = read_iteration_audits(run_dir)
    if not audits:
        return None
    s = audits[-1].library_summary
    m = s.micro.overall
    return {"learned": s.n, "exact": s.n_exact, "precision": round(m.precision, 4), "recall": round(m.recall, 4)}


def cell_text(figures: dict | None) -> str:
    """``P 0.99 R 0.99`` (empty for None): what Table 1 shows next to the solved %."""
    if not figures:
        return ""
    return f"P {figures['precision']:.2f} R {figures['recall']:.2f}"


__all__ = ["cell_figures", "cell_text", "iteration_rows", "report_section"]
