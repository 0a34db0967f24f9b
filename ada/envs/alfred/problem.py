"""PDDL problems for ALFRED scenes: every object Φ can mention, Φ(initial state) and a goal."""

from __future__ import annotations

import re

from ada.core.formula import Formula, Param
from ada.core.problem import Problem
from ada.envs.alfred.simulator import AlfredSimulator
from ada.envs.alfred.vocabulary import AGENT, DOMAIN_NAME, alfred_vocabulary


def problem_name(trial_id: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]", "_", trial_id) or "alfred_problem"


def scene_objects(sim: AlfredSimulator) -> tuple[Param, ...]:
    """Every name Φ can mention in any state of the scene (slice pieces included), plus the type
    constants the scene uses that the vocabulary does not declare (e.g. ``TVStandType``)."""
    declared = {c.name for c in alfred_vocabulary().constants}
    out = [Param(AGENT, "agent")]
    out += [Param(l, "location") for l in sim.locations]
    out += [Param(r, "receptacle") for r in sim.rec_names]
    out += [Param(o, "object") for o in sim.obj_names]
    out += [Param(c, t) for c, t in sim.scene.type_constants() if c not in declared]
    return tuple(out)


def scene_problem(sim: AlfredSimulator, goal: Formula, name: str = "") -> Problem:
    init = sim.abstract(sim.initial_state())
    return Problem(problem_name(name or sim.scene.trial), DOMAIN_NAME, scene_objects(sim), init, goal)

