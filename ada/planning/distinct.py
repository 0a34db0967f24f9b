"""Injective parameter semantics: an operator's parameters name pairwise different objects.

Plain PDDL lets two parameters bind the same object, so an LLM-written ``craft-sword`` that asks
for ``(inventory-holding ?inv1 ?stick) (inventory-holding ?inv2 ?stick)`` is applicable with one
stick held once. Read as a person writes it — ``?ingredient1`` and ``?ingredient2`` are two
things — each pair of parameters of compatible types must differ. ``with_distinct_parameters``
compiles that into ``(not (= ?a ?b))`` preconditions, so any planner that supports equality
(ada's lifted planner, Fast Downward) plans with it; the ground-truth Mini Minecraft and ALFRED
libraries never need two parameters to coincide, so nothing solvable is lost for them.
"""

from __future__ import annotations

from dataclasses import dataclass

from ada.core.domain import Domain, Library, Operator, Vocabulary
from ada.core.formula import And, Atom, Not, conjuncts
from ada.core.problem import Problem
from ada.planning.base import Planner, PlanResult


def _compatible(vocab: Vocabulary, a: str, b: str) -> bool:
    return a == b or vocab.is_subtype(a, b) or vocab.is_subtype(b, a)


def distinct_operator(op: Operator, vocab: Vocabulary) -> Operator:
    params = op.parameters
    extra = [
        Not(Atom("=", (p.name, q.name)))
        for i, p in enumerate(params) for q in params[i + 1 :]
        if _compatible(vocab, p.type, q.type)
    ]
    if not extra:
        return op
    return Operator(op.name, op.parameters, And(conjuncts(op.precondition) + tuple(extra)), op.effects)


def with_distinct_parameters(domain: Domain) -> Domain:
    vocab = domain.vocabulary
    return Domain(vocab, Library(tuple(distinct_operator(o, vocab) for o in domain.library)))


@dataclass(frozen=True)
class DistinctParametersPlanner:
    """Plans with injective parameter semantics (see the module docstring) using ``inner``."""

    inner: Planner

    @property
    def name(self) -> str:
        return f"{self.inner.name}+distinct"

    def plan(self, domain: Domain, problem: Problem, timeout: float | None = None) -> PlanResult:
        return self.inner.plan(with_distinct_parameters(domain), problem, timeout)
