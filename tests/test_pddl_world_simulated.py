"""The simulated model (a TEST DOUBLE) answering from a PDDL world's oracle: which of its error modes
apply there. Nothing in it is specific to Mini Minecraft or ALFRED; the modes that swap a type
constant for a sibling find nothing to change in a world without constants."""

from __future__ import annotations

import pytest

from ada.envs.pddl import builtin_world, pddl_oracle
from ada.llm.simulated.model import SimulatedBackend
from ada.llm.simulated.rates import ErrorRates
from ada.llm.types import RequestTag
from ada.prompts import parse_decomposition, parse_goal_completion, parse_operator_completions


def _backend(world: str, mode: str | None):
    w = builtin_world(world)
    tasks = w.tasks()[5:8]
    rates = ErrorRates.none() if mode is None else ErrorRates(**{m: float(m == mode) for m in ErrorRates.none().as_dict()})
    return w, tasks, SimulatedBackend(pddl_oracle(w, tasks), seed=0, rates=rates)


def test_error_free_answers_are_the_ground_truth():
    w, tasks, b = _backend("logistics", None)
    t = tasks[0]
    goal = parse_goal_completion(b.answer(RequestTag("goal", t.id, 0), 0).text).goals[0]
    assert goal == t.problem.goal
    sketch = parse_decomposition(b.answer(RequestTag("decompose", t.id, 0), 0).text)
    assert len(sketch.steps) > 0 and set(sketch.action_names()) <= set(w.ground_truth.names())
    for name in w.to_learn:
        op = parse_operator_completions([b.answer(RequestTag("operator", name, 0), 0).text], name).definitions[0]
        assert op.renamed(name) == w.ground_truth.get(name)


@pytest.mark.parametrize("world,mode,kind,applies", [
    ("blocksworld", "missing_precondition", "operator", True),
    ("blocksworld", "invented_predicate", "operator", True),
    ("blocksworld", "wrong_arg_types", "operator", False),   # one type only: nothing to retype
    ("logistics", "wrong_arg_types", "operator", True),
    ("logistics", "wrong_tool_or_station", "operator", False),  # no type constants
    ("logistics", "ambiguous_goal_object", "goal", False),      # no type constants
    ("logistics", "wrong_arg_types", "goal", True),
    ("gripper", "missing_precondition", "decompose", True),
])
def test_which_error_modes_apply(world, mode, kind, applies):
    w, tasks, b = _backend(world, mode)
    key = w.to_learn[0] if kind == "operator" else tasks[-1].id
    applied = {m for k in range(3) for m in b.answer(RequestTag(kind, key, 0), k).errors}
    assert (mode in applied) == applies
