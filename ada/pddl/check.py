"""A problem checked against its domain before any planner sees it — the same check for every planner.

``check_problem(domain, problem)`` returns the problems it finds, each naming what is wrong and
where: the domain name, object types, and every atom of the initial state and the goal (declared
predicate, arity, declared objects or constants or bound variables, argument types). A planner
given an unchecked problem may accept an undeclared predicate (and "validate" a plan against it),
crash on it, or print its own translator's text; ``require_valid_problem`` raises one
``ProblemMismatch`` instead.
"""

from __future__ import annotations

from dataclasses import dataclass

from ada.core.domain import Domain
from ada.core.formula import And, Atom, Exists, Forall, Formula, Not, Or, is_variable
from ada.core.problem import Problem
from ada.errors import AdaError


class ProblemMismatch(AdaError):
    """A problem that does not fit its domain (lists every issue found)."""

    def __init__(self, issues: tuple["ProblemIssue", ...], source: str = ""):
        self.issues = issues
        where = f"{source}: " if source else ""
        head = "; ".join(str(i) for i in issues[:5]) + (f"; and {len(issues) - 5} more" if len(issues) > 5 else "")
        super().__init__(f"{where}the problem does not fit the domain: {head}")


@dataclass(frozen=True, slots=True)
class ProblemIssue:
    where: str
    """``domain``, ``objects``, ``init``, ``goal``."""
    message: str
    warning: bool = False
    """A mismatch no planner's semantics depends on (the problem's ``:domain`` name differs from the
    domain's: PDDL planners ignore it and published datasets disagree with their domain files);
    reported, never raised."""

    def __str__(self) -> str:
        return f"{self.where}: {self.message}"


def check_problem(domain: Domain, problem: Problem) -> tuple[ProblemIssue, ...]:
    vocab = domain.vocabulary
    issues: list[ProblemIssue] = []
    if problem.domain_name.lower() != domain.name.lower():
        issues.append(ProblemIssue("domain", f"the problem names domain {problem.domain_name!r}, the domain file "
                                             f"defines {domain.name!r}", warning=True))
    types = set(vocab.type_names()) | {"object"}
    objects: dict[str, str] = {}
    for o in problem.objects:
        if o.type not in types:
            issues.append(ProblemIssue("objects", f"object {o.name} has undeclared type {o.type!r}"))
        if o.name in objects and objects[o.name] != o.type:
            issues.append(ProblemIssue("objects", f"object {o.name} is declared twice, as {objects[o.name]} and {o.type}"))
        objects[o.name] = o.type
    known = {c.name: c.type for c in vocab.constants} | objects

    def atom(a: Atom, where: str, bound: dict[str, str]) -> None:
        if a.predicate == "=":
            if len(a.args) != 2:
                issues.append(ProblemIssue(where, f"{a.to_pddl()}: equality takes 2 arguments"))
            for x in a.args:
                term(x, a, where, bound)
            return
        p = vocab.predicate(a.predicate)
        if p is None:
            issues.append(ProblemIssue(where, f"{a.to_pddl()}: undeclared predicate {a.predicate!r}"))
            return
        if len(a.args) != len(p.params):
            issues.append(ProblemIssue(where, f"{a.to_pddl()}: {a.predicate} takes {len(p.params)} argument(s), "
                                              f"got {len(a.args)}"))
            return
        for x, param in zip(a.args, p.params):
            t = term(x, a, where, bound)
            if t is not None and not (vocab.is_subtype(t, param.type) or vocab.is_subtype(param.type, t)):
                issues.append(ProblemIssue(where, f"{a.to_pddl()}: {x} is a {t}, {a.predicate} expects a {param.type}"))

    def term(x: str, a: Atom, where: str, bound: dict[str, str]) -> str | None:
        if is_variable(x):
            if x not in bound:
                issues.append(ProblemIssue(where, f"{a.to_pddl()}: variable {x} is not bound by a quantifier"))
                return None
            return bound[x]
        if x not in known:
            issues.append(ProblemIssue(where, f"{a.to_pddl()}: undeclared object {x!r}"))
            return None
        return known[x]

    def formula(f: Formula, where: str, bound: dict[str, str]) -> None:
        if isinstance(f, Atom):
            atom(f, where, bound)
        elif isinstance(f, Not):
            formula(f.arg, where, bound)
        elif isinstance(f, (And, Or)):
            for g in f.args:
                formula(g, where, bound)
        elif isinstance(f, (Exists, Forall)):
            inner = dict(bound)
            for v in f.variables:
                if v.type not in types:
                    issues.append(ProblemIssue(where, f"variable {v.name} has undeclared type {v.type!r}"))
                inner[v.name] = v.type
            formula(f.body, where, inner)

    for a in sorted(problem.init):
        if any(is_variable(x) for x in a.args):
            issues.append(ProblemIssue("init", f"{a.to_pddl()}: the initial state holds ground atoms only"))
            continue
        atom(a, "init", {})
    formula(problem.goal, "goal", {})
    return tuple(issues)


def require_valid_problem(domain: Domain, problem: Problem, source: str = "") -> tuple[ProblemIssue, ...]:
    """Raise ``ProblemMismatch`` listing the errors; return the warnings (for the caller to show)."""
    issues = check_problem(domain, problem)
    errors = tuple(i for i in issues if not i.warning)
    if errors:
        raise ProblemMismatch(errors, source)
    return tuple(i for i in issues if i.warning)


__all__ = ["ProblemIssue", "ProblemMismatch", "check_problem", "require_valid_problem"]
