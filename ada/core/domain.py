"""Domain vocabulary (types, constants, predicates), operators and operator libraries."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Iterable, Iterator

from ada.core.formula import TRUE, And, Formula, Literal, Param, params_to_pddl
from ada.core.standard import standard_formula, standard_types


@dataclass(frozen=True, slots=True, order=True)
class Predicate:
    name: str
    params: tuple[Param, ...] = ()

    @property
    def arity(self) -> int:
        return len(self.params)

    @property
    def types(self) -> tuple[str, ...]:
        return tuple(p.type for p in self.params)

    def to_pddl(self) -> str:
        inner = " ".join((self.name, *(p.to_pddl() for p in self.params)))
        return f"({inner})"


@dataclass(frozen=True, slots=True, order=True)
class TypeDecl:
    name: str
    parent: str | None = None

    def to_pddl(self) -> str:
        return self.name if self.parent is None else f"{self.name} - {self.parent}"


@dataclass(frozen=True, slots=True)
class Vocabulary:
    """The fixed part of a domain that operators are written over: types, constants, predicates."""

    name: str
    types: tuple[TypeDecl, ...] = ()
    constants: tuple[Param, ...] = ()
    predicates: tuple[Predicate, ...] = ()
    requirements: tuple[str, ...] = (":strips", ":typing")

    def predicate(self, name: str) -> Predicate | None:
        for p in self.predicates:
            if p.name == name:
                return p
        lower = name.lower()
        for p in self.predicates:
            if p.name.lower() == lower:
                return p
        return None

    def constant(self, name: str) -> Param | None:
        for c in self.constants:
            if c.name == name:
                return c
        lower = name.lower()
        for c in self.constants:
            if c.name.lower() == lower:
                return c
        return None

    def type_names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.types)

    def ancestors(self, type_name: str) -> tuple[str, ...]:
        """``type_name`` followed by its parents up to the root (cycle-safe)."""
        parents = {t.name: t.parent for t in self.types}
        out = [type_name]
        while (p := parents.get(out[-1])) is not None and p not in out:
            out.append(p)
        return tuple(out)

    def is_subtype(self, sub: str, sup: str) -> bool:
        return sup in self.ancestors(sub) or (sup == "object" and "object" not in self.type_names())

    def to_pddl_sections(self) -> list[str]:
        """Standard PDDL sections (``ada/core/standard.py``): subtypes after their parents, then
        the root types; no empty ``:requirements``/``:predicates`` (unified-planning rejects them)."""
        lines = [f"  (:requirements {' '.join(self.requirements)})"] if self.requirements else []
        if self.types:
            lines.append("  (:types " + " ".join(t.to_pddl() for t in standard_types(self.types)) + ")")
        if self.constants:
            lines.append("  (:constants")
            lines.extend(f"    {c.to_pddl()}" for c in self.constants)
            lines.append("  )")
        if self.predicates:
            lines.append("  (:predicates")
            lines.extend(f"    {p.to_pddl()}" for p in self.predicates)
            lines.append("  )")
        return lines


@dataclass(frozen=True, slots=True)
class Operator:
    """A lifted planning operator: typed parameters, a precondition formula, effect literals."""

    name: str
    parameters: tuple[Param, ...] = ()
    precondition: Formula = TRUE
    effects: tuple[Literal, ...] = ()

    @property
    def arity(self) -> int:
        return len(self.parameters)

    @property
    def add_effects(self) -> tuple[Literal, ...]:
        return tuple(e for e in self.effects if e.positive)

    @property
    def delete_effects(self) -> tuple[Literal, ...]:
        return tuple(e for e in self.effects if not e.positive)

    def renamed(self, name: str) -> "Operator":
        return replace(self, name=name)

    def to_pddl(self, indent: str = "  ") -> str:
        eff = And(tuple(e.atom if e.positive else _not(e.atom) for e in self.effects))
        return (
            f"{indent}(:action {self.name}\n"
            f"{indent}  :parameters ({params_to_pddl(self.parameters)})\n"
            f"{indent}  :precondition {self.precondition.to_pddl()}\n"
            f"{indent}  :effect {eff.to_pddl()}\n"
            f"{indent})"
        )

    def __str__(self) -> str:
        return self.to_pddl(indent="")


def _not(atom):  # local import cycle guard
    from ada.core.formula import Not

    return Not(atom)


@dataclass(frozen=True, slots=True)
class Library:
    """An ordered, name-unique collection of operators."""

    operators: tuple[Operator, ...] = ()

    def __post_init__(self) -> None:
        names = [o.name for o in self.operators]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise ValueError(f"duplicate operator names in library: {dupes}")

    def __iter__(self) -> Iterator[Operator]:
        return iter(self.operators)

    def __len__(self) -> int:
        return len(self.operators)

    def __contains__(self, name: object) -> bool:
        return any(o.name == name for o in self.operators)

    def get(self, name: str) -> Operator | None:
        for o in self.operators:
            if o.name == name:
                return o
        lower = name.lower()
        for o in self.operators:
            if o.name.lower() == lower:
                return o
        return None

    def names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.operators)

    def with_operators(self, ops: Iterable[Operator]) -> "Library":
        """This library plus ``ops`` (an operator of the same name is replaced)."""
        new = list(ops)
        new_names = {o.name for o in new}
        return Library(tuple(o for o in self.operators if o.name not in new_names) + tuple(new))

    def without(self, names: Iterable[str]) -> "Library":
        drop = set(names)
        return Library(tuple(o for o in self.operators if o.name not in drop))


@dataclass(frozen=True, slots=True)
class Domain:
    """A vocabulary plus an operator library: a full PDDL domain."""

    vocabulary: Vocabulary
    library: Library = field(default_factory=Library)

    @property
    def name(self) -> str:
        return self.vocabulary.name

    def with_library(self, library: Library) -> "Domain":
        return Domain(self.vocabulary, library)

    def to_pddl(self) -> str:
        """The domain as standard PDDL: preconditions pass through ``standard_formula`` (only forms
        tarski rejects change; ``Operator.to_pddl`` itself prints the operator as it is)."""
        lines = [f"(define (domain {self.vocabulary.name})"]
        lines.extend(self.vocabulary.to_pddl_sections())
        for op in self.library:
            pre = standard_formula(op.precondition, (p.name for p in op.parameters))
            lines.append((op if pre is op.precondition else replace(op, precondition=pre)).to_pddl())
        lines.append(")")
        return "\n".join(lines) + "\n"

    def __str__(self) -> str:
        return self.to_pddl()
