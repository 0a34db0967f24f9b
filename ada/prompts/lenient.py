"""Lenient reading of LLM-written formulas and ``(:action ...)`` blocks.

Strict reading (``ada.pddl.parser``) is tried first; only when it fails are the recoverable
mistakes fixed here, each one recorded as a :class:`ParseIssue` of kind ``lenient``:

- ``(exists (?a - agent) (?l - location) (and ...))``: several variable lists -> merged;
- a quantifier or ``not`` with several bodies -> their conjunction;
- a malformed conjunct inside ``and`` -> that conjunct is skipped (the rest is kept);
- a parameter list with names lacking ``?`` (``?x - object Hypothetical ?y``) -> those names skipped;
- an unsupported effect (``forall``, ``when``, numeric) or an unknown action section -> skipped.

What cannot be recovered raises ``ParseError`` (with the position), as strict parsing does.
"""

from __future__ import annotations

from ada.core import TRUE, And, Atom, Exists, Forall, Formula, Literal, Not, Operator, Or, Param
from ada.errors import ParseError
from ada.pddl.parser import (
    _err,
    _kw,
    _render,
    effects_from_sexpr,
    formula_from_sexpr,
    operator_from_sexpr,
)
from ada.pddl.sexpr import SExpr, SList, Token
from ada.prompts.text import LENIENT, ParseIssue

_QUANTIFIERS = ("exists", "forall")


def _issue(detail: str, node: SExpr | None) -> ParseIssue:
    return ParseIssue(LENIENT, detail, node.line if node is not None else 0)


def _looks_like_var_list(node: SExpr) -> bool:
    return (
        isinstance(node, SList)
        and bool(node.items)
        and all(isinstance(x, Token) for x in node.items)
        and node.items[0].text.startswith("?")
    )


def lenient_typed_list(items: tuple[SExpr, ...], issues: list[ParseIssue], *, variables: bool) -> tuple[Param, ...]:
    """A typed list; nested lists, names without ``?`` (when ``variables``) and dangling ``-`` skipped."""
    out: list[Param] = []
    pending: list[str] = []
    i = 0
    while i < len(items):
        it = items[i]
        if isinstance(it, SList):  # ``(either ...)`` after a '-' is read below; a stray list is skipped
            issues.append(_issue(f"skipped list {_render(it)[:40]!r} in a typed list", it))
            i += 1
            continue
        if it.text == "-":
            nxt = items[i + 1] if i + 1 < len(items) else None
            type_name: str | None = None
            if isinstance(nxt, Token):
                type_name = nxt.text
            elif isinstance(nxt, SList) and nxt.items and _kw(nxt.items[0]) == "either" and len(nxt.items) > 1:
                first = nxt.items[1]
                if isinstance(first, Token):
                    type_name = first.text
                    issues.append(_issue(f"'either' type reduced to {type_name!r}", nxt))
            if type_name is None or not pending:
                issues.append(_issue("skipped a '-' without names or type", it))
                i += 2 if nxt is not None else 1
                continue
            out.extend(Param(n, type_name) for n in pending)
            pending = []
            i += 2
            continue
        if variables and not it.text.startswith("?"):
            issues.append(_issue(f"skipped {it.text!r}: not a variable", it))
            i += 1
            continue
        pending.append(it.text)
        i += 1
    out.extend(Param(n, "object") for n in pending)
    return tuple(out)


def lenient_formula(node: SExpr, issues: list[ParseIssue], source: str = "") -> Formula:
    """``node`` as a formula; strict first, then the recoverable fixes listed in the module doc."""
    try:
        return formula_from_sexpr(node, source)
    except ParseError:
        pass
    if isinstance(node, Token):
        raise _err("expected a formula in parentheses", node, source)
    if not node.items:
        return TRUE
    head, rest = node.items[0], node.items[1:]
    kw = _kw(head)
    if kw == ":goal" and rest:
        issues.append(_issue("nested (:goal ...) unwrapped", node))
        return _conjoin([lenient_formula(x, issues, source) for x in rest])
    if kw in ("and", "or"):
        args: list[Formula] = []
        for x in rest:
            try:
                args.append(lenient_formula(x, issues, source))
            except ParseError as e:
                issues.append(_issue(f"skipped a malformed {kw}-argument: {e}", x))
        if not args and rest:
            raise _err(f"no readable argument in '{kw}'", node, source)
        return And(tuple(args)) if kw == "and" else Or(tuple(args))
    if kw == "not":
        if not rest:
            raise _err("'not' without a formula", node, source)
        if len(rest) > 1:
            issues.append(_issue("'not' with several formulas read as 'not' of their conjunction", node))
        return Not(_conjoin([lenient_formula(x, issues, source) for x in rest]))
    if kw in _QUANTIFIERS:
        var_lists = []
        i = 0
        while i < len(rest) and (_looks_like_var_list(rest[i]) or (i == 0 and isinstance(rest[i], SList) and not rest[i].items)):
            var_lists.append(rest[i])
            i += 1
        bodies = rest[i:]
        if not var_lists or not bodies:
            raise _err(f"'{kw}' needs a variable list and a body", node, source)
        if len(var_lists) > 1:
            issues.append(_issue(f"'{kw}' with {len(var_lists)} variable lists merged", node))
        if len(bodies) > 1:
            issues.append(_issue(f"'{kw}' with {len(bodies)} bodies read as their conjunction", node))
        variables: list[Param] = []
        for vl in var_lists:
            variables.extend(lenient_typed_list(vl.items, issues, variables=True))
        body = _conjoin([lenient_formula(b, issues, source) for b in bodies])
        return Exists(tuple(variables), body) if kw == "exists" else Forall(tuple(variables), body)
    # an atom with a nested term, a keyword head, ...: not recoverable
    return formula_from_sexpr(node, source)


def _conjoin(parts: list[Formula]) -> Formula:
    return parts[0] if len(parts) == 1 else And(tuple(parts))


def lenient_effects(node: SExpr, issues: list[ParseIssue], source: str = "") -> tuple[Literal, ...]:
    try:
        return effects_from_sexpr(node, source)
    except ParseError:
        pass
    if isinstance(node, Token):
        raise _err("expected an effect in parentheses", node, source)
    if not node.items:
        return ()
    if _kw(node.items[0]) == "and":
        out: list[Literal] = []
        for x in node.items[1:]:
            try:
                out.extend(lenient_effects(x, issues, source))
            except ParseError as e:
                issues.append(_issue(f"skipped an effect: {e}", x))
        return tuple(out)
    f = lenient_formula(node, issues, source)
    if isinstance(f, Atom):
        return (Literal(f, True),)
    if isinstance(f, Not) and isinstance(f.arg, Atom):
        return (Literal(f.arg, False),)
    raise _err("effects must be literals", node, source)


def lenient_operator(node: SList, source: str = "") -> tuple[Operator, tuple[ParseIssue, ...]]:
    """One ``(:action ...)`` node as an operator, with the lenient fixes applied (and listed)."""
    try:
        return operator_from_sexpr(node, source), ()
    except ParseError:
        pass
    issues: list[ParseIssue] = []
    if not node.items or _kw(node.items[0]) != ":action":
        raise _err("expected (:action ...)", node, source)
    if len(node.items) < 2 or not isinstance(node.items[1], Token) or node.items[1].text.startswith(":"):
        raise _err("action without a name", node, source)
    name = node.items[1].text
    params: tuple[Param, ...] = ()
    pre: Formula = TRUE
    eff: tuple[Literal, ...] = ()
    items = node.items[2:]
    seen: set[str] = set()
    i = 0
    while i < len(items):
        key = _kw(items[i])
        if key is None or not key.startswith(":"):
            issues.append(_issue(f"skipped {_render(items[i])[:40]!r} between action sections", items[i]))
            i += 1
            continue
        if i + 1 >= len(items):
            issues.append(_issue(f"{key} without a value", items[i]))
            break
        val = items[i + 1]
        if key in seen:
            issues.append(_issue(f"duplicate {key} ignored", items[i]))
            i += 2
            continue
        seen.add(key)
        if key == ":parameters":
            if isinstance(val, SList):
                params = lenient_typed_list(val.items, issues, variables=True)
            else:
                issues.append(_issue(":parameters without a list ignored", val))
        elif key == ":precondition":
            pre = lenient_formula(val, issues, source)
        elif key == ":effect":
            eff = lenient_effects(val, issues, source)
        else:
            issues.append(_issue(f"unknown action section {key} skipped", items[i]))
        i += 2
    if ":effect" not in seen:
        raise _err("action without an :effect", node, source)
    return Operator(name, params, pre, eff), tuple(issues)
