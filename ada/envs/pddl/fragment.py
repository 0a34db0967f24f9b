"""The PDDL fragment a PDDL world accepts, and a reader that says where a file leaves it.

Supported (what ada's core, its lifted planner and the PDDL-world simulator share): STRIPS actions
with typed parameters (a type hierarchy), domain constants, preconditions with positive and
negative literals, equality, ``and`` / ``or`` / ``not`` / ``exists`` / ``forall``; effects that
are conjunctions of literals; problems with typed objects, an initial state of ground atoms and a
goal formula of the same precondition language; action costs (``total-cost``) read and ignored
(``ada.pddl.costs``).

Outside it, each reported as ``ada.errors.UnsupportedPDDL`` naming the construct, its 1-based line
and column in the file, and an excerpt: conditional effects (``when``), universally quantified
effects (``forall`` in an effect), numeric fluents (``increase`` of anything but ``total-cost``,
``decrease`` / ``assign`` / ``scale-up`` / ``scale-down``, numeric comparisons),
object fluents (function terms as arguments), durative actions, derived predicates, implications
(``imply``), ``either`` types outside predicate declarations (in a declaration they stand for the
members' nearest common type: ``ada.pddl.parser``), constraints and preferences, timed initial
literals.

:func:`read_domain` / :func:`read_problem` check the whole text first (so the line numbers are the
file's), then parse it with ``ada.pddl``; a ``ParseError`` of the shared parser is re-raised with
its line moved to the file's numbering (the shared parser counts from the ``(define`` block).
"""

from __future__ import annotations

from typing import Iterator

from ada.core.domain import Domain
from ada.core.problem import Problem
from ada.errors import ParseError, UnsupportedPDDL
from ada.pddl import parse_domain, parse_problem
from ada.pddl.costs import is_cost_increase, is_function_value
from ada.pddl.sexpr import SExpr, SList, Token, parse_sexprs

SUPPORTED = ("STRIPS with typing, constants, negative preconditions, equality, and/or/not/exists/forall "
             "preconditions and goals, literal effects")

NUMERIC_EFFECTS = ("increase", "decrease", "assign", "scale-up", "scale-down")
COMPARISONS = ("<", ">", "<=", ">=")
SECTIONS = {
    ":derived": "derived predicates (:derived)",
    ":durative-action": "durative actions (:durative-action)",
    ":constraints": "constraints (:constraints)",
}
"""Sections outside the fragment (``:functions`` and ``:metric`` are read for action costs, which
are ignored: ``ada.pddl.costs``; a function used otherwise is refused where it is used)."""


def _kw(node: SExpr) -> str | None:
    return node.text.lower() if isinstance(node, Token) else None


def _render(node: SExpr) -> str:
    if isinstance(node, Token):
        return node.text
    return "(" + " ".join(_render(x) for x in node.items) + ")"


def _unsupported(construct: str, node: SExpr, source: str) -> UnsupportedPDDL:
    return UnsupportedPDDL(f"unsupported construct: {construct} (a PDDL world accepts {SUPPORTED})",
                           line=node.line, column=node.column, text=_render(node)[:80], source=source)


def _head(node: SExpr) -> str | None:
    return _kw(node.items[0]) if isinstance(node, SList) and node.items else None


def _lists(node: SExpr) -> Iterator[SList]:
    if isinstance(node, SList):
        yield node
        for x in node.items:
            yield from _lists(x)


def _check_formula(node: SExpr, where: str, source: str) -> None:
    """A precondition or goal: the shared language, with nothing numeric or functional in it."""
    if not isinstance(node, SList) or not node.items:
        return
    kw = _head(node)
    rest = node.items[1:]
    if kw in ("and", "or", "not"):
        for x in rest:
            _check_formula(x, where, source)
        return
    if kw in ("exists", "forall"):
        if len(rest) == 2:
            _check_formula(rest[1], where, source)
        return
    if kw == "imply":
        raise _unsupported(f"an implication ('imply') in {where}", node, source)
    if kw == "preference":
        raise _unsupported(f"preferences ('preference') in {where}", node, source)
    if kw in COMPARISONS or (kw == "=" and any(isinstance(x, SList) for x in rest)):
        raise _unsupported(f"numeric fluents (a comparison '{node.items[0].text}') in {where}", node, source)
    if kw == "when":
        raise _unsupported(f"conditional effects ('when') in {where}", node, source)
    for x in rest:
        if isinstance(x, SList):
            raise _unsupported(f"object fluents (a function term as an argument) in {where}", x, source)


def _check_effect(node: SExpr, source: str) -> None:
    if not isinstance(node, SList) or not node.items:
        return
    kw = _head(node)
    rest = node.items[1:]
    if kw == "and":
        for x in rest:
            _check_effect(x, source)
        return
    if kw == "when":
        raise _unsupported("conditional effects ('when')", node, source)
    if kw == "forall":
        if any(_head(x) == "when" for x in _lists(node)):
            raise _unsupported("conditional effects ('forall' ... 'when')", node, source)
        raise _unsupported("universally quantified effects ('forall' in an effect)", node, source)
    if is_cost_increase(node):
        return  # an action cost: read and ignored (ada.pddl.costs)
    if kw in NUMERIC_EFFECTS:
        raise _unsupported(f"numeric fluents ('{node.items[0].text}' in an effect)", node, source)
    if kw == "not":
        for x in rest:
            _check_formula(x, "an effect", source)
        return
    if kw in ("or", "exists", "imply"):
        raise _unsupported(f"'{node.items[0].text}' in an effect", node, source)
    _check_formula(node, "an effect", source)


def _check_typed_list(items: tuple[SExpr, ...], source: str, allow_either: bool = False) -> None:
    for x in items:
        if isinstance(x, SList) and _head(x) == "either" and not allow_either:
            raise _unsupported("'either' types outside predicate declarations", x, source)


def _define(text: str, kind: str, source: str) -> SList:
    """The ``(define (KIND NAME) ...)`` node of the text (positions are the file's)."""
    for node in parse_sexprs(text, source):
        if isinstance(node, SList) and _head(node) == "define":
            if len(node.items) > 1 and _head(node.items[1]) == kind:
                return node
            found = _head(node.items[1]) if len(node.items) > 1 else None
            raise ParseError(f"expected (define ({kind} NAME) ...), found ({found or '?'} ...)",
                             line=node.line, column=node.column, text=_render(node)[:80], source=source)
    raise ParseError(f"no (define ({kind} ...)) found", source=source, text=text.strip()[:80])


def check_domain_text(text: str, source: str = "") -> None:
    """Raise ``UnsupportedPDDL`` (construct, line, column) where the domain leaves the fragment."""
    node = _define(text, "domain", source)
    for s in node.items[2:]:
        kw = _head(s)
        if kw in SECTIONS:
            raise _unsupported(SECTIONS[kw], s, source)
        if kw in (":types", ":constants"):
            _check_typed_list(s.items[1:], source)
        elif kw == ":predicates":
            for p in s.items[1:]:
                if isinstance(p, SList):
                    _check_typed_list(p.items[1:], source, allow_either=True)
        elif kw == ":action":
            items = s.items[2:]
            for key, value in zip(items[0::2], items[1::2]):
                k = _kw(key)
                if k == ":parameters" and isinstance(value, SList):
                    _check_typed_list(value.items, source)
                elif k == ":precondition":
                    _check_formula(value, "a precondition", source)
                elif k == ":effect":
                    _check_effect(value, source)
                elif k in (":duration", ":condition"):
                    raise _unsupported(f"durative actions ({key.text})", key, source)


def check_problem_text(text: str, source: str = "") -> None:
    """Raise ``UnsupportedPDDL`` (construct, line, column) where the problem leaves the fragment."""
    node = _define(text, "problem", source)
    for s in node.items[2:]:
        kw = _head(s)
        if kw in SECTIONS:
            raise _unsupported(SECTIONS[kw], s, source)
        if kw == ":objects":
            _check_typed_list(s.items[1:], source)
        elif kw == ":init":
            for fact in s.items[1:]:
                h = _head(fact)
                if is_function_value(fact):
                    continue  # a function's value (action costs: ignored)
                if h == "=":
                    raise _unsupported("numeric fluents ('=' in :init)", fact, source)
                if h == "at" and len(fact.items) > 2 and _is_number(fact.items[1]):
                    raise _unsupported("timed initial literals ('at' with a time in :init)", fact, source)
                if h == "not":
                    raise _unsupported("negative facts in :init (the initial state is closed-world)", fact, source)
                _check_formula(fact, ":init", source)
        elif kw == ":goal":
            for g in s.items[1:]:
                _check_formula(g, "the goal", source)


def _is_number(node: SExpr) -> bool:
    if not isinstance(node, Token):
        return False
    try:
        float(node.text)
    except ValueError:
        return False
    return True


def _block_offset(text: str) -> int:
    """Lines before the ``(define`` block (the shared parser numbers lines from the block)."""
    i = text.lower().find("(define")
    return text.count("\n", 0, i) if i > 0 else 0


def _shifted(e: ParseError, offset: int) -> ParseError:
    if not e.line or not offset:
        return e
    return type(e)(e.message, line=e.line + offset, column=e.column, text=e.text, source=e.source)


def read_domain(text: str, source: str = "") -> Domain:
    """The domain in ``text``, checked against the fragment first (see the module docstring)."""
    check_domain_text(text, source)
    try:
        return parse_domain(text, source)
    except ParseError as e:
        raise _shifted(e, _block_offset(text)) from None


def read_problem(text: str, source: str = "") -> Problem:
    """The problem in ``text``, checked against the fragment first."""
    check_problem_text(text, source)
    try:
        return parse_problem(text, source)
    except ParseError as e:
        raise _shifted(e, _block_offset(text)) from None


__all__ = ["SUPPORTED", "check_domain_text", "check_problem_text", "read_domain", "read_problem"]
