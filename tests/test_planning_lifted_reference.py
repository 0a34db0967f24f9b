"""The lifted planner on the reference Mini Minecraft tasks with the full ground-truth library.

Default run: a sample of each dataset; ``-m slow``: every task. Skipped when the shared data is absent.
"""

from __future__ import annotations

import json

import pytest

from ada.pddl import parse_domain, parse_problem
from ada.planning.base import PlanStatus
from ada.planning.lifted import LiftedPlanner
from ada.planning.validate import validate_plan

DATASETS = {
    "mining": "crafting_world_v20230204_mining_only",
    "crafting": "crafting_world_v20230829_crafting_only",
    "crafting-exists": "crafting_world_v20230829_crafting_only_exists",
    "compositional": "crafting_world_v20230913_mixed",
}
SAMPLE = {"mining": (0, 57), "crafting": (0, 41), "crafting-exists": (3, 77), "compositional": (2, 64)}


@pytest.fixture(scope="module")
def reference_domain(reference_domain_text):
    return parse_domain(reference_domain_text)


def records(shared_data, bench):
    path = shared_data / "ada-reference/data/dataset" / DATASETS[bench] / "dataset.json"
    data = json.loads(path.read_text())
    return data["train"] + data["valid"]


def solve_and_validate(domain, record, timeout=60.0):
    problem = parse_problem(record["problem_pddl"])
    res = LiftedPlanner().plan(domain, problem, timeout=timeout)
    assert res.status is PlanStatus.SOLVED, (record["problem_id"], res.status, res.message)
    report = validate_plan(domain, problem, res.plan)
    assert report.valid, (record["problem_id"], report.reason, res.plan.to_pddl())
    return res


@pytest.mark.parametrize("bench", sorted(DATASETS))
def test_sample_of_reference_tasks(shared_data, reference_domain, bench):
    recs = records(shared_data, bench)
    for i in SAMPLE[bench]:
        res = solve_and_validate(reference_domain, recs[i])
        assert {p for p, _ in res.timings} >= {"prune", "ground", "search"}


@pytest.mark.slow
@pytest.mark.parametrize("bench", sorted(DATASETS))
def test_every_reference_task(shared_data, reference_domain, bench):
    for rec in records(shared_data, bench):
        solve_and_validate(reference_domain, rec)


def test_published_learned_library_plans_validate(shared_data):
    # an LLM-written library (the authors' merged Mining + Crafting run): other names, other shapes
    text = (shared_data / "ada-reference/generated/_cw_final_generated.pddl").read_text()
    domain = parse_domain(text) if "(define" in text else None
    if domain is None:
        pytest.skip("learned library is not a full domain file")
    recs = records(shared_data, "mining")[:3] + records(shared_data, "crafting")[:3]
    for rec in recs:
        problem = parse_problem(rec["problem_pddl"])
        res = LiftedPlanner().plan(domain, problem, timeout=60)
        assert res.status in (PlanStatus.SOLVED, PlanStatus.UNSOLVABLE), res
        if res.solved:
            assert validate_plan(domain, problem, res.plan).valid
