"""ALFRED high-level plans as skill programs over the ALFRED code API (``code_api.AlfredWorld``).

The counterpart of ``minecraft_code`` for the Code Policy baseline, used twice, never as the
learner's knowledge:

- the Code Policy prompt's few-shot examples: the constructed decomposition examples (plans over the
  *initial* pick-and-place library on the toy kitchen, what Ada's decomposition prompt gets) written
  as programs;
- the simulated responder (a TEST DOUBLE) writes "ground-truth" programs from the true plans over
  ``ground_truth_library()``.

A plan step becomes one call of a skill defined over the API only (``goto``, ``pickup``, ``put``,
``open_receptacle``, ``close_receptacle``, ``toggle_on``, ``slice_object`` and the queries):

==================================  =========================================================
operator (base name)                call
==================================  =========================================================
``GotoLocation``                    absorbed when another step follows (every skill goes where
                                    it needs to); a trailing one is ``goto(location)``
``Pickup...``                       ``fetch(obj)``
``Put...``                          ``place_in(obj, receptacle)``
``OpenObject`` / ``CloseObject``    ``open_at(receptacle)`` / ``close_at(receptacle)``
``ToggleObject``                    ``switch_on(obj)``
``SliceObject...``                  ``slice_with_held_knife(obj)``
``HeatObject``                      ``heat_in_microwave(obj, microwave)`` (switch on the closed
                                    microwave the object is in)
``CoolObject``                      ``cool_in_fridge(obj, fridge)`` (close the fridge)
``CleanObject``                     ``clean_in_sink(obj, basin)`` (run the basin's faucet)
==================================  =========================================================

Each skill used is defined once, with a docstring.
"""

from __future__ import annotations

from typing import Sequence

from ada.baselines.minecraft_code import Call, Program, bound_steps, quote
from ada.core import Library, PlanStep

HELPERS: dict[str, str] = {
    "go_to": (
        "def go_to(thing):\n"
        "    \"\"\"Go to thing (a location, or where a receptacle or object is) unless already there.\"\"\"\n"
        "    where = thing if thing in locations() else location_of(thing)\n"
        "    if where is not None and where != agent_location():\n"
        "        goto(where)\n"
    ),
    "fetch": (
        "def fetch(obj):\n"
        "    \"\"\"Go to obj and pick it up (the hand must be empty; an openable container must be open).\"\"\"\n"
        "    go_to(obj)\n"
        "    pickup(obj)\n"
    ),
    "place_in": (
        "def place_in(obj, receptacle):\n"
        "    \"\"\"Carry the held obj to receptacle and put it there (an openable receptacle must be open).\"\"\"\n"
        "    go_to(receptacle)\n"
        "    put(obj, receptacle)\n"
    ),
    "open_at": (
        "def open_at(receptacle):\n"
        "    \"\"\"Go to receptacle and open it.\"\"\"\n"
        "    go_to(receptacle)\n"
        "    open_receptacle(receptacle)\n"
    ),
    "close_at": (
        "def close_at(receptacle):\n"
        "    \"\"\"Go to receptacle and close it.\"\"\"\n"
        "    go_to(receptacle)\n"
        "    close_receptacle(receptacle)\n"
    ),
    "switch_on": (
        "def switch_on(obj):\n"
        "    \"\"\"Go to a toggleable object (a lamp) and switch it on.\"\"\"\n"
        "    go_to(obj)\n"
        "    toggle_on(obj)\n"
    ),
    "slice_with_held_knife": (
        "def slice_with_held_knife(obj):\n"
        "    \"\"\"Go to obj and slice it with the knife in the hand.\"\"\"\n"
        "    go_to(obj)\n"
        "    slice_object(obj)\n"
    ),
    "heat_in_microwave": (
        "def heat_in_microwave(obj, microwave):\n"
        "    \"\"\"Heat obj, which is inside the closed microwave, by switching the microwave on.\"\"\"\n"
        "    go_to(microwave)\n"
        "    toggle_on(microwave)\n"
    ),
    "cool_in_fridge": (
        "def cool_in_fridge(obj, fridge):\n"
        "    \"\"\"Cool obj, which is inside the open fridge, by closing the fridge.\"\"\"\n"
        "    go_to(fridge)\n"
        "    close_receptacle(fridge)\n"
    ),
    "clean_in_sink": (
        "def clean_in_sink(obj, basin):\n"
        "    \"\"\"Clean obj, which lies in the sink basin, by switching on the faucet at the basin.\"\"\"\n"
        "    go_to(basin)\n"
        "    here = agent_location()\n"
        "    for faucet in objects_of_type(\"Faucet\"):\n"
        "        if location_of(faucet) == here:\n"
        "            toggle_on(faucet)\n"
        "            return\n"
        "    raise ActionError(\"no faucet at \" + basin)\n"
    ),
}

CALLS: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    # (operator base-name prefix, skill, parameters passed in order)
    ("Pickup", "fetch", ("?o",)),
    ("PutReceptacleObject", "place_in", ("?outerO", "?r")),
    ("Put", "place_in", ("?o", "?r")),
    ("OpenObject", "open_at", ("?r",)),
    ("CloseObject", "close_at", ("?r",)),
    ("ToggleObject", "switch_on", ("?o",)),
    ("SliceObject", "slice_with_held_knife", ("?o",)),
    ("HeatObject", "heat_in_microwave", ("?o", "?r")),
    ("CoolObject", "cool_in_fridge", ("?o", "?r")),
    ("CleanObject", "clean_in_sink", ("?o", "?r")),
)


def _add(program: Program, name: str) -> None:
    if name != "go_to":
        _add(program, "go_to")
    if name not in program.skills:
        program.skills[name] = HELPERS[name]


def _call_for(base: str) -> tuple[str, tuple[str, ...]] | None:
    for prefix, skill, params in CALLS:
        if base.startswith(prefix):
            return skill, params
    return None


def program_from_plan(plan: Sequence[PlanStep], library: Library) -> Program:
    """The skill program for ``plan`` (steps of ``library``'s operators, named as in the reference
    ALFRED domain). Steps of unknown operators, or whose parameters the table does not name, are skipped."""
    program = Program()
    for base, b, followed in bound_steps(plan, library):
        if base.startswith("GotoLocation"):
            if followed:
                continue
            target = b.get("?lEnd") or b.get("?l")
            if target is not None:
                program.calls.append(Call("goto", [quote(target)]))
            continue
        found = _call_for(base)
        if found is None:
            continue
        skill, params = found
        if not all(p in b for p in params):
            continue
        _add(program, skill)
        program.calls.append(Call(skill, [quote(b[p]) for p in params]))
    return program


__all__ = ["CALLS", "HELPERS", "program_from_plan"]
