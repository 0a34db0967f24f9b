"""Baseline 3 — Code Policy Prediction (Voyager-like): the LLM writes Python skills over an
imperative API of the environment and the calls for each task; skills that run are kept in a
library shown to later prompts. No planner, no operator library.

Per round (the baselines' one loop, ``ada.baselines.rounds``), for every task not yet solved:

1. **write** — prompt (``ada.prompts.baseline_code``): the environment's API (``code_api.api_doc``:
   queries such as ``objects_of_type(t)``, ``agent_location()``, ``inventory()`` and the primitive
   actions ``move_to``, ``pick_up``, ``place_down``, ``mine``, ``craft`` — for ALFRED ``goto``,
   ``pickup``, ``put``, ...), the rules, the skill library (verified skills, at most
   ``max_prompt_skills``, most recently verified first, shown sorted by name), few-shot examples
   (the constructed decomposition examples Ada gets — plans over the initial library only —
   written as programs; ALFRED's on the toy kitchen), the goal in language and the initial state. Request
   kind ``other`` keyed ``code:<task id>``, ``n_code_samples`` completions (one program each).
   The library shown is the one the tasks before (in earlier rounds and earlier in this round) left,
   as in Voyager, so the requests are asked one task at a time (each task's samples together); with
   ``max_prompt_skills=0`` they are independent and the round is one ``LLM.answer_all`` batch
   (``results.answered``);
2. **parse** — the tolerant parser (``parse_code_completion``); no code -> a recorded rejection;
3. **run** — in the sandbox (``ada.baselines.sandbox``: static check, separate process with a
   step budget, memory, action and file-descriptor limits, restricted builtins, CPU / wall-clock
   safety nets), with the whole library defined first (the program may redefine a skill); the
   child owns a copy of the simulator and returns the trace of primitive actions;
4. **verify and judge** — the trace is replayed in the real simulator (a step it rejects:
   ``invalid-trace``); the *hidden* goal is checked on the state after the trace (also when the
   program raised after its last action); best-of over the programs. A program stopped by a
   safety net (``cpu-timeout`` / ``wall-timeout``) is never judged — where the clock cut its trace
   depends on the machine —: its attempt fails with ``non-reproducible: <status>``
   (``ada.core.work.NON_REPRODUCIBLE``) and none of its skills is kept;
5. **keep skills** — a new or changed skill (top-level function) joins the library (replacing a
   skill of the same name) when it was called, never raised, and the program's trace replayed
   (``keep_rule="ran"``, the default), or only when the program also solved its task
   (``keep_rule="solved"``). Others are recorded as rejected with the reason (``not-called``,
   ``raised``, ``program-<status>``, ``task-not-solved``).

``Attempt``: ``goal`` the program text, ``failure`` the sandbox status (``step-limit``, ``memory``,
``forbidden-import``, ``exception``, ...), ``hidden-goal-not-reached`` / ``invalid-trace``, or
``non-reproducible: cpu-timeout`` / ``non-reproducible: wall-timeout`` (counted apart from the
failures in ``failures_by_reason``), ``message`` the sandbox's message and traceback excerpt,
``plan`` the primitive actions.
"""

from __future__ import annotations

from typing import Callable, Sequence

from ada.baselines.code_api import WORLDS, api_doc, world_spec_for
from ada.baselines.config import BaselineConfig
from ada.baselines.results import BaselineResult, Skill, SolvedRecord
from ada.baselines.rounds import RoundSystem, TaskOutcome, run_rounds
from ada.baselines.sandbox import SandboxResult, run_program
from ada.baselines.search import goal_holds
from ada.core.env import Task
from ada.core.work import NON_REPRODUCIBLE
from ada.envs.base import LearningEnvironment
from ada.llm import LLM, ChatRequest, ChatResponse, RequestTag
from ada.learner.state import Attempt, TaskRecord
from ada.baselines.subgoals import constructed_plan_examples
from ada.prompts.baseline_code import CodeExample, CodeParse, SkillSource, build_code_messages, parse_code_completion
from ada.prompts.baseline_subgoals import render_facts

NAME = "code-policy"
KEY_PREFIX = "code:"


def state_text(task: Task, env: LearningEnvironment) -> str:
    """The initial state as the model sees it: the facts (static map facts left out)."""
    return render_facts(task.problem, env.static_predicates, prefix="")


def constructed_code_examples(env: LearningEnvironment, config: BaselineConfig, api: str) -> tuple[CodeExample, ...]:
    """Ada's constructed decomposition examples (initial library only) written as programs
    (Mini Minecraft and ALFRED; no examples for other APIs)."""
    if api == "minecraft":
        from ada.baselines.minecraft_code import program_from_plan
    elif api == "alfred":
        from ada.baselines.alfred_code import program_from_plan
    else:
        return ()

    return tuple(
        CodeExample(e.goal, program_from_plan(e.plan, env.initial_library).render(),
                    render_facts(problem, env.static_predicates, prefix=""))  # type: ignore[arg-type]
        for e, problem in constructed_plan_examples(env, config.seed, 3)
    )


def _shown(library: dict[str, Skill], limit: int) -> tuple[SkillSource, ...]:
    recent = list(library.values())[-limit:] if limit > 0 else []
    return tuple(SkillSource(s.name, s.source, 0, s.doc) for s in sorted(recent, key=lambda s: s.name))


def _replay(sim, actions) -> tuple[bool, object, str]:
    state = sim.initial_state()
    for k, a in enumerate(actions):
        out = sim.step(state, a)
        if not out.ok:
            return False, state, f"step {k} {a.to_pddl()}: {out.reason}"
        state = out.state
    return True, state, ""


def code_request(llm: LLM, task: Task, env: LearningEnvironment, doc: str, library: dict[str, Skill],
                 examples: Sequence[CodeExample], config: BaselineConfig, it: int) -> ChatRequest:
    """The request of ``task`` in round ``it``: the API, the library's skills as they are now (at most
    ``max_prompt_skills``), the examples, the goal and the initial state."""
    msgs = build_code_messages(task.language, state_text(task, env), doc, _shown(library, config.max_prompt_skills),
                               examples)
    return llm.request(msgs, tag=RequestTag("other", KEY_PREFIX + task.id, it), n=config.n_code_samples,
                       temperature=config.temperature)


class CodePolicy(RoundSystem):
    """Programs from the LLM, run in the sandbox against the environment's API; skills that pass
    join the library (module docstring)."""

    name = NAME

    def __init__(self, tasks: Sequence[Task], env: LearningEnvironment, llm: LLM, config: BaselineConfig):
        self.env, self.llm, self.config = env, llm, config
        # a task's prompt shows the library as the tasks before it (also in this round) left it: the
        # requests can be one batch only when it shows no skill (max_prompt_skills=0); else one
        # task at a time
        self.batch = config.max_prompt_skills == 0
        self.library: dict[str, Skill] = {}
        if tasks:
            self.api = world_spec_for(env.simulator(tasks[0])).api
            self.doc = api_doc(self.api)
            self.api_names = WORLDS[self.api].api_names()
            self.examples = constructed_code_examples(env, config, self.api)

    def begin(self, iteration: int) -> None:
        self.proposed: list[str] = []
        self.accepted: list[str] = []
        self.skill_rejections: list[str] = []

    def request(self, task: Task, iteration: int) -> ChatRequest:
        return code_request(self.llm, task, self.env, self.doc, self.library, self.examples, self.config, iteration)

    def solve(self, task: Task, answer: ChatResponse | None, iteration: int) -> TaskOutcome:
        env, library, config = self.env, self.library, self.config
        attempts: list[Attempt] = []
        rejections: list[str] = []
        programs: list[str] = []
        solved = None
        seen: set[str] = set()
        for text in (c.text for c in answer.completions):
            if not text.strip():
                rejections.append("no-proposal: empty completion")
                continue
            parsed = parse_code_completion(text)
            if parsed.empty:
                rejections.append("parse-error: " + ("; ".join(str(x) for x in parsed.issues) or "no code")[:200])
                continue
            if parsed.source in seen:
                continue
            seen.add(parsed.source)
            programs.append(parsed.source)
            sim = env.simulator(task)
            result = run_program(world_spec_for(sim), "\n\n".join(s.source for s in parsed.skills), parsed.main,
                                 tuple(SkillSource(s.name, s.source) for s in library.values()), config.limits,
                                 api_names=self.api_names)
            replayed, final, why = _replay(sim, result.actions)
            # a trace cut by a clock is not judged: its length depends on the machine
            success = result.reproducible and replayed and goal_holds(sim, final, task.problem.goal, env.vocabulary)
            attempts.append(_attempt(parsed, result, replayed, why, success))
            new_skills = [s for s in parsed.skills if s.name not in library or library[s.name].source != s.source]
            self.proposed.extend(s.name for s in new_skills)
            for s in new_skills:
                verdict = _keep(s, result, replayed, success, config.keep_rule)
                if verdict is None:
                    library.pop(s.name, None)  # re-insert: most recently verified last
                    library[s.name] = Skill(s.name, s.source, iteration, task.id, s.doc)
                    self.accepted.append(s.name)
                else:
                    self.skill_rejections.append(verdict)
            if success:
                solved = SolvedRecord(task.id, iteration, parsed.source, result.actions)
                break
        record = TaskRecord(task.id, iteration, solved is not None, tuple(programs), tuple(rejections), (),
                            tuple(attempts))
        return TaskOutcome(record, solved, tuple(rejections))

    def round_fields(self) -> dict:
        return {"n_candidates": len(self.proposed), "names_proposed": tuple(dict.fromkeys(self.proposed)),
                "accepted": tuple(dict.fromkeys(self.accepted)), "rejected": self.skill_rejections,
                "library_size": len(self.library)}

    def event_fields(self) -> dict:
        return {"library": len(self.library)}

    def skills(self) -> tuple[Skill, ...]:
        return tuple(self.library.values())


def run_code_policy(
    tasks: Sequence[Task], env: LearningEnvironment, llm: LLM, config: BaselineConfig = BaselineConfig(),
    on_event: Callable[..., None] | None = None,
) -> BaselineResult:
    return run_rounds(CodePolicy(tasks, env, llm, config), tasks, llm, config, on_event)


def _attempt(parsed: CodeParse, result: SandboxResult, replayed: bool, why: str, success: bool) -> Attempt:
    plan = tuple(a.to_pddl() for a in result.actions)
    if not result.reproducible:
        failure, message = f"{NON_REPRODUCIBLE}: {result.status}", result.describe()
    elif success:
        failure, message = "", ("" if result.ok else f"solved, then {result.describe()}")
    elif not replayed:
        failure, message = "invalid-trace", why
    elif not result.ok:
        failure, message = result.status, result.describe()
    else:
        failure, message = "hidden-goal-not-reached", f"the program ran ({len(plan)} actions); hidden goal false"
    return Attempt(parsed.source, success, failure, message[:2000], plan, result.line or None, 0)


def _keep(skill: SkillSource, result: SandboxResult, replayed: bool, success: bool, rule: str) -> str | None:
    """None if the skill joins the library, else the rejection reason."""
    run = result.skill(skill.name)
    if not result.reproducible:
        return f"program-{NON_REPRODUCIBLE}: {skill.name} ({result.status})"
    if not result.skill_runs and not result.ok:
        return f"program-{result.status}: {skill.name}"
    if not replayed:
        return f"invalid-trace: {skill.name}"
    if run is None or run.calls == 0:
        return f"not-called: {skill.name}"
    if run.raises:
        return f"raised: {skill.name} raised in {run.raises} of {run.calls} calls"
    if rule == "solved" and not success:
        return f"task-not-solved: {skill.name}"
    return None


__all__ = ["KEY_PREFIX", "NAME", "CodePolicy", "code_request", "constructed_code_examples", "run_code_policy", "state_text"]
