"""Semantic checks on benchmark tasks (generated Mini Minecraft tasks: no shared data needed)."""

from __future__ import annotations

import pytest

from ada.audit import audit_library
from ada.audit.predictive import SemanticAudit, semantic_audit_for
from ada.audit.truth import ground_truth
from ada.core import And, Operator, conjuncts
from ada.envs.minecraft import generate_benchmark
from ada.envs.minecraft import ground_truth as mc_ground_truth

TRUTH = ground_truth("mining")


@pytest.fixture(scope="module")
def wood_tasks():
    gt = mc_ground_truth(True)
    tasks = [t for t in generate_benchmark("mining", seed=0) if "mine-wood" in gt.skill_names(t)]
    return tasks[:3]


def _check(library, tasks):
    audit = audit_library(library, TRUTH)
    return semantic_audit_for(audit, library, TRUTH, tasks, timeout=60)


def test_ground_truth_admits_its_own_plans(wood_tasks):
    sem = _check(TRUTH.library, wood_tasks)
    assert sem.n == 3 and sem.with_truth_plan == sem.admitted == 3
    assert sem.with_learned_plan == sem.valid == 3 and sem.same_solvable and not sem.unknown
    assert SemanticAudit.from_json(sem.to_json()) == sem


def test_a_wrong_tool_breaks_the_plans_that_need_it(wood_tasks):
    w = TRUTH.library.get("mine-wood")
    pre = And(tuple(c.substitute({}) if "Axe" not in c.to_pddl() else type(c)(c.predicate, ("?tool", "Key"))
                    for c in conjuncts(w.precondition)))
    wrong = Operator("mine-wood_0", w.parameters, pre, w.effects)
    library = TRUTH.library.without(["mine-wood"]).with_operators([wrong])
    sem = _check(library, wood_tasks)
    assert sem.admitted == 0 and sem.with_truth_plan == 3
    for t in sem.tasks:
        assert t.truth_plan_admitted is False and "mine-wood_0" in t.rejected_reason
        assert "(object-of-type" in t.rejected_reason and "Key" in t.rejected_reason
    # no key on the map: the learned library solves none of them, the ground truth all
    assert set(sem.only_truth) == {t.id for t in wood_tasks} and not sem.same_solvable


def test_a_missing_operator_is_named(wood_tasks):
    library = TRUTH.library.without(["mine-wood"])
    sem = _check(library, wood_tasks[:1])
    (t,) = sem.tasks
    assert t.truth_plan_admitted is False and "no learned operator stands for mine-wood" in t.rejected_reason


def test_a_too_permissive_operator_gives_plans_invalid_under_the_truth(wood_tasks):
    w = TRUTH.library.get("mine-wood")
    pre = And(tuple(c for c in conjuncts(w.precondition) if "Axe" not in c.to_pddl() and "inventory-holding" not in c.to_pddl()))
    params = tuple(p for p in w.parameters if p.name not in ("?tool", "?toolinv"))
    loose = Operator("mine-wood_0", params, pre, w.effects)  # wood without an axe
    library = TRUTH.library.without(["mine-wood"]).with_operators([loose])
    sem = _check(library, wood_tasks)
    assert sem.admitted == 3  # every true step is still allowed
    assert sem.with_learned_plan == 3 and sem.valid < 3
    bad = [t for t in sem.tasks if t.learned_valid is False]
    assert all("mine-wood" in t.learned_reason for t in bad)
