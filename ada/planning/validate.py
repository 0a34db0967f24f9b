"""Plan validation by simulating a plan on the symbolic model (closed world, STRIPS semantics)."""

from __future__ import annotations

from dataclasses import dataclass

from ada.core.domain import Domain, Operator
from ada.core.evaluate import holds
from ada.core.formula import Atom
from ada.core.problem import Plan, PlanStep, Problem


@dataclass(frozen=True, slots=True)
class ValidationReport:
    valid: bool
    failing_step: int | None = None
    reason: str = ""
    final_state: frozenset[Atom] = frozenset()

    def __bool__(self) -> bool:
        return self.valid


def typed_objects(domain: Domain, problem: Problem) -> dict[str, str]:
    """Object and constant names -> types (problem objects win over constants)."""
    out = {c.name: c.type for c in domain.vocabulary.constants}
    out.update({o.name: o.type for o in problem.objects})
    return out


def ground_step(op: Operator, step: PlanStep) -> dict[str, str]:
    return {p.name: a for p, a in zip(op.parameters, step.args)}


def apply_step(
    domain: Domain, objects: dict[str, str], state: frozenset[Atom], step: PlanStep
) -> tuple[frozenset[Atom] | None, str]:
    """Successor of ``state`` under ``step``, or (None, reason) when the step is not applicable."""
    op = domain.library.get(step.action)
    if op is None:
        return None, f"unknown action {step.action!r}"
    if len(step.args) != len(op.parameters):
        return None, f"{step.action} takes {len(op.parameters)} arguments, got {len(step.args)}"
    vocab = domain.vocabulary
    for p, a in zip(op.parameters, step.args):
        t = objects.get(a)
        if t is None:
            return None, f"unknown object {a!r}"
        if t != p.type and not vocab.is_subtype(t, p.type):
            return None, f"argument {a} has type {t}, parameter {p.name} needs {p.type}"
    binding = ground_step(op, step)
    if not holds(op.precondition.substitute(binding), state, objects, vocab.is_subtype):
        return None, f"precondition of {step.to_pddl()} does not hold"
    adds = {e.atom.substitute(binding) for e in op.effects if e.positive}
    dels = {e.atom.substitute(binding) for e in op.effects if not e.positive}
    return frozenset((state - dels) | adds), ""


def validate_plan(domain: Domain, problem: Problem, plan: Plan) -> ValidationReport:
    """Execute ``plan`` from ``problem.init``; valid iff every step applies and the goal holds at the end."""
    objects = typed_objects(domain, problem)
    state = frozenset(problem.init)
    for i, step in enumerate(plan.steps):
        nxt, reason = apply_step(domain, objects, state, step)
        if nxt is None:
            return ValidationReport(False, i, reason, state)
        state = nxt
    if not holds(problem.goal, state, objects, domain.vocabulary.is_subtype):
        return ValidationReport(False, None, "goal does not hold after the plan", state)
    return ValidationReport(True, None, "", state)
