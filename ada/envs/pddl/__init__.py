"""PDDL worlds: any classic planning domain as an Ada learning environment.

A ground-truth domain file (its actions are the primitive actions), a set of problems (files, or a
seeded generator) and the names of the operators the learner is given become a benchmark: the
vocabulary (types, constants, predicates — never the ground-truth actions), the simulator
(``simulator``), the prompts' state rendering, the goal in language (``verbalise``) and the
simulated model's oracle (``oracle``). Three classic domains are built in (``domains``:
``blocksworld``, ``gripper``, ``logistics``); a user's files are registered with
:func:`world_from_files`::

    from ada.envs.pddl import world_from_files
    from ada.runs.learning import learn_benchmark

    spec = world_from_files("domain.pddl", "problems/", given=["pick-up", "put-down"])
    state, setup = learn_benchmark(spec.name, "runs/mine", llm="simulated:0")   # the TEST DOUBLE

Modules: ``fragment`` (the supported PDDL fragment, ``UnsupportedPDDL`` with construct and line),
``simulator``, ``verbalise``, ``world`` (``PDDLWorld`` -> ``LearningEnvironment``), ``oracle``,
``domains`` (the built-in domains and generators), ``learning`` (registration).
"""

from ada.envs.pddl.fragment import read_domain, read_problem
from ada.envs.pddl.learning import (
    builtin_world,
    export_world,
    known_worlds,
    load_world_card,
    pddl_world,
    register_from_card,
    register_pddl_world,
    world_card,
    world_from_files,
)
from ada.envs.pddl.oracle import ground_truth_plans, pddl_oracle
from ada.envs.pddl.simulator import PDDLSimulator
from ada.envs.pddl.verbalise import Language, Verbaliser, load_language, verbalise
from ada.envs.pddl.world import PDDLWorld, WorldProblem

__all__ = [
    "Language", "PDDLSimulator", "PDDLWorld", "Verbaliser", "WorldProblem", "builtin_world", "export_world",
    "ground_truth_plans", "known_worlds", "load_language", "load_world_card", "pddl_oracle", "pddl_world",
    "read_domain", "read_problem", "register_from_card", "register_pddl_world", "verbalise", "world_card",
    "world_from_files",
]
