"""The one loop of the three baselines: rounds over the tasks still unsolved.

A round, for every baseline alike (:func:`run_rounds`):

1. the system starts the round (:meth:`RoundSystem.begin`: the examples its prompts show are fixed
   here, from the earlier rounds' solved tasks);
2. each pending task's request is built (:meth:`RoundSystem.request`; None: nothing to ask) and the
   requests are answered through the LLM seam — as ONE ``LLM.answer_all`` batch when no request
   depends on what the round does with the tasks before it (``batch``), else one task at a time
   (``ada.baselines.results.answered``);
3. each task's answer is parsed, repaired and tried in the environment (:meth:`RoundSystem.solve`),
   giving its :class:`TaskOutcome`; the first candidate that passes the hidden goal solves it;
4. the round's summary (LLM use, rejections, what the system kept) and records are written.

What differs between the baselines is only what a :class:`RoundSystem` asks and how it tries an
answer: candidate goals for the low-level search (``lowlevel_only``), subgoal sequences
(``subgoals``), programs run in the sandbox (``code_policy``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

from ada.baselines.config import BaselineConfig
from ada.baselines.results import (
    BaselineIteration, BaselineResult, Skill, SolvedRecord, answered, baseline_result, iteration_record, pending_tasks,
    summary,
)
from ada.core.env import Task
from ada.learner.rounds import rounds
from ada.llm import LLM, ChatRequest, ChatResponse
from ada.learner.state import TaskRecord


@dataclass(frozen=True, slots=True)
class TaskOutcome:
    """One task's try in a round: its record, what solved it (None: nothing passed), the rejected
    outputs' reasons and how many candidates were tried."""

    record: TaskRecord
    solved: SolvedRecord | None
    rejections: tuple[str, ...] = ()
    n_candidates: int = 0


class RoundSystem:
    """What a baseline supplies to :func:`run_rounds` (module docstring). ``batch``: whether a
    round's requests may be one batch (they depend only on what :meth:`begin` fixed)."""

    name: str = ""
    batch: bool = True

    def begin(self, iteration: int) -> None:
        """Start round ``iteration`` (fix what its prompts show)."""

    def request(self, task: Task, iteration: int) -> ChatRequest | None:
        raise NotImplementedError

    def solve(self, task: Task, answer: ChatResponse | None, iteration: int) -> TaskOutcome:
        raise NotImplementedError

    def round_fields(self) -> Mapping[str, Any]:
        """Extra fields of the round's summary (``ada.baselines.results.summary`` keywords)."""
        return {}

    def event_fields(self) -> Mapping[str, Any]:
        """Extra fields of the per-task progress event."""
        return {}

    def skills(self) -> tuple[Skill, ...]:
        """What the system keeps across rounds and reports (the code library), if anything."""
        return ()


@dataclass(frozen=True, slots=True)
class _Rounds:
    """What the rounds have done so far: the next round's index, the tasks solved, each round's record."""

    iteration: int = 0
    solved: tuple[SolvedRecord, ...] = ()
    iterations: tuple[BaselineIteration, ...] = ()


def run_rounds(system: RoundSystem, tasks: Sequence[Task], llm: LLM, config: BaselineConfig,
               on_event: Callable[..., None] | None = None) -> BaselineResult:
    """At most ``config.iterations`` rounds of ``system`` over the tasks not yet solved (the loop
    skeleton Ada's learning runs too: :func:`ada.learner.rounds.rounds`)."""

    def one_round(progress: _Rounds) -> tuple[_Rounds, BaselineIteration]:
        it = progress.iteration
        done, unsolved = pending_tasks(tasks, progress.solved)
        solved = list(progress.solved)
        usage0 = llm.usage()
        system.begin(it)
        records: list[TaskRecord] = []
        rejections: list[str] = []
        n_candidates = 0
        for i, (t, answer) in enumerate(answered(llm, unsolved, lambda t: system.request(t, it), batch=system.batch)):
            out = system.solve(t, answer, it)
            records.append(out.record)
            rejections.extend(out.rejections)
            n_candidates += out.n_candidates
            if out.solved is not None:
                solved.append(out.solved)
            if on_event is not None:
                on_event("task", baseline=system.name, iteration=it, done=i + 1, total=len(unsolved),
                         solved=len(solved), **system.event_fields())
        fields = {"n_candidates": n_candidates, **system.round_fields()}
        s = summary(it, len(tasks), len(done), len(solved), usage0, llm.usage(), output_rejections=rejections,
                    **fields)
        record = iteration_record(s, records)
        return _Rounds(it + 1, tuple(solved), progress.iterations + (record,)), record

    end = rounds(one_round, _Rounds(), iterations=config.iterations, iteration=lambda p: p.iteration,
                 finished=lambda p: not pending_tasks(tasks, p.solved)[1])
    return baseline_result(system.name, tasks, end.iterations, end.solved, config, llm, system.skills())


__all__ = ["RoundSystem", "TaskOutcome", "run_rounds"]
