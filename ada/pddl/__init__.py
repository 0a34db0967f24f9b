"""PDDL text <-> core types, and core types <-> unified-planning."""

from ada.pddl.parser import (
    parse_vocabulary,
    parse_domain,
    parse_formula,
    parse_operator,
    parse_operators,
    parse_plan,
    parse_problem,
)

__all__ = ["parse_vocabulary", "parse_domain", "parse_formula", "parse_operator", "parse_operators", "parse_plan", "parse_problem"]
