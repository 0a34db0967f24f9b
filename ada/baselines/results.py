"""Result records of the baselines — Ada's own record types, plus a thin wrapper.

Per task and round an ``ada.learner.loop.TaskRecord`` (``solved``, ``goals`` = the candidate outputs tried —
goals, subgoal sequences or programs —, ``goal_rejections`` = why outputs were dropped before
running, ``attempts`` = one ``ada.learner.loop.Attempt`` per candidate run: ``goal`` the candidate,
``success``, ``failure`` the failure kind, ``message``, ``plan`` the primitive actions executed,
``failed_step``, ``nodes_expanded``); per round an ``ada.learner.loop.IterationSummary`` (fields that do not
apply are empty: e.g. ``names_proposed``/``accepted`` are the skills proposed/kept by Code Policy
Prediction and empty for the other two; ``library_size`` is the skill library's size).

And the scaffold the three baselines' rounds share: ``pending_tasks`` (a round's tasks),
``answered`` (their LLM answers, in task order: one ``LLM.answer_all`` batch when the requests are
independent of one another, else one task at a time), ``iteration_record``, ``baseline_result``.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import asdict, dataclass, replace
from typing import Any, Callable, Iterable, Iterator, Sequence

from ada.core.env import Task
from ada.core.problem import PlanStep
from ada.core.work import total_work
from ada.llm import LLM, ChatRequest, ChatResponse
from ada.learner.state import IterationSummary, TaskRecord


@dataclass(frozen=True, slots=True)
class SolvedRecord:
    """A task a baseline solved: when, with which candidate output, by which primitive actions."""

    task_id: str
    iteration: int
    output: str
    actions: tuple[PlanStep, ...]


@dataclass(frozen=True, slots=True)
class Skill:
    """A Code Policy skill in the library: name, source, the round and task that verified it."""

    name: str
    source: str
    iteration: int
    task_id: str
    doc: str = ""


@dataclass(frozen=True, slots=True)
class BaselineIteration:
    summary: IterationSummary
    tasks: tuple[TaskRecord, ...]
    failures_by_reason: tuple[tuple[str, int], ...] = ()
    """Over the tasks still unsolved after this round: the failure of their last attempt."""


@dataclass(frozen=True, slots=True)
class BaselineResult:
    name: str
    n_tasks: int
    iterations: tuple[BaselineIteration, ...]
    solved: tuple[SolvedRecord, ...]
    skills: tuple[Skill, ...] = ()
    config: tuple[tuple[str, object], ...] = ()
    llm: str = ""

    @property
    def solved_ids(self) -> frozenset[str]:
        return frozenset(s.task_id for s in self.solved)

    @property
    def solved_count(self) -> int:
        return len(self.solved)

    def solved_after(self, iteration: int) -> int:
        """Tasks solved in rounds ``0..iteration``."""
        return sum(1 for s in self.solved if s.iteration <= iteration)

    def records(self, task_id: str) -> tuple[TaskRecord, ...]:
        return tuple(r for it in self.iterations for r in it.tasks if r.task_id == task_id)

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "n_tasks": self.n_tasks,
            "llm": self.llm,
            "config": dict(self.config),
            "solved": [{"task_id": s.task_id, "iteration": s.iteration, "output": s.output,
                        "actions": [a.to_pddl() for a in s.actions]} for s in self.solved],
            "skills": [asdict(s) for s in self.skills],
            "iterations": [
                {"summary": asdict(it.summary), "failures_by_reason": dict(it.failures_by_reason),
                 "tasks": [asdict(r) for r in it.tasks]}
                for it in self.iterations
            ],
        }


def failure_counts(records: Iterable[TaskRecord]) -> tuple[tuple[str, int], ...]:
    c: Counter[str] = Counter()
    for r in records:
        if r.solved:
            continue
        c[r.attempts[-1].failure if r.attempts else "no-candidate"] += 1
    return tuple(sorted(c.items()))


def pending_tasks(tasks: Sequence[Task], solved: Iterable[SolvedRecord]) -> tuple[set[str], list[Task]]:
    """At the start of a round: the ids solved so far and the tasks still to do (in ``tasks``' order)."""
    done = {s.task_id for s in solved}
    return done, [t for t in tasks if t.id not in done]


def answered(llm: LLM, tasks: Sequence[Task], request_for: Callable[[Task], ChatRequest | None], *,
             batch: bool) -> Iterator[tuple[Task, ChatResponse | None]]:
    """Each task with the answer to its request (None: ``request_for`` asked nothing), in task order.

    ``batch=True``: every task's request is built first and all are asked in ONE
    ``LLM.answer_all`` (up to ``--llm-concurrency`` backend calls in flight, committed in request
    order) — only for requests that depend on nothing the loop body does with the earlier tasks.
    ``batch=False``: a task's request is built only once the loop body is done with the task before
    (this is a generator: ``for t, answer in answered(...)`` resumes it after each body), so it may
    depend on what that task changed; it is asked alone (its ``n`` samples are still one batch).
    Both give the same requests — hence the same answers and run files — whenever ``batch=True`` is
    allowed."""
    if batch:
        asked = [(t, request_for(t)) for t in tasks]
        responses = iter(llm.answer_all([r for _, r in asked if r is not None]))
        for t, r in asked:
            yield t, (None if r is None else next(responses))
        return
    for t in tasks:
        r = request_for(t)
        yield t, (None if r is None else llm.answer_all([r])[0])


def iteration_record(summary: IterationSummary, records: Sequence[TaskRecord]) -> BaselineIteration:
    """One finished round: its summary (with the tasks that hit a wall-clock safety net and the work
    spent), its task records and their failure counts."""
    summary = replace(summary, non_reproducible=tuple(r.task_id for r in records if r.non_reproducible),
                      work=total_work(r.work for r in records))
    return BaselineIteration(summary, tuple(records), failure_counts(records))


def baseline_result(name: str, tasks: Sequence[Task], iterations: Sequence[BaselineIteration],
                    solved: Sequence[SolvedRecord], config: Any, llm: Any,
                    skills: Sequence[Skill] = ()) -> BaselineResult:
    """The result of a baseline run over ``tasks`` (``config.to_dict()`` sorted, ``llm.describe()``)."""
    return BaselineResult(name, len(tasks), tuple(iterations), tuple(solved), tuple(skills),
                          tuple(sorted(config.to_dict().items())), llm.describe())


def reason_counts(reasons: Iterable[str]) -> tuple[tuple[str, int], ...]:
    return tuple(sorted(Counter(r.split(":")[0] for r in reasons).items()))


def summary(
    iteration: int, n_tasks: int, solved_before: int, solved_after: int, usage0, usage1, *,
    n_candidates: int, output_rejections: Sequence[str] = (), names_proposed: Sequence[str] = (),
    accepted: Sequence[str] = (), rejected: Sequence[str] = (), library_size: int = 0,
) -> IterationSummary:
    return IterationSummary(
        iteration=iteration,
        n_tasks=n_tasks,
        solved_before=solved_before,
        solved_after=solved_after,
        names_proposed=tuple(names_proposed),
        n_candidates=n_candidates,
        accepted=tuple(accepted),
        rejected_by_reason=reason_counts(rejected),
        goals_rejected_by_reason=reason_counts(output_rejections),
        llm_calls=usage1.calls - usage0.calls,
        prompt_tokens=usage1.used_prompt_tokens - usage0.used_prompt_tokens,
        completion_tokens=usage1.used_completion_tokens - usage0.used_completion_tokens,
        library_size=library_size,
    )


__all__ = [
    "BaselineIteration", "BaselineResult", "Skill", "SolvedRecord", "answered", "baseline_result", "failure_counts",
    "iteration_record", "pending_tasks", "reason_counts", "summary",
]
