"""Completion text in the shapes the published GPT-3.5 runs show, so one set of parsers reads both.

- goal: ``(:goal (and\\n   (atom)\\n   ...\\n ))``, optionally prefixed ``;; PDDL Goal: `` or ``PDDL Goal: ``
  on its own line (all three occur in the published Mining run);
- decomposition: one ``(operator arg ...)`` per line, then ``<END>``;
- operator: a ``;; Parameter Reasoning: ...`` comment, an ``(:action ...)`` block, a blank line, ``<END>``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

from ada.llm.simulated.sexpr import SExpr, dumps, parse

GOAL_PREFIXES: tuple[str, ...] = ("", ";; PDDL Goal: \n", "PDDL Goal: \n")
PARAMETER_REASONING = (
    ";; Parameter Reasoning: every object, tool, inventory slot and location the operator uses must be "
    "one of its parameters."
)
END = "<END>"


def goal_formula(text: str) -> SExpr:
    """Parse a goal given as a formula or as ``(:goal FORMULA)``."""
    expr = parse(text)
    if isinstance(expr, list) and expr and expr[0] == ":goal":
        if len(expr) != 2:
            raise ValueError("(:goal ...) must hold exactly one formula")
        return expr[1]
    return expr


def conjuncts(formula: SExpr) -> list[SExpr] | None:
    """The conjuncts of a top-level ``and``, or None if the formula is not a conjunction."""
    if isinstance(formula, list) and formula and formula[0] == "and":
        return list(formula[1:])
    return None


def format_goal(formula: SExpr, prefix: str = "") -> str:
    parts = conjuncts(formula)
    if parts is not None:
        body = "".join(f"   {dumps(a)}\n" for a in parts)
        return f"{prefix}(:goal (and\n{body} ))"
    return f"{prefix}(:goal\n   {dumps(formula)}\n )"


def format_plan(steps: Sequence[tuple[str, Sequence[str]]]) -> str:
    lines = ["(" + " ".join([op, *args]) + ")" for op, args in steps]
    return "\n".join(lines + [END])


@dataclass
class OperatorAST:
    """A parsed ``(:action ...)`` block, mutable scratch space for corruptions."""

    name: str
    params: list[tuple[str, str | None]] = field(default_factory=list)
    pre: list[SExpr] = field(default_factory=list)
    eff: list[SExpr] = field(default_factory=list)


def _conj(expr: SExpr) -> list[SExpr]:
    if isinstance(expr, list) and not expr:
        return []
    parts = conjuncts(expr)
    return parts if parts is not None else [expr]


def parse_params(items: list[SExpr]) -> list[tuple[str, str | None]]:
    out: list[tuple[str, str | None]] = []
    pending: list[str] = []
    i = 0
    while i < len(items):
        tok = items[i]
        if not isinstance(tok, str):
            raise ValueError("nested list in :parameters")
        if tok == "-":
            if i + 1 >= len(items) or not isinstance(items[i + 1], str):
                raise ValueError("dangling '-' in :parameters")
            t = items[i + 1]
            out.extend((v, t) for v in pending)
            pending = []
            i += 2
            continue
        pending.append(tok)
        i += 1
    out.extend((v, None) for v in pending)
    return out


def parse_operator(text: str) -> OperatorAST:
    """Parse ``(:action name :parameters (...) :precondition F :effect G)``; ValueError otherwise."""
    expr = parse(text)
    if not (isinstance(expr, list) and len(expr) >= 2 and expr[0] == ":action" and isinstance(expr[1], str)):
        raise ValueError("not an (:action ...) block")
    op = OperatorAST(name=expr[1])
    rest = expr[2:]
    if len(rest) % 2:
        raise ValueError("odd number of items after the action name")
    for key, value in zip(rest[0::2], rest[1::2]):
        if key == ":parameters":
            if not isinstance(value, list):
                raise ValueError(":parameters must be a list")
            op.params = parse_params(value)
        elif key == ":precondition":
            op.pre = _conj(value)
        elif key == ":effect":
            op.eff = _conj(value)
        else:
            raise ValueError(f"unsupported action field {key!r}")
    return op


def format_params(params: Sequence[tuple[str, str | None]]) -> str:
    return " ".join(f"{v} - {t}" if t else v for v, t in params)


def format_action(op: OperatorAST) -> str:
    lines = [f"(:action {op.name}", f"  :parameters ({format_params(op.params)})", "  :precondition (and"]
    lines += [f"    {dumps(a)}" for a in op.pre]
    lines += ["  )", "  :effect (and"]
    lines += [f"    {dumps(a)}" for a in op.eff]
    lines += ["  )", " )"]
    return "\n".join(lines)


def format_operator(op: OperatorAST) -> str:
    return f"{PARAMETER_REASONING}\n{format_action(op)}\n\n{END}"
