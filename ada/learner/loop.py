"""The Ada learning loop (Algorithm 1): one iteration is a function ``LearnerState -> LearnerState``.

``run_iteration`` composes the six steps of :mod:`ada.steps` in the paper's order — decompose,
define operators, propose goals, plan, execute, score. Each LLM step builds its requests (pure),
has the LLM seam answer them as one batch (``LLM.answer_all``: the only side effect, cached,
replayed or live, with concurrent requests answered in request order), then parses and repairs the
answers (pure). The goal requests depend on neither the sketches nor the definitions, so they ride
in the decomposition's batch: an iteration waits for two rounds of LLM calls, not three. Everything else is a pure function of the state, the tasks, the environment and the
seed; randomness (example sampling) comes from ``random.Random`` seeded by sha256 of (seed,
iteration, purpose), so results never depend on Python's hash seed; every limit that can change an
outcome counts work (``ada.core.work``).
"""

from __future__ import annotations

from typing import Callable, Sequence

from ada.core.env import Task
from ada.envs.base import LearningEnvironment
from ada.learner.config import AdaConfig
from ada.learner.rounds import rounds
from ada.learner.state import IterationReport, LearnerState, initial_state
from ada.llm import LLM
from ada.steps import (
    decompose,
    decompose_requests,
    define_operators,
    goal_requests,
    new_operator_uses,
    operator_requests,
    propose_goals,
    score,
    solve,
    unsolved,
)

Event = Callable[..., None]


def _noop(*_a, **_k) -> None:
    return None


# ----------------------------------------------------------------------------- the iteration


def run_iteration(
    state: LearnerState, tasks: Sequence[Task], env: LearningEnvironment, llm: LLM,
    config: AdaConfig = AdaConfig(), on_event: Event = _noop, workers: int | None = 1,
) -> tuple[LearnerState, IterationReport]:
    """One iteration of Ada over ``tasks`` (the training pool). Returns the new state and a report.
    ``workers``: processes for planning tasks that are independent (``ada.steps.best_of``; None: the
    cores available) — the result is the same at any count."""
    it, usage0, model = state.iteration, llm.usage(), llm.model
    pending = unsolved(state, tasks)
    # 1. decompose: plan sketches per pending task; their unknown action names are to be defined.
    #    The goal requests (step 3) depend only on the state, so they travel in the same batch: one
    #    round of LLM waiting fewer per iteration; answers come back in request order, split below.
    asks_sketch = decompose_requests(pending, state, env, config, model)
    asks_goal = goal_requests(pending, tasks, state, env, config, model)
    answers = llm.answer_all(asks_sketch + asks_goal)
    sketches = decompose(pending, answers[:len(asks_sketch)])
    on_event("decompose", iteration=it, done=len(pending), total=len(pending))
    uses = new_operator_uses(sketches, state.library, config)
    # 2. define operators: up to N repaired, distinct definitions per new name
    proposals = define_operators(uses, llm.answer_all(operator_requests(uses, state, env, config, model)),
                                 state, env, config)
    on_event("define", iteration=it, done=len(uses), total=len(uses))
    # 3. propose goals: up to K repaired candidate goals per task (supervised tasks keep their own)
    goals = propose_goals(pending, tasks, answers[len(asks_sketch):], env, config)
    on_event("goals", iteration=it, done=len(pending), total=len(pending))
    # 4.-5. plan and execute, best-of over each task's candidate goals, with library + candidates
    library = state.library.with_operators(c.operator for c in proposals if c.operator is not None)
    solving = solve(pending, goals, sketches, library, env, state.policy, config, it,
                    on_task=lambda done, total, n: on_event("plan", iteration=it, done=done, total=total, solved=n),
                    workers=workers)
    # 6. score: b and s per candidate; the accepted ones join the library
    u = llm.usage()  # answers used, cache hits included: a resumed iteration counts as an uninterrupted one
    usage = (u.calls - usage0.calls, u.used_prompt_tokens - usage0.used_prompt_tokens,
             u.used_completion_tokens - usage0.used_completion_tokens)
    return score(state, tasks, tuple(uses), proposals, solving, config, usage)


def learn(
    tasks: Sequence[Task],
    env: LearningEnvironment,
    llm: LLM,
    config: AdaConfig = AdaConfig(),
    state: LearnerState | None = None,
    on_iteration: Callable[[LearnerState, IterationReport], None] | None = None,
    on_event: Event = _noop,
    workers: int | None = 1,
) -> LearnerState:
    """Run iterations until ``config.iterations`` are done or every task is solved (``workers``: as
    in :func:`run_iteration`)."""
    return rounds(lambda s: run_iteration(s, tasks, env, llm, config, on_event, workers),
                  state if state is not None else initial_state(env), iterations=config.iterations,
                  iteration=lambda s: s.iteration, finished=lambda s: len(s.solved_ids) >= len(tasks),
                  on_round=on_iteration)
