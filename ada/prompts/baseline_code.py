"""Code Policy Prediction baseline (Voyager-like): the model writes Python skills over an API.

Prompt (chat messages): a system message with the header, the environment's imperative API (its
query and action functions with signatures and docstrings, rendered by the environment's code API,
``ada.baselines.code_api``), the rules, and the skill library so far (the source of every skill that
was verified by execution, sorted by name); one user/assistant pair per example (goal, state,
program); then the task: its goal in language and its initial state.

A program is one Python module: top-level ``def`` skills (new or re-defined), then the call sequence
for this task (any other top-level statements, in order), e.g.::

    def get_wood(slot):
        \"\"\"Mine wood from a tree holding an axe.\"\"\"
        ...

    get_wood("i2")

Parser (:func:`parse_code_completion`) — tolerant, never raises:

- the text after the first ``<END>`` is ignored; if there are Markdown fences, the code is the
  content of the fenced blocks (joined; an unclosed last fence runs to the end), otherwise the
  whole text;
- if the module does not parse, it is split into top-level blocks (a block starts at a line with no
  indentation) and each block is kept if it parses alone: an unparsable *last* block is reported as
  ``truncated``, any other as ``parse-error`` (that block is skipped, the rest kept);
- a skill defined twice keeps the last definition (issue ``duplicate``), as Python would;
- no code at all gives issue ``no-block``.

Safety is not the parser's job: ``ada.baselines.code_check`` rejects forbidden constructs and
``ada.baselines.sandbox`` runs the program in a separate, resource-limited process.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from typing import Sequence

from ada.llm.types import ChatMessage
from ada.prompts.text import DUPLICATE, END_MARKER, LENIENT, NO_BLOCK, PARSE_ERROR, TRUNCATED, ParseIssue, cut_at_end

HEADER = "# Write Python skills (functions) for an agent in this world, and the calls that achieve the goal."

RULES = (
    "# Rules:\n"
    "# - Use only the API functions above, Python built-ins (len, range, sorted, min, max, ...) and the\n"
    "#   modules math, itertools, functools, collections, heapq. No other imports, no files, no classes,\n"
    "#   no names or attributes starting with an underscore.\n"
    "# - An API action that cannot be done raises ActionError with the reason.\n"
    "# - Write each skill as a top-level function with a docstring, so it can be reused for other goals;\n"
    "#   you may call the skills of the library.\n"
    "# - After the functions, write the calls that achieve the goal, one statement per line.\n"
    "# - Answer with one ```python block, then " + END_MARKER + "."
)


@dataclass(frozen=True, slots=True)
class CodeExample:
    """A few-shot example: goal in language, the state text shown, the program (source)."""

    goal: str
    program: str
    state: str = ""


@dataclass(frozen=True, slots=True)
class SkillSource:
    """One top-level function of a program: its name, source text, and first line in the program."""

    name: str
    source: str
    line: int = 0
    doc: str = ""


@dataclass(frozen=True, slots=True)
class CodeParse:
    """A parsed program: the module ``source`` that parses, its ``skills`` and ``main`` statements."""

    source: str
    skills: tuple[SkillSource, ...]
    main: str
    issues: tuple[ParseIssue, ...] = ()

    @property
    def empty(self) -> bool:
        return not self.source.strip()

    def skill(self, name: str) -> SkillSource | None:
        for s in self.skills:
            if s.name == name:
                return s
        return None


# --------------------------------------------------------------------------- prompt


def render_library(skills: Sequence[SkillSource]) -> str:
    if not skills:
        return "# Skill library: (empty)"
    body = "\n\n".join(s.source.rstrip() for s in skills)
    return "# Skill library (verified skills you may call):\n" + body


def _task_text(goal: str, state: str) -> str:
    lines = [f"# Goal: {goal.strip()}"]
    if state:
        lines.append("# Initial state:")
        lines.extend(f"#   {line}" for line in state.split("\n"))
    lines.append("# Program:")
    return "\n".join(lines)


def _program_text(program: str) -> str:
    return f"```python\n{program.rstrip()}\n```\n{END_MARKER}"


def build_code_messages(
    language: str,
    state: str,
    api_doc: str,
    library: Sequence[SkillSource],
    examples: Sequence[CodeExample],
    *,
    header: str = HEADER,
) -> tuple[ChatMessage, ...]:
    """The code prompt for one task (the hidden goal is never shown)."""
    system = "\n".join([header, "# The API:", api_doc.rstrip(), RULES, render_library(library)])
    messages = [ChatMessage("system", system)]
    for ex in examples:
        messages.append(ChatMessage("user", _task_text(ex.goal, ex.state)))
        messages.append(ChatMessage("assistant", _program_text(ex.program)))
    messages.append(ChatMessage("user", _task_text(language, state)))
    return tuple(messages)


# --------------------------------------------------------------------------- parsing

_FENCE = re.compile(r"^\s*```")
_CONTINUATION = re.compile(r"^(else|elif|except|finally)\b")


def extract_code(text: str) -> tuple[str, list[ParseIssue]]:
    """The code of a completion: fenced blocks if any (joined), else the whole text (before ``<END>``)."""
    issues: list[ParseIssue] = []
    head, _ = cut_at_end(text)
    lines = head.split("\n")
    fences = [i for i, line in enumerate(lines) if _FENCE.match(line)]
    if not fences:
        return head, issues
    blocks: list[list[str]] = []
    for k in range(0, len(fences), 2):
        start = fences[k] + 1
        end = fences[k + 1] if k + 1 < len(fences) else len(lines)
        if k + 1 >= len(fences):
            issues.append(ParseIssue(TRUNCATED, "unclosed code fence: read to the end", start))
        # keep line numbers stable: blank what is outside fences
        blocks.append(lines[start:end])
    if len(blocks) > 1:
        issues.append(ParseIssue(LENIENT, f"{len(blocks)} code blocks joined"))
    return "\n\n".join("\n".join(b) for b in blocks), issues


def _top_level_blocks(source: str) -> list[tuple[int, str]]:
    """(first line, text) of each top-level block: a block starts at a non-blank, non-comment line
    with no indentation (decorators and comments directly above stay with the block)."""
    lines = source.split("\n")
    starts: list[int] = []
    pending: int | None = None
    for i, line in enumerate(lines):
        if not line.strip():
            continue
        top = not line[0].isspace()
        if top and (line.startswith("#") or line.startswith("@")):
            if pending is None:
                pending = i
            continue
        if top and not line.startswith((")", "]", "}")) and not _CONTINUATION.match(line):
            starts.append(pending if pending is not None else i)
        pending = None
    if not starts:
        return [(1, source)] if source.strip() else []
    starts[0] = 0
    bounds = starts + [len(lines)]
    return [(bounds[k] + 1, "\n".join(lines[bounds[k]:bounds[k + 1]])) for k in range(len(starts))]


def _parses(text: str) -> SyntaxError | None:
    """None if ``text`` compiles (``ast.parse`` alone accepts e.g. ``*0``, which compile rejects)."""
    try:
        compile(text, "<completion>", "exec", dont_inherit=True)
    except SyntaxError as e:
        return e
    except (ValueError, RecursionError, MemoryError) as e:  # null bytes, absurd nesting
        return SyntaxError(str(e))
    return None


def parse_code_completion(text: str) -> CodeParse:
    """A program from a completion (see the module docstring). Never raises."""
    code, issues = extract_code(text)
    code = code.replace("\t", "    ").rstrip() + "\n" if code.strip() else ""
    if not code:
        return CodeParse("", (), "", tuple(issues) + (ParseIssue(NO_BLOCK, "no code found"),))
    err = _parses(code)
    if err is not None:
        blocks = _top_level_blocks(code)
        kept: list[str] = []
        for k, (line, block) in enumerate(blocks):
            e = _parses(block)
            if e is None:
                kept.append(block)
                continue
            where = line + (e.lineno or 1) - 1
            kind = TRUNCATED if k == len(blocks) - 1 else PARSE_ERROR
            issues.append(ParseIssue(kind, f"skipped a block that does not parse ({e.msg})", where))
        code = "\n".join(kept).rstrip() + "\n" if kept else ""
        if not code.strip() or _parses(code) is not None:
            if not any(i.kind in (TRUNCATED, PARSE_ERROR) for i in issues):
                issues.append(ParseIssue(PARSE_ERROR, f"the code does not parse ({err.msg})", err.lineno or 0))
            return CodeParse("", (), "", tuple(issues))
    module = ast.parse(code)
    skills: dict[str, SkillSource] = {}
    main: list[str] = []
    for node in module.body:
        segment = ast.get_source_segment(code, node, padded=False) or ast.unparse(node)
        if isinstance(node, ast.FunctionDef):
            if node.decorator_list:
                first = min(d.lineno for d in node.decorator_list)
                segment = "\n".join(code.split("\n")[first - 1:node.end_lineno])
            if node.name in skills:
                issues.append(ParseIssue(DUPLICATE, f"skill {node.name} defined again: the last definition is kept",
                                         node.lineno))
                del skills[node.name]
            skills[node.name] = SkillSource(node.name, segment, node.lineno, ast.get_docstring(node) or "")
        else:
            main.append(segment)
    return CodeParse(code, tuple(skills.values()), "\n".join(main), tuple(issues))


__all__ = [
    "HEADER", "RULES", "CodeExample", "CodeParse", "SkillSource", "build_code_messages", "extract_code",
    "parse_code_completion", "render_library",
]
