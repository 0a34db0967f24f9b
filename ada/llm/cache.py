"""Content-addressed completion cache on disk (sqlite, one file per run directory).

Key = :func:`ada.llm.types.cache_key` — sha256 of (backend namespace, normalised request content,
sample index[, tag for tag-keyed backends]). Value = the completion, its usage and provenance. The
first answer stored for a key is kept (``INSERT OR IGNORE``), so a resumed run sees exactly what the
interrupted one saw and re-asks nothing. No timestamps are stored: same inputs, same rows.

Answers of a batch in progress are *staged* first (:meth:`SqliteCache.stage`) in a receipt journal
beside the file (``<name>.pending.jsonl``, :mod:`ada.llm.journal`); :meth:`get` finds them too, and
the batch commits them to sqlite in request order (:meth:`put` / :meth:`commit_staged`), so the
sqlite file does not depend on the order in which answers arrived.
"""

from __future__ import annotations

import contextlib
import os
import sqlite3
import threading
from pathlib import Path
from typing import Iterator, Sequence

from ada.errors import FileFormatError
from ada.llm.backend import BaseBackend
from ada.llm.journal import ReceiptJournal
from ada.llm.types import ChatRequest, Completion, Provenance, SampleReply, Usage, cache_key, request_key

CACHE_FILENAME = "llm-cache.sqlite"
JOURNAL_SUFFIX = ".pending.jsonl"

_SCHEMA = """
CREATE TABLE IF NOT EXISTS completions (
    key TEXT PRIMARY KEY,
    request_key TEXT NOT NULL,
    sample INTEGER NOT NULL,
    model TEXT NOT NULL,
    kind TEXT NOT NULL,
    tag_key TEXT NOT NULL,
    iteration INTEGER NOT NULL,
    text TEXT NOT NULL,
    finish_reason TEXT NOT NULL,
    prompt_tokens INTEGER NOT NULL,
    completion_tokens INTEGER NOT NULL,
    usage_estimated INTEGER NOT NULL,
    backend TEXT NOT NULL,
    source TEXT NOT NULL,
    simulated INTEGER NOT NULL
)
"""


_COLUMNS = ["key", "request_key", "sample", "model", "kind", "tag_key", "iteration", "text", "finish_reason",
            "prompt_tokens", "completion_tokens", "usage_estimated", "backend", "source", "simulated"]


def _first_line(e: BaseException, limit: int = 160) -> str:
    """An sqlite message on one line (it may quote a stored text)."""
    text = " ".join(str(e).split())
    return text if len(text) <= limit else text[:limit] + "..."


class SqliteCache:
    """A thread-safe sqlite store of :class:`SampleReply` s by cache key."""

    def __init__(self, path: str | os.PathLike[str]):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock = threading.Lock()
        self._conn = self._open()
        journal_path = self.path.with_name(self.path.name + JOURNAL_SUFFIX)
        self._journal: ReceiptJournal | None = ReceiptJournal(journal_path) if journal_path.exists() else None
        if self._journal is not None:  # killed between the sqlite commit and the journal cleanup
            self._journal.discard([k for k in self._journal.keys() if self._get_committed(k) is not None])

    def _open(self) -> sqlite3.Connection:
        """Connect and check the file is an ada cache (a truncated or foreign file is a
        ``FileFormatError`` naming it; nothing is overwritten)."""
        existed = self.path.exists() and self.path.stat().st_size > 0
        try:
            conn = sqlite3.connect(str(self.path), check_same_thread=False, isolation_level=None)
            if existed:  # a database without the table is not ours: never add the table to it
                tables = sorted(r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'"))
                if "completions" not in tables:
                    conn.close()
                    raise FileFormatError(self.path, f"not an ada LLM cache (no table 'completions'; tables: "
                                                     f"{', '.join(tables) or 'none'}); move it away or restore it")
            conn.execute(_SCHEMA)
            conn.execute("SELECT COUNT(*) FROM completions").fetchone()
            cols = [r[1] for r in conn.execute("PRAGMA table_info(completions)")]
        except sqlite3.DatabaseError as e:
            raise FileFormatError(self.path, f"not a readable ada LLM cache (sqlite: {_first_line(e)}); move it away "
                                             f"to start a new cache, or restore it") from None
        if cols != _COLUMNS:
            conn.close()
            raise FileFormatError(self.path, f"an LLM cache of another layout (columns {', '.join(cols)})")
        if existed:
            self._check_rows(conn)
        return conn

    def _check_rows(self, conn: sqlite3.Connection) -> None:
        """sqlite's ``quick_check``, then every row once in key order: a damaged file (broken pages or
        index, undecodable text, a field of the wrong type) is a ``FileFormatError`` when the cache is
        opened, before a run has used or written anything."""
        try:
            damage = [str(r[0]) for r in conn.execute("PRAGMA quick_check")]
            if damage != ["ok"]:
                conn.close()
                raise FileFormatError(self.path, f"a damaged sqlite file ({_first_line(damage[0])}); move it away "
                                                 f"or restore it")
            for row in conn.execute("SELECT * FROM completions ORDER BY key"):  # every column decoded
                key = row[0]
                try:
                    if not (all(isinstance(v, str) for v in row[:2] + row[3:6]) and isinstance(row[6], int)):
                        raise ValueError("a field of the wrong type")
                    self._reply(row[2], *row[7:15])
                except ValueError:
                    conn.close()
                    raise FileFormatError(self.path, f"a corrupt row (key {str(key)[:16]}...: a field of the wrong "
                                                     f"type); move the file away or restore it") from None
        except sqlite3.DatabaseError as e:
            conn.close()
            raise FileFormatError(self.path, f"not a readable ada LLM cache (sqlite: {_first_line(e)}); move it away "
                                             f"to start a new cache, or restore it") from None

    def canonicalize(self) -> None:
        """Rewrite the file with its rows in key order in one transaction, so its bytes depend only on
        its rows — not on how batches, resumes or concurrency grouped the writes (a run directory is
        then byte-identical whenever its answers are). Staged answers are left in the journal."""
        tmp = self.path.with_name(self.path.name + ".canonical")
        with self._lock:
            rows = self._conn.execute("SELECT * FROM completions ORDER BY key").fetchall()
            if tmp.exists():
                tmp.unlink()
            out = sqlite3.connect(str(tmp), isolation_level=None)
            try:
                out.execute(_SCHEMA)
                out.execute("BEGIN")
                out.executemany("INSERT INTO completions VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)", rows)
                out.execute("COMMIT")
            finally:
                out.close()
            self._conn.close()
            os.replace(tmp, self.path)
            self._conn = sqlite3.connect(str(self.path), check_same_thread=False, isolation_level=None)

    @classmethod
    def for_run_dir(cls, run_dir: str | os.PathLike[str]) -> "SqliteCache":
        """The cache file ``<run_dir>/llm-cache.sqlite``."""
        return cls(Path(run_dir) / CACHE_FILENAME)

    @property
    def journal(self) -> ReceiptJournal:
        """The receipt journal (``<file>.pending.jsonl``), opened on first use."""
        if self._journal is None:
            self._journal = ReceiptJournal(self.path.with_name(self.path.name + JOURNAL_SUFFIX))
        return self._journal

    @staticmethod
    def row(key: str, request: ChatRequest, reply: SampleReply) -> tuple:
        """The stored row of sample ``reply`` of ``request`` under ``key``."""
        tag = request.tag
        c, u, p = reply.completion, reply.usage, reply.provenance
        return (
            key, request_key(request), c.sample_index, request.model,
            tag.kind if tag else "other", tag.key if tag else "", tag.iteration if tag else 0,
            c.text, c.finish_reason, u.prompt_tokens, u.completion_tokens, int(u.estimated),
            p.backend, p.source, int(p.simulated),
        )

    @staticmethod
    def _reply(sample, text, finish, pt, ct, est, backend, source, sim) -> SampleReply:
        """The reply of a stored row; a ``ValueError`` if a field has the wrong type (a corrupt row)."""
        if not (all(isinstance(v, str) for v in (text, finish, backend, source))
                and all(isinstance(v, int) for v in (sample, pt, ct, est, sim))):
            raise ValueError("a field of the wrong type")
        return SampleReply(
            completion=Completion(text, int(sample), finish),
            usage=Usage(int(pt), int(ct), bool(est)),
            provenance=Provenance(backend, source, bool(sim)),
            latency_s=0.0,
        )

    def _get_committed(self, key: str) -> SampleReply | None:
        with self._lock:
            row = self._conn.execute(
                "SELECT sample, text, finish_reason, prompt_tokens, completion_tokens, usage_estimated, "
                "backend, source, simulated FROM completions WHERE key = ?",
                (key,),
            ).fetchone()
        if row is None:
            return None
        try:
            return self._reply(*row)
        except ValueError:
            raise FileFormatError(self.path, f"a corrupt row (key {key[:16]}...: a field of the wrong type); "
                                             f"move the file away or restore it") from None

    def lookup(self, key: str) -> tuple[SampleReply, bool] | None:
        """``(reply, staged)``: from the sqlite file (``staged=False``) or the journal (``True``)."""
        hit = self._get_committed(key)
        if hit is not None:
            return hit, False
        if self._journal is None:
            return None
        row = self._journal.get(key)
        if row is None:
            return None
        try:
            return self._reply(row[2], *row[7:15]), True
        except (ValueError, TypeError, IndexError):  # a malformed journal line: ignored, like an unreadable one
            return None

    def get(self, key: str) -> SampleReply | None:
        """The answer stored (or staged) under ``key``, or None."""
        found = self.lookup(key)
        return None if found is None else found[0]

    def put(self, key: str, request: ChatRequest, reply: SampleReply) -> None:
        self._insert(self.row(key, request, reply))

    def _insert(self, row: Sequence) -> None:
        with self._lock:
            self._conn.execute("INSERT OR IGNORE INTO completions VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)", tuple(row))

    @contextlib.contextmanager
    def transaction(self) -> Iterator[None]:
        """Group writes into one sqlite transaction (one disk sync per batch instead of one per row);
        rolled back if the block raises. Not re-entrant."""
        with self._lock:
            self._conn.execute("BEGIN")
        try:
            yield
        except BaseException:
            with self._lock:
                self._conn.execute("ROLLBACK")
            raise
        with self._lock:
            self._conn.execute("COMMIT")

    def stage(self, key: str, request: ChatRequest, reply: SampleReply) -> None:
        """Keep ``reply`` in the journal until its batch commits (found by :meth:`get` meanwhile)."""
        self.journal.append(key, self.row(key, request, reply))

    def commit_staged(self, key: str) -> None:
        """Write the staged answer under ``key`` to the sqlite file (it stays staged until :meth:`discard_staged`)."""
        row = self.journal.get(key)
        if row is not None:
            self._insert(row)

    def discard_staged(self, keys: Sequence[str]) -> None:
        """Forget committed keys from the journal (the journal file goes when it is empty)."""
        if self._journal is not None:
            self._journal.discard(keys)

    def __len__(self) -> int:
        with self._lock:
            return int(self._conn.execute("SELECT COUNT(*) FROM completions").fetchone()[0])

    def keys(self) -> Iterator[str]:
        with self._lock:
            rows = self._conn.execute("SELECT key FROM completions ORDER BY key").fetchall()
        return iter(r[0] for r in rows)

    def close(self) -> None:
        with self._lock:
            self._conn.close()

    def __enter__(self) -> "SqliteCache":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"SqliteCache({str(self.path)!r})"


class CachedBackend(BaseBackend):
    """Any backend behind a :class:`SqliteCache` (the :class:`~ada.llm.client.LLM` facade does the
    same, with budget checks between cache and backend; use this where a bare Backend is needed)."""

    def __init__(self, inner: BaseBackend, cache: SqliteCache):
        self.inner = inner
        self.cache = cache
        self.name = inner.name
        self.keyed_by_tag = inner.keyed_by_tag
        self.cache_namespace = inner.cache_namespace
        self.simulated = inner.simulated
        self.default_model = getattr(inner, "default_model", BaseBackend.default_model)
        self.hits = 0
        self.misses = 0

    def key(self, request: ChatRequest, k: int) -> str:
        return cache_key(request, k, namespace=self.cache_namespace, include_tag=self.keyed_by_tag)

    def sample(self, request: ChatRequest, k: int) -> SampleReply:
        return self.samples(request, [k])[0]

    def samples(self, request: ChatRequest, ks: Sequence[int]) -> list[SampleReply]:
        found: dict[int, SampleReply] = {}
        for k in ks:
            hit = self.cache.get(self.key(request, k))
            if hit is not None:
                p = hit.provenance
                found[k] = SampleReply(hit.completion, hit.usage, Provenance(p.backend, p.source, p.simulated, True))
        missing = [k for k in ks if k not in found]
        self.hits += len(ks) - len(missing)
        self.misses += len(missing)
        if missing:
            for k, reply in zip(missing, self.inner.samples(request, missing)):
                self.cache.put(self.key(request, k), request, reply)
                found[k] = reply
        return [found[k] for k in ks]

    def describe(self) -> str:
        return f"cached({self.inner.describe()}) at {self.cache.path}"

    def probe_request(self, model: str | None = None) -> tuple[ChatRequest, int]:
        return self.inner.probe_request(model)
