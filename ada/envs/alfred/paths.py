"""Where the ALFRED data lives under the data root (``ada.io.paths.data_root``: ``$ADA_DATA`` or
``../shared/data`` beside the project root).

The data is third-party and read-only; nothing from it is copied into the project.
"""

from __future__ import annotations

import os
from pathlib import Path

from ada.errors import DataNotFound
from ada.io.paths import data_root as _data_root


def shared_data_root(explicit: str | os.PathLike | None = None) -> Path:
    """The data root (``ada.io.paths.data_root``; existence not checked)."""
    return _data_root(explicit)


def alfred_root(data_root: str | os.PathLike | None = None) -> Path:
    """The ALFRED trial folders: ``<data>/alfred/json_2.1.1``."""
    return shared_data_root(data_root) / "alfred" / "json_2.1.1"


def constants_path(data_root: str | os.PathLike | None = None) -> Path:
    return shared_data_root(data_root) / "alfred" / "metadata" / "alfred_constants.json"


def ada_dataset_dir(data_root: str | os.PathLike | None = None) -> Path:
    return shared_data_root(data_root) / "ada-reference" / "data" / "dataset"


def require(path: Path, what: str) -> Path:
    if not path.exists():
        raise DataNotFound(f"{what} not found at {path} (set ADA_DATA or pass data_root)")
    return path
