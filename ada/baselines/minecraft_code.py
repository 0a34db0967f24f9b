"""Mini Minecraft high-level plans as skill programs over the code API (``MinecraftWorld``).

Used twice, never as the learner's knowledge:

- to build the Code Policy prompt's few-shot examples from the constructed decomposition examples
  (plans over the *initial* library only — move, pick up, place down and the benchmark's one example
  skill, exactly the material Ada's decomposition prompt gets);
- by the simulated responder (a TEST DOUBLE) to write "ground-truth" programs from the true plans.

A plan step becomes one call: ``pick-up`` -> ``fetch(obj, slot)``, ``place-down`` ->
``drop_at(slot, obj, tile)``, ``mine-X`` -> ``mine_X(site, slot, target[, tool_slot, tool])``,
``craft-X`` -> ``craft_X(station, slot, target, [(slot, obj), ...])``; a ``move-to`` followed by
another step is absorbed (every skill goes where it needs to), a trailing one is kept as
``move_to(tile)``. Each skill used is defined once, with a docstring, over the API only.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Sequence

from ada.core import Library, PlanStep

HELPERS: dict[str, str] = {
    "go_to": (
        "def go_to(obj):\n"
        "    \"\"\"Teleport to the tile where obj lies (if not there already).\"\"\"\n"
        "    tile = location_of(obj)\n"
        "    if tile is not None and tile != agent_location():\n"
        "        move_to(tile)\n"
    ),
    "fetch": (
        "def fetch(obj, slot):\n"
        "    \"\"\"Go to obj and pick it up into the empty inventory slot.\"\"\"\n"
        "    go_to(obj)\n"
        "    pick_up(slot, obj)\n"
    ),
    "drop_at": (
        "def drop_at(slot, obj, tile):\n"
        "    \"\"\"Put obj, held in slot, down on tile.\"\"\"\n"
        "    if agent_location() != tile:\n"
        "        move_to(tile)\n"
        "    place_down(slot, obj)\n"
    ),
}

HELPER_DEPENDENCIES: dict[str, tuple[str, ...]] = {"fetch": ("go_to",), "drop_at": (), "go_to": ()}


def skill_name(operator: str) -> str:
    """``mine-wood`` -> ``mine_wood``; ``craft-shears1`` -> ``craft_shears1``."""
    return re.sub(r"[^0-9a-zA-Z_]", "_", operator)


def _rule(operator: str):
    from ada.envs.minecraft.rules import rule_for_operator_name

    rules = rule_for_operator_name(operator)
    return rules[0] if rules else None


def skill_source(operator: str) -> str | None:
    """The skill for a mine-*/craft-* operator (None for other names)."""
    from ada.envs.minecraft.rules import CraftingRule, MiningRule

    rule = _rule(operator)
    name = skill_name(operator)
    if isinstance(rule, MiningRule):
        tool = f", holding a {rule.tool}" if rule.tool else ""
        return (
            f"def {name}(site, slot, target, tool_slot=None, tool=None):\n"
            f"    \"\"\"Mine {rule.product} at site (a {rule.location}){tool}; it ends up in the empty slot.\"\"\"\n"
            "    go_to(site)\n"
            "    mine(site, slot, target, tool_slot, tool)\n"
        )
    if isinstance(rule, CraftingRule):
        return (
            f"def {name}(station, slot, target, ingredients):\n"
            f"    \"\"\"Craft {rule.product} at station (a {rule.station}) from the held ingredients, a list of\n"
            f"    (slot, object) pairs ({', '.join(rule.ingredients)}); it ends up in the empty slot.\"\"\"\n"
            "    go_to(station)\n"
            f"    craft(station, {rule.product!r}, slot, target, ingredients)\n"
        )
    return None


@dataclass
class Call:
    """One top-level call: function name and its (already rendered) argument expressions."""

    function: str
    args: list[str] = field(default_factory=list)

    def render(self) -> str:
        return f"{self.function}({', '.join(self.args)})"


@dataclass
class Program:
    """Skills (name -> source, in definition order) and the call sequence. Mutable scratch space
    for the simulated responder's corruptions; :meth:`render` gives the module text."""

    skills: dict[str, str] = field(default_factory=dict)
    calls: list[Call] = field(default_factory=list)
    prelude: list[str] = field(default_factory=list)

    def render(self) -> str:
        parts = list(self.prelude)
        parts += [src.rstrip() for src in self.skills.values()]
        body = "\n\n".join(parts)
        calls = "\n".join(c.render() for c in self.calls)
        return (body + "\n\n" + calls).strip() + "\n"


def quote(s: str) -> str:
    """``s`` as a Python string literal for generated program text."""
    return repr(str(s))


def step_binding(step: PlanStep, library: Library) -> dict[str, str] | None:
    """The step's arguments by its operator's parameter names; None for an unknown operator or a
    step with the wrong number of arguments."""
    op = library.get(step.action)
    if op is None or len(op.parameters) != len(step.args):
        return None
    return {p.name: a for p, a in zip(op.parameters, step.args)}


def bound_steps(plan: Sequence[PlanStep], library: Library):
    """Per step of a known operator (``step_binding`` not None), in order: (its base name without
    the ``_k`` suffix, its binding, whether the very next step is of a known operator too — the
    program builders fold a movement step into the skill that follows it)."""
    steps = list(plan)
    for i, step in enumerate(steps):
        b = step_binding(step, library)
        if b is None:
            continue
        followed = i + 1 < len(steps) and step_binding(steps[i + 1], library) is not None
        yield re.sub(r"_\d+$", "", step.action), b, followed


def _add_skill(program: Program, name: str, source: str) -> None:
    for dep in HELPER_DEPENDENCIES.get(name, ()):
        _add_skill(program, dep, HELPERS[dep])
    if name not in program.skills:
        program.skills[name] = source


def program_from_plan(plan: Sequence[PlanStep], library: Library) -> Program:
    """The skill program for ``plan`` (steps of ``library``'s reference-encoded operators).
    Unknown steps are skipped."""
    program = Program()
    for base, b, followed in bound_steps(plan, library):
        if base == "move-to":
            if followed:
                continue
            program.calls.append(Call("move_to", [quote(b["?t2"])]))
        elif base == "pick-up":
            _add_skill(program, "fetch", HELPERS["fetch"])
            program.calls.append(Call("fetch", [quote(b["?x"]), quote(b["?i"])]))
        elif base == "place-down":
            _add_skill(program, "drop_at", HELPERS["drop_at"])
            program.calls.append(Call("drop_at", [quote(b["?i"]), quote(b["?x"]), quote(b["?t"])]))
        else:
            source = skill_source(base)
            if source is None:
                continue
            name = skill_name(base)
            _add_skill(program, "go_to", HELPERS["go_to"])
            _add_skill(program, name, source)
            if base.startswith("mine"):
                args = [quote(b["?x"]), quote(b["?targetinv"]), quote(b["?target"])]
                if "?tool" in b and "?toolinv" in b:
                    args += [quote(b["?toolinv"]), quote(b["?tool"])]
            else:
                pairs = []
                k = 1
                while f"?ingredient{k}" in b:
                    pairs.append(f"({quote(b[f'?ingredientinv{k}'])}, {quote(b[f'?ingredient{k}'])})")
                    k += 1
                if "?ingredient" in b:
                    pairs.append(f"({quote(b['?ingredientinv'])}, {quote(b['?ingredient'])})")
                args = [quote(b["?station"]), quote(b["?targetinv"]), quote(b["?target"]), "[" + ", ".join(pairs) + "]"]
            program.calls.append(Call(name, args))
    return program


__all__ = ["HELPERS", "Call", "Program", "bound_steps", "program_from_plan", "quote", "skill_name", "skill_source", "step_binding"]
