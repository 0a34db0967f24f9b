"""Action costs as the planning competitions write them, read and ignored.

Most IPC domains since 2008 declare ``(:functions (total-cost) - number)``, raise it in every
action's effect (``(increase (total-cost) 1)``, or by a static function such as
``(road-length ?a ?b)``), set the functions in the problem's ``:init`` (``(= (total-cost) 0)``)
and ask ``(:metric minimize (total-cost))``. ada's planners are satisficing and count steps, so the
readers accept exactly this use of numbers and drop it: the problems are planned as if every action
cost 1, and the commands say so (``COST_NOTE``). Any other numeric use — another fluent raised or
lowered, a numeric comparison in a precondition — is still ``UnsupportedPDDL``.
"""

from __future__ import annotations

import re

from ada.pddl.sexpr import SExpr, SList, Token

TOTAL_COST = "total-cost"

COST_NOTE = ("the domain's action costs (total-cost) are ignored: every action is planned as costing 1, "
             "and no planner here minimises the cost")

_INCREASE_TOTAL_COST = re.compile(r"\(\s*increase\s*\(\s*total-cost\s*\)", re.IGNORECASE)


def _kw(node: SExpr) -> str | None:
    return node.text.lower() if isinstance(node, Token) else None


def is_cost_increase(node: SExpr) -> bool:
    """``(increase (total-cost) X)``: an action's cost, which the readers drop."""
    return (isinstance(node, SList) and len(node.items) == 3 and _kw(node.items[0]) == "increase"
            and isinstance(node.items[1], SList) and len(node.items[1].items) == 1
            and _kw(node.items[1].items[0]) == TOTAL_COST)


def is_function_value(node: SExpr) -> bool:
    """``(= (f ...) N)`` in a problem's ``:init``: a function's value, which the readers drop."""
    return (isinstance(node, SList) and len(node.items) == 3 and _kw(node.items[0]) == "="
            and isinstance(node.items[1], SList) and isinstance(node.items[2], Token))


def mentions_action_costs(domain_text: str) -> bool:
    """Whether a domain's actions raise ``total-cost`` (what ``COST_NOTE`` is about)."""
    return _INCREASE_TOTAL_COST.search(domain_text) is not None


__all__ = ["COST_NOTE", "TOTAL_COST", "is_cost_increase", "is_function_value", "mentions_action_costs"]
