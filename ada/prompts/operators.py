"""Step 2 — operator definition: one new action name -> up to N distinct PDDL definitions.

Prompt (chat messages): a system message with the header, the full predicate vocabulary P
(types, constants, predicates, printed canonically) and the rules; one user/assistant turn pair
per example definition (the initial library — never the operators to learn — and, from iteration 1,
the accepted operators), each with its usage examples when known; then the request: the name, its
usage examples from the decompositions (``;; Example: (mine-wood t7 o4 i1 o12 i3 o17)``) and the
number of *distinct* definitions wanted in the one completion.

Parser: :func:`parse_operator_completion` reads every ``(:action ...)`` block — one malformed block
does not lose the others: its ``ParseError`` is kept in ``errors`` — renames the distinct ones to
``name_0, name_1, ...`` and drops repeated definitions (equal up to parameter renaming and order,
see :func:`~ada.prompts.canonical.definition_key`). It reads the published GPT-3.5 completions
(one definition each, ``;; Parameter Reasoning:`` chatter, ``<END>``) as well as several
definitions in one completion. :func:`parse_operator_completions` merges several completions.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable, Iterable, Sequence

from ada.core import Library, Operator, Vocabulary
from ada.errors import ParseError
from ada.llm.types import ChatMessage
from ada.pddl.sexpr import SList, find_blocks, parse_sexprs
from ada.prompts.canonical import definition_key
from ada.prompts.lenient import lenient_operator
from ada.prompts.render import render_vocabulary
from ada.prompts.text import (
    CHATTER,
    DUPLICATE,
    END_MARKER,
    NO_BLOCK,
    OVER_LIMIT,
    PARSE_ERROR,
    RENAMED,
    TRUNCATED,
    ParseIssue,
    strip_fences,
)

DEFAULT_DEFINITIONS = 3

HEADER = ";;;; Define PDDL planning operators."

RULES = (
    ";;;; Rules.\n"
    ";; Use only the predicates, types and constants listed above.\n"
    ";; Every object, tool, inventory slot and location the action uses must be one of its\n"
    ";; :parameters, typed as in the predicate declarations.\n"
    ";; :precondition is a conjunction of literals; :effect lists what becomes true and, with\n"
    ";; (not ...), what stops being true: delete only what the precondition requires.\n"
    ";; Answer with (:action ...) blocks only, then " + END_MARKER + "."
)


@dataclass(frozen=True, slots=True)
class OperatorExample:
    """An example definition shown to the model, with optional usage examples (argument tuples)."""

    operator: Operator
    usages: tuple[tuple[str, ...], ...] = ()


def _as_examples(examples: Iterable[Operator | OperatorExample] | Library) -> list[OperatorExample]:
    out = []
    for e in examples:
        out.append(e if isinstance(e, OperatorExample) else OperatorExample(e))
    return out


def _usage_lines(name: str, usages: Sequence[Sequence[str]], limit: int | None) -> list[str]:
    shown = list(usages) if limit is None else list(usages)[:limit]
    return [f";; Example: ({' '.join((name, *args))})" for args in shown]


def _request_text(name: str, usages: Sequence[Sequence[str]], limit: int | None, n: int) -> str:
    lines = [f";; Operator: {name}", *_usage_lines(name, usages, limit)]
    if n > 1:
        lines.append(
            f";; Write up to {n} different definitions of {name}, each a separate (:action {name} ...) block:"
            f" different guesses at what it needs and what it changes (tools, ingredients, places)."
        )
    return "\n".join(lines)


def build_operator_messages(
    name: str,
    usages: Sequence[Sequence[str]],
    vocabulary: Vocabulary,
    examples: Iterable[Operator | OperatorExample] | Library,
    *,
    n_definitions: int = DEFAULT_DEFINITIONS,
    max_usages: int | None = 10,
    header: str = HEADER,
) -> tuple[ChatMessage, ...]:
    """The definition prompt for one new action ``name`` used with argument tuples ``usages``."""
    system = "\n".join([
        header,
        ";;;; The PDDL domain: types, constants and predicates.",
        render_vocabulary(vocabulary),
        RULES,
    ])
    messages = [ChatMessage("system", system)]
    for ex in _as_examples(examples):
        op = ex.operator
        messages.append(ChatMessage("user", _request_text(op.name, ex.usages, max_usages, 1)))
        messages.append(ChatMessage("assistant", f"{op.to_pddl(indent='')}\n{END_MARKER}"))
    messages.append(ChatMessage("user", _request_text(name, usages, max_usages, n_definitions)))
    return tuple(messages)


# --------------------------------------------------------------------------- parsing


@dataclass(frozen=True, slots=True)
class BlockError:
    """A ``(:action ...)`` block that could not be read: its index in the completion and the error
    (and, when several completions were parsed together, the index of the one it came from)."""

    index: int
    error: ParseError
    completion: int = 0

    def __str__(self) -> str:
        return f"block {self.index}: {self.error}"


@dataclass(frozen=True, slots=True)
class OperatorParse:
    """The distinct definitions (renamed ``name_k``), the unreadable blocks and other issues."""

    name: str
    definitions: tuple[Operator, ...]
    errors: tuple[BlockError, ...] = ()
    issues: tuple[ParseIssue, ...] = ()
    n_blocks: int = 0


_OTHER_OPERATOR = re.compile(r"^\s*;+\s*operator\s*:\s*(\S+)", re.IGNORECASE | re.MULTILINE)


def _cut_at_other_operator(text: str, name: str, issues: list[ParseIssue]) -> str:
    """A model that goes on with ``;; Operator: other-name`` writes another request: cut there."""
    for m in _OTHER_OPERATOR.finditer(text):
        if m.group(1).lower() != name.lower():
            line = text.count("\n", 0, m.start()) + 1
            issues.append(ParseIssue(CHATTER, f"completion went on with operator {m.group(1)!r}; rest ignored", line))
            return text[: m.start()]
    return text


def read_operator_blocks(text: str, source: str = "") -> tuple[list[tuple[Operator, tuple[ParseIssue, ...]]], list[BlockError]]:
    """Every ``(:action ...)`` block of ``text``, each read on its own (lenient, see ``lenient.py``)."""
    ops: list[tuple[Operator, tuple[ParseIssue, ...]]] = []
    errors: list[BlockError] = []
    for i, block in enumerate(find_blocks(text, ":action")):
        try:
            nodes = [n for n in parse_sexprs(block, source) if isinstance(n, SList)]
            if not nodes:
                raise ParseError("empty block", source=source)
            ops.append(lenient_operator(nodes[0], source))
        except ParseError as e:
            errors.append(BlockError(i, e))
    return ops, errors


def _parse_texts(
    texts: Sequence[str],
    name: str,
    max_definitions: int | None,
    normalize: Callable[[Operator], Operator | None] | None,
) -> OperatorParse:
    issues: list[ParseIssue] = []
    errors: list[BlockError] = []
    kept: list[Operator] = []
    keys: set[str] = set()
    n_blocks = 0
    for t_index, text in enumerate(texts):
        body = _cut_at_other_operator(strip_fences(text), name, issues)
        ops, errs = read_operator_blocks(body)
        for e in errs:
            kind = TRUNCATED if "unbalanced" in e.error.message else PARSE_ERROR
            issues.append(ParseIssue(kind, f"completion {t_index}, block {e.index}: {e.error}"))
        errors.extend(BlockError(n_blocks + e.index, e.error, t_index) for e in errs)
        n_blocks += len(ops) + len(errs)
        if not ops and not errs:
            issues.append(ParseIssue(NO_BLOCK, f"completion {t_index}: no (:action ...) block"))
        for op, block_issues in ops:
            issues.extend(block_issues)
            if op.name.lower() != name.lower():
                issues.append(ParseIssue(RENAMED, f"definition named {op.name!r} read as {name!r}"))
            candidate = normalize(op) if normalize is not None else op
            if candidate is None:
                continue
            key = definition_key(candidate)
            if key in keys:
                issues.append(ParseIssue(DUPLICATE, f"completion {t_index}: a repeated definition of {name} dropped"))
                continue
            if max_definitions is not None and len(kept) >= max_definitions:
                issues.append(ParseIssue(OVER_LIMIT, f"completion {t_index}: more than {max_definitions} definitions"))
                continue
            keys.add(key)
            kept.append(candidate.renamed(f"{name}_{len(kept)}"))
    return OperatorParse(name, tuple(kept), tuple(errors), tuple(issues), n_blocks)


def parse_operator_completion(
    text: str,
    name: str,
    *,
    max_definitions: int | None = DEFAULT_DEFINITIONS,
    normalize: Callable[[Operator], Operator | None] | None = None,
) -> OperatorParse:
    """The distinct definitions of ``name`` in one completion, renamed ``name_0, name_1, ...``.

    ``normalize`` (e.g. ``lambda op: repair_operator(op, vocab).operator``) is applied to each
    definition before de-duplication; a ``None`` result drops it silently (the caller records why).
    """
    return _parse_texts([text], name, max_definitions, normalize)


def parse_operator_completions(
    texts: Sequence[str],
    name: str,
    *,
    max_definitions: int | None = None,
    normalize: Callable[[Operator], Operator | None] | None = None,
) -> OperatorParse:
    """Several completions for one name (e.g. the published runs: one definition per sample) merged:
    distinct definitions over all of them, renamed ``name_k`` in order of first appearance."""
    return _parse_texts(list(texts), name, max_definitions, normalize)

