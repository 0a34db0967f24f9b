"""Test helper: a directory's files as {relative path: bytes} (for byte-for-byte comparisons of run
directories)."""

from __future__ import annotations

from pathlib import Path


def file_tree(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(Path(root).rglob("*")) if p.is_file()}
