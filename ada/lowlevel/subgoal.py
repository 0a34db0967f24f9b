"""Subgoals of the low-level search: conjunctions of ground literals evaluated on Φ(state).

A subgoal is a sorted, duplicate-free tuple of ``Literal``; a positive literal holds when its atom is
in the abstract state, a negative one when it is not (closed world).
"""

from __future__ import annotations

from typing import Iterable

from ada.core.formula import Formula, Literal, as_literals

Subgoal = tuple[Literal, ...]


def as_subgoal(subgoal: Formula | Iterable[Literal]) -> Subgoal:
    """Normalise a conjunction of literals (a formula or an iterable of ``Literal``) to a ``Subgoal``.

    Raises ``ValueError`` for a formula that is not a conjunction of literals (``or``, quantifiers).
    """
    if isinstance(subgoal, Literal):
        return (subgoal,)
    if hasattr(subgoal, "to_pddl") and not isinstance(subgoal, (tuple, list, frozenset, set)):
        lits = as_literals(subgoal)  # type: ignore[arg-type]
        if lits is None:
            raise ValueError(f"a subgoal must be a conjunction of literals, got {subgoal.to_pddl()}")
        return tuple(sorted(set(lits)))
    out = []
    for lit in subgoal:  # type: ignore[union-attr]
        if not isinstance(lit, Literal):
            raise ValueError(f"a subgoal holds Literal values, got {lit!r}")
        out.append(lit)
    return tuple(sorted(set(out)))


def literal_holds(literal: Literal, atoms: frozenset | set) -> bool:
    return (literal.atom in atoms) == literal.positive


def subgoal_holds(subgoal: Iterable[Literal], atoms: frozenset | set) -> bool:
    return all((lit.atom in atoms) == lit.positive for lit in subgoal)


def pending_literals(subgoal: Iterable[Literal], atoms: frozenset | set) -> Subgoal:
    """The literals of ``subgoal`` that do not hold in ``atoms`` (what a trajectory must change)."""
    return tuple(lit for lit in subgoal if (lit.atom in atoms) != lit.positive)


def subgoal_to_pddl(subgoal: Iterable[Literal]) -> str:
    return "(and " + " ".join(lit.to_pddl() for lit in subgoal) + ")"
