"""Step 1 of Algorithm 1, **decompose**: per pending task, plan sketches from the LLM.

``decompose_requests`` builds one request per pending task (``n_plan_samples`` completions; the few-shot
examples are constructed from example problems that are not benchmark tasks, plus solved tasks'
plans from earlier iterations, drawn with a seeded rng); the LLM seam answers them as one batch;
``decompose`` parses the answers; ``new_operator_uses`` lists the action names the sketches use that
the library does not define, with their argument tuples (what the next step defines). All pure.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping, Sequence

from ada.core.domain import Library
from ada.core.env import Task
from ada.llm.types import ChatRequest, ChatResponse, RequestTag
from ada.prompts import (
    DecompositionExample,
    PlanSketch,
    build_decompose_messages,
    constructed_examples,
    example_from_solved,
    new_operator_usages,
    parse_decomposition,
    sample_examples,
)
from ada.learner.state import LearnerState, base_name
from ada.steps.common import STOP, rng_for

if TYPE_CHECKING:  # annotations only (no import cycle at run time)
    from ada.learner.config import AdaConfig
    from ada.envs.base import LearningEnvironment


@dataclass(frozen=True, slots=True)
class Sketches:
    """Per pending task (in order), the parsed plan sketches of its completions."""

    by_task: tuple[tuple[str, tuple[PlanSketch, ...]], ...]

    def of(self, task_id: str) -> tuple[PlanSketch, ...]:
        return dict(self.by_task).get(task_id, ())

    def all(self) -> tuple[PlanSketch, ...]:
        return tuple(s for _, sks in self.by_task for s in sks)


def constructed(env: LearningEnvironment, config: AdaConfig) -> tuple[DecompositionExample, ...]:
    """Decomposition examples constructed from the environment's example problems (never benchmark tasks)."""
    if not env.example_problems or config.n_constructed_examples <= 0:
        return ()
    return constructed_examples(
        list(env.example_problems), env.initial_library, env.vocabulary, spec=env.state_spec,
        rng=rng_for(config.seed, "constructed"), n=config.n_constructed_examples, hide_types=env.hide_types,
    )


def decompose_requests(pending: Sequence[Task], state: LearnerState, env: LearningEnvironment, config: AdaConfig,
                       model: str) -> tuple[ChatRequest, ...]:
    """One request per pending task: its language goal and initial state, with few-shot examples."""
    it = state.iteration
    made = constructed(env, config)
    pool = [example_from_solved(s.language, s.plan) for s in state.solved]
    out = []
    for t in pending:
        examples = tuple(made) + sample_examples(pool, config.n_solved_examples, rng_for(config.seed, it, "decompose", t.id))
        msgs = build_decompose_messages(t.language, t.problem, examples, spec=env.state_spec)
        out.append(ChatRequest(model=model, messages=msgs, temperature=config.temperature, n=config.n_plan_samples,
                               max_tokens=config.completion.max_tokens("decompose"), stop=STOP,
                               tag=RequestTag("decompose", t.id, it)))
    return tuple(out)


def decompose(pending: Sequence[Task], responses: Sequence[ChatResponse]) -> Sketches:
    """The plan sketches of each task's completions (a completion that holds none gives an empty sketch)."""
    return Sketches(tuple((t.id, tuple(parse_decomposition(c.text) for c in r.completions))
                          for t, r in zip(pending, responses, strict=True)))


def known_names(library: Library) -> set[str]:
    names = set(library.names())
    return names | {base_name(n) for n in names}


def new_operator_uses(sketches: Sketches, library: Library, config: AdaConfig) -> Mapping[str, list[tuple[str, ...]]]:
    """Action names in the sketches that the library does not define -> their uses (argument tuples)."""
    return new_operator_usages(sketches.all(), known_names(library), max_examples=config.max_usages)


__all__ = ["Sketches", "constructed", "decompose", "decompose_requests", "known_names", "new_operator_uses"]
