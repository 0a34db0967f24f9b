"""Planning without given ground steps: a domain and problem in which steps that failed in
execution are not applicable, in a form the lifted planner's relaxation reads exactly.

A step of a *given* operator can fail in the simulator although its precondition holds: the
operator is right in general and missed a case (ALFRED's ``PutObjectInReceptacle`` does not ask for
an opened receptacle). Learning then plans again without that one ground step
(``ada.steps.goal_planning``). ``forbid_steps`` compiles an operator's forbidden argument tuples
``F`` into standard PDDL: the allowed bindings are split along a trie of ``F``'s prefixes — for each
prefix ``(a1 … a(k-1))`` that some forbidden tuples share, one disjunct fixes the first ``k-1``
parameters to it (positive equalities, which the planner substitutes) and asks the ``k``-th to be an
object *not* continuing a forbidden tuple, through a fresh unary static predicate
``ada-allow-OP-N`` listed in the problem's init. The disjuncts are exclusive, cover every binding
outside ``F`` once, and number at most ``arity × |F|``; each one's constraint is a unary static atom,
which grounding folds into the bindings of its variable's precondition component, so the delete
relaxation sees the forbidden step as gone (a negative literal over several components, or an
inequality, would be checked on successors only, and the heuristic would keep counting the
forbidden step: tried, see docs/alfred.md). Operators keep their names, so plans name the given
operators.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Iterable, Sequence

from ada.core.domain import Domain, Library, Operator, Predicate, Vocabulary
from ada.core.formula import And, Atom, Formula, Or, Param, conjuncts
from ada.core.problem import PlanStep, Problem

PREFIX = "ada-allow-"
REQUIREMENTS = (":negative-preconditions", ":disjunctive-preconditions", ":equality")


def forbid_steps(domain: Domain, problem: Problem, steps: Iterable[PlanStep]) -> tuple[Domain, Problem]:
    """``domain`` and ``problem`` in which each of ``steps`` (an operator of the library and its
    arguments) is not applicable and every other ground step is as before; the same pair when
    ``steps`` is empty. An operator without parameters whose one step is forbidden leaves the
    library. ``ValueError`` for a step whose operator the library lacks or whose argument count is
    wrong."""
    by_op: dict[str, set[tuple[str, ...]]] = {}
    for s in steps:
        op = domain.library.get(s.action)
        if op is None or op.name != s.action:
            raise ValueError(f"cannot forbid {s.to_pddl()}: no operator {s.action!r} in the library")
        if len(s.args) != op.arity:
            raise ValueError(f"cannot forbid {s.to_pddl()}: {op.name} takes {op.arity} arguments")
        by_op.setdefault(op.name, set()).add(tuple(s.args))
    if not by_op:
        return domain, problem
    vocab = domain.vocabulary
    things = tuple((o.name, o.type) for o in problem.objects) + tuple((c.name, c.type) for c in vocab.constants)
    taken = {p.name for p in vocab.predicates}
    preds: list[Predicate] = []
    facts: set[Atom] = set()
    ops: list[Operator] = []
    for op in domain.library:
        forbidden = by_op.get(op.name)
        if not forbidden:
            ops.append(op)
        elif op.arity > 0:
            allowed = _allowed(op, sorted(forbidden), vocab, things, preds, facts, taken)
            ops.append(replace(op, precondition=And(conjuncts(op.precondition) + (allowed,))))
    requirements = vocab.requirements + tuple(r for r in REQUIREMENTS if r not in vocab.requirements)
    vocab = replace(vocab, predicates=vocab.predicates + tuple(preds), requirements=requirements)
    return Domain(vocab, Library(tuple(ops))), replace(problem, init=problem.init | frozenset(facts))


def _allowed(op: Operator, forbidden: Sequence[tuple[str, ...]], vocab: Vocabulary,
             things: tuple[tuple[str, str], ...], preds: list[Predicate], facts: set[Atom], taken: set[str]) -> Formula:
    """The disjunction of the trie's disjuncts (module docstring), adding their predicates and facts."""
    params, n = op.parameters, op.arity
    disjuncts: list[Formula] = []

    def node(prefix: tuple[str, ...], tuples: Sequence[tuple[str, ...]]) -> None:
        k = len(prefix)
        here = {t[k] for t in tuples}
        name = f"{PREFIX}{op.name}-{len(preds)}"
        if name in taken:
            raise ValueError(f"cannot forbid steps of {op.name}: the vocabulary already has a predicate {name!r}")
        preds.append(Predicate(name, (Param("?x", params[k].type),)))
        facts.update(Atom(name, (o,)) for o, t in things
                     if o not in here and (t == params[k].type or vocab.is_subtype(t, params[k].type)))
        fixed = tuple(Atom("=", (params[i].name, prefix[i])) for i in range(k))
        disjuncts.append(And(fixed + (Atom(name, (params[k].name,)),)))
        if k + 1 < n:
            for v in sorted(here):
                node(prefix + (v,), [t for t in tuples if t[k] == v])

    node((), forbidden)
    return Or(tuple(disjuncts))


__all__ = ["PREFIX", "forbid_steps"]
