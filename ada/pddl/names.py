"""PDDL names are case-insensitive: one spelling per name, the one its declaration uses.

The competitions' files rely on it (IPC-2002 depots declares ``depot`` in the domain and objects
``- Depot`` in its problems), while ada's model compares names exactly. ``canonical_domain``
rewrites every use of a type, predicate, constant or variable inside a domain to the spelling of its
declaration; ``canonical_problem`` does the same for a problem against its domain (types, predicates
and constants in the domain's spelling, objects in the spelling of the problem's ``:objects``). A
file whose names already agree comes back unchanged (the same object), so the shipped domains and
everything computed from them are untouched. A name used but never declared keeps its spelling, for
``ada.pddl.check`` to report.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from ada.core.domain import Domain, Library, Operator, Predicate, TypeDecl, Vocabulary
from ada.core.formula import And, Atom, Exists, Forall, Formula, Literal, Not, Or, Param
from ada.core.problem import Problem

ROOT_TYPE = "object"


def spellings(names: Iterable[str]) -> dict[str, str]:
    """lower-case name -> the first spelling given."""
    out: dict[str, str] = {}
    for n in names:
        out.setdefault(n.lower(), n)
    return out


def _spell(name: str, table: Mapping[str, str]) -> str:
    return table.get(name.lower(), name)


class _Speller:
    """The spellings of one scope: types, predicates, constants/objects, and bound variables."""

    def __init__(self, types: Mapping[str, str], predicates: Mapping[str, str], terms: Mapping[str, str]):
        self.types, self.predicates, self.terms = types, predicates, terms

    def param(self, p: Param, variables: Mapping[str, str]) -> Param:
        return Param(_spell(p.name, variables), _spell(p.type, self.types))

    def atom(self, a: Atom, variables: Mapping[str, str]) -> Atom:
        pred = a.predicate if a.predicate == "=" else _spell(a.predicate, self.predicates)
        args = tuple(_spell(x, variables) if x.startswith("?") else _spell(x, self.terms) for x in a.args)
        return Atom(pred, args)

    def formula(self, f: Formula, variables: Mapping[str, str]) -> Formula:
        if isinstance(f, Atom):
            return self.atom(f, variables)
        if isinstance(f, Not):
            return Not(self.formula(f.arg, variables))
        if isinstance(f, (And, Or)):
            return type(f)(tuple(self.formula(x, variables) for x in f.args))
        if isinstance(f, (Exists, Forall)):
            inner = {**variables, **spellings(v.name for v in f.variables)}
            return type(f)(tuple(self.param(v, inner) for v in f.variables), self.formula(f.body, inner))
        raise TypeError(f"not a formula: {f!r}")

    def operator(self, op: Operator) -> Operator:
        variables = spellings(p.name for p in op.parameters)
        return Operator(op.name, tuple(self.param(p, variables) for p in op.parameters),
                        self.formula(op.precondition, variables),
                        tuple(Literal(self.atom(e.atom, variables), e.positive) for e in op.effects))


def _type_table(vocab: Vocabulary) -> dict[str, str]:
    return spellings([ROOT_TYPE, *vocab.type_names()])


def canonical_domain(domain: Domain) -> Domain:
    """``domain`` with every name in its declared spelling (the same object when nothing differs)."""
    vocab = domain.vocabulary
    types = _type_table(vocab)
    sp = _Speller(types, spellings(p.name for p in vocab.predicates), spellings(c.name for c in vocab.constants))
    new_vocab = Vocabulary(
        vocab.name,
        tuple(TypeDecl(t.name, None if t.parent is None else _spell(t.parent, types)) for t in vocab.types),
        tuple(Param(c.name, _spell(c.type, types)) for c in vocab.constants),
        tuple(Predicate(p.name, tuple(sp.param(x, spellings(y.name for y in p.params)) for x in p.params))
              for p in vocab.predicates),
        vocab.requirements,
    )
    new_lib = Library(tuple(sp.operator(op) for op in domain.library))
    if new_vocab == vocab and new_lib == domain.library:
        return domain
    return Domain(new_vocab, new_lib)


def canonical_problem(domain: Domain, problem: Problem) -> Problem:
    """``problem`` with its types, predicates and constants in ``domain``'s spelling and its objects
    in the spelling of its ``:objects`` (the same object when nothing differs)."""
    vocab = domain.vocabulary
    types = _type_table(vocab)
    terms = spellings([*(o.name for o in problem.objects), *(c.name for c in vocab.constants)])
    sp = _Speller(types, spellings(p.name for p in vocab.predicates), terms)
    objects = tuple(Param(o.name, _spell(o.type, types)) for o in problem.objects)
    init = frozenset(sp.atom(a, {}) for a in problem.init)
    goal = sp.formula(problem.goal, {})
    if objects == problem.objects and init == problem.init and goal == problem.goal:
        return problem
    return Problem(problem.name, problem.domain_name, objects, init, goal)


__all__ = ["canonical_domain", "canonical_problem", "spellings"]
