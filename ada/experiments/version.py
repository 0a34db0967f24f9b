"""The code version that enters every cell's cache key."""

from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path

from ada import __version__

PACKAGE_ROOT = Path(__file__).resolve().parents[1]

PRESENTATION_ONLY = frozenset({
    "cli.py", "cli_learn.py", "experiments/cli.py", "experiments/report.py", "experiments/plots.py", "experiments/render.py",
    "experiments/paper.py", "experiments/engines.py", "experiments/runner.py", "experiments/store.py",
})
"""Modules (relative to ``ada/``) that cannot change a cell's result: editing them keeps the cache."""


@lru_cache(maxsize=1)
def code_version() -> str:
    """``<ada version>+<sha256 of the package's sources>`` (sorted paths and bytes of ``ada/**/*.py``,
    without the presentation-only modules): any edit that may change a result changes it."""
    h = hashlib.sha256()
    for p in sorted(PACKAGE_ROOT.rglob("*.py")):
        rel = p.relative_to(PACKAGE_ROOT).as_posix()
        if rel in PRESENTATION_ONLY:
            continue
        h.update(rel.encode() + b"\0" + p.read_bytes() + b"\0")
    return f"{__version__}+{h.hexdigest()[:16]}"


__all__ = ["PRESENTATION_ONLY", "code_version"]
