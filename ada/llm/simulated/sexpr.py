"""A tiny, self-contained s-expression reader/printer for the simulated model's corruptions.

It is deliberately minimal (the project's real PDDL parser lives in ``ada/pddl``): atoms are strings,
lists are Python lists, ``;`` comments are dropped. Malformed text raises ``ValueError``.
"""

from __future__ import annotations

from typing import Union

SExpr = Union[str, list["SExpr"]]


def tokenize(text: str) -> list[str]:
    tokens: list[str] = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == ";":
            while i < n and text[i] != "\n":
                i += 1
        elif c in "()":
            tokens.append(c)
            i += 1
        elif c.isspace():
            i += 1
        else:
            j = i
            while j < n and not text[j].isspace() and text[j] not in "();":
                j += 1
            tokens.append(text[i:j])
            i = j
    return tokens


def parse(text: str) -> SExpr:
    """Parse exactly one s-expression (surrounding whitespace/comments allowed)."""
    tokens = tokenize(text)
    if not tokens:
        raise ValueError("empty s-expression")
    pos = 0

    def read() -> SExpr:
        nonlocal pos
        if pos >= len(tokens):
            raise ValueError("unexpected end of s-expression")
        tok = tokens[pos]
        pos += 1
        if tok == "(":
            out: list[SExpr] = []
            while True:
                if pos >= len(tokens):
                    raise ValueError("unbalanced '('")
                if tokens[pos] == ")":
                    pos += 1
                    return out
                out.append(read())
        if tok == ")":
            raise ValueError("unexpected ')'")
        return tok

    expr = read()
    if pos != len(tokens):
        raise ValueError("trailing tokens after s-expression")
    return expr


def dumps(expr: SExpr) -> str:
    """Compact one-line form: ``(a b (c d))``."""
    if isinstance(expr, str):
        return expr
    return "(" + " ".join(dumps(e) for e in expr) + ")"


def atoms_in(expr: SExpr) -> list[str]:
    """All atom strings in ``expr`` in reading order."""
    if isinstance(expr, str):
        return [expr]
    out: list[str] = []
    for e in expr:
        out.extend(atoms_in(e))
    return out


def substitute(expr: SExpr, mapping: dict[str, str]) -> SExpr:
    if isinstance(expr, str):
        return mapping.get(expr, expr)
    return [substitute(e, mapping) for e in expr]
