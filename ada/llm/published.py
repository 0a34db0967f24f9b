"""Replay of the Ada authors' published GPT-3.5 runs (read-only; nothing is ever written).

A published run folder (``<data_root>/ada-reference/generated/<run>/``) has one folder per iteration
(``0/``, ``1/``, ...) holding, when that step ran:

- ``*_codex_goals_.json`` and ``*_codex_plans.json``: ``{problem_id: {codex_prompt: str,
  codex_output: [raw completion, ...]}}``;
- ``*_codex_operators.json``: ``{operator_name: {codex_prompt: [messages], codex_output: [definition,
  ...]}}`` (the k-th output became operator ``name_k``).

:class:`PublishedRunBackend` answers a request by its tag: kind ``goal`` -> goals file, ``decompose``
-> plans file, ``operator`` -> operators file, at ``tag.iteration``, key ``tag.key``, output ``k``.
The prompt text is ignored (the caller's prompts need not equal the authors'). Anything absent is a
:class:`~ada.errors.PublishedRunMiss` naming run, iteration, kind, key and sample — or, with
``on_miss="empty"``, an empty completion with ``finish_reason="no_proposal"`` whose provenance says
``MISS``. Token counts (the prompt ada sends, the published completion) are gpt-3.5-turbo's own
tokenizer's where it is at hand offline (``cl100k_base``, :mod:`ada.llm.tokens`), else the ``len/4``
approximation, flagged ``estimated``.

Data root: explicit ``data_root``, else ``$ADA_DATA``, else ``../shared/data`` beside the project
(see :func:`ada.io.paths.data_root`). The raw published prompts are exposed by :class:`PublishedRun`.
"""

from __future__ import annotations

import json
import os
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from ada.errors import ConfigError, DataNotFound, PublishedRunMiss
from ada.llm.tokens import count_usage
from ada.llm.backend import BaseBackend
from ada.llm.types import ChatMessage, ChatRequest, Completion, Provenance, RequestTag, SampleReply
from ada.io.paths import data_root as _data_root

RUNS: Mapping[str, str] = {
    "mining": "_cw_v20230204_mining_only_final_generated",
    "crafting": "_cw_v20230829_crafting_only_final_generated",
    "alfred-dev": "alfred_cot_250_ground_truth_080123",
    "alfred-linearized": "alfred_linearized_100_codex_goals_gt_operators",
}
"""Short run names -> folder under ``ada-reference/generated``."""

FILE_PATTERNS: Mapping[str, tuple[str, ...]] = {
    "goal": ("*_codex_goals_.json", "*_codex_goals.json"),
    "decompose": ("*_codex_plans.json",),
    "operator": ("*_codex_operators.json",),
}
STEP_KINDS: tuple[str, ...] = tuple(FILE_PATTERNS)
ON_MISS = ("raise", "empty")
ITERATION_POLICIES = ("exact", "nearest")


def resolve_run_dir(run: str | os.PathLike[str], data_root: str | os.PathLike[str] | None = None) -> Path:
    """A registry name (:data:`RUNS`), a folder name under ``ada-reference/generated``, or a path."""
    text = str(run)
    generated = _data_root(data_root) / "ada-reference" / "generated"
    if text in RUNS:
        path = generated / RUNS[text]
    elif Path(text).is_absolute() or Path(text).exists():
        path = Path(text)
    else:
        path = generated / text
    if not path.is_dir():
        raise DataNotFound(
            f"published run {text!r} not found at {path} (known runs: {', '.join(RUNS)}; set ADA_DATA or data_root)"
        )
    return path


@dataclass(frozen=True, slots=True)
class PublishedEntry:
    """One problem's (or operator name's) record: the authors' prompt and their completions."""

    kind: str
    iteration: int
    key: str
    prompt: tuple[ChatMessage, ...]
    raw_prompt: Any
    outputs: tuple[str, ...]
    file: str


def _prompt_messages(raw: Any) -> tuple[ChatMessage, ...]:
    if isinstance(raw, str):
        return (ChatMessage("user", raw),)
    if isinstance(raw, list):
        return tuple(ChatMessage(str(m["role"]), str(m["content"])) for m in raw)
    return ()


class PublishedRun:
    """Lazy, read-only index of one published run: iterations x kinds x keys -> entries."""

    def __init__(self, run: str | os.PathLike[str], data_root: str | os.PathLike[str] | None = None):
        self.path = resolve_run_dir(run, data_root)
        self.name = str(run) if str(run) in RUNS else self.path.name
        self._entries: dict[tuple[str, int], dict[str, PublishedEntry]] = {}
        self._lock = threading.Lock()

    def __repr__(self) -> str:
        return f"PublishedRun({self.name!r}, path={str(self.path)!r})"

    def iterations(self) -> tuple[int, ...]:
        return tuple(sorted(int(p.name) for p in self.path.iterdir() if p.is_dir() and p.name.isdigit()))

    def file(self, kind: str, iteration: int) -> Path | None:
        """The completions file of ``kind`` at ``iteration``, or None if that step left none."""
        if kind not in FILE_PATTERNS:
            raise ConfigError(f"published runs hold kinds {STEP_KINDS}, not {kind!r}")
        folder = self.path / str(iteration)
        if not folder.is_dir():
            return None
        for pattern in FILE_PATTERNS[kind]:
            hits = sorted(folder.glob(pattern))
            if hits:
                return hits[0]
        return None

    def entries(self, kind: str, iteration: int) -> Mapping[str, PublishedEntry]:
        """All records of ``kind`` at ``iteration`` (empty if the file is absent)."""
        slot = (kind, iteration)
        with self._lock:
            if slot in self._entries:
                return self._entries[slot]
        path = self.file(kind, iteration)
        out: dict[str, PublishedEntry] = {}
        if path is not None:
            with path.open(encoding="utf-8") as fh:
                data = json.load(fh)
            for key, rec in data.items():
                if not isinstance(rec, dict):
                    continue
                raw_outputs = rec.get("codex_output") or []
                outputs = tuple(o if isinstance(o, str) else json.dumps(o) for o in raw_outputs)
                raw_prompt = rec.get("codex_prompt")
                out[key] = PublishedEntry(
                    kind, iteration, key, _prompt_messages(raw_prompt), raw_prompt, outputs, path.name
                )
        with self._lock:
            self._entries[slot] = out
        return out

    def keys(self, kind: str, iteration: int) -> tuple[str, ...]:
        return tuple(self.entries(kind, iteration))

    def entry(self, kind: str, iteration: int, key: str) -> PublishedEntry | None:
        return self.entries(kind, iteration).get(key)

    def outputs(self, kind: str, iteration: int, key: str) -> tuple[str, ...]:
        e = self.entry(kind, iteration, key)
        return e.outputs if e else ()

    def prompt(self, kind: str, iteration: int, key: str) -> tuple[ChatMessage, ...]:
        """The authors' prompt as chat messages (Codex-style string prompts become one user message)."""
        e = self.entry(kind, iteration, key)
        return e.prompt if e else ()

    def raw_prompt(self, kind: str, iteration: int, key: str) -> Any:
        """The prompt exactly as stored (a string for goals/plans, a message list for operators)."""
        e = self.entry(kind, iteration, key)
        return e.raw_prompt if e else None

    def completion(self, kind: str, iteration: int, key: str, k: int) -> str:
        """Output ``k``; :class:`PublishedRunMiss` (with the reason) if absent."""
        where = f"published run {self.name!r} iteration {iteration} kind={kind} key={key!r} sample={k}"
        if iteration not in self.iterations():
            raise PublishedRunMiss(f"{where}: the run has no iteration {iteration} (has {list(self.iterations())})")
        if self.file(kind, iteration) is None:
            raise PublishedRunMiss(f"{where}: no {kind} file in iteration {iteration}")
        e = self.entry(kind, iteration, key)
        if e is None:
            raise PublishedRunMiss(f"{where}: no record for {key!r} in {self.file(kind, iteration).name}")  # type: ignore[union-attr]
        if not 0 <= k < len(e.outputs):
            raise PublishedRunMiss(f"{where}: only {len(e.outputs)} completion(s) stored")
        return e.outputs[k]


class PublishedRunBackend(BaseBackend):
    """Answers tagged requests with the published completions (see the module docstring)."""

    name = "published"
    keyed_by_tag = True
    simulated = False

    def __init__(
        self,
        run: str | PublishedRun,
        *,
        data_root: str | os.PathLike[str] | None = None,
        on_miss: str = "raise",
        iterations: str = "exact",
    ):
        if on_miss not in ON_MISS:
            raise ConfigError(f"on_miss must be one of {ON_MISS}, got {on_miss!r}")
        if iterations not in ITERATION_POLICIES:
            raise ConfigError(f"iterations must be one of {ITERATION_POLICIES}, got {iterations!r}")
        self.iterations = iterations
        self.run = run if isinstance(run, PublishedRun) else PublishedRun(run, data_root)
        self.on_miss = on_miss
        self.cache_namespace = f"published:{self.run.path.name}" + ("" if iterations == "exact" else f":{iterations}")

    def describe(self) -> str:
        return (f"published run {self.run.name} ({self.run.path}) on_miss={self.on_miss}"
                f" iterations={self.iterations}")

    def _iteration_for(self, tag: RequestTag) -> int:
        """The iteration to answer ``tag`` from: its own, or with ``iterations="nearest"`` the closest
        iteration holding the key (earlier first). The authors' runs were resumed from checkpoints,
        so some iteration files hold only the requests made after the resume (e.g. the Mining run's
        iteration 0 has goal and plan proposals for 2 tasks only)."""
        if self.iterations == "exact" or self.run.entry(tag.kind, tag.iteration, tag.key) is not None:
            return tag.iteration
        its = sorted(self.run.iterations(), key=lambda i: (abs(i - tag.iteration), i > tag.iteration))
        for it in its:
            if self.run.entry(tag.kind, it, tag.key) is not None:
                return it
        return tag.iteration

    def sample(self, request: ChatRequest, k: int) -> SampleReply:
        tag = request.tag
        try:
            if tag is None or tag.kind not in FILE_PATTERNS:
                raise PublishedRunMiss(
                    f"published run {self.run.name!r}: cannot answer "
                    f"{'an untagged request' if tag is None else 'kind ' + repr(tag.kind)} sample={k} "
                    f"(needs a RequestTag of kind {'/'.join(STEP_KINDS)})"
                )
            used = self._iteration_for(tag)
            text = self.run.completion(tag.kind, used, tag.key, k)
        except PublishedRunMiss as miss:
            if self.on_miss == "raise":
                raise
            return SampleReply(
                completion=Completion("", k, "no_proposal"),
                usage=count_usage(request, ""),
                provenance=Provenance("published", f"MISS, recorded as no proposal: {miss}", False),
            )
        e = self.run.entry(tag.kind, used, tag.key)
        moved = "" if used == tag.iteration else f" (asked for iteration {tag.iteration})"
        src = f"{self.run.name} iteration {used}{moved} {tag.kind}:{tag.key}#{k} ({e.file if e else '?'})"
        return SampleReply(
            completion=Completion(text, k, "stop"),
            usage=count_usage(request, text),
            provenance=Provenance("published", src, False),
        )

    def probe_request(self, model: str | None = None) -> tuple[ChatRequest, int]:
        """The first goal record of the first iteration that has one, with its published prompt."""
        for it in self.run.iterations():
            for kind in STEP_KINDS:
                for key, e in self.run.entries(kind, it).items():
                    if e.outputs and e.prompt:
                        return ChatRequest(
                            model=model or self.default_model, messages=e.prompt, tag=RequestTag(kind, key, it)
                        ), 0
        return super().probe_request(model)
