"""Frozen value types shared by every part of ada."""

from ada.core.domain import Domain, Library, Operator, Predicate, TypeDecl, Vocabulary
from ada.core.formula import (
    TRUE,
    And,
    Atom,
    Exists,
    Forall,
    Formula,
    Literal,
    Not,
    Or,
    Param,
    as_literals,
    conjuncts,
    free_variables,
    from_literals,
    is_variable,
    unsupported_constructs,
)
from ada.core.problem import Plan, PlanStep, Problem

__all__ = [
    "TRUE", "And", "Atom", "Domain", "Exists", "Forall", "Formula", "Library", "Literal", "Not",
    "Operator", "Or", "Param", "Plan", "PlanStep", "Predicate", "Problem", "TypeDecl", "Vocabulary",
    "as_literals", "conjuncts", "free_variables", "from_literals", "is_variable",
    "unsupported_constructs",
]
