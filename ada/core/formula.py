"""Atoms, literals and first-order goal/precondition formulas as frozen values.

Terms are plain strings: a variable starts with ``?``, anything else names an object or constant.
Every formula prints as PDDL via ``to_pddl()``; printing is canonical, so equal formulas print equally.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator, Mapping, Union


def is_variable(term: str) -> bool:
    return term.startswith("?")


@dataclass(frozen=True, slots=True, order=True)
class Param:
    """A typed name: an operator parameter, a quantified variable, an object or a constant."""

    name: str
    type: str = "object"

    def to_pddl(self) -> str:
        return f"{self.name} - {self.type}"


def params_to_pddl(params: tuple[Param, ...]) -> str:
    return " ".join(p.to_pddl() for p in params)


@dataclass(frozen=True, slots=True, order=True)
class Atom:
    predicate: str
    args: tuple[str, ...] = ()

    def to_pddl(self) -> str:
        return f"({' '.join((self.predicate, *self.args))})"

    def substitute(self, binding: Mapping[str, str]) -> "Atom":
        return Atom(self.predicate, tuple(binding.get(a, a) for a in self.args))

    def atoms(self) -> Iterator["Atom"]:
        yield self

    def __str__(self) -> str:
        return self.to_pddl()


@dataclass(frozen=True, slots=True)
class Not:
    arg: "Formula"

    def to_pddl(self) -> str:
        return f"(not {self.arg.to_pddl()})"

    def substitute(self, binding: Mapping[str, str]) -> "Not":
        return Not(self.arg.substitute(binding))

    def atoms(self) -> Iterator[Atom]:
        yield from self.arg.atoms()

    def __str__(self) -> str:
        return self.to_pddl()


@dataclass(frozen=True, slots=True)
class And:
    args: tuple["Formula", ...] = ()

    def to_pddl(self) -> str:
        if not self.args:
            return "(and)"
        return "(and " + " ".join(a.to_pddl() for a in self.args) + ")"

    def substitute(self, binding: Mapping[str, str]) -> "And":
        return And(tuple(a.substitute(binding) for a in self.args))

    def atoms(self) -> Iterator[Atom]:
        for a in self.args:
            yield from a.atoms()

    def __str__(self) -> str:
        return self.to_pddl()


@dataclass(frozen=True, slots=True)
class Or:
    args: tuple["Formula", ...] = ()

    def to_pddl(self) -> str:
        return "(or " + " ".join(a.to_pddl() for a in self.args) + ")"

    def substitute(self, binding: Mapping[str, str]) -> "Or":
        return Or(tuple(a.substitute(binding) for a in self.args))

    def atoms(self) -> Iterator[Atom]:
        for a in self.args:
            yield from a.atoms()

    def __str__(self) -> str:
        return self.to_pddl()


@dataclass(frozen=True, slots=True)
class Exists:
    variables: tuple[Param, ...]
    body: "Formula"

    def to_pddl(self) -> str:
        return f"(exists ({params_to_pddl(self.variables)}) {self.body.to_pddl()})"

    def substitute(self, binding: Mapping[str, str]) -> "Exists":
        bound = {v.name for v in self.variables}
        inner = {k: v for k, v in binding.items() if k not in bound}
        return Exists(self.variables, self.body.substitute(inner))

    def atoms(self) -> Iterator[Atom]:
        yield from self.body.atoms()

    def __str__(self) -> str:
        return self.to_pddl()


@dataclass(frozen=True, slots=True)
class Forall:
    variables: tuple[Param, ...]
    body: "Formula"

    def to_pddl(self) -> str:
        return f"(forall ({params_to_pddl(self.variables)}) {self.body.to_pddl()})"

    def substitute(self, binding: Mapping[str, str]) -> "Forall":
        bound = {v.name for v in self.variables}
        inner = {k: v for k, v in binding.items() if k not in bound}
        return Forall(self.variables, self.body.substitute(inner))

    def atoms(self) -> Iterator[Atom]:
        yield from self.body.atoms()

    def __str__(self) -> str:
        return self.to_pddl()


Formula = Union[Atom, Not, And, Or, Exists, Forall]

TRUE = And(())


@dataclass(frozen=True, slots=True, order=True)
class Literal:
    """An effect or precondition literal: an atom, possibly negated."""

    atom: Atom
    positive: bool = True

    def to_pddl(self) -> str:
        return self.atom.to_pddl() if self.positive else f"(not {self.atom.to_pddl()})"

    def substitute(self, binding: Mapping[str, str]) -> "Literal":
        return Literal(self.atom.substitute(binding), self.positive)

    def negate(self) -> "Literal":
        return Literal(self.atom, not self.positive)

    def __str__(self) -> str:
        return self.to_pddl()


def conjuncts(formula: Formula) -> tuple[Formula, ...]:
    """The top-level conjuncts of a formula (nested ``and`` flattened)."""
    if isinstance(formula, And):
        out: list[Formula] = []
        for a in formula.args:
            out.extend(conjuncts(a))
        return tuple(out)
    return (formula,)


def as_literals(formula: Formula) -> tuple[Literal, ...] | None:
    """The formula as a conjunction of literals, or None if it has ``or``/quantifiers/nested negation."""
    out: list[Literal] = []
    for c in conjuncts(formula):
        if isinstance(c, Atom):
            out.append(Literal(c, True))
        elif isinstance(c, Not) and isinstance(c.arg, Atom):
            out.append(Literal(c.arg, False))
        else:
            return None
    return tuple(out)


def from_literals(literals: tuple[Literal, ...] | list[Literal]) -> And:
    return And(tuple(l.atom if l.positive else Not(l.atom) for l in literals))


def free_variables(formula: Formula) -> frozenset[str]:
    if isinstance(formula, Atom):
        return frozenset(a for a in formula.args if is_variable(a))
    if isinstance(formula, Not):
        return free_variables(formula.arg)
    if isinstance(formula, (And, Or)):
        out: frozenset[str] = frozenset()
        for a in formula.args:
            out |= free_variables(a)
        return out
    if isinstance(formula, (Exists, Forall)):
        return free_variables(formula.body) - {v.name for v in formula.variables}
    raise TypeError(f"not a formula: {formula!r}")


def unsupported_constructs(formula: Formula) -> tuple[str, ...]:
    """Names of constructs outside ada's goal language (conjunction, negation, nested exists)."""
    found: list[str] = []

    def walk(f: Formula) -> None:
        if isinstance(f, Or):
            found.append("or")
        elif isinstance(f, Forall):
            found.append("forall")
        if isinstance(f, (And, Or)):
            for a in f.args:
                walk(a)
        elif isinstance(f, Not):
            walk(f.arg)
        elif isinstance(f, (Exists, Forall)):
            walk(f.body)

    walk(formula)
    return tuple(dict.fromkeys(found))
