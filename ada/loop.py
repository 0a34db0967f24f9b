"""The Ada learning loop (Algorithm 1): one iteration is a function ``LearnerState -> LearnerState``.

Per iteration, for the tasks not yet solved:

1. **decompose** — the LLM writes plan sketches (``n_plan_samples`` per task); action names not in
   the library are the operators to define, with their uses as examples;
2. **define operators** — per new name, up to ``n_definitions`` distinct PDDL definitions, repaired
   (``ada.repair``) and named ``name_k``; what repair rejects is recorded with its reason;
3. **propose goals** — per task, up to ``n_goals`` distinct candidate goals, repaired likewise;
4. **plan and execute** — bi-level planning (``ada.bilevel.solve_task``) with the library plus all
   candidates, for each candidate goal in turn until the hidden goal holds (best-of);
5. **score** — per candidate, ``b`` (uses in high-level plans) and ``s`` (subgoals achieved);
   ``ada.scoring`` keeps it or rejects it with the reason. Accepted operators join the library;
   solved tasks leave the pool and become prompt examples.

The LLM is the only side effect and is passed in (cached, replayed or live); everything else is a
pure function of the state, the tasks, the environment and the seed. Randomness (example sampling)
comes from ``random.Random`` seeded by sha256 of (seed, iteration, purpose), so results never depend
on Python's hash seed.
"""

from __future__ import annotations

import hashlib
import random
from collections import Counter
from dataclasses import dataclass, field, replace
from typing import Callable, Iterable, Sequence

from ada.bilevel import TaskResult, solve_task
from ada.core.domain import Library, Operator
from ada.core.env import Task
from ada.core.formula import Formula
from ada.core.problem import PlanStep
from ada.core.work import NON_REPRODUCIBLE, Work, total_work
from ada.environments import LearningEnvironment
from ada.llm import LLM, RequestTag
from ada.lowlevel.policy import Policy
from ada.planning.budget import PlanningBudget
from ada.prompts import (
    DecompositionExample,
    GoalExample,
    build_decompose_messages,
    build_goal_messages,
    build_operator_messages,
    constructed_examples,
    distinct_definitions,
    example_from_solved,
    formula_key,
    new_operator_usages,
    parse_decomposition,
    parse_goal_completion,
    parse_operator_completions,
    sample_examples,
    supervised_goal_examples,
)
from ada.repair import repair_goal, repair_operator
from ada.scoring import OperatorCounts, ScoringConfig, verdict


# ----------------------------------------------------------------------------- configuration


@dataclass(frozen=True, slots=True)
class AdaConfig:
    """Loop settings. Defaults follow the paper (gpt-3.5-turbo-16k, temperature 1.0, 4 goal
    samples, 4 decompositions, 3 definitions per name, 2 iterations, best-of)."""

    iterations: int = 2
    n_plan_samples: int = 4
    n_goals: int = 4
    goal_completions: int = 4
    """Completions asked per goal request — the paper's 4 goal samples; each may hold up to
    ``n_goals`` goals, and the first ``n_goals`` distinct ones are kept."""
    n_definitions: int = 3
    operator_completions: int = 3
    """Completions per operator request — the paper's 3 definitions per name; each completion may
    hold up to ``n_definitions`` definitions, and the first ``n_definitions`` distinct ones (after
    repair) become candidates."""
    goal_supervision: float = 0.1
    n_solved_examples: int = 5
    n_goal_examples: int = 10
    n_constructed_examples: int = 3
    max_usages: int = 10
    temperature: float = 1.0
    seed: int = 0
    scoring: ScoringConfig = ScoringConfig()
    planning: PlanningBudget = PlanningBudget()
    """The high-level planner's work budget (evaluations, grounding steps) — what ends a hopeless
    search — and its wall-clock safety net (a hit is recorded as non-reproducible, never as
    unsolved; ``ada.planning.budget``)."""
    balance: str = "drop"
    """How repair treats a delete effect the precondition does not require (``ada.repair``):
    ``drop`` it (default: deleting a false atom changes nothing in STRIPS), ``reject`` the operator,
    or ``off``."""
    operator_retries: int = 6
    """After a step whose (learned or candidate) operator missed its subgoal, plan the same goal
    again without that operator, at most this many times per goal (the authors' planner likewise
    made several attempts over subsets of the operators; ``ada evaluate`` uses the same 6). Every
    attempt counts towards scoring. With direct execution several wrong definitions of one name
    (a coal-less recipe, then one at the wrong station) may have to fail before the right one is
    tried: with 2 retries the published Crafting replay never used its coal-ful iron-ingot
    definition and stopped at 95 solved tasks, with 6 it does (docs/reproduction.md)."""
    learning_budget: int | None = None
    """Low-level node budget per step while learning (the executions that score candidates);
    None: the environment's ``learning_budget`` (Mini Minecraft: 1), else its ``low_level_budget``,
    which evaluation and the baselines use. 1 is
    direct execution: a step counts as achieved only if the one primitive action it names achieves
    its effects — the authors' published Mini Minecraft runs (their motion-plan records show no
    sampled low-level trajectory for any step). A larger budget lets the search repair a definition
    that leaves out a precondition (a recipe without its coal), which then gets accepted."""
    supervised_ids: tuple[str, ...] | None = None
    """The goal-supervised tasks (their true goals are prompt examples and their planning goal).
    None: a ``goal_supervision`` fraction drawn with the seed."""

    def to_dict(self) -> dict:
        d = {f: getattr(self, f) for f in self.__dataclass_fields__ if f not in ("scoring", "planning")}
        d["scoring"] = {"tau_b": self.scoring.tau_b, "tau_r": self.scoring.tau_r}
        d["planning"] = {"max_evaluations": self.planning.max_evaluations,
                         "max_grounding": self.planning.max_grounding,
                         "safety_seconds": self.planning.safety_seconds}
        return d

    @staticmethod
    def from_dict(d: dict) -> "AdaConfig":
        d = dict(d)
        s = d.pop("scoring", {})
        p = d.pop("planning", {})
        d.pop("planner_timeout", None)  # runs before work budgets: a wall-clock limit, now a safety net
        if d.get("supervised_ids") is not None:
            d["supervised_ids"] = tuple(d["supervised_ids"])
        return AdaConfig(**d, scoring=ScoringConfig(**s), planning=PlanningBudget(**p))


PUBLISHED_REPLAY = dict(goal_completions=4, operator_completions=3, n_plan_samples=5)
# (operator_completions: the published files hold one definition per completion, 3 per name)
"""Overrides for replaying the authors' published runs (their files hold 4 goal completions,
up to 5 decompositions and 3 operator completions per key, one proposal each)."""


def rng_for(seed: int, *parts: object) -> random.Random:
    h = hashlib.sha256(repr((seed, *parts)).encode()).digest()
    return random.Random(int.from_bytes(h[:8], "big"))


# ----------------------------------------------------------------------------- state


@dataclass(frozen=True, slots=True)
class Candidate:
    """One proposed operator definition (or a proposal that repair rejected: ``operator=None``)."""

    name: str
    base: str
    iteration: int
    operator: Operator | None
    status: str  # "accepted" | "rejected"
    reason: str
    b: int = 0
    s: int = 0
    repairs: tuple[str, ...] = ()
    source: str = ""


@dataclass(frozen=True, slots=True)
class SolvedTask:
    task_id: str
    iteration: int
    language: str
    goal: Formula
    plan: tuple[PlanStep, ...]


@dataclass(frozen=True, slots=True)
class Attempt:
    goal: str
    success: bool
    failure: str
    message: str
    plan: tuple[str, ...]
    failed_step: int | None
    nodes_expanded: int
    excluded: tuple[str, ...] = ()
    """Operators left out of this attempt because they failed in an earlier one."""
    outcomes: tuple[tuple[str, bool], ...] = ()
    """(operator, subgoal achieved?) for every step tried: the scoring's b and s."""
    work: Work = Work()
    """Planner and low-level work of this attempt (deterministic counts)."""

    @property
    def non_reproducible(self) -> bool:
        """A call of this attempt (planner, sandbox) hit a wall-clock safety net."""
        return self.failure.startswith(NON_REPRODUCIBLE)


@dataclass(frozen=True, slots=True)
class TaskRecord:
    task_id: str
    iteration: int
    solved: bool
    goals: tuple[str, ...]
    goal_rejections: tuple[str, ...]
    sketches: tuple[tuple[str, ...], ...]
    attempts: tuple[Attempt, ...]

    @property
    def non_reproducible(self) -> bool:
        """Some attempt hit a wall-clock safety net (the record may differ on another machine)."""
        return any(a.non_reproducible for a in self.attempts)

    @property
    def work(self) -> Work:
        return total_work(a.work for a in self.attempts)


@dataclass(frozen=True, slots=True)
class IterationSummary:
    iteration: int
    n_tasks: int
    solved_before: int
    solved_after: int
    names_proposed: tuple[str, ...]
    n_candidates: int
    accepted: tuple[str, ...]
    rejected_by_reason: tuple[tuple[str, int], ...]
    goals_rejected_by_reason: tuple[tuple[str, int], ...]
    llm_calls: int
    prompt_tokens: int
    completion_tokens: int
    library_size: int
    non_reproducible: tuple[str, ...] = ()
    """Tasks with an attempt that hit a wall-clock safety net (never counted as unsolved: their
    outcome depends on the machine). Empty on any idle run of the shipped benchmarks."""
    work: Work = Work()
    """Planner and low-level work of the iteration's attempts."""


@dataclass(frozen=True, slots=True)
class LearnerState:
    iteration: int
    library: Library
    candidates: tuple[Candidate, ...] = ()
    policy: Policy = field(default_factory=Policy.empty)
    solved: tuple[SolvedTask, ...] = ()
    history: tuple[IterationSummary, ...] = ()

    @property
    def solved_ids(self) -> frozenset[str]:
        return frozenset(s.task_id for s in self.solved)


@dataclass(frozen=True, slots=True)
class IterationReport:
    summary: IterationSummary
    candidates: tuple[Candidate, ...]
    tasks: tuple[TaskRecord, ...]


def initial_state(env: LearningEnvironment) -> LearnerState:
    return LearnerState(0, env.initial_library, policy=Policy.empty(c.name for c in env.vocabulary.constants))


# ----------------------------------------------------------------------------- helpers


def base_name(name: str) -> str:
    """``mine-wood_2`` -> ``mine-wood``."""
    head, sep, tail = name.rpartition("_")
    return head if sep and tail.isdigit() and head else name


def known_names(library: Library) -> set[str]:
    names = set(library.names())
    return names | {base_name(n) for n in names}


def _next_names(base: str, taken: set[str], k: int) -> list[str]:
    out, i = [], 0
    while len(out) < k:
        n = f"{base}_{i}"
        if n not in taken:
            out.append(n)
            taken.add(n)
        i += 1
    return out


Event = Callable[..., None]


def _noop(*_a, **_k) -> None:
    return None


# ----------------------------------------------------------------------------- the iteration


def run_iteration(
    state: LearnerState,
    tasks: Sequence[Task],
    env: LearningEnvironment,
    llm: LLM,
    config: AdaConfig = AdaConfig(),
    on_event: Event = _noop,
) -> tuple[LearnerState, IterationReport]:
    """One iteration of Ada over ``tasks`` (the training pool). Returns the new state and a report."""
    it = state.iteration
    usage0 = llm.usage()
    solved_ids = state.solved_ids
    unsolved = [t for t in tasks if t.id not in solved_ids]
    vocab = env.vocabulary
    library = state.library

    # ---- 1. decompose
    constructed = _constructed_examples(env, config)
    solved_pool = [example_from_solved(s.language, s.plan) for s in state.solved]
    sketches: dict[str, list] = {}
    for i, t in enumerate(unsolved):
        rng = rng_for(config.seed, it, "decompose", t.id)
        examples = tuple(constructed) + sample_examples(solved_pool, config.n_solved_examples, rng)
        msgs = build_decompose_messages(t.language, t.problem, examples, spec=env.state_spec)
        req = llm.request(msgs, tag=RequestTag("decompose", t.id, it), n=config.n_plan_samples,
                          temperature=config.temperature)
        sketches[t.id] = [parse_decomposition(c.text) for c in llm.complete(req).completions]
        on_event("decompose", iteration=it, done=i + 1, total=len(unsolved))
    usages = new_operator_usages(
        (sk for t in unsolved for sk in sketches[t.id]), known_names(library), max_examples=config.max_usages
    )

    # ---- 2. define operators
    taken = {c.name for c in state.candidates} | set(library.names())
    proposals: list[Candidate] = []
    examples_ops = tuple(env.initial_library) + tuple(o for o in library if o.name not in env.initial_library)
    for j, (name, uses) in enumerate(usages.items()):
        msgs = build_operator_messages(name, uses, vocab, examples_ops, n_definitions=config.n_definitions,
                                       max_usages=config.max_usages)
        req = llm.request(msgs, tag=RequestTag("operator", name, it), n=config.operator_completions,
                          temperature=config.temperature)
        resp = llm.complete(req)
        texts = [c.text for c in resp.completions if c.finish_reason != "no_proposal"]
        proposals.extend(_define(name, texts, env, config, it, taken, resp.provenance.source))
        on_event("define", iteration=it, done=j + 1, total=len(usages), name=name)
    candidates = [c for c in proposals if c.operator is not None]
    cand_library = library.with_operators(c.operator for c in candidates)

    # ---- 3. propose goals
    goal_examples = _goal_examples(tasks, state, config, it)
    supervised = {t.id for t in supervised_tasks(tasks, config)}
    goals: dict[str, tuple[Formula, ...]] = {}
    goal_rejections: dict[str, tuple[str, ...]] = {}
    for i, t in enumerate(unsolved):
        if t.id in supervised:  # its goal is the supervision: no goal proposal needed
            goals[t.id], goal_rejections[t.id] = (t.problem.goal,), ()
            continue
        msgs = build_goal_messages(t.language, t.problem, vocab, goal_examples, n_goals=config.n_goals,
                                   spec=env.state_spec)
        req = llm.request(msgs, tag=RequestTag("goal", t.id, it), n=config.goal_completions,
                          temperature=config.temperature)
        goals[t.id], goal_rejections[t.id] = _goals(
            [c.text for c in llm.complete(req).completions], t, env, config)
        on_event("goals", iteration=it, done=i + 1, total=len(unsolved))

    # ---- 4. plan and execute (best-of over candidate goals)
    planner = env.planner(config.planning)
    policy = state.policy
    learning_budget = config.learning_budget if config.learning_budget is not None else env.learning_budget
    records: list[TaskRecord] = []
    newly: list[SolvedTask] = []
    outcomes: list[tuple[str, bool]] = []
    for i, t in enumerate(unsolved):
        attempts: list[Attempt] = []
        solved = False
        for g in goals[t.id]:
            result, policy, tried = attempt_goal(t, g, cand_library, env, planner, policy, config,
                                                 budget=learning_budget)
            attempts.extend(tried)
            outcomes.extend(o for a in tried for o in a.outcomes)
            if result.success:
                solved = True
                newly.append(SolvedTask(t.id, it, t.language, g, result.plan.steps if result.plan else ()))
                break
        records.append(TaskRecord(
            t.id, it, solved, tuple(g.to_pddl() for g in goals[t.id]), goal_rejections[t.id],
            tuple(tuple(s.to_pddl() for s in sk.steps) for sk in sketches[t.id]), tuple(attempts),
        ))
        on_event("plan", iteration=it, done=i + 1, total=len(unsolved), solved=len(newly))

    # ---- 5. score
    counts = {c.name: OperatorCounts(c.name) for c in candidates}
    for name, achieved in outcomes:
        if name in counts:
            counts[name] = counts[name].add(achieved)
    scored: list[Candidate] = []
    for c in proposals:
        if c.operator is None:
            scored.append(c)
            continue
        v = verdict(counts[c.name], config.scoring)
        scored.append(replace(c, status="accepted" if v.accepted else "rejected", reason=v.reason, b=v.b, s=v.s))
    accepted = [c for c in scored if c.status == "accepted"]
    new_library = library.with_operators(c.operator for c in accepted)

    usage1 = llm.usage()
    rejected = Counter(c.reason.split(":")[0] for c in scored if c.status == "rejected")
    goal_rej = Counter(r.split(":")[0] for rs in goal_rejections.values() for r in rs)
    summary = IterationSummary(
        iteration=it,
        n_tasks=len(tasks),
        solved_before=len(solved_ids),
        solved_after=len(solved_ids) + len(newly),
        names_proposed=tuple(usages),
        n_candidates=len(candidates),
        accepted=tuple(c.name for c in accepted),
        rejected_by_reason=tuple(sorted(rejected.items())),
        goals_rejected_by_reason=tuple(sorted(goal_rej.items())),
        llm_calls=usage1.calls - usage0.calls,
        prompt_tokens=usage1.prompt_tokens - usage0.prompt_tokens,
        completion_tokens=usage1.completion_tokens - usage0.completion_tokens,
        library_size=len(new_library),
        non_reproducible=tuple(r.task_id for r in records if r.non_reproducible),
        work=total_work(r.work for r in records),
    )
    new_state = LearnerState(
        it + 1, new_library, state.candidates + tuple(scored), policy, state.solved + tuple(newly),
        state.history + (summary,),
    )
    return new_state, IterationReport(summary, tuple(scored), tuple(records))


def _constructed_examples(env: LearningEnvironment, config: AdaConfig) -> tuple[DecompositionExample, ...]:
    if not env.example_problems or config.n_constructed_examples <= 0:
        return ()
    return constructed_examples(
        list(env.example_problems), env.initial_library, env.vocabulary, spec=env.state_spec,
        rng=rng_for(config.seed, "constructed"), n=config.n_constructed_examples, hide_types=env.hide_types,
    )


def supervised_tasks(tasks: Sequence[Task], config: AdaConfig) -> tuple[Task, ...]:
    """The goal-supervised tasks: ``config.supervised_ids``, else a seeded ``goal_supervision`` fraction."""
    if config.supervised_ids is not None:
        wanted = set(config.supervised_ids)
        return tuple(t for t in tasks if t.id in wanted)
    examples = supervised_goal_examples(list(tasks), config.goal_supervision, rng_for(config.seed, "supervision"))
    chosen = []
    for ex in examples:
        t = next(t for t in sorted(tasks, key=lambda t: t.id) if t.language == ex.language and t.problem.goal == ex.goal
                 and t not in chosen)
        chosen.append(t)
    return tuple(sorted(chosen, key=lambda t: t.id))


def _goal_examples(tasks: Sequence[Task], state: LearnerState, config: AdaConfig, it: int) -> tuple[GoalExample, ...]:
    supervised = [GoalExample(t.language, t.problem.goal) for t in supervised_tasks(tasks, config)]
    solved = [GoalExample(s.language, s.goal) for s in state.solved]
    rng = rng_for(config.seed, it, "goal-examples")
    extra = max(0, config.n_goal_examples - len(supervised))
    picked = rng.sample(solved, min(extra, len(solved))) if solved else []
    return tuple(supervised) + tuple(picked)


def _define(
    name: str, texts: list[str], env: LearningEnvironment, config: AdaConfig, it: int, taken: set[str], source: str
) -> list[Candidate]:
    """Parse, repair and de-duplicate the definitions of ``name``; rejected ones are kept as records."""
    out: list[Candidate] = []
    if not texts:
        return [Candidate(f"{name}#it{it}", name, it, None, "rejected", "no-proposal: the LLM gave no completion",
                          source=source)]
    parsed = parse_operator_completions(texts, name, max_definitions=None)
    for err in parsed.errors:
        out.append(Candidate(f"{name}#it{it}.block{err.index}", name, it, None, "rejected", f"parse-error: {err.error}",
                             source=source))
    if not parsed.definitions and not parsed.errors:
        out.append(Candidate(f"{name}#it{it}", name, it, None, "rejected",
                             "no-definition: the completion held no (:action ...) block", source=source))
    repaired: list[tuple[Operator, tuple[str, ...]]] = []
    for k, op in enumerate(parsed.definitions):
        r = repair_operator(op, env.vocabulary, static_predicates=env.static_predicates,
                            max_arity=env.max_arity, balance=config.balance)
        notes = tuple(str(d) for d in r.drops) + tuple(str(f) for f in r.fixes)
        if r.operator is None:
            out.append(Candidate(f"{name}#it{it}.def{k}", name, it, None, "rejected",
                                 f"repair: {r.rejected_reason} {r.rejected_detail}".strip(), repairs=notes, source=source))
        else:
            repaired.append((r.operator, notes))
    distinct = distinct_definitions([op for op, _ in repaired])[: config.n_definitions]
    keep = {id(op) for op in distinct}
    names = _next_names(name, taken, len(distinct))
    for (op, notes), new_name in zip(((o, n) for o, n in repaired if id(o) in keep), names):
        out.append(Candidate(new_name, name, it, op.renamed(new_name), "proposed", "", repairs=notes, source=source))
    return out


def _goals(texts: list[str], task: Task, env: LearningEnvironment, config: AdaConfig) -> tuple[tuple[Formula, ...], tuple[str, ...]]:
    seen: dict[str, Formula] = {}
    rejections: list[str] = []
    objects = {o.name: o.type for o in task.problem.objects}
    for text in texts:
        if not text.strip():
            rejections.append("no-proposal: empty completion")
            continue
        gp = parse_goal_completion(text, max_goals=config.n_goals)
        if not gp.goals:
            rejections.append("parse-error: no goal formula in the completion")
        for g in gp.goals:
            r = repair_goal(g, env.vocabulary, objects)
            if r.goal is None:
                rejections.append(f"repair: {r.rejected_reason} {r.rejected_detail}".strip())
                continue
            seen.setdefault(formula_key(r.goal), r.goal)
    return tuple(seen.values())[: config.n_goals], tuple(rejections)


def attempt_goal(
    task: Task, goal: Formula, library: Library, env: LearningEnvironment, planner, policy: Policy,
    config: AdaConfig, budget: int | None = None,
) -> tuple[TaskResult, Policy, list[Attempt]]:
    """Bi-level planning for one candidate goal; after a failed step of a non-initial operator,
    plan again without it (``config.operator_retries`` times at most). ``budget``: low-level node
    budget per step (None: ``env.low_level_budget``)."""
    budget = env.low_level_budget if budget is None else budget
    excluded: list[str] = []
    attempts: list[Attempt] = []
    lib = library
    for _ in range(config.operator_retries + 1):
        result, policy = solve_task(task, lib, env.simulator(task), planner, goal=goal,
                                    budget=budget, policy=policy,
                                    timeout=config.planning.safety_seconds, vocabulary=env.vocabulary)
        attempts.append(_attempt(result, tuple(excluded)))
        if result.success or result.failed_step is None or not result.steps:
            break
        failed = result.steps[-1].operator
        if failed in env.initial_library or result.failure is None or result.failure.value != "subgoal-failed":
            break
        excluded.append(failed)
        lib = lib.without([failed])
    return result, policy, attempts


def _attempt(r: TaskResult, excluded: tuple[str, ...] = ()) -> Attempt:
    return Attempt(
        goal=r.goal.to_pddl(),
        success=r.success,
        failure="" if r.failure is None else r.failure.value,
        message=r.message,
        plan=tuple(s.to_pddl() for s in r.plan.steps) if r.plan is not None else (),
        failed_step=r.failed_step,
        nodes_expanded=r.nodes_expanded,
        excluded=excluded,
        outcomes=tuple((o.operator, o.achieved) for o in r.operator_outcomes if o.attempted),
        work=r.work,
    )


def learn(
    tasks: Sequence[Task],
    env: LearningEnvironment,
    llm: LLM,
    config: AdaConfig = AdaConfig(),
    state: LearnerState | None = None,
    on_iteration: Callable[[LearnerState, IterationReport], None] | None = None,
    on_event: Event = _noop,
) -> LearnerState:
    """Run iterations until ``config.iterations`` are done or every task is solved."""
    state = state if state is not None else initial_state(env)
    while state.iteration < config.iterations and len(state.solved_ids) < len(tasks):
        state, report = run_iteration(state, tasks, env, llm, config, on_event)
        if on_iteration is not None:
            on_iteration(state, report)
    return state
