"""A domain checked against itself, and a problem against its domain, before any planner sees them
— the same checks for every planner.

``check_domain(domain)`` finds actions whose parameters have undeclared types, and atoms of
preconditions and effects with an undeclared predicate, a wrong arity, an unbound variable, an
undeclared constant or an incompatible type.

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


class _Checker:
    """Atoms and formulas checked against a vocabulary: declared predicate, arity, every term a
    bound variable or a declared object or constant, argument types compatible."""

    def __init__(self, domain: Domain, objects: dict[str, str], issues: list[ProblemIssue]):
        self.vocab = domain.vocabulary
        self.types = set(self.vocab.type_names()) | {"object"}
        self.known = {c.name: c.type for c in self.vocab.constants} | objects
        self.issues = issues

    def atom(self, a: Atom, where: str, bound: dict[str, str]) -> None:
        vocab, issues = self.vocab, self.issues
        if a.predicate == "=":
            if len(a.args) != 2:
                issues.append(ProblemIssue(where, f"{a.to_pddl()}: equality takes 2 arguments"))
            for x in a.args:
                self.term(x, a, where, bound)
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
            t = self.term(x, a, where, bound)
            if t is not None and not (vocab.is_subtype(t, param.type) or vocab.is_subtype(param.type, t)):
                issues.append(ProblemIssue(where, f"{a.to_pddl()}: {x} is a {t}, {a.predicate} expects a {param.type}"))

    def term(self, x: str, a: Atom, where: str, bound: dict[str, str]) -> str | None:
        if is_variable(x):
            if x not in bound:
                self.issues.append(ProblemIssue(where, f"{a.to_pddl()}: variable {x} is not bound"))
                return None
            return bound[x]
        if x not in self.known:
            self.issues.append(ProblemIssue(where, f"{a.to_pddl()}: undeclared object {x!r}"))
            return None
        return self.known[x]

    def formula(self, f: Formula, where: str, bound: dict[str, str]) -> None:
        if isinstance(f, Atom):
            self.atom(f, where, bound)
        elif isinstance(f, Not):
            self.formula(f.arg, where, bound)
        elif isinstance(f, (And, Or)):
            for g in f.args:
                self.formula(g, where, bound)
        elif isinstance(f, (Exists, Forall)):
            inner = dict(bound)
            for v in f.variables:
                if v.type not in self.types:
                    self.issues.append(ProblemIssue(where, f"variable {v.name} has undeclared type {v.type!r}"))
                inner[v.name] = v.type
            self.formula(f.body, where, inner)


def check_domain(domain: Domain) -> tuple[ProblemIssue, ...]:
    """The domain against its own declarations: per action, its parameters' types declared, and
    every atom of its precondition and effects a declared predicate with its arity, over its
    parameters, quantified variables and the domain's constants, of compatible types."""
    issues: list[ProblemIssue] = []
    ck = _Checker(domain, {}, issues)
    for op in domain.library:
        where = f"action {op.name}"
        bound: dict[str, str] = {}
        for prm in op.parameters:
            if prm.type not in ck.types:
                issues.append(ProblemIssue(where, f"parameter {prm.name} has undeclared type {prm.type!r}"))
            if prm.name in bound:
                issues.append(ProblemIssue(where, f"parameter {prm.name} is declared twice"))
            bound[prm.name] = prm.type
        ck.formula(op.precondition, f"{where}, precondition", bound)
        for e in op.effects:
            ck.atom(e.atom, f"{where}, effect", bound)
    return tuple(issues)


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
    ck = _Checker(domain, objects, issues)
    for a in sorted(problem.init):
        if any(is_variable(x) for x in a.args):
            issues.append(ProblemIssue("init", f"{a.to_pddl()}: the initial state holds ground atoms only"))
            continue
        ck.atom(a, "init", {})
    ck.formula(problem.goal, "goal", {})
    return tuple(issues)


class DomainInconsistent(AdaError):
    """A domain whose actions do not fit its own declarations (lists every issue found)."""

    def __init__(self, issues: tuple[ProblemIssue, ...], source: str = ""):
        self.issues = issues
        where = f"{source}: " if source else ""
        head = "; ".join(str(i) for i in issues[:5]) + (f"; and {len(issues) - 5} more" if len(issues) > 5 else "")
        super().__init__(f"{where}the domain does not fit its own declarations: {head}")


def require_valid_domain(domain: Domain, source: str = "") -> None:
    """Raise ``DomainInconsistent`` listing what ``check_domain`` found."""
    issues = check_domain(domain)
    if issues:
        raise DomainInconsistent(issues, source)


def require_valid_problem(domain: Domain, problem: Problem, source: str = "", *,
                          domain_source: str = "") -> tuple[ProblemIssue, ...]:
    """Raise ``DomainInconsistent`` when the domain does not fit itself, then ``ProblemMismatch``
    listing the problem's errors; return the warnings (for the caller to show)."""
    require_valid_domain(domain, domain_source)
    issues = check_problem(domain, problem)
    errors = tuple(i for i in issues if not i.warning)
    if errors:
        raise ProblemMismatch(errors, source)
    return tuple(i for i in issues if i.warning)


__all__ = ["DomainInconsistent", "ProblemIssue", "ProblemMismatch", "check_domain", "check_problem",
           "require_valid_domain", "require_valid_problem"]
