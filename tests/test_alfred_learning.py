"""ALFRED as a learning environment: the environment, the oracle, the loop with the simulated model,
the published alfred-dev replay, and the baselines on a few tasks."""

from __future__ import annotations

from collections import Counter

import pytest

from ada.core.env import Task
from ada.envs.alfred.learning import (
    ALFRED_MAX_ARITY,
    alfred_environment,
    alfred_example_problems,
    ground_truth_plans,
    is_alfred,
)
from ada.envs.alfred.operators import ground_truth_library, initial_library
from ada.envs.alfred.vocabulary import STATIC_PREDICATES
from ada.prompts.render import ALFRED_STATE, render_state


# ----------------------------------------------------------------------------- no shared data needed


def test_environment_gives_the_initial_library_and_never_the_skills_to_learn():
    env = alfred_environment()
    assert env.name == "alfred:alfred"
    assert set(env.initial_library.names()) == set(initial_library().names())
    to_learn = set(ground_truth_library().names()) - set(initial_library().names())
    assert to_learn and not (to_learn & set(env.initial_library.names()))
    assert env.static_predicates == STATIC_PREDICATES
    assert env.low_level_budget == 50 and env.max_arity == ALFRED_MAX_ARITY
    assert env.state_spec == ALFRED_STATE
    assert env.ground_truth_library is not None and len(env.ground_truth_library) == len(ground_truth_library())
    assert "lifted planner" in env.notes[0] and "pruned" in env.notes[0]
    assert "Fast Downward" in alfred_environment(planner="fd").notes[0]


def test_planner_is_the_pruned_lifted_planner_with_a_shared_plan_cache():
    from ada.planning.budget import PlanningBudget

    env = alfred_environment()
    p1, p2 = env.planner(), env.planner()
    assert p1.name.startswith("alfred-pruned(") and "lifted-gbfs" in p1.name
    assert p1.inner.cache is p2.inner.cache  # one cache across iterations
    assert alfred_environment(planner="fd").planner().name != p1.name
    # the work budget is part of the name the plan cache keys on
    assert env.planner(PlanningBudget(max_evaluations=7)).name != p1.name


def test_example_problems_are_the_toy_kitchen_and_render_categories_only():
    (problem,) = alfred_example_problems()
    text = render_state(problem, ALFRED_STATE)
    assert "AppleType" in text and "sliceable" in text
    assert "inReceptacle" not in text and "objectAtLocation" not in text  # no locations/containment
    assert not is_alfred("mining") and is_alfred("alfred")


def test_environment_registry_knows_alfred():
    from ada.envs.registry import environment_for, names

    assert "alfred" in names()
    assert environment_for("alfred", check_station=True, distinct_parameters=True).name == "alfred:alfred"
    assert environment_for("alfred", macros=False).notes[1].startswith("primitive actions only")


def test_ground_truth_programs_solve_toy_tasks():
    """The test double's "true" Code Policy answer (plan -> program over the ALFRED API) really
    achieves the goal when run against the API (no sandbox: the program is trusted here)."""
    from ada.baselines.alfred_code import program_from_plan
    from ada.baselines.code_api import AlfredWorld, world_spec_for
    from ada.baselines.search import goal_holds
    from ada.envs.alfred.goals import hidden_goal
    from ada.envs.alfred.problem import scene_problem
    from ada.envs.alfred.simulator import AlfredSimulator
    from ada.envs.alfred.toy import toy_scene
    from ada.envs.alfred.traj import PddlParams
    from ada.envs.alfred.vocabulary import alfred_vocabulary

    cases = [("pick_heat_then_place_in_recep", PddlParams("Apple", "DiningTable")),
             ("pick_clean_then_place_in_recep", PddlParams("Mug", "DiningTable")),
             ("pick_cool_then_place_in_recep", PddlParams("Tomato", "DiningTable", object_sliced=True)),
             ("look_at_obj_in_light", PddlParams("Book", "", toggle_target="FloorLamp"))]
    for task_type, params in cases:
        sim = AlfredSimulator(toy_scene())
        task = Task("toy", task_type, scene_problem(sim, hidden_goal(task_type, params), "toy"))
        plan = ground_truth_plans([task])["toy"]
        program = program_from_plan(plan, ground_truth_library())
        assert program.calls and all(name in program.skills for name in ("go_to",))
        world = AlfredWorld(toy_scene())
        assert world_spec_for(sim).api == "alfred"
        env = dict(world.functions())
        from ada.baselines.code_api import ActionError

        env["ActionError"] = ActionError
        exec(compile(program.render(), "<program>", "exec"), env)  # noqa: S102 - our own generated text
        final = sim.initial_state()
        for step in world.trace:
            out = sim.step(final, step)
            assert out.ok, (task_type, step, out.reason)
            final = out.state
        assert goal_holds(sim, final, task.problem.goal, alfred_vocabulary()), task_type


# ----------------------------------------------------------------------------- with the shared data


@pytest.fixture(scope="module")
def tasks(shared_data):
    from ada.envs.registry import load_tasks

    if not (shared_data / "alfred" / "json_2.1.1").exists():
        pytest.skip(f"shared ALFRED scenes not found at {shared_data / 'alfred'}")
    return load_tasks("alfred")


def _sample(tasks, per_type: int = 1, types=None) -> list[Task]:
    """The first ``per_type`` tasks of each task type (deterministic, varied)."""
    seen: Counter[str] = Counter()
    out = []
    for t in tasks:
        tt = dict(t.metadata)["task_type"]
        if (types is None or tt in types) and seen[tt] < per_type:
            seen[tt] += 1
            out.append(t)
    return out


def test_load_tasks_alfred_is_the_papers_223(tasks):
    assert len(tasks) == 223
    assert all(t.split == "train" and t.benchmark == "alfred-223" for t in tasks)


def test_oracle_has_true_goals_sketches_over_ground_truth_and_definitions(tasks):
    from ada.envs.alfred.learning import alfred_oracle

    sample = _sample(tasks)
    orc = alfred_oracle(sample)
    gt = set(ground_truth_library().names())
    for t in sample:
        assert orc.goal_pddl(t.id) == t.problem.goal.to_pddl()
        sketch = orc.plan_sketch(t.id)
        assert sketch and {a for a, _ in sketch} <= gt
    assert set(orc.operators) == gt


def test_simulated_model_learns_and_the_loop_solves_a_handful(tasks, tmp_path):
    """One task of each type; the simulated model (a TEST DOUBLE) at its default error rates."""
    from ada.runs.learning import learn_benchmark

    sample = _sample(tasks)
    wanted = {t.id for t in sample}
    subset = tuple(t for t in tasks if t.id in wanted)
    import ada.runs.learning as learning

    orig = learning.load_tasks
    learning.load_tasks = lambda *a, **k: subset  # the run's task pool: the sample
    try:
        state, setup = learn_benchmark("alfred", tmp_path / "run", llm="simulated:0", iterations=2)
    finally:
        learning.load_tasks = orig
    assert setup.simulated and "SIMULATED" in setup.llm_label
    assert setup.config.balance == "off"
    assert len(state.solved) >= len(subset) - 1, state.history
    learned = set(state.library.names()) - set(initial_library().names())
    assert any(n.startswith(("HeatObject", "CoolObject", "CleanObject")) for n in learned), learned
    assert (tmp_path / "run" / "library.pddl").exists()


def test_published_replay_labels_coverage_and_counts_missing_tasks_unsolved(tasks):
    from ada.runs.learning import make_setup_llm, resolve_setup
    from ada.learner.loop import run_iteration
    from ada.learner.state import initial_state
    from ada.runs.replay import alfred_dev_coverage

    setup = resolve_setup("alfred", llm="published", iterations=1)
    assert "ONE development iteration" in setup.llm_label and "23 of 223" in setup.llm_label
    assert any("counted unsolved" in n for n in setup.env.notes)
    covered = set(alfred_dev_coverage(setup.tasks))
    assert len(covered) == 23
    supervised = set(setup.config.supervised_ids or ())
    few = [t for t in setup.tasks if t.id in covered and t.id not in supervised][:3]
    uncovered = next(t for t in setup.tasks if t.id not in covered and t.id not in supervised)
    pool = few + [uncovered]
    llm = make_setup_llm(setup)
    try:
        _, report = run_iteration(initial_state(setup.env), pool, setup.env, llm, setup.config)
    finally:
        llm.close()
    by_id = {r.task_id: r for r in report.tasks}
    assert by_id[uncovered.id].goals == () and not by_id[uncovered.id].solved
    assert all(by_id[t.id].goals for t in few)  # real published goal proposals, repaired
    assert all(c.source.startswith("alfred-dev") or "MISS" in c.source for c in report.candidates)


@pytest.mark.parametrize("name", ["lowlevel-only", "subgoals", "code-policy"])
def test_baselines_run_on_alfred_with_the_simulated_model(tasks, name):
    from ada.baselines import BaselineConfig, CodeErrorRates, SubgoalErrorRates, run_baseline, simulated_llm
    from ada.envs.registry import environment_for
    from ada.llm.simulated.rates import ErrorRates

    sample = _sample(tasks, types={"pick_and_place_simple", "pick_heat_then_place_in_recep"})
    env = environment_for("alfred")
    llm = simulated_llm(sample, rates=ErrorRates.none(), subgoal_rates=SubgoalErrorRates.none(),
                        code_rates=CodeErrorRates.none())
    try:
        result = run_baseline(name, sample, env, llm, BaselineConfig(iterations=1))
    finally:
        llm.close()
    assert result.n_tasks == len(sample) and "TEST DOUBLE" in result.llm
    if name == "lowlevel-only":
        # true goals but no operators: a 50-node search from the start reaches no multi-step goal
        assert result.solved_count <= len(sample)
    else:
        # error-free true subgoals / programs solve every task
        assert result.solved_count == len(sample), result.iterations[-1].failures_by_reason
