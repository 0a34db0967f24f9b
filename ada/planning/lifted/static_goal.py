"""A goal whose static part is false in the initial state has no plan: checked before grounding.

*Static* predicates are those no operator's effect mentions; their atoms never change. Replacing
every fluent literal of the goal by the truth value most favourable to it (``true`` where it occurs
positively, ``false`` under a negation) gives a formula the goal implies and that every state
agrees on; if it is false in the initial state, no state satisfies the goal. The check is sound and
costs one formula evaluation — much less than grounding a large scene to find the same thing (an
ALFRED goal asking for an object type the scene lacks).
"""

from __future__ import annotations

from ada.core.domain import Domain
from ada.core.evaluate import holds
from ada.core.formula import TRUE, And, Atom, Exists, Forall, Formula, Not, Or
from ada.core.problem import Problem

_FALSE = Or(())


def relax_fluents(f: Formula, fluent: frozenset[str], positive: bool = True) -> Formula:
    """``f`` with each fluent atom replaced by ``true`` (positive occurrence) or ``false`` (under an
    odd number of negations): implied by ``f``, and the same in every state."""
    if isinstance(f, Atom):
        if f.predicate in fluent:
            return TRUE if positive else _FALSE
        return f
    if isinstance(f, Not):
        return Not(relax_fluents(f.arg, fluent, not positive))
    if isinstance(f, And):
        return And(tuple(relax_fluents(a, fluent, positive) for a in f.args))
    if isinstance(f, Or):
        return Or(tuple(relax_fluents(a, fluent, positive) for a in f.args))
    if isinstance(f, Exists):
        return Exists(f.variables, relax_fluents(f.body, fluent, positive))
    if isinstance(f, Forall):
        return Forall(f.variables, relax_fluents(f.body, fluent, positive))
    return f


def statically_false(domain: Domain, problem: Problem) -> bool:
    """True if no state reachable (or not) from the initial one can satisfy the goal."""
    fluent = frozenset(e.atom.predicate for op in domain.library for e in op.effects)
    objects = {o.name: o.type for o in problem.objects}
    for c in domain.vocabulary.constants:
        objects.setdefault(c.name, c.type)
    relaxed = relax_fluents(problem.goal, fluent)
    return not holds(relaxed, problem.init, objects, domain.vocabulary.is_subtype)
