"""Step 6 of Algorithm 1, **score**: keep a candidate operator if ``b > tau_b`` and ``s/b > tau_r``.

``b`` = times it appeared in a tried high-level step, ``s`` = times its subgoal was achieved, counted
by ``ada.learner.acceptance.count_uses`` over the outcomes of plan + execute. Accepted candidates join the
library; the new ``LearnerState`` adds this iteration's candidates (with verdicts), the solved tasks
and the summary. Pure.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import replace
from typing import TYPE_CHECKING, Sequence

from ada.core.env import Task
from ada.core.work import total_work
from ada.learner.acceptance import count_uses, verdict
from ada.learner.state import Candidate, IterationReport, IterationSummary, LearnerState
from ada.steps.best_of import Solving

if TYPE_CHECKING:  # annotations only (no import cycle at run time)
    from ada.learner.config import AdaConfig


def scored_candidates(proposals: Sequence[Candidate], outcomes: Sequence[tuple[str, bool]],
                      config: AdaConfig) -> tuple[Candidate, ...]:
    """Each proposal with its verdict (records that repair rejected stay as they are)."""
    counts = count_uses(outcomes, (c.name for c in proposals if c.operator is not None))
    out = []
    for c in proposals:
        if c.operator is None:
            out.append(c)
            continue
        v = verdict(counts[c.name], config.scoring)
        out.append(replace(c, status="accepted" if v.accepted else "rejected", reason=v.reason, b=v.b, s=v.s))
    return tuple(out)


def score(state: LearnerState, tasks: Sequence[Task], names: Sequence[str], proposals: Sequence[Candidate],
          solving: Solving, config: AdaConfig, usage: tuple[int, int, int] = (0, 0, 0)) -> tuple[LearnerState,
          IterationReport]:
    """The next state and this iteration's report. ``usage``: (LLM calls, prompt tokens, completion
    tokens) of the iteration."""
    scored = scored_candidates(proposals, solving.outcomes, config)
    accepted = [c for c in scored if c.status == "accepted"]
    library = state.library.with_operators(c.operator for c in accepted)
    rejected = Counter(c.reason.split(":")[0] for c in scored if c.status == "rejected")
    goal_rej = Counter(r.split(":")[0] for rec in solving.records for r in rec.goal_rejections)
    before = len(state.solved_ids)
    summary = IterationSummary(
        iteration=state.iteration, n_tasks=len(tasks), solved_before=before, solved_after=before + len(solving.solved),
        names_proposed=tuple(names), n_candidates=sum(1 for c in proposals if c.operator is not None),
        accepted=tuple(c.name for c in accepted), rejected_by_reason=tuple(sorted(rejected.items())),
        goals_rejected_by_reason=tuple(sorted(goal_rej.items())), llm_calls=usage[0], prompt_tokens=usage[1],
        completion_tokens=usage[2], library_size=len(library),
        non_reproducible=tuple(r.task_id for r in solving.records if r.non_reproducible),
        work=total_work(r.work for r in solving.records),
    )
    new_state = LearnerState(state.iteration + 1, library, state.candidates + scored, solving.policy,
                             state.solved + solving.solved, state.history + (summary,))
    return new_state, IterationReport(summary, scored, solving.records)


__all__ = ["score", "scored_candidates"]
