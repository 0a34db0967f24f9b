"""Completion-text hygiene shared by the three parsers: issues, end markers, fences, numbering.

A parser never raises on model output: it returns what it could read plus a tuple of
:class:`ParseIssue` saying what it skipped and why.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

END_MARKER = "<END>"

# kinds of issue (stable strings; tests and reports count them)
TRUNCATED = "truncated"
NOT_A_STEP = "not-a-step"
CHATTER = "chatter"
PARSE_ERROR = "parse-error"
NO_BLOCK = "no-block"
DUPLICATE = "duplicate"
RENAMED = "renamed"
LENIENT = "lenient"
OVER_LIMIT = "over-limit"
EMPTY = "empty"


@dataclass(frozen=True, slots=True)
class ParseIssue:
    """Something a parser skipped or fixed in a completion. ``line`` is 1-based (0 = unknown)."""

    kind: str
    detail: str
    line: int = 0

    def __str__(self) -> str:
        where = f"line {self.line}: " if self.line else ""
        return f"{self.kind}: {where}{self.detail}"


_FENCE = re.compile(r"^\s*```[\w+-]*\s*$")


def strip_fences(text: str) -> str:
    """Blank out Markdown code-fence lines (keeps line numbers)."""
    return "\n".join("" if _FENCE.match(line) else line for line in text.split("\n"))


def cut_at_end(text: str) -> tuple[str, bool]:
    """The text before the first ``<END>`` (case-insensitive) and whether a marker was found."""
    i = text.upper().find(END_MARKER)
    return (text, False) if i < 0 else (text[:i], True)


_NUMBERING = re.compile(r"^\s*(?:(?:step\s*)?\d+\s*[.):\]]\s*|[-*•]\s+|#\d+\s*[.:]?\s*)", re.IGNORECASE)


def strip_numbering(line: str) -> str:
    """``"1. (move-to t1 t2)"``, ``"- (..)"``, ``"Step 3: (..)"`` -> ``"(...)"``."""
    return _NUMBERING.sub("", line, count=1)


def paren_balance(text: str) -> int:
    """Open minus close parentheses outside ``;`` comments."""
    depth = 0
    for line in text.split("\n"):
        code = line.split(";", 1)[0]
        depth += code.count("(") - code.count(")")
    return depth
