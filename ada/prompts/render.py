"""Canonical text for prompts: the vocabulary P, a task's objects, its initial state as unary facts.

Everything here is printed in a fixed order (the vocabulary's and the problem's own tuple order,
never set or hash order), so the same inputs always give the same prompt bytes — prompts are cache
and cassette keys.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

from ada.core import Atom, Param, Problem, Vocabulary

WRAP = 96


def _wrap_words(words: Sequence[str], indent: str, suffix: str = "", width: int = WRAP) -> list[str]:
    lines: list[str] = []
    cur = indent
    for w in words:
        if cur.strip() and len(cur) + 1 + len(w) > width:
            lines.append(cur)
            cur = indent + w
        else:
            cur = cur + (" " if cur.strip() else "") + w
    if suffix:
        cur = cur + (" " if cur.strip() else "") + suffix
    if cur.strip():
        lines.append(cur)
    return lines


def _group_by_type(params: Iterable[Param]) -> list[tuple[str, list[str]]]:
    """Consecutive-insensitive grouping: types in order of first appearance, names in given order."""
    groups: dict[str, list[str]] = {}
    for p in params:
        groups.setdefault(p.type, []).append(p.name)
    return list(groups.items())


def render_vocabulary(vocabulary: Vocabulary) -> str:
    """The predicate vocabulary P as PDDL sections: types, constants (grouped by type), predicates."""
    lines: list[str] = []
    if vocabulary.types:
        lines.append("(:types " + " ".join(t.to_pddl() for t in vocabulary.types) + ")")
    if vocabulary.constants:
        lines.append("(:constants")
        for type_name, names in _group_by_type(vocabulary.constants):
            lines.extend(_wrap_words(names, "  ", f"- {type_name}"))
        lines.append(")")
    lines.append("(:predicates")
    lines.extend(f"  {p.to_pddl()}" for p in vocabulary.predicates)
    lines.append(")")
    return "\n".join(lines)


@dataclass(frozen=True, slots=True)
class StateSpec:
    """Which initial-state facts describe an object in a prompt.

    ``categories``: binary predicates ``(P obj C)`` whose second argument names the object's
    category (Mini Minecraft ``object-of-type``; ALFRED ``objectType``, ``receptacleType``).
    ``properties``: unary predicates ``(P obj)`` printed as flags (ALFRED ``pickupable``, ...).
    ``facts``: predicates whose initial-state atoms are printed as PDDL facts after the objects
    (``(on b1 b2) (clear b1) ...``, sorted) — for relational states such as a classic planning
    domain's, where categories and flags say too little. Every other fact (locations, adjacency,
    containment) is left out of the prompt.
    """

    categories: tuple[str, ...] = ()
    properties: tuple[str, ...] = ()
    facts: tuple[str, ...] = ()


MINECRAFT_STATE = StateSpec(categories=("object-of-type",), properties=("agent-at", "inventory-empty"))
"""Mini Minecraft: ``o4: Tree``; also where the agent starts and which inventory slots are empty."""

ALFRED_STATE = StateSpec(
    categories=("objectType", "receptacleType"),
    properties=(
        "pickupable", "openable", "heatable", "coolable", "cleanable", "sliceable", "toggleable",
    ),
)
"""ALFRED: ``apple_1: AppleType (pickupable, sliceable)``; the ``*-able`` flags of each object."""


def describe_state(
    objects: Sequence[Param], init: Iterable[Atom], spec: StateSpec
) -> tuple[tuple[str, ...], tuple[tuple[str, tuple[str, ...]], ...]]:
    """(described lines ``"o4: Tree"``, remaining objects grouped by type ``(type, names)``).

    Objects are taken in ``objects`` order; categories and flags in the spec's order, then by name.
    """
    cats: dict[str, list[str]] = {}
    props: dict[str, list[str]] = {}
    known = {o.name for o in objects}
    prop_rank = {p: i for i, p in enumerate(spec.properties)}
    for a in sorted(init):
        if a.predicate in spec.categories and len(a.args) == 2 and a.args[0] in known:
            cats.setdefault(a.args[0], []).append(a.args[1])
        elif a.predicate in prop_rank and len(a.args) == 1 and a.args[0] in known:
            props.setdefault(a.args[0], []).append(a.predicate)
    for name in cats:
        cats[name] = sorted(dict.fromkeys(cats[name]))
    for name in props:
        props[name] = sorted(dict.fromkeys(props[name]), key=lambda p: (prop_rank[p], p))
    lines: list[str] = []
    rest: list[Param] = []
    for o in objects:
        c, f = cats.get(o.name), props.get(o.name)
        if not c and not f:
            rest.append(o)
            continue
        text = f"{o.name}: {', '.join(c)}" if c else f"{o.name}:"
        if f:
            text += f" ({', '.join(f)})"
        lines.append(text)
    return tuple(lines), tuple((t, tuple(ns)) for t, ns in _group_by_type(rest))


def render_state(problem: Problem, spec: StateSpec, prefix: str = ";; ") -> str:
    """The initial state as unary facts, one object per line, then the other objects by type (then
    the ``spec.facts`` atoms, if the spec names any)."""
    lines, rest = describe_state(problem.objects, problem.init, spec)
    out = [f"{prefix}{line}" for line in lines]
    for type_name, names in rest:
        out.append(f"{prefix}{type_name}: {' '.join(names)}")
    if spec.facts:
        wanted = set(spec.facts)
        facts = [a.to_pddl() for a in sorted(problem.init) if a.predicate in wanted]
        if facts:
            out.extend(prefix + line for line in _wrap_words(["facts:", *facts], "", width=WRAP - len(prefix)))
    return "\n".join(out)


def object_categories(problem: Problem, spec: StateSpec) -> dict[str, str]:
    """Object name -> its categories joined by ``", "`` (objects without one are absent)."""
    cats: dict[str, list[str]] = {}
    names = {o.name for o in problem.objects}
    for a in sorted(problem.init):
        if a.predicate in spec.categories and len(a.args) == 2 and a.args[0] in names:
            cats.setdefault(a.args[0], []).append(a.args[1])
    return {k: ", ".join(sorted(dict.fromkeys(v))) for k, v in cats.items()}


def render_objects(problem: Problem, spec: StateSpec | None = None, prefix: str = "") -> str:
    """The task's objects as a PDDL ``(:objects ...)`` list; described objects carry a ``; Tree`` note."""
    cats = object_categories(problem, spec) if spec is not None else {}
    lines = ["(:objects"]
    plain: list[Param] = []
    for o in problem.objects:
        if o.name in cats:
            lines.append(f"  {o.name} - {o.type} ; {cats[o.name]}")
        else:
            plain.append(o)
    for type_name, names in _group_by_type(plain):
        lines.extend(_wrap_words(names, "  ", f"- {type_name}"))
    lines.append(")")
    return "\n".join(prefix + line for line in lines)
