"""Replay forever: strict, offline replay of an ada cassette (``--llm cassette:PATH``).

Sample ``k`` of a request is answered from the cassette entry with the same request key (content)
and sample index — and tag, if the recording backend answered by tag — with the usage and
provenance that were recorded, so a replayed run fills its cache and run directory exactly as the
recorded run did. Nothing is ever sent anywhere. A request the cassette does not hold raises
:class:`~ada.errors.ReplayMismatch` naming the call, the closest recorded request and the first
difference, or :class:`~ada.errors.ReplayMiss` when there is nothing close (or only other sample
indices of the same request).
"""

from __future__ import annotations

import difflib
import os
from pathlib import Path
from typing import Any

from ada.errors import FileFormatError, ReplayMiss, ReplayMismatch
from ada.llm.backend import BaseBackend
from ada.llm.diff import first_difference
from ada.llm.cassettes.format import AnswerKey, CassetteAnswer, answer_key, read_cassette
from ada.llm.types import ChatMessage, ChatRequest, Completion, SampleReply, request_key


def _call(request: ChatRequest, k: int) -> str:
    tag = request.tag
    what = f"kind={tag.kind} key={tag.key} iteration={tag.iteration}" if tag else "untagged request"
    return f"{what} sample={k} model={request.model} request_key={request_key(request)[:12]}"


def _describe(a: CassetteAnswer, content: dict[str, Any]) -> str:
    t = a.tag
    what = f"kind={t.kind} key={t.key} iteration={t.iteration}" if t else "untagged request"
    return f"{what} sample={a.sample} model={content.get('model')} request_key={a.request_key[:12]}"


class CassetteBackend(BaseBackend):
    """Answers from the ada cassette at ``path`` (see the module docstring)."""

    name = "cassette"

    def __init__(self, path: str | os.PathLike[str]):
        self.path = Path(path)
        tape = read_cassette(self.path)
        if not tape.answers:
            raise FileFormatError(self.path, "the cassette holds no answers (an empty or unfinished recording); "
                                             "record it again")
        self.tape = tape
        self.keyed_by_tag = tape.keyed_by_tag
        self.cache_namespace = tape.namespace
        self.simulated = tape.simulated
        self._index: dict[AnswerKey, CassetteAnswer] = {}
        for a in sorted(tape.answers, key=CassetteAnswer.order):
            self._index.setdefault(a.key(tape.keyed_by_tag), a)
        first = min(tape.answers, key=CassetteAnswer.order, default=None)
        model = tape.requests.get(first.request_key, {}).get("model") if first is not None else None
        self.default_model = model or BaseBackend.default_model

    def describe(self) -> str:
        label = ", answers of the SIMULATED test double" if self.simulated else ""
        return f"cassette {self.path} (ada cassette, strict replay, {len(self._index)} answers{label})"

    def sample(self, request: ChatRequest, k: int) -> SampleReply:
        a = self._index.get(answer_key(request_key(request), k, request.tag, self.keyed_by_tag))
        if a is None:
            raise self._miss(request, k)
        return SampleReply(Completion(a.text, k, a.finish_reason), a.usage, a.provenance, 0.0)

    # -- diagnostics -----------------------------------------------------------------------------

    def _miss(self, request: ChatRequest, k: int) -> ReplayMiss:
        call = _call(request, k)
        rkey = request_key(request)
        same = sorted((a.sample for a in self.tape.answers if a.request_key == rkey
                       and (not self.keyed_by_tag or a.tag == request.tag)))
        if same:
            e = ReplayMiss(f"strict replay: cassette {self.path} holds samples {same} of {call.rsplit(' sample=', 1)[0]}"
                           f" but not sample {k}")
            e.call, e.closest = call, None  # type: ignore[attr-defined]
            return e
        if not self.tape.answers:
            e = ReplayMiss(f"strict replay: cassette {self.path} holds no answer to compare with {call}")
            e.call, e.closest = call, None  # type: ignore[attr-defined]
            return e
        best = self._closest(request, k)
        content = dict(self.tape.requests.get(best.request_key, {}))
        asked = request.content()
        diff = first_difference(asked, content) if content else "the recorded request's content is missing"
        closest = _describe(best, content)
        e = ReplayMismatch(
            f"strict replay: no recorded answer for {call} in cassette {self.path}; "
            f"closest recorded: {closest}; first difference: {diff}"
        )
        e.call, e.closest, e.difference = call, closest, diff  # type: ignore[attr-defined]
        return e

    def _closest(self, request: ChatRequest, k: int) -> CassetteAnswer:
        answers = sorted(self.tape.answers, key=CassetteAnswer.order)
        if request.tag is not None:
            tagged = [a for a in answers if a.tag == request.tag]
            if tagged:
                return min(tagged, key=lambda a: (a.sample != k, a.sample))
        asked = request.prompt_text()

        def text(a: CassetteAnswer) -> str:
            msgs = self.tape.requests.get(a.request_key, {}).get("messages", [])
            return "\n".join(m.get("content", "") for m in msgs)

        firsts = list({a.request_key: a for a in reversed(answers)}.values())
        scored = sorted(firsts, key=lambda a: -difflib.SequenceMatcher(None, asked, text(a), autojunk=False).quick_ratio())
        return max(scored[:5], key=lambda a: difflib.SequenceMatcher(None, asked, text(a), autojunk=False).ratio())

    def probe_request(self, model: str | None = None) -> tuple[ChatRequest, int]:
        """The first recorded request (so ``ada llm check`` on a cassette replays something real)."""
        for a in sorted(self.tape.answers, key=CassetteAnswer.order):
            c = self.tape.requests.get(a.request_key)
            if not c:
                continue
            req = ChatRequest(
                model=c["model"], messages=tuple(ChatMessage(m["role"], m["content"]) for m in c["messages"]),
                temperature=c.get("temperature", 1.0), max_tokens=c.get("max_tokens"), stop=tuple(c.get("stop") or ()),
                tag=a.tag,
            )
            if request_key(req) == a.request_key:  # not scrubbed: replays
                return req, a.sample
        return super().probe_request(model)
