"""Where the third-party benchmark data lives (read-only, never copied into the project)."""

from __future__ import annotations

import os
from pathlib import Path

from ada.errors import DataNotFound

PROJECT_ROOT = Path(__file__).resolve().parents[2]


def data_root(explicit: str | os.PathLike | None = None, *, must_exist: bool = False) -> Path:
    """``explicit``, else ``$ADA_DATA``, else ``../shared/data`` beside the project (or the cwd)."""
    if explicit is not None:
        root = Path(explicit)
    elif os.environ.get("ADA_DATA"):
        root = Path(os.environ["ADA_DATA"])
    else:
        root = PROJECT_ROOT.parent / "shared" / "data"
        if not root.exists():
            alt = Path.cwd().parent / "shared" / "data"
            root = alt if alt.exists() else root
    if must_exist and not root.exists():
        raise DataNotFound(f"benchmark data not found at {root} (set ADA_DATA or pass --data)")
    return root


def reference_root(explicit: str | os.PathLike | None = None, *, must_exist: bool = False) -> Path:
    return data_root(explicit, must_exist=must_exist) / "ada-reference"
