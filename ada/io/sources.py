"""The digest of a set of the package's source files: what the code versions of the plan cache
(``planning.cache.planning_code_version``) and of experiment cells (``experiments.version``) are
made of."""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from pathlib import Path

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
"""The ``ada`` package directory."""


def sources_digest(files: Iterable[Path], root: Path = PACKAGE_ROOT) -> str:
    """sha256 (hex) of the files' paths relative to ``root`` and their bytes, in sorted path order."""
    h = hashlib.sha256()
    for p in sorted(files, key=lambda f: f.relative_to(root).as_posix()):
        h.update(p.relative_to(root).as_posix().encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()
