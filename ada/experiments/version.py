"""The code version that enters every cell's cache key."""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

from ada import __version__
from ada.io.sources import PACKAGE_ROOT, sources_digest

PRESENTATION_ONLY = frozenset({
    "cli/__init__.py", "cli/learn.py", "experiments/cli.py", "experiments/report.py", "experiments/plots.py", "experiments/render.py",
    "experiments/paper.py", "experiments/engines.py", "experiments/runner.py", "experiments/store.py",
    "experiments/estimate.py", "experiments/dry_run.py", "experiments/override.py",
})
"""Modules (relative to ``ada/``) that cannot change a cell's result: editing them keeps the cache."""


@lru_cache(maxsize=1)
def code_version() -> str:
    """``<ada version>+<sha256 of the package's sources>`` (sorted paths and bytes of ``ada/**/*.py``,
    without the presentation-only modules): any edit that may change a result changes it."""
    files = (p for p in PACKAGE_ROOT.rglob("*.py") if p.relative_to(PACKAGE_ROOT).as_posix() not in PRESENTATION_ONLY)
    return f"{__version__}+{sources_digest(files)[:16]}"


STAMP = re.compile(r"code version `([^`]+)`")
"""How a report names the code version of its cells (``report.py``: "... (code version `X`)")."""


def stamped_version(report_text: str) -> str | None:
    """The code version a generated report names, or None."""
    m = STAMP.search(report_text)
    return m.group(1) if m else None


def report_staleness(report_path: str | Path) -> str | None:
    """None when the report at ``report_path`` was generated from cells computed by this code;
    else why not (its code version differs from :func:`code_version`, or it names none)."""
    from ada.io.files import read_text

    text = read_text(report_path, "report")
    stamped = stamped_version(text)
    if stamped is None:
        return f"{report_path} names no code version (not written by ada report?)"
    now = code_version()
    if stamped != now:
        return (f"{report_path} was generated from cells of code version {stamped}; this code is {now}: "
                f"rerun the experiment and ada report")
    return None


__all__ = ["PRESENTATION_ONLY", "code_version", "report_staleness", "stamped_version"]
