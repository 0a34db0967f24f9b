"""The three baselines on a PDDL world, with the baselines' simulated responder (a TEST DOUBLE), and
the generic program API of the Code Policy baseline (``ada.baselines.pddl_code``)."""

from __future__ import annotations

import pickle

import pytest

from ada.baselines.code_api import WORLDS, ActionError, api_doc, make_world, world_spec_for
from ada.baselines.config import BaselineConfig
from ada.baselines.pddl_code import function_names, program_from_plan, python_name
from ada.baselines.run import run_baseline
from ada.baselines.simulated import make_baseline_llm, pddl_baseline_oracle
from ada.baselines.code_api import WorldSpec
from ada.core.problem import PlanStep
from ada.envs.registry import environment_for, load_tasks
from ada.envs.pddl import builtin_world, ground_truth_plans


@pytest.mark.parametrize("name", ["lowlevel-only", "subgoals", "code-policy"])
def test_each_baseline_runs_on_a_pddl_world(name):
    tasks = load_tasks("logistics")[:3]
    env = environment_for("logistics")
    llm = make_baseline_llm("simulated:0", tasks)
    try:
        result = run_baseline(name, tasks, env, llm, BaselineConfig(iterations=1))
    finally:
        llm.close()
    assert llm.simulated and result.n_tasks == 3
    assert result.solved_count >= 1  # the test double answers from the ground truth


def test_api_one_function_per_primitive_action_and_no_operator_semantics():
    world = builtin_world("logistics")
    sim = world.simulator(world.tasks()[0].problem)
    spec = world_spec_for(sim)
    assert spec.api.startswith("pddl:logistics@") and spec.api in WORLDS
    doc = api_doc(spec.api)
    for fn in ("load_truck", "unload_truck", "load_airplane", "unload_airplane", "drive_truck", "fly_airplane"):
        assert f"def {fn}(" in doc
    assert "def drive_truck(truck, from_, to, city):" in doc  # ?from is a keyword in Python
    assert "in-city" not in doc.split("def drive_truck")[1].split("def ")[0]  # no precondition is shown
    for q in ("objects", "objects_of_type", "facts", "facts_about", "holds", "type_of"):
        assert f"def {q}(" in doc


def test_child_rebuilds_the_world_from_the_spec_alone():
    world = builtin_world("blocksworld")
    problem = world.tasks()[3].problem
    spec = world_spec_for(world.simulator(problem))
    # in the sandbox's child the class is not registered: it is built from the pickled domain
    fresh = WorldSpec("pddl:" + spec.api.split(":", 1)[1] + "-unregistered", pickle.loads(pickle.dumps(spec.payload)))
    w = make_world(fresh, max_actions=10)
    plan = ground_truth_plans(world, world.tasks()[3:4])[world.tasks()[3].id]
    names = function_names(world.domain)
    for step in plan:
        w.functions()[names[step.action]](*step.args)
    assert w.trace == list(plan)
    goal_atom = problem.goal.args[0]
    assert w.holds(goal_atom.predicate, *goal_atom.args)
    with pytest.raises(ActionError):
        w.functions()["stack"]("b1", "b1")
    with pytest.raises(ActionError, match="missing argument"):
        w.functions()["stack"]("b1")
    assert w.functions()["objects_of_type"]("block") == [o.name for o in problem.objects]


def test_true_programs_call_the_primitive_actions():
    tasks = load_tasks("gripper")[:2]
    oracle = pddl_baseline_oracle(tasks)
    assert oracle.code_api == "pddl" and oracle.movement == ("move",)
    plan = oracle.plan(tasks[1].id)
    program = program_from_plan(plan, oracle.library)
    assert [c.function for c in program.calls] == [python_name(s.action) for s in plan]
    assert program.calls[0].args == [repr(a) for a in plan[0].args]
    assert not program.skills
    # a candidate's name maps to its base operator's function
    pick = next(s for s in plan if s.action == "pick")
    renamed = program_from_plan((PlanStep("pick_0", pick.args),),
                                oracle.library.with_operators([oracle.library.get("pick").renamed("pick_0")]))
    assert [c.function for c in renamed.calls] == ["pick"]
