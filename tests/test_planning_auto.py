"""The ``auto`` planner: a grounding estimate decides between Fast Downward and the lifted planner."""

from __future__ import annotations

import json
import random

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ada.core.domain import Domain
from ada.pddl import parse_domain, parse_problem
from ada.planning import FastDownwardPlanner, PlanStatus, make_planner, validate_plan
from ada.planning.auto import DEFAULT_MAX_GROUND_ACTIONS, AutoPlanner, estimate_ground_actions
from ada.planning.lifted import LiftedPlanner
from ada.planning.validate import apply_step, typed_objects

from test_planning_lifted import COUNTER, counter_problem, ground_steps, random_task


def test_explicit_choices_are_kept_and_auto_is_registered():
    assert isinstance(make_planner("fd"), FastDownwardPlanner)
    assert isinstance(make_planner("lifted"), LiftedPlanner)
    auto = make_planner("auto")
    assert isinstance(auto, AutoPlanner) and auto.name.startswith("auto[")
    assert auto.max_ground_actions == DEFAULT_MAX_GROUND_ACTIONS


def test_threshold_decides_and_the_answer_names_its_planner():
    d = parse_domain(COUNTER)
    p = counter_problem(3, 2, "(and (holding s1 x2))")
    n = estimate_ground_actions(d, p)
    assert n > 0
    r = AutoPlanner(max_ground_actions=n - 1).plan(d, p, 60)  # estimate above the threshold: lifted
    assert r.solved and r.planner.startswith("auto>lifted-gbfs") and "auto chose lifted" in r.message
    assert validate_plan(d, p, r.plan).valid
    assert AutoPlanner(max_ground_actions=n).choose(d, p)[0] == "fd"


def _reachable_applicable_steps(domain, problem, max_states=3000):
    """Ground steps applicable in some reachable state (brute force), or None if too many states."""
    objs = typed_objects(domain, problem)
    steps = ground_steps(domain, problem)
    start = frozenset(problem.init)
    seen, frontier, used = {start}, [start], set()
    while frontier:
        s = frontier.pop()
        for st_ in steps:
            nxt, _ = apply_step(domain, objs, s, st_)
            if nxt is None:
                continue
            used.add(st_)
            if nxt not in seen:
                if len(seen) > max_states:
                    return None
                seen.add(nxt)
                frontier.append(nxt)
    return used


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_estimate_bounds_the_reachable_ground_actions(seed):
    # every ground action applicable in a reachable state is counted (the estimate over-approximates)
    domain, problem = random_task(random.Random(seed))
    used = _reachable_applicable_steps(domain, problem)
    if used is None:
        return
    assert estimate_ground_actions(domain, problem) >= len(used)


REFERENCE_CRAFTING = "crafting_world_v20230829_crafting_only"


def test_reference_crafting_task_goes_to_the_lifted_planner(shared_data, reference_domain_text):
    domain = parse_domain(reference_domain_text)
    rec = json.loads((shared_data / "ada-reference/data/dataset" / REFERENCE_CRAFTING / "dataset.json")
                     .read_text())["train"][0]
    problem = parse_problem(rec["problem_pddl"])
    assert estimate_ground_actions(domain, problem) > 100 * DEFAULT_MAX_GROUND_ACTIONS  # FD grounds ~450k
    r = make_planner("auto").plan(domain, problem, 120)
    assert r.status is PlanStatus.SOLVED, r.message
    assert r.planner.startswith("auto>lifted-gbfs")
    assert validate_plan(domain, problem, r.plan).valid


def test_alfred_task_goes_to_fast_downward(shared_data):
    from ada.envs.registry import environment_for, load_tasks

    env = environment_for("alfred")
    domain = Domain(env.vocabulary, env.ground_truth_library)
    task = load_tasks("alfred", data_root=shared_data)[1]
    assert estimate_ground_actions(domain, task.problem) <= DEFAULT_MAX_GROUND_ACTIONS
    r = make_planner("auto").plan(domain, task.problem, 120)
    assert r.status is PlanStatus.SOLVED, r.message
    assert r.planner == "auto>fast-downward:lama-first" and "reachable ground actions" in r.message
    assert validate_plan(domain, task.problem, r.plan).valid


def test_input_outside_the_lifted_language_is_left_to_fast_downward():
    # no estimate without the lifted planner's normal form: auto leaves the task to Fast Downward
    from ada.core.domain import Operator
    from ada.core.formula import And, Atom, Literal, Param

    d = parse_domain(COUNTER)
    bad = Operator("bad", (Param("?s", "slot"),), And(()), (Literal(Atom("free", ("?nope",)), True),))
    d2 = d.with_library(d.library.with_operators([bad]))
    which, why = AutoPlanner().choose(d2, counter_problem(1, 1, "(and (free s0))"))
    assert which == "fd" and "no grounding estimate" in why
