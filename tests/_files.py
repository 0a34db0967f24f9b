"""Test helper: a directory's files as {relative path: bytes} (for byte-for-byte comparisons of run
directories) — the one reader ``ada experiment compare`` uses."""

from ada.experiments.store import file_tree

__all__ = ["file_tree"]
