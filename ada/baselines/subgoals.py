"""Baseline 2 — Subgoal Prediction (SayCan-like): the LLM predicts a sequence of subgoals; the
low-level search reaches them in order. No operator library, no goal translation.

Per round (the baselines' one loop, ``ada.baselines.rounds``), for every task not yet solved:

1. **predict** — prompt (``ada.prompts.baseline_subgoals``): the predicates P, the goal in language,
   the initial state as PDDL facts (static map facts left out); few-shot examples built from the
   constructed decomposition examples Ada gets (plans over the initial library only; each step's
   positive effects as a subgoal) plus, from round 1, up to ``n_solved_examples`` sequences of the
   tasks solved in earlier rounds (as Ada's decomposition prompt and Low-level Planning Only's goal
   prompt: the examples are fixed at the round's start). Request kind ``other`` keyed
   ``subgoals:<task id>``, ``n_subgoal_samples`` completions (one sequence each); a round's requests
   are independent of one another, so they are asked as one ``LLM.answer_all`` batch
   (``results.answered``: ``--llm-concurrency`` applies). Until 2026-12-25 a task's prompt also
   showed tasks solved earlier in the same round, contrary to this description; that made every
   request wait for the tasks before it;
2. **parse and repair** — the tolerant parser, then ``repair_goal`` per subgoal over the task's
   objects: a subgoal repair rejects is dropped from the sequence (recorded), a sequence with
   nothing left is dropped (recorded); identical sequences are tried once;
3. **reach in order** — per sequence, from the initial state: ``ada.baselines.search.achieve`` for
   each subgoal with Ada's per-step low-level budget (``env.low_level_budget``), the policy threaded
   through as in Ada; the actions found are executed and the next subgoal starts from there;
4. **judge** — after the last subgoal the *hidden* goal decides (best-of over the sequences).

``Attempt``: ``goal`` the sequence (one subgoal per line), ``failure`` ``subgoal-failed`` (with
``failed_step`` = the subgoal's index and the search's reason) or ``hidden-goal-not-reached``,
``plan`` the primitive actions executed, ``nodes_expanded`` summed over the subgoals.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Callable, Sequence

from ada.baselines.config import BaselineConfig
from ada.baselines.results import BaselineResult, SolvedRecord
from ada.baselines.rounds import RoundSystem, TaskOutcome, run_rounds
from ada.baselines.search import achieve, goal_holds
from ada.core import Formula, conjuncts
from ada.core.env import Task
from ada.envs.base import LearningEnvironment
from ada.llm import LLM, ChatRequest, ChatResponse, RequestTag
from ada.learner.state import Attempt, TaskRecord
from ada.steps import rng_for
from ada.lowlevel import Policy, simulate
from ada.prompts import constructed_examples
from ada.prompts.baseline_subgoals import (
    SubgoalExample,
    build_subgoal_messages,
    parse_subgoal_completion,
    render_facts,
    subgoals_from_plan,
)
from ada.prompts.canonical import formula_key
from ada.prompts.examples import describe_step
from ada.learner.repair import repair_goal

NAME = "subgoals"
KEY_PREFIX = "subgoals:"


def state_text(task: Task, env: LearningEnvironment) -> str:
    return render_facts(task.problem, env.static_predicates)


@lru_cache(maxsize=16)
def _constructed(problems, library, vocabulary, spec, hide_types, seed: int, n: int):
    """Ada's constructed decomposition examples with the problem each was built from (cached:
    building them searches the example problems, ~2 s)."""
    made: dict[tuple, object] = {}

    def describe(plan, problem):
        text = describe_step(plan[-1], problem, spec, hide_types)
        made[(text, plan)] = problem
        return text

    exs = constructed_examples(list(problems), library, vocabulary, spec=spec, rng=rng_for(seed, "constructed"), n=n,
                               hide_types=hide_types, describe=describe, with_state=False)
    return tuple((e, made[(e.goal, e.plan)]) for e in exs)


def constructed_plan_examples(env: LearningEnvironment, seed: int, n: int = 3):
    """(DecompositionExample, its problem) pairs: the examples Ada's decomposition prompt gets
    (plans over the initial library only), built the same way (same seed, same count)."""
    if not env.example_problems or n <= 0:
        return ()
    return _constructed(env.example_problems, env.initial_library, env.vocabulary, env.state_spec,
                        tuple(env.hide_types), seed, n)


def constructed_subgoal_examples(env: LearningEnvironment, config: BaselineConfig) -> tuple[SubgoalExample, ...]:
    """Ada's constructed decomposition examples (initial library only), as subgoal sequences."""
    return tuple(
        SubgoalExample(e.goal, subgoals_from_plan(e.plan, env.initial_library),
                       render_facts(problem, env.static_predicates))  # type: ignore[arg-type]
        for e, problem in constructed_plan_examples(env, config.seed, config.n_subgoal_examples)
    )


def render_sequence(subgoals: Sequence[Formula]) -> str:
    return "\n".join("(and " + " ".join(c.to_pddl() for c in conjuncts(g)) + ")" for g in subgoals)


def repaired_sequences(texts: Sequence[str], task: Task, env: LearningEnvironment, max_subgoals: int
                       ) -> tuple[tuple[tuple[Formula, ...], ...], tuple[str, ...]]:
    """(distinct repaired subgoal sequences, rejection reasons) from the completions' texts."""
    objects = {o.name: o.type for o in task.problem.objects}
    out: dict[tuple[str, ...], tuple[Formula, ...]] = {}
    rejections: list[str] = []
    for text in texts:
        if not text.strip():
            rejections.append("no-proposal: empty completion")
            continue
        parsed = parse_subgoal_completion(text, max_subgoals=max_subgoals)
        seq: list[Formula] = []
        for g in parsed.subgoals:
            r = repair_goal(g, env.vocabulary, objects)
            if r.goal is None:
                rejections.append(f"repair: {r.rejected_reason} {r.rejected_detail}".strip())
                continue
            seq.append(r.goal)
        if not seq:
            rejections.append("parse-error: no usable subgoal in the completion")
            continue
        out.setdefault(tuple(formula_key(g) for g in seq), tuple(seq))
    return tuple(out.values()), tuple(rejections)


def subgoal_request(llm: LLM, task: Task, env: LearningEnvironment, constructed: Sequence[SubgoalExample],
                    solved_examples: Sequence[SubgoalExample], config: BaselineConfig, it: int) -> ChatRequest:
    """The request of ``task`` in round ``it``: the constructed examples plus up to
    ``n_solved_examples`` of the earlier rounds' solved tasks' sequences (sampled with
    ``rng_for(seed, round, "subgoal-examples", task id)``)."""
    rng = rng_for(config.seed, it, "subgoal-examples", task.id)
    pool = list(solved_examples)
    extra = tuple(rng.sample(pool, min(config.n_solved_examples, len(pool)))) if pool else ()
    msgs = build_subgoal_messages(task.language, state_text(task, env), env.vocabulary, tuple(constructed) + extra)
    return llm.request(msgs, tag=RequestTag("other", KEY_PREFIX + task.id, it), n=config.n_subgoal_samples,
                       temperature=config.temperature)


class SubgoalPrediction(RoundSystem):
    """Subgoal sequences from the LLM, each reached in order by the low-level search (module docstring)."""

    name = NAME
    batch = True  # the examples are the earlier rounds' solved tasks, fixed at the round's start

    def __init__(self, tasks: Sequence[Task], env: LearningEnvironment, llm: LLM, config: BaselineConfig):
        self.env, self.llm, self.config = env, llm, config
        self.budget = config.budget if config.budget is not None else env.low_level_budget
        self.policy = Policy.empty(c.name for c in env.vocabulary.constants)
        self.constructed = constructed_subgoal_examples(env, config)
        self.solved_examples: list[SubgoalExample] = []
        self.round_examples: tuple[SubgoalExample, ...] = ()

    def begin(self, iteration: int) -> None:
        self.round_examples = tuple(self.solved_examples)

    def request(self, task: Task, iteration: int) -> ChatRequest:
        return subgoal_request(self.llm, task, self.env, self.constructed, self.round_examples, self.config, iteration)

    def solve(self, task: Task, answer: ChatResponse | None, iteration: int) -> TaskOutcome:
        texts = [c.text for c in answer.completions]
        sequences, rejections = repaired_sequences(texts, task, self.env, self.config.max_subgoals)
        attempts: list[Attempt] = []
        solved = None
        for seq in sequences:
            attempt, self.policy, actions = _run_sequence(task, seq, self.env, self.budget, self.policy,
                                                          self.config.use_policy)
            attempts.append(attempt)
            if attempt.success:
                solved = SolvedRecord(task.id, iteration, attempt.goal, actions)
                self.solved_examples.append(SubgoalExample(task.language, seq, state_text(task, self.env)))
                break
        record = TaskRecord(task.id, iteration, solved is not None, tuple(render_sequence(q) for q in sequences),
                            tuple(rejections), (), tuple(attempts))
        return TaskOutcome(record, solved, tuple(rejections), len(sequences))


def run_subgoal_prediction(
    tasks: Sequence[Task], env: LearningEnvironment, llm: LLM, config: BaselineConfig = BaselineConfig(),
    on_event: Callable[..., None] | None = None,
) -> BaselineResult:
    return run_rounds(SubgoalPrediction(tasks, env, llm, config), tasks, llm, config, on_event)


def _run_sequence(task: Task, seq: Sequence[Formula], env: LearningEnvironment, budget: int, policy: Policy,
                  use_policy: bool):
    sim = env.simulator(task)
    state = sim.initial_state()
    actions: list = []
    nodes = 0
    text = render_sequence(seq)
    for k, g in enumerate(seq):
        res, policy = achieve(sim, state, g, budget, policy, vocabulary=env.vocabulary, use_policy=use_policy)
        nodes += res.nodes_expanded
        if not res.success:
            reason = res.reason.value if res.reason is not None else "failed"
            return (Attempt(text, False, "subgoal-failed", f"subgoal {k} {g.to_pddl()}: {reason}",
                            tuple(a.to_pddl() for a in actions), k, nodes), policy, tuple(actions))
        ok, new_state, _ = simulate(sim, state, res.actions)
        if not ok:
            return (Attempt(text, False, "execution-failed", f"subgoal {k}: the simulator rejected the found actions",
                            tuple(a.to_pddl() for a in actions), k, nodes), policy, tuple(actions))
        state = new_state
        actions.extend(res.actions)
    success = goal_holds(sim, state, task.problem.goal, env.vocabulary)
    return (Attempt(text, success, "" if success else "hidden-goal-not-reached",
                    "" if success else "every subgoal reached; hidden goal false",
                    tuple(a.to_pddl() for a in actions), None, nodes), policy, tuple(actions))


__all__ = ["KEY_PREFIX", "NAME", "SubgoalPrediction", "constructed_plan_examples", "constructed_subgoal_examples", "repaired_sequences",
           "run_subgoal_prediction", "subgoal_request"]
