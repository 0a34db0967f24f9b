"""Planning problems and plans."""

from __future__ import annotations

from dataclasses import dataclass

from ada.core.formula import Atom, Formula, Param
from ada.core.standard import standard_formula


@dataclass(frozen=True, slots=True)
class Problem:
    """A PDDL problem. ``init`` is a set; it prints sorted, so printing is canonical."""

    name: str
    domain_name: str
    objects: tuple[Param, ...]
    init: frozenset[Atom]
    goal: Formula

    def object_type(self, name: str) -> str | None:
        for o in self.objects:
            if o.name == name:
                return o.type
        return None

    def with_goal(self, goal: Formula) -> "Problem":
        return Problem(self.name, self.domain_name, self.objects, self.init, goal)

    def with_init(self, init: frozenset[Atom]) -> "Problem":
        return Problem(self.name, self.domain_name, self.objects, frozenset(init), self.goal)

    def to_pddl(self) -> str:
        """Standard PDDL; the goal passes through ``standard_formula`` (``ada/core/standard.py``)."""
        lines = [f"(define (problem {self.name})", f"  (:domain {self.domain_name})", "  (:objects"]
        lines.extend(f"    {o.to_pddl()}" for o in self.objects)
        lines.append("  )")
        lines.append("  (:init")
        lines.extend(f"    {a.to_pddl()}" for a in sorted(self.init))
        lines.append("  )")
        lines.append(f"  (:goal {standard_formula(self.goal).to_pddl()})")
        lines.append(")")
        return "\n".join(lines) + "\n"

    def __str__(self) -> str:
        return self.to_pddl()


@dataclass(frozen=True, slots=True, order=True)
class PlanStep:
    action: str
    args: tuple[str, ...] = ()

    def to_pddl(self) -> str:
        return f"({' '.join((self.action, *self.args))})"

    def __str__(self) -> str:
        return self.to_pddl()


@dataclass(frozen=True, slots=True)
class Plan:
    steps: tuple[PlanStep, ...] = ()

    def __len__(self) -> int:
        return len(self.steps)

    def __iter__(self):
        return iter(self.steps)

    def to_pddl(self) -> str:
        return "\n".join(s.to_pddl() for s in self.steps)

    def __str__(self) -> str:
        return self.to_pddl()
