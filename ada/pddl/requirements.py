"""The PDDL requirement flags a domain (and its problems) use, and the ones it fails to declare.

tarski and unified-planning do not check requirement flags (tarski only reacts to
``:action-costs``/``:numeric-fluents``), so ``ada.pddl.strict`` reports undeclared ones itself, as
warnings. ``:strips`` is never reported missing: PDDL assumes it when nothing is declared.
"""

from __future__ import annotations

from typing import Iterable

from ada.core.domain import Domain
from ada.core.formula import And, Atom, Exists, Forall, Formula, Not, Or
from ada.core.problem import Problem
from ada.core.standard import standard_formula

ORDER = (
    ":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions", ":equality",
    ":existential-preconditions", ":universal-preconditions",
)
"""Every flag ada's language can need, in the order they are listed."""

IMPLIES = {
    ":adl": (":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions", ":equality",
             ":quantified-preconditions", ":conditional-effects"),
    ":quantified-preconditions": (":existential-preconditions", ":universal-preconditions"),
}


def expand(declared: Iterable[str]) -> frozenset[str]:
    """``declared`` plus every flag they imply (``:adl`` -> ``:typing`` ...), lower-cased."""
    out: set[str] = set()
    todo = [r.lower() for r in declared]
    while todo:
        r = todo.pop()
        if r not in out:
            out.add(r)
            todo.extend(IMPLIES.get(r, ()))
    return frozenset(out)


def _formula(f: Formula, out: set[str]) -> None:
    if isinstance(f, Atom):
        if f.predicate == "=":
            out.add(":equality")
    elif isinstance(f, Not):
        out.add(":negative-preconditions" if isinstance(f.arg, Atom) else ":disjunctive-preconditions")
        _formula(f.arg, out)
    elif isinstance(f, (And, Or)):
        if isinstance(f, Or):
            out.add(":disjunctive-preconditions")
        for a in f.args:
            _formula(a, out)
    elif isinstance(f, (Exists, Forall)):
        out.add(":existential-preconditions" if isinstance(f, Exists) else ":universal-preconditions")
        if f.variables:
            out.add(":typing")
        _formula(f.body, out)


def used_requirements(domain: Domain, problems: Iterable[Problem] = ()) -> tuple[str, ...]:
    """The flags the text of ``domain`` (and ``problems``) needs, in ``ORDER``: of the formulas as
    ``Domain.to_pddl``/``Problem.to_pddl`` write them (``standard_formula``).

    ada writes every parameter, constant and object with a ``- type``, so any of them needs
    ``:typing``; negated atoms in preconditions or goals need ``:negative-preconditions``.
    """
    out = {":strips"}
    v = domain.vocabulary
    if v.types or v.constants or any(p.params for p in v.predicates):
        out.add(":typing")
    for op in domain.library:
        if op.parameters:
            out.add(":typing")
        _formula(standard_formula(op.precondition, (p.name for p in op.parameters)), out)
    for pr in problems:
        if pr.objects:
            out.add(":typing")
        _formula(standard_formula(pr.goal), out)
    return tuple(r for r in ORDER if r in out)


def missing_requirements(domain: Domain, problems: Iterable[Problem] = ()) -> tuple[str, ...]:
    """Flags the text uses but ``domain.vocabulary.requirements`` does not declare (nor imply)."""
    declared = expand(domain.vocabulary.requirements)
    if not declared:
        declared = frozenset({":strips"})
    return tuple(r for r in used_requirements(domain, problems) if r not in declared and r != ":strips")
