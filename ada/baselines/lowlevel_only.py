"""Baseline 1 — Low-level Planning Only (LLM+P-like): the LLM proposes only goals; the low-level
search plans from the initial state straight to each goal. No operator library, no high-level plan.

Per round (the baselines' one loop, ``ada.baselines.rounds``), for every task not yet solved:

1. **goals** — asked as one batch per round (``results.answered``, one ``LLM.answer_all``:
   ``--llm-concurrency`` requests in flight, the same answers and run files at any concurrency;
   every request depends only on the round's examples), Ada's goal step unchanged
   (``ada.baselines.goals``): the goal prompt, request kind
   ``goal`` keyed by the task id (so ``published:mining`` goal proposals replay exactly as for Ada),
   the tolerant parser and ``repair_goal``; a goal-supervised task (``supervised_tasks``, as in Ada)
   plans for its true goal instead;
2. **search** — per candidate goal, in order: ``ada.baselines.search.achieve`` from the task's
   initial state with the low-level budget Ada's search gets per step (``env.low_level_budget``:
   1000 node expansions in Mini Minecraft). A ground conjunctive goal is the subgoal of Ada's own
   ``search_subgoal`` (learned policy first, then BFS; the policy is threaded through all searches
   as in Ada); an existential goal is searched with the goal test extended to the formula;
3. **execute and judge** — the actions found are executed in the simulator; the *hidden* goal
   decides success (best-of: the first candidate that passes solves the task).

The recorded ``Attempt`` per candidate: ``goal`` (PDDL), ``success``, ``failure``
(``subgoal-failed`` with the search's reason — ``budget-exhausted`` or ``space-exhausted`` — in
``message``; ``hidden-goal-not-reached`` when the candidate goal was reached but the hidden goal is
false), ``plan`` (the primitive actions), ``nodes_expanded``.
"""

from __future__ import annotations

from typing import Callable, Sequence

from ada.baselines.config import BaselineConfig
from ada.baselines.goals import goal_examples, goal_messages, repaired_goals
from ada.baselines.results import BaselineResult, SolvedRecord
from ada.baselines.rounds import RoundSystem, TaskOutcome, run_rounds
from ada.baselines.search import achieve, goal_holds
from ada.core.env import Task
from ada.envs.base import LearningEnvironment
from ada.llm import LLM, ChatRequest, ChatResponse, RequestTag
from ada.learner.state import Attempt, TaskRecord
from ada.steps import supervised_tasks
from ada.lowlevel import Policy, simulate
from ada.prompts import GoalExample

NAME = "lowlevel-only"


class LowLevelOnly(RoundSystem):
    """Candidate goals from the LLM, each searched for from the initial state (module docstring)."""

    name = NAME
    batch = True  # every goal request of a round depends only on the round's examples

    def __init__(self, tasks: Sequence[Task], env: LearningEnvironment, llm: LLM, config: BaselineConfig):
        self.tasks, self.env, self.llm, self.config = tasks, env, llm, config
        self.budget = config.budget if config.budget is not None else env.low_level_budget
        self.policy = Policy.empty(c.name for c in env.vocabulary.constants)
        self.supervised = {t.id for t in supervised_tasks(tasks, config)}
        self.solved_goals: list[GoalExample] = []
        self.examples: tuple[GoalExample, ...] = ()

    def begin(self, iteration: int) -> None:
        self.examples = tuple(goal_examples(self.tasks, self.solved_goals, self.config, iteration))

    def request(self, task: Task, iteration: int) -> ChatRequest | None:
        if task.id in self.supervised:  # plans for its true goal: nothing to ask
            return None
        return self.llm.request(goal_messages(task, self.env, self.examples, self.config.n_goals),
                                tag=RequestTag("goal", task.id, iteration), n=self.config.goal_completions,
                                temperature=self.config.temperature)

    def solve(self, task: Task, answer: ChatResponse | None, iteration: int) -> TaskOutcome:
        env, vocab = self.env, self.env.vocabulary
        if answer is None:
            goals, rejections = (task.problem.goal,), ()
        else:
            goals, rejections = repaired_goals([c.text for c in answer.completions], task, env, self.config.n_goals)
        attempts: list[Attempt] = []
        solved = None
        for g in goals:
            sim = env.simulator(task)
            s0 = sim.initial_state()
            res, self.policy = achieve(sim, s0, g, self.budget, self.policy, vocabulary=vocab,
                                       use_policy=self.config.use_policy)
            plan = tuple(a.to_pddl() for a in res.actions)
            if not res.success:
                reason = res.reason.value if res.reason is not None else "failed"
                attempts.append(Attempt(g.to_pddl(), False, "subgoal-failed",
                                        f"{reason} after {res.nodes_expanded} nodes", (), 0, res.nodes_expanded))
                continue
            executed, final, _ = simulate(sim, s0, res.actions)
            if not executed:
                attempts.append(Attempt(g.to_pddl(), False, "execution-failed",
                                        "the simulator rejected the found actions", plan, 0, res.nodes_expanded))
                continue
            ok = goal_holds(sim, final, task.problem.goal, vocab)
            attempts.append(Attempt(g.to_pddl(), ok, "" if ok else "hidden-goal-not-reached",
                                    "" if ok else "candidate goal reached; hidden goal false", plan, None,
                                    res.nodes_expanded))
            if ok:
                solved = SolvedRecord(task.id, iteration, g.to_pddl(), res.actions)
                self.solved_goals.append(GoalExample(task.language, g))
                break
        record = TaskRecord(task.id, iteration, solved is not None, tuple(g.to_pddl() for g in goals),
                            tuple(rejections), (), tuple(attempts))
        return TaskOutcome(record, solved, tuple(rejections), len(goals))


def run_lowlevel_only(
    tasks: Sequence[Task], env: LearningEnvironment, llm: LLM, config: BaselineConfig = BaselineConfig(),
    on_event: Callable[..., None] | None = None,
) -> BaselineResult:
    return run_rounds(LowLevelOnly(tasks, env, llm, config), tasks, llm, config, on_event)


__all__ = ["NAME", "LowLevelOnly", "run_lowlevel_only"]
