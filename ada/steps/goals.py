"""Step 3 of Algorithm 1, **propose goals**: per pending task, up to K candidate FOL goals over P.

The goal-supervised tasks (a seeded ``goal_supervision`` fraction, or ``supervised_ids``) are not
asked: their true goal is the supervision — a prompt example and their planning goal.
``goal_requests`` builds one request per other pending task (``goal_completions`` completions; the
examples: the supervised goals, then goals of solved tasks, drawn with a seeded rng);
``propose_goals`` parses and repairs the answers (``ada.learner.repair.repair_goal`` over the task's objects)
and keeps the first ``n_goals`` distinct goals, recording every dropped output with its reason. All pure.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

from ada.core.env import Task
from ada.core.formula import Formula
from ada.llm.types import ChatRequest, ChatResponse, RequestTag
from ada.prompts import GoalExample, build_goal_messages, formula_key, parse_goal_completion
from ada.learner.repair import repair_goal
from ada.learner.state import LearnerState
from ada.steps.common import CUT_NOTE, STOP, rng_for, supervised_tasks

if TYPE_CHECKING:  # annotations only (no import cycle at run time)
    from ada.learner.config import AdaConfig
    from ada.envs.base import LearningEnvironment


@dataclass(frozen=True, slots=True)
class CandidateGoals:
    """Per pending task (in order): its candidate goals and the reasons outputs were dropped."""

    by_task: tuple[tuple[str, tuple[Formula, ...], tuple[str, ...]], ...]

    def goals(self, task_id: str) -> tuple[Formula, ...]:
        return next((g for t, g, _ in self.by_task if t == task_id), ())

    def rejections(self, task_id: str) -> tuple[str, ...]:
        return next((r for t, _, r in self.by_task if t == task_id), ())


def goal_examples(tasks: Sequence[Task], solved: Sequence[GoalExample], config: AdaConfig,
                  iteration: int) -> tuple[GoalExample, ...]:
    """The goal prompt's examples: the supervised tasks' true goals, then solved ones (sampled)."""
    supervised = [GoalExample(t.language, t.problem.goal) for t in supervised_tasks(tasks, config)]
    rng = rng_for(config.seed, iteration, "goal-examples")
    extra = max(0, config.n_goal_examples - len(supervised))
    picked = rng.sample(list(solved), min(extra, len(solved))) if solved else []
    return tuple(supervised) + tuple(picked)


def asked(pending: Sequence[Task], tasks: Sequence[Task], config: AdaConfig) -> tuple[Task, ...]:
    """The pending tasks whose goals are asked of the LLM (all but the goal-supervised ones)."""
    supervised = {t.id for t in supervised_tasks(tasks, config)}
    return tuple(t for t in pending if t.id not in supervised)


def goal_request(task: Task, env: LearningEnvironment, examples: Sequence[GoalExample], config: AdaConfig,
                 model: str, iteration: int,
                 n: int) -> ChatRequest:
    msgs = build_goal_messages(task.language, task.problem, env.vocabulary, examples, n_goals=config.n_goals,
                               spec=env.state_spec)
    return ChatRequest(model=model, messages=msgs, temperature=config.temperature, n=n,
                       max_tokens=config.completion.max_tokens("goal", config.n_goals), stop=STOP,
                       tag=RequestTag("goal", task.id, iteration))


def goal_requests(pending: Sequence[Task], tasks: Sequence[Task], state: LearnerState, env: LearningEnvironment,
                  config: AdaConfig,
                  model: str) -> tuple[ChatRequest, ...]:
    """One request per asked task (see :func:`asked`)."""
    examples = goal_examples(tasks, [GoalExample(s.language, s.goal) for s in state.solved], config, state.iteration)
    return tuple(goal_request(t, env, examples, config, model, state.iteration, config.goal_completions)
                 for t in asked(pending, tasks, config))


def repaired_goals(texts: Sequence[str], task: Task, env: LearningEnvironment, n_goals: int,
                   cut: frozenset[int] = frozenset()) -> tuple[tuple[Formula, ...], tuple[str, ...]]:
    """(distinct repaired goals, rejection reasons) from the completions' texts (``cut``: the indices
    of those that ended at their ``max_tokens``; a cut one holding no goal says so)."""
    seen: dict[str, Formula] = {}
    rejections: list[str] = []
    objects = {o.name: o.type for o in task.problem.objects}
    placeholders = dict(getattr(env, "goal_placeholders", ()))
    for i, text in enumerate(texts):
        if not text.strip():
            rejections.append("no-proposal: empty completion")
            continue
        gp = parse_goal_completion(text, max_goals=n_goals)
        if not gp.goals:
            rejections.append("parse-error: no goal formula in the completion" + (CUT_NOTE if i in cut else ""))
        for g in gp.goals:
            r = repair_goal(g, env.vocabulary, objects, placeholders=placeholders)
            if r.goal is None:
                rejections.append(f"repair: {r.rejected_reason} {r.rejected_detail}".strip())
                continue
            seen.setdefault(formula_key(r.goal), r.goal)
    return tuple(seen.values())[:n_goals], tuple(rejections)


def propose_goals(pending: Sequence[Task], tasks: Sequence[Task], responses: Sequence[ChatResponse],
                  env: LearningEnvironment,
                  config: AdaConfig) -> CandidateGoals:
    """Candidate goals per pending task: a supervised task's true goal, else the repaired answers."""
    answers = dict(zip((t.id for t in asked(pending, tasks, config)), responses, strict=True))
    out = []
    for t in pending:
        if t.id not in answers:  # goal-supervised: its goal is the supervision
            out.append((t.id, (t.problem.goal,), ()))
            continue
        completions = answers[t.id].completions
        goals, rejections = repaired_goals([c.text for c in completions], t, env, config.n_goals,
                                           frozenset(i for i,
                  c in enumerate(completions) if c.finish_reason == "length"))
        out.append((t.id, goals, rejections))
    return CandidateGoals(tuple(out))


__all__ = ["CandidateGoals", "asked", "goal_examples", "goal_request", "goal_requests", "propose_goals",
           "repaired_goals"]
