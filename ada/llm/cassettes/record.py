"""Record once: every answer the LLM seam gives, written to an ada cassette (:mod:`ada.llm.cassettes.format`).

:class:`Recorder` is attached to an :class:`~ada.llm.LLM` (``make_llm(spec, record=PATH)``). The
facade hands it each sample it answers — live or from the run's cache, so a resumed run still
yields a complete cassette — in its deterministic commit order; the file is sorted anyway, so its
bytes depend only on the set of answers, not on concurrency or completion order. The first answer
for a (request, sample) is kept.

``mode="fresh"`` starts a new cassette and refuses a path that exists (a ``--record`` at another
run's cassette would otherwise replace its answers, paid for once); ``mode="replace"`` starts an
empty cassette that replaces the file at the first write (``ada cassettes record``, which
re-records a project cassette on purpose); ``mode="append"`` (default) keeps the answers already in
the file — what a resumed run needs. A directory is refused in every mode.
Writes are atomic and throttled (at most every ``min_interval_s``, and always on :meth:`close`).
"""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path
from typing import Any, Callable, Iterable

from ada.errors import ConfigError
from ada.llm.secrets import known_secrets, scrub
from ada.llm.cassettes.format import Cassette, CassetteAnswer, is_ada_cassette, read_cassette, write_cassette
from ada.llm.types import ChatRequest, Provenance, SampleReply, request_key

MODES = ("fresh", "append", "replace")


def _check_writable(path: Path) -> None:
    """Refuse at once a cassette path that cannot be written (``/proc/x.json``, a read-only folder),
    instead of failing at the first write, mid-run."""
    import tempfile

    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".probe")
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise ConfigError(f"cannot record to {path}: {e.strerror or e} (its folder must be writable)") from None


class Recorder:
    """Collects answers and writes them to ``path`` (see the module docstring)."""

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        namespace: str = "llm",
        keyed_by_tag: bool = False,
        secrets: Iterable[str] = (),
        mode: str = "append",
        min_interval_s: float = 2.0,
        clock: Callable[[], float] = time.monotonic,
    ):
        if mode not in MODES:
            raise ConfigError(f"record mode must be one of {MODES}, got {mode!r}")
        self.path = Path(path)
        self.namespace = namespace
        self.keyed_by_tag = keyed_by_tag
        self._secrets = known_secrets(*secrets)
        self._requests: dict[str, dict[str, Any]] = {}
        self._answers: dict[tuple, CassetteAnswer] = {}
        self._lock = threading.Lock()
        self._clock = clock
        self._min_interval = min_interval_s
        self._last_write: float | None = None
        if self.path.is_dir():
            raise ConfigError(f"cannot record to {self.path}: it is a directory (give a file path, e.g. {self.path}/answers.json.gz)")
        if mode == "fresh" and self.path.exists():
            what = "a file"
            if is_ada_cassette(self.path):
                try:
                    what = f"a cassette of {len(read_cassette(self.path).answers)} answers"
                except Exception:  # unreadable: still not ours to replace
                    what = "a damaged cassette"
            raise ConfigError(f"{self.path} exists ({what}); recording would replace it. Choose another path, delete "
                              f"it first, or resume the run that recorded it (ada learn --resume RUN --record {self.path} "
                              f"appends)")
        self._dirty = mode in ("fresh", "replace")  # a new cassette is written even if nothing is recorded
        _check_writable(self.path)
        if mode == "append" and self.path.exists():
            if not is_ada_cassette(self.path):
                raise ConfigError(f"cannot append to {self.path}: it is not an ada cassette")
            tape = read_cassette(self.path)
            if (tape.namespace, tape.keyed_by_tag) != (namespace, keyed_by_tag):
                raise ConfigError(
                    f"cannot append to {self.path}: it was recorded from another kind of backend "
                    f"(namespace {tape.namespace!r}, keyed_by_tag={tape.keyed_by_tag}; now {namespace!r}, {keyed_by_tag})"
                )
            self._requests.update({k: dict(v) for k, v in tape.requests.items()})
            for a in tape.answers:
                self._answers.setdefault(a.key(keyed_by_tag), a)

    def __len__(self) -> int:
        with self._lock:
            return len(self._answers)

    def _scrub(self, text: str) -> str:
        return scrub(text, self._secrets)

    def add(self, request: ChatRequest, k: int, reply: SampleReply) -> None:
        """Record sample ``k`` of ``request`` (ignored if that sample is already recorded)."""
        rkey = request_key(request)
        p = reply.provenance
        answer = CassetteAnswer(
            request_key=rkey, sample=int(k), tag=request.tag, text=self._scrub(reply.completion.text),
            finish_reason=reply.completion.finish_reason, usage=reply.usage,
            provenance=Provenance(p.backend, self._scrub(p.source), p.simulated),
        )
        key = answer.key(self.keyed_by_tag)
        with self._lock:
            if key in self._answers:
                return
            self._answers[key] = answer
            if rkey not in self._requests:
                content = request.content()
                content["messages"] = [{"role": m["role"], "content": self._scrub(m["content"])} for m in content["messages"]]
                content["stop"] = [self._scrub(s) for s in content["stop"]]
                self._requests[rkey] = content
            self._dirty = True

    def tape(self) -> Cassette:
        with self._lock:
            return Cassette(self.namespace, self.keyed_by_tag, dict(self._requests), tuple(self._answers.values()))

    def flush(self, force: bool = False) -> bool:
        """Write the cassette if anything changed (and, unless ``force``, the last write is old enough)."""
        with self._lock:
            if not self._dirty:
                return False
            now = self._clock()
            if not force and self._last_write is not None and now - self._last_write < self._min_interval:
                return False
            self._dirty = False
            self._last_write = now
        write_cassette(self.path, self.tape())
        return True

    def close(self) -> None:
        self.flush(force=True)

    def __repr__(self) -> str:
        return f"Recorder({str(self.path)!r}, answers={len(self)})"
