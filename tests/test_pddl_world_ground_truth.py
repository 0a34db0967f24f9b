"""Each built-in PDDL world is solvable as generated: bi-level planning with the ground-truth
operators (the world's own planner: lifted, injective parameters; the hidden goal as planning goal)
solves every generated problem, with direct execution (the learning setting)."""

from __future__ import annotations

import pytest

from ada.steps.bilevel import solve_task
from ada.core.domain import Domain
from ada.envs.registry import environment_for, family, load_tasks
from ada.envs.pddl import builtin_world, ground_truth_plans, pddl_oracle
from ada.envs.pddl.domains import BUILTIN_DOMAINS

WORLDS = tuple(BUILTIN_DOMAINS)


def _solve_all(world: str, seed: int) -> list[str]:
    env = environment_for(world)
    planner = env.planner()
    domain = Domain(env.vocabulary, env.ground_truth_library)
    failed = []
    for t in load_tasks(world, splits=None, seed=seed):
        r, _ = solve_task(t, domain, env.simulator(t), planner, budget=env.learning_budget)
        if not r.success:
            failed.append(f"{t.id}: {r.failure} {r.message}")
    return failed


@pytest.mark.parametrize("world", WORLDS)
def test_ground_truth_bilevel_solves_every_generated_problem(world):
    assert _solve_all(world, seed=0) == []


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("world", WORLDS)
def test_ground_truth_bilevel_solves_fresh_seeds(world, seed):
    assert _solve_all(world, seed=seed) == []


@pytest.mark.parametrize("world", WORLDS)
def test_registration_vocabulary_and_tasks(world):
    spec_env = environment_for(world)
    w = builtin_world(world)
    assert family(world) == "pddl" and family(f"pddl:{world}") == "pddl"
    assert spec_env.name == f"pddl:{world}"
    # the learner sees the vocabulary, starts from the given operators, never the others
    assert spec_env.initial_library.names() == BUILTIN_DOMAINS[world].given
    assert set(w.to_learn).isdisjoint(spec_env.initial_library.names())
    assert not hasattr(spec_env.vocabulary, "library")
    train = load_tasks(world)
    assert len(train) == len(BUILTIN_DOMAINS[world].train) and {t.split for t in train} == {"train"}
    test = load_tasks(world, splits=("test",))
    assert len(test) == len(BUILTIN_DOMAINS[world].test)
    # seeded: the same problems every time, other problems for another seed
    assert load_tasks(world) == train
    assert [t.problem for t in load_tasks(world, seed=1)] != [t.problem for t in train]
    # problems grow
    sizes = [len(t.problem.objects) for t in train]
    assert sizes == sorted(sizes) and sizes[0] < sizes[-1]
    for t in train:
        assert t.language and t.language.endswith(".") and dict(t.metadata)["world"] == world


def test_oracle_answers_from_ground_truth_plans():
    w = builtin_world("gripper")
    tasks = w.tasks()[:4]
    oracle = pddl_oracle(w, tasks)
    plans = ground_truth_plans(w, tasks)
    for t in tasks:
        assert oracle.goal_pddl(t.id) == t.problem.goal.to_pddl()
        assert oracle.plan_sketch(t.id) == tuple((s.action, s.args) for s in plans[t.id])
    assert set(oracle.operators) == set(w.ground_truth.names())
    assert "(:action pick" in oracle.operator_pddl("pick")


def test_environment_settings():
    env = environment_for("logistics")
    assert env.learning_budget == 1 and env.low_level_budget == 1000
    assert env.max_arity == 4 + 2  # drive-truck has 4 parameters
    assert "in-city" in env.static_predicates and "at" not in env.static_predicates
    assert env.state_spec.facts == ("in-city", "at", "in")
    assert "+distinct" in env.planner().name
    plain = environment_for("logistics", distinct_parameters=False, check_station=True, data_root=None)
    assert "+distinct" not in plain.planner().name
    with pytest.raises(TypeError):
        environment_for("logistics", no_such_option=1)
