"""Canonical PDDL text for Fast Downward (deterministic: no hash-seed dependence).

Fast Downward's translator treats ``object`` as the root type, and lower-cases every name. The
reference Mini Minecraft domain declares a type called ``object`` beside ``tile`` and ``inventory``;
it is renamed here (``object`` -> ``item``-like fresh name) and names are mapped back afterwards.
"""

from __future__ import annotations

from dataclasses import replace

from ada.core.domain import Domain, Operator, Predicate, TypeDecl, Vocabulary
from ada.core.formula import And, Exists, Forall, Formula, Not, Or, Param
from ada.core.problem import Problem

RESERVED_TYPE = "object"


def _fresh_type_name(vocab: Vocabulary) -> str:
    names = {t.name.lower() for t in vocab.types}
    candidate = "object_t"
    while candidate in names:
        candidate += "_"
    return candidate


def _rename_formula(f: Formula, ren) -> Formula:
    if isinstance(f, (And, Or)):
        return type(f)(tuple(_rename_formula(a, ren) for a in f.args))
    if isinstance(f, Not):
        return Not(_rename_formula(f.arg, ren))
    if isinstance(f, (Exists, Forall)):
        return type(f)(tuple(Param(v.name, ren(v.type)) for v in f.variables), _rename_formula(f.body, ren))
    return f


def fd_domain_and_problem(domain: Domain, problem: Problem) -> tuple[str, str]:
    """(domain text, problem text) ready for Fast Downward."""
    vocab = domain.vocabulary
    declared = {t.name for t in vocab.types}
    if RESERVED_TYPE in declared:
        fresh = _fresh_type_name(vocab)
        ren = lambda t: fresh if t == RESERVED_TYPE else t  # noqa: E731
    else:
        ren = lambda t: t  # noqa: E731

    types = tuple(TypeDecl(ren(t.name), ren(t.parent) if t.parent else None) for t in vocab.types)
    preds = tuple(Predicate(p.name, tuple(Param(q.name, ren(q.type)) for q in p.params)) for p in vocab.predicates)
    consts = tuple(Param(c.name, ren(c.type)) for c in vocab.constants)
    reqs = (":strips", ":typing", ":negative-preconditions", ":existential-preconditions", ":universal-preconditions", ":disjunctive-preconditions", ":equality")
    new_vocab = Vocabulary(vocab.name, types, consts, preds, reqs)
    ops = tuple(
        Operator(
            o.name,
            tuple(Param(p.name, ren(p.type)) for p in o.parameters),
            _rename_formula(o.precondition, ren),
            o.effects,
        )
        for o in domain.library
    )
    new_domain = Domain(new_vocab, replace(domain.library, operators=ops))
    const_names = {c.name for c in vocab.constants}
    objects = tuple(Param(o.name, ren(o.type)) for o in problem.objects if o.name not in const_names)
    new_problem = Problem(problem.name, vocab.name, objects, problem.init, _rename_formula(problem.goal, ren))
    return new_domain.to_pddl(), new_problem.to_pddl()
