"""S-expression reading with positions, tolerant of the chatter around LLM-written PDDL.

``;`` starts a comment to the end of the line; a ``?`` starts a token (a variable) even when glued
to the name before it, as in Fast Downward's reader. Tokens remember their 1-based line and column, so
every parse error can point at the offending text.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from ada.errors import ParseError


@dataclass(frozen=True, slots=True)
class Token:
    text: str
    line: int
    column: int

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True, slots=True)
class SList:
    items: tuple["SExpr", ...]
    line: int
    column: int

    def __len__(self) -> int:
        return len(self.items)

    def __getitem__(self, i):
        return self.items[i]

    def __iter__(self):
        return iter(self.items)


SExpr = Union[Token, SList]

_DELIMS = set("();")

MAX_DEPTH = 100
"""Deepest nesting the reader accepts: real PDDL rarely goes past 15 levels (a quantified goal in
a conditional effect), and every reader of the tree recurses on it, so a text nested deeper is a
``ParseError`` with its position instead of a ``RecursionError`` in whatever reads it next."""


def tokenize(text: str, source: str = "") -> list[Token]:
    """Split into ``(``, ``)`` and atoms, dropping comments and whitespace."""
    tokens: list[Token] = []
    i, n, line, col = 0, len(text), 1, 1
    while i < n:
        c = text[i]
        if c == "\n":
            i, line, col = i + 1, line + 1, 1
            continue
        if c.isspace() or c == "`":
            i, col = i + 1, col + 1
            continue
        if c == ";":
            while i < n and text[i] != "\n":
                i += 1
            continue
        if c in "()":
            tokens.append(Token(c, line, col))
            i, col = i + 1, col + 1
            continue
        j = i + 1
        # a '?' starts a variable even when glued to the name before it: PDDL names cannot hold one,
        # and Fast Downward's reader splits there too (zenotravel's "(aircraft?a)" is "(aircraft ?a)")
        while j < n and not text[j].isspace() and text[j] not in _DELIMS and text[j] not in "`?":
            j += 1
        tokens.append(Token(text[i:j], line, col))
        col += j - i
        i = j
    return tokens


def parse_sexprs(text: str, source: str = "") -> list[SExpr]:
    """All top-level s-expressions. Unbalanced parentheses raise ``ParseError`` with the position."""
    tokens = tokenize(text, source)
    stack: list[tuple[Token, list[SExpr]]] = []
    top: list[SExpr] = []
    for tok in tokens:
        if tok.text == "(":
            if len(stack) >= MAX_DEPTH:
                raise ParseError(f"nested deeper than {MAX_DEPTH} levels", line=tok.line, column=tok.column,
                                 text="(", source=source)
            stack.append((tok, []))
        elif tok.text == ")":
            if not stack:
                raise ParseError("unexpected ')'", line=tok.line, column=tok.column, text=")", source=source)
            open_tok, items = stack.pop()
            node = SList(tuple(items), open_tok.line, open_tok.column)
            (stack[-1][1] if stack else top).append(node)
        else:
            (stack[-1][1] if stack else top).append(tok)
    if stack:
        open_tok, items = stack[0]
        head = " ".join(_head_text(x) for x in items[:3])
        raise ParseError(
            "unbalanced '(' (text truncated?)",
            line=open_tok.line, column=open_tok.column, text=f"({head}", source=source,
        )
    return top


def _head_text(x: SExpr) -> str:
    return x.text if isinstance(x, Token) else "(...)"


def find_blocks(text: str, keyword: str) -> list[str]:
    """Substrings of ``text`` that are balanced ``(keyword ...)`` blocks, in order (case-insensitive).

    Used to pull ``(:action ...)`` or ``(define ...)`` out of chatter. An unterminated final block is
    returned as-is, so that parsing it reports truncation with a position.
    """
    out: list[str] = []
    low = text.lower()
    key = "(" + keyword.lower()
    pos = 0
    while True:
        start = _find_open(low, key, pos)
        if start < 0:
            return out
        depth, i, n = 0, start, len(text)
        while i < n:
            c = text[i]
            if c == ";":
                while i < n and text[i] != "\n":
                    i += 1
                continue
            if c == "(":
                depth += 1
            elif c == ")":
                depth -= 1
                if depth == 0:
                    break
            i += 1
        out.append(text[start : i + 1])
        pos = i + 1


def _find_open(low: str, key: str, pos: int) -> int:
    """Index of ``(`` followed by optional whitespace and ``key[1:]`` (not inside a comment).

    Linear in the text: the current line's start and the next ``;`` at or after it are carried
    forward as the scan advances (each part of the text is looked at a bounded number of times),
    so a long line of parentheses costs no more than its length."""
    word = key[1:]
    i = pos
    scanned = pos  # every newline before ``scanned`` is accounted for in ``line_start``
    line_start = low.rfind("\n", 0, pos) + 1
    semi = low.find(";", line_start)  # the first ';' at or after line_start (-1: none left)
    while True:
        i = low.find("(", i)
        if i < 0:
            return -1
        nl = low.rfind("\n", scanned, i)
        if nl >= 0:
            line_start = nl + 1
        scanned = i
        if semi != -1 and semi < line_start:
            semi = low.find(";", line_start)
        if semi != -1 and semi < i:  # a ';' earlier on this line: the rest of the line is a comment
            nxt = low.find("\n", i)
            if nxt < 0:
                return -1
            i = nxt + 1
            continue
        j = i + 1
        while j < len(low) and low[j] in " \t\r\n":
            j += 1
        if low.startswith(word, j):
            end = j + len(word)
            if end >= len(low) or low[end].isspace() or low[end] in "()":
                return i
        i += 1
