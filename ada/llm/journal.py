"""The cache's receipt journal: answers that arrived but whose batch has not been committed yet.

:meth:`ada.llm.LLM.answer_all` writes the cache (sqlite) only when a batch is complete, in request
order, so the cache file is the same whatever order answers arrived in. Until then each answer is
appended here the moment it arrives — one JSON line, flushed — so a failed batch, a Ctrl-C or a
killed process loses nothing already paid for: the next run finds these answers as cache hits and
commits them (in order) with its own batch. The file is deleted once every entry in it has been
committed, so a finished run directory holds no journal.

Lines that cannot be read (the last line of a killed process) are ignored.
"""

from __future__ import annotations

import json
import os
import threading
from pathlib import Path
from typing import Any, Iterable


class ReceiptJournal:
    """A thread-safe ``key -> row`` store backed by a JSON-lines file at ``path`` (created lazily)."""

    def __init__(self, path: str | os.PathLike[str]):
        self.path = Path(path)
        self._rows: dict[str, list[Any]] = {}
        self._lock = threading.Lock()
        if self.path.exists():
            from ada.io.files import read_bytes

            for line in read_bytes(self.path, "receipt journal").splitlines():
                try:
                    item = json.loads(line)  # bytes: an undecodable line is a ValueError, ignored like the others
                    self._rows.setdefault(str(item["key"]), list(item["row"]))
                except (ValueError, KeyError, TypeError):
                    continue

    def __len__(self) -> int:
        with self._lock:
            return len(self._rows)

    def __contains__(self, key: object) -> bool:
        with self._lock:
            return key in self._rows

    def keys(self) -> list[str]:
        with self._lock:
            return sorted(self._rows)

    def get(self, key: str) -> list[Any] | None:
        with self._lock:
            row = self._rows.get(key)
            return None if row is None else list(row)

    def append(self, key: str, row: Iterable[Any]) -> None:
        """Keep ``row`` under ``key`` (the first row for a key wins) and append it to the file."""
        row = list(row)
        with self._lock:
            if key in self._rows:
                return
            self._rows[key] = row
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with self.path.open("a", encoding="utf-8") as f:
                f.write(json.dumps({"key": key, "row": row}, ensure_ascii=False, sort_keys=True) + "\n")
                f.flush()

    def discard(self, keys: Iterable[str]) -> None:
        """Forget ``keys`` (committed); delete the file when nothing is left, else rewrite it."""
        with self._lock:
            removed = False
            for k in keys:
                removed = self._rows.pop(k, None) is not None or removed
            if not removed:
                return
            if not self._rows:
                self.path.unlink(missing_ok=True)
                return
            tmp = self.path.with_name(self.path.name + ".tmp")
            tmp.write_text(
                "".join(json.dumps({"key": k, "row": r}, ensure_ascii=False, sort_keys=True) + "\n"
                        for k, r in sorted(self._rows.items())),
                encoding="utf-8",
            )
            os.replace(tmp, self.path)
