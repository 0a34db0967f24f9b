"""ada's own cassette format ("tape"): the answers of a run, one entry per (request, sample index).

Recorded at the seam (:mod:`ada.llm.cassettes.record`), not at the HTTP level, so a tape does not depend on
how answers travelled (concurrency, retries, ``n`` fallbacks, a 429 in between) and replays through
:class:`~ada.llm.cassettes.replay.CassetteBackend` with no network. The file is JSON, written in a
deterministic layout — the requests by key, then the answers ordered by (iteration, kind, key,
request key, sample), one per line — so the same answers always give the same bytes::

    {"format": "ada-cassette/1",
     "namespace": "llm", "keyed_by_tag": false, "note": "...",
     "requests": {
      "<request_key>": {"max_tokens": null, "messages": [...], "model": "...", "stop": [], "temperature": 1.0},
      ...},
     "answers": [
      {"finish_reason": "stop", "provenance": {...}, "request_key": "...", "sample": 0, "tag": {...}, "text": "...", "usage": {...}},
      ...]}

No HTTP headers, hosts or ports are stored. Texts are scrubbed of secrets before they are written
(:mod:`ada.llm.secrets`); an answer is found by the *original* request's key, so a prompt that held
a secret still replays. ``namespace`` and ``keyed_by_tag`` are the recording backend's, so a replay
fills a run's cache under the same keys as the live run did.
"""

from __future__ import annotations

import gzip
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from ada.errors import DataNotFound, FileFormatError
from ada.llm.types import Provenance, RequestTag, Usage

FORMAT = "ada-cassette/1"
NOTE = ("answers recorded by ada's LLM seam; replay with --llm cassette:PATH (strict, no network). "
        "Secrets are scrubbed; hosts and ports are not stored.")

AnswerKey = tuple[str, int, tuple[str, str, int] | None]


@dataclass(frozen=True, slots=True)
class CassetteAnswer:
    """Sample ``sample`` of the request with key ``request_key`` (``tag``: what it was asked for)."""

    request_key: str
    sample: int
    tag: RequestTag | None
    text: str
    finish_reason: str
    usage: Usage
    provenance: Provenance

    def key(self, keyed_by_tag: bool) -> AnswerKey:
        return answer_key(self.request_key, self.sample, self.tag, keyed_by_tag)

    def order(self) -> tuple:
        t = self.tag
        return (t.iteration if t else -1, t.kind if t else "", t.key if t else "", self.request_key, self.sample)

    def to_json(self) -> dict[str, Any]:
        return {
            "request_key": self.request_key,
            "sample": self.sample,
            "tag": self.tag.as_dict() if self.tag is not None else None,
            "text": self.text,
            "finish_reason": self.finish_reason,
            "usage": {"prompt_tokens": self.usage.prompt_tokens, "completion_tokens": self.usage.completion_tokens,
                      "estimated": self.usage.estimated},
            "provenance": {"backend": self.provenance.backend, "source": self.provenance.source,
                           "simulated": self.provenance.simulated},
        }

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> "CassetteAnswer":
        tag = d.get("tag")
        u, p = d["usage"], d["provenance"]
        return cls(
            request_key=str(d["request_key"]),
            sample=int(d["sample"]),
            tag=RequestTag(str(tag["kind"]), str(tag["key"]), int(tag["iteration"])) if tag else None,
            text=str(d["text"]),
            finish_reason=str(d.get("finish_reason", "stop")),
            usage=Usage(int(u["prompt_tokens"]), int(u["completion_tokens"]), bool(u.get("estimated", False))),
            provenance=Provenance(str(p["backend"]), str(p["source"]), bool(p.get("simulated", False))),
        )


def answer_key(request_key: str, sample: int, tag: RequestTag | None, keyed_by_tag: bool) -> AnswerKey:
    """How an answer is found: request content and sample, plus the tag for tag-keyed backends."""
    t = (tag.kind, tag.key, tag.iteration) if (keyed_by_tag and tag is not None) else None
    return (request_key, int(sample), t)


@dataclass(frozen=True, slots=True)
class Cassette:
    """A whole cassette: ``requests`` (key -> content, scrubbed) and ``answers`` (any order)."""

    namespace: str
    keyed_by_tag: bool
    requests: Mapping[str, Mapping[str, Any]]
    answers: tuple[CassetteAnswer, ...]

    @property
    def simulated(self) -> bool:
        return any(a.provenance.simulated for a in self.answers)

    def text(self) -> str:
        """The file's text: deterministic for the same set of answers."""
        head = {"format": FORMAT, "namespace": self.namespace, "keyed_by_tag": self.keyed_by_tag, "note": NOTE}
        lines = [json.dumps(head, ensure_ascii=False)[:-1] + ","]
        lines.append(' "requests": {')
        req_items = sorted(self.requests.items())
        for i, (key, content) in enumerate(req_items):
            sep = "," if i + 1 < len(req_items) else ""
            lines.append(f"  {json.dumps(key)}: {json.dumps(content, ensure_ascii=False, sort_keys=True)}{sep}")
        lines.append(" },")
        lines.append(' "answers": [')
        answers = sorted(self.answers, key=CassetteAnswer.order)
        for i, a in enumerate(answers):
            sep = "," if i + 1 < len(answers) else ""
            lines.append("  " + json.dumps(a.to_json(), ensure_ascii=False, sort_keys=True) + sep)
        lines.append(" ]}")
        return "\n".join(lines) + "\n"


GZIP_MAGIC = b"\x1f\x8b"


def _read(p: Path) -> str:
    """The cassette's text; a ``.gz`` cassette (gzip, any name) is decompressed."""
    from ada.io.files import gunzip_bounded, read_bytes

    data = read_bytes(p, "cassette")
    if data[:2] == GZIP_MAGIC:
        data = gunzip_bounded(data, p, "cassette")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise FileFormatError(p, f"not UTF-8 text at byte {err.start}: not a cassette") from None


def is_ada_cassette(path: str | os.PathLike[str]) -> bool:
    """True if ``path`` is an ada cassette (as opposed to a vcrpy cassette), gzipped or not."""
    p = Path(path)
    if not p.is_file():
        return False
    with p.open("rb") as f:
        head = f.read(256)
    if head[:2] == GZIP_MAGIC:
        try:
            with gzip.open(p, "rb") as g:
                head = g.read(256)
        except (OSError, EOFError):
            return True  # a damaged gzip cassette: reading it reports the damage
    return b'"format": "ada-cassette/' in head or b'"format":"ada-cassette/' in head


def read_cassette(path: str | os.PathLike[str]) -> Cassette:
    from ada.io.files import parse_json

    p = Path(path)
    if not p.exists():
        raise DataNotFound(f"cassette not found: {p}")
    data = parse_json(_read(p), p, "cassette")
    if not isinstance(data, dict) or not str(data.get("format", "")).startswith("ada-cassette/"):
        raise FileFormatError(p, f"not an ada cassette (no \"format\": \"{FORMAT}\")")
    if data["format"] != FORMAT:
        raise FileFormatError(p, f"cassette format {data['format']!r}; this ada reads {FORMAT!r}", key="format")
    requests, raw = data.get("requests", {}), data.get("answers", [])
    if not isinstance(requests, dict) or not all(isinstance(v, dict) for v in requests.values()):
        raise FileFormatError(p, "must be an object of request objects (request key -> content)", key="requests")
    if not isinstance(raw, list):
        raise FileFormatError(p, "must be a list of answers", key="answers")
    try:
        answers = tuple(CassetteAnswer.from_json(a) for a in raw)
    except (KeyError, TypeError, ValueError, AttributeError, OverflowError) as err:
        raise FileFormatError(p, f"a malformed answer ({type(err).__name__}: {err})", key="answers") from None
    return Cassette(str(data.get("namespace", "llm")), bool(data.get("keyed_by_tag", False)), requests, answers)


def write_cassette(path: str | os.PathLike[str], tape: Cassette) -> None:
    """Write atomically (a temporary file, then rename): a reader never sees half a cassette."""
    from ada.io.files import atomic_write_bytes

    p = Path(path)
    data = tape.text().encode("utf-8")
    if p.suffix == ".gz":  # deterministic gzip: no time stamp, no file name
        data = gzip.compress(data, compresslevel=9, mtime=0)
    atomic_write_bytes(p, data)
