"""Bi-level planning and execution: a high-level plan over an operator library, refined step by step
by low-level search in the simulator, judged by the hidden goal.

``solve_task`` is the one entry point:

1. **plan** — the planner gets the domain (vocabulary + library) and the problem with its goal
   replaced by the candidate goal and its init replaced by Φ(initial state) (``init="simulator"``,
   the default: the agent plans from what it observes) or kept (``init="problem"``);
2. **refine** — for each high-level step, the operator's effects grounded with the step's arguments
   are the subgoal (add-after-delete: an atom both added and deleted is added); the low-level search
   (``ada.lowlevel.search_subgoal``: learned policy first, then BFS within ``budget``) looks for
   primitive actions reaching it from the current simulator state; a step whose effects already
   hold is achieved with no actions;
3. **execute** — the actions found are run in the simulator and the state advances;
4. **judge** — after the last step the *hidden* goal (``task.problem.goal``) is checked on Φ of the
   final state. The agent never used it (unless no candidate goal was given: then the hidden goal is
   also the planning goal, the "ground-truth goal" setting).

When a step's subgoal cannot be reached, the task fails at that step — or, with ``replan=True``,
the planner is called again from the current state (at most ``max_replans`` times). The paper does
not replan; the default is off.

Every outcome is decided by work: the planner's work budget, the low-level node ``budget``, the
number of replans. ``timeout`` is only the wall-clock safety net of each planner call; a call that
hits it ends the task as ``TaskFailure.NON_REPRODUCIBLE`` — not "unsolved": its outcome depends on
the machine (``ada.core.work``). ``TaskResult.work`` sums the work spent.

The policy is threaded through: ``solve_task`` returns the new policy next to the result.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Callable, Iterable, Literal as TypingLiteral

from ada.core.domain import Domain, Library, Operator, Vocabulary
from ada.core.env import Simulator, Task
from ada.core.evaluate import holds
from ada.core.formula import Formula, Literal
from ada.core.work import NON_REPRODUCIBLE, Work, total_work
from ada.core.problem import Plan, PlanStep, Problem
from ada.lowlevel.policy import DEFAULT_CONFIG, PolicyConfig, search_subgoal, simulate
from ada.lowlevel.policy import Policy
from ada.errors import SimulatorError
from ada.lowlevel.search import DEFAULT_BUDGET, FailureReason, SearchMethod, SearchResult
from ada.lowlevel.subgoal import as_subgoal, subgoal_holds
from ada.lowlevel.subgoal import Subgoal
from ada.planning.base import PlanResult, PlanStatus, Planner
from ada.planning.forbidden import forbid_steps


class TaskFailure(str, Enum):
    PLAN_NOT_FOUND = "plan-not-found"  # the planner did not solve the high-level problem
    UNKNOWN_OPERATOR = "unknown-operator"  # the plan names an operator the library lacks
    BAD_STEP = "bad-step"  # wrong number of arguments for the operator
    SUBGOAL_FAILED = "subgoal-failed"  # low-level search did not reach a step's subgoal
    EXECUTION_FAILED = "execution-failed"  # the simulator rejected actions the search had found
    HIDDEN_GOAL_NOT_REACHED = "hidden-goal-not-reached"  # every step done, the hidden goal false
    NON_REPRODUCIBLE = NON_REPRODUCIBLE  # a planner call hit the wall-clock safety net


@dataclass(frozen=True, slots=True)
class StepRecord:
    """One attempted high-level step. ``index`` is its position in plan number ``plan_index``."""

    index: int
    plan_index: int
    operator: str
    args: tuple[str, ...]
    subgoal: Subgoal
    success: bool
    nodes_expanded: int = 0
    actions: tuple[PlanStep, ...] = ()
    method: SearchMethod | None = None
    reason: str = ""


@dataclass(frozen=True, slots=True)
class OperatorOutcome:
    """For scoring: an operator appeared in a high-level plan; was its step tried, was it achieved?"""

    operator: str
    attempted: bool
    achieved: bool


@dataclass(frozen=True, slots=True)
class TaskResult:
    task_id: str
    success: bool  # the hidden goal holds after execution
    goal: Formula  # the goal the high-level planner was given
    plan_results: tuple[PlanResult, ...] = ()  # the first plan, then one per replan
    steps: tuple[StepRecord, ...] = ()
    failed_step: int | None = None  # index (within its plan) of the step that failed
    failure: TaskFailure | None = None
    message: str = ""
    nodes_expanded: int = 0
    actions: tuple[PlanStep, ...] = ()  # every primitive action executed, in order
    operator_outcomes: tuple[OperatorOutcome, ...] = ()
    planned_goal_reached: bool = False  # the candidate goal holds at the end
    timings: tuple[tuple[str, float], ...] = ()
    final_state: Any = field(default=None, compare=False)

    @property
    def plan_result(self) -> PlanResult | None:
        return self.plan_results[0] if self.plan_results else None

    @property
    def plan(self) -> Plan | None:
        r = self.plan_result
        return r.plan if r is not None else None

    @property
    def plan_status(self) -> PlanStatus | None:
        r = self.plan_result
        return r.status if r is not None else None

    def timing(self, phase: str) -> float:
        return sum(t for p, t in self.timings if p == phase)

    @property
    def non_reproducible(self) -> bool:
        return self.failure is TaskFailure.NON_REPRODUCIBLE

    @property
    def work(self) -> Work:
        """Planner work of every plan (cached results count the work that found them) plus the
        low-level nodes expanded."""
        return total_work(r.work for r in self.plan_results) + Work(lowlevel_nodes=self.nodes_expanded)


def ground_effects(operator: Operator, args: tuple[str, ...]) -> Subgoal:
    """The operator's effect literals under ``parameters := args`` (an atom both added and deleted
    is added, as in PDDL), sorted."""
    if len(args) != len(operator.parameters):
        raise ValueError(f"{operator.name} takes {len(operator.parameters)} arguments, got {len(args)}")
    binding = {p.name: a for p, a in zip(operator.parameters, args)}
    grounded = [e.substitute(binding) for e in operator.effects]
    added = {e.atom for e in grounded if e.positive}
    out = {Literal(a, True) for a in added}
    out |= {Literal(e.atom, False) for e in grounded if not e.positive and e.atom not in added}
    return tuple(sorted(out))


def _as_domain(domain: Domain | Library, vocabulary: Vocabulary | None) -> Domain:
    if isinstance(domain, Domain):
        return domain if vocabulary is None else Domain(vocabulary, domain.library)
    if vocabulary is None:
        raise ValueError("a Library needs its vocabulary (pass vocabulary=...)")
    return Domain(vocabulary, domain)


def _name_fixer(problem: Problem):
    """Map plan arguments back to the problem's object names when a planner changed their case."""
    names = {o.name for o in problem.objects}
    lower: dict[str, list[str]] = {}
    for n in names:
        lower.setdefault(n.lower(), []).append(n)

    def fix(arg: str) -> str:
        if arg in names:
            return arg
        c = lower.get(arg.lower(), [])
        return c[0] if len(c) == 1 else arg

    return fix


def solve_task(
    task: Task | Problem,
    domain: Domain | Library,
    simulator: Simulator,
    planner: Planner,
    goal: Formula | None = None,
    budget: int = DEFAULT_BUDGET,
    policy: Policy | None = None,
    timeout: float | None = None,
    *,
    vocabulary: Vocabulary | None = None,
    init: TypingLiteral["simulator", "problem"] = "simulator",
    initial_state: Any = None,
    replan: bool = False,
    max_replans: int = 2,
    config: PolicyConfig = DEFAULT_CONFIG,
    direct: Callable[[Operator, tuple[str, ...]], PlanStep] | None = None,
    forbidden: tuple[PlanStep, ...] = (),
) -> tuple[TaskResult, Policy]:
    """Plan over the library for ``goal`` (default: the hidden goal), refine and execute each step,
    and check the hidden goal. Returns (result, new policy). ``timeout``: the safety net of each
    planner call in seconds (None: the planner's default). ``direct``: *direct execution* — each
    step runs only the primitive action it names (``direct(operator, args)``; ``SimulatorError``:
    it names none) and is achieved iff its effects then hold; no search, no learned policy.
    ``forbidden``: ground steps the planner may not use (``ada.planning.forbidden``)."""
    t_start = time.perf_counter()
    problem = task.problem if isinstance(task, Task) else task
    task_id = task.id if isinstance(task, Task) else problem.name
    hidden = problem.goal
    dom = _as_domain(domain, vocabulary)
    vocab = dom.vocabulary
    planning_goal = goal if goal is not None else hidden
    policy = policy if policy is not None else Policy.empty(c.name for c in vocab.constants)
    state = initial_state if initial_state is not None else simulator.initial_state()
    fix = _name_fixer(problem)

    plan_results: list[PlanResult] = []
    steps: list[StepRecord] = []
    outcomes: list[OperatorOutcome] = []
    executed: list[PlanStep] = []
    nodes = 0
    t_plan = t_low = 0.0

    def finish(failure: TaskFailure | None, message: str = "", failed_step: int | None = None):
        atoms = simulator.abstract(state)
        objs = simulator.objects(state)
        success = failure is None and holds(hidden, atoms, objs, vocab.is_subtype)
        reached = holds(planning_goal, atoms, objs, vocab.is_subtype)
        if failure is None and not success:
            failure, message = TaskFailure.HIDDEN_GOAL_NOT_REACHED, "all steps achieved; hidden goal false"
        timings = (("plan", t_plan), ("lowlevel", t_low), ("total", time.perf_counter() - t_start))
        result = TaskResult(
            task_id, success, planning_goal, tuple(plan_results), tuple(steps), failed_step, failure,
            message, nodes, tuple(executed), tuple(outcomes), reached, timings, state,
        )
        return result, policy

    plan_index = 0
    while True:
        pinit = simulator.abstract(state) if (init == "simulator" or plan_index > 0) else problem.init
        hl_problem = Problem(problem.name, dom.name, problem.objects, frozenset(pinit), planning_goal)
        plan_dom, hl_problem = forbid_steps(dom, hl_problem, forbidden)
        t0 = time.perf_counter()
        pr = planner.plan(plan_dom, hl_problem, timeout)
        t_plan += time.perf_counter() - t0
        plan_results.append(pr)
        if pr.non_reproducible:
            return finish(TaskFailure.NON_REPRODUCIBLE, f"planner {pr.planner}: {pr.message}".strip())
        if not pr.solved or pr.plan is None:
            return finish(TaskFailure.PLAN_NOT_FOUND, f"planner {pr.planner}: {pr.status.value} {pr.message}".strip())

        plan_steps = [PlanStep(s.action, tuple(fix(a) for a in s.args)) for s in pr.plan.steps]
        failed: tuple[int, TaskFailure, str] | None = None
        for i, hl_step in enumerate(plan_steps):
            op = dom.library.get(hl_step.action)
            if op is None:
                failed = (i, TaskFailure.UNKNOWN_OPERATOR, f"no operator {hl_step.action!r} in the library")
                steps.append(StepRecord(i, plan_index, hl_step.action, hl_step.args, (), False, reason=failed[2]))
                outcomes.append(OperatorOutcome(hl_step.action, True, False))
                break
            try:
                subgoal = ground_effects(op, hl_step.args)
            except ValueError as e:
                failed = (i, TaskFailure.BAD_STEP, str(e))
                steps.append(StepRecord(i, plan_index, op.name, hl_step.args, (), False, reason=str(e)))
                outcomes.append(OperatorOutcome(op.name, True, False))
                break
            t0 = time.perf_counter()
            if direct is not None:
                res = execute_directly(simulator, state, subgoal, direct, op, hl_step.args)
            else:
                res, policy = search_subgoal(simulator, state, subgoal, budget, policy, config=config)
            t_low += time.perf_counter() - t0
            nodes += res.nodes_expanded
            if not res.success:
                reason = res.reason.value if res.reason is not None else "failed"
                steps.append(StepRecord(i, plan_index, op.name, hl_step.args, subgoal, False,
                                        res.nodes_expanded, (), res.method, reason))
                outcomes.append(OperatorOutcome(op.name, True, False))
                failed = (i, TaskFailure.SUBGOAL_FAILED, f"step {i} {hl_step.to_pddl()}: {reason}")
                break
            ok, new_state, _ = simulate(simulator, state, res.actions)
            if not ok:
                steps.append(StepRecord(i, plan_index, op.name, hl_step.args, subgoal, False,
                                        res.nodes_expanded, res.actions, res.method, "execution failed"))
                outcomes.append(OperatorOutcome(op.name, True, False))
                failed = (i, TaskFailure.EXECUTION_FAILED, f"step {i}: the simulator rejected the found actions")
                break
            state = new_state
            executed.extend(res.actions)
            steps.append(StepRecord(i, plan_index, op.name, hl_step.args, subgoal, True,
                                    res.nodes_expanded, res.actions, res.method))
            outcomes.append(OperatorOutcome(op.name, True, True))

        if failed is None:
            return finish(None)
        i_failed, kind, message = failed
        outcomes.extend(
            OperatorOutcome(dom.library.get(s.action).name if dom.library.get(s.action) else s.action, False, False)
            for s in plan_steps[i_failed + 1 :]
        )
        if kind is TaskFailure.SUBGOAL_FAILED and replan and plan_index < max_replans:
            plan_index += 1
            continue
        return finish(kind, message, i_failed)


def execute_directly(simulator: Simulator, state: Any, subgoal: Subgoal, direct, op: Operator,
                     args: tuple[str, ...]) -> SearchResult:
    """Run the one primitive action the step names; achieved iff the subgoal then holds."""
    try:
        action = direct(op, tuple(args))
    except SimulatorError:
        return SearchResult(False, (), 1, state, FailureReason.NO_NAMED_ACTION, SearchMethod.DIRECT)
    out = simulator.step(state, action)
    if out.ok and subgoal_holds(as_subgoal(subgoal), simulator.abstract(out.state)):
        return SearchResult(True, (action,), 1, out.state, None, SearchMethod.DIRECT)
    why = FailureReason.ACTION_INVALID if not out.ok else FailureReason.EFFECTS_NOT_ACHIEVED
    return SearchResult(False, (), 1, state, why, SearchMethod.DIRECT)


def operator_counts(
    results: Iterable[TaskResult], *, count_unattempted: bool = False
) -> dict[str, tuple[int, int]]:
    """Per operator, (b, s): b = times it appeared in a high-level plan, s = times its step's subgoal
    was achieved. Steps never tried (after an earlier step failed) count towards b only when
    ``count_unattempted``. Sorted by operator name."""
    b: Counter[str] = Counter()
    s: Counter[str] = Counter()
    for r in results:
        for o in r.operator_outcomes:
            if o.attempted or count_unattempted:
                b[o.operator] += 1
            if o.achieved:
                s[o.operator] += 1
    return {name: (b[name], s[name]) for name in sorted(b | s)}


def effect_subgoals(domain: Domain | Library, plan: Plan) -> tuple[tuple[str, Subgoal], ...]:
    """The subgoal of every step of ``plan`` (operator name, grounded effects); unknown operators
    raise ``KeyError``."""
    lib = domain.library if isinstance(domain, Domain) else domain
    out = []
    for step in plan.steps:
        op = lib.get(step.action)
        if op is None:
            raise KeyError(step.action)
        out.append((op.name, ground_effects(op, step.args)))
    return tuple(out)


__all__ = [
    "OperatorOutcome", "StepRecord", "TaskFailure", "TaskResult", "effect_subgoals", "ground_effects",
    "operator_counts", "solve_task",
]
