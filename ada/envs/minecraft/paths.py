"""Where the reference Mini Minecraft files live in the shared (read-only) data folder."""

from __future__ import annotations

import os
from pathlib import Path

from ada.errors import DataNotFound
from ada.io.paths import data_root as _data_root

REFERENCE_DIR = "ada-reference"


def shared_data_root(data_root: str | os.PathLike | None = None) -> Path:
    """The data root (``ada.io.paths.data_root``: ``data_root``, else ``$ADA_DATA``, else ``../shared/data``)."""
    return _data_root(data_root)


def reference_file(relative: str, data_root: str | os.PathLike | None = None) -> Path:
    """``<data_root>/ada-reference/<relative>``; raises ``DataNotFound`` naming the path if missing.

    ``data_root`` may also point at the ``ada-reference`` folder itself.
    """
    root = shared_data_root(data_root)
    candidates = [root / REFERENCE_DIR / relative, root / relative]
    for c in candidates:
        if c.exists():
            return c
    raise DataNotFound(f"reference file not found: {candidates[0]} (set ADA_DATA or pass data_root)")


def has_reference_data(data_root: str | os.PathLike | None = None) -> bool:
    root = shared_data_root(data_root)
    return (root / REFERENCE_DIR).exists() or (root / "data" / "dataset").exists()
