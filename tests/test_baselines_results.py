"""The round helpers shared by the three baselines (``ada.baselines.results``)."""

from __future__ import annotations

from ada.baselines.config import BaselineConfig
from ada.baselines.results import (
    BaselineIteration, Skill, SolvedRecord, baseline_result, failure_counts, iteration_record, pending_tasks, summary,
)
from ada.core import PlanStep
from ada.envs.minecraft import generate_benchmark
from ada.llm.accounting import UsageSummary
from ada.learner.state import Attempt, TaskRecord

TASKS = generate_benchmark("mining", seed=3)[:5]


class _LLM:
    def describe(self) -> str:
        return "fake llm"


def _attempt(failure: str) -> Attempt:
    return Attempt("(g)", not failure, failure, "", (), None, 0)


def test_pending_tasks_keeps_the_task_order_and_leaves_out_solved_ones():
    solved = [SolvedRecord(TASKS[3].id, 0, "x", ()), SolvedRecord(TASKS[0].id, 1, "y", ())]
    done, todo = pending_tasks(TASKS, solved)
    assert done == {TASKS[0].id, TASKS[3].id}
    assert todo == [TASKS[1], TASKS[2], TASKS[4]]
    assert pending_tasks(TASKS, []) == (set(), list(TASKS))


def test_iteration_record_counts_the_last_failure_of_unsolved_tasks():
    records = [
        TaskRecord("a", 0, False, (), (), (), (_attempt("subgoal-failed"), _attempt("hidden-goal-not-reached"))),
        TaskRecord("b", 0, False, (), (), (), ()),
        TaskRecord("c", 0, True, (), (), (), (_attempt(""),)),
        TaskRecord("d", 0, False, (), (), (), (_attempt("subgoal-failed"),)),
    ]
    u = UsageSummary(0, 0, 0, 0, 0.0, False, True, (), ())
    s = summary(0, 4, 0, 1, u, u, n_candidates=3)
    it = iteration_record(s, records)
    assert it == BaselineIteration(s, tuple(records), failure_counts(records))
    assert dict(it.failures_by_reason) == {"hidden-goal-not-reached": 1, "no-candidate": 1, "subgoal-failed": 1}


def test_baseline_result_records_the_sorted_config_and_the_llm():
    config = BaselineConfig(iterations=3)
    solved = [SolvedRecord(TASKS[1].id, 0, "out", (PlanStep("move-to", ("t1", "t2")),))]
    skill = Skill("go_to", "def go_to(o): ...", 0, TASKS[1].id)
    r = baseline_result("name", TASKS, [], solved, config, _LLM(), [skill])
    assert (r.name, r.n_tasks, r.iterations, r.solved, r.skills, r.llm) == ("name", 5, (), tuple(solved), (skill,), "fake llm")
    assert r.config == tuple(sorted(config.to_dict().items())) and dict(r.config)["iterations"] == 3
    assert [k for k, _ in r.config] == sorted(k for k, _ in r.config)
    assert baseline_result("name", (), (), (), config, _LLM()).skills == ()
