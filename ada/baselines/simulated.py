"""The baselines' simulated responder — a deterministic, seeded TEST DOUBLE (never an LLM).

The simulated model of ``ada.llm.simulated`` answers ``goal``/``decompose``/``operator`` requests
and gives a fixed text to kind ``other``. The Subgoal Prediction and Code Policy baselines ask kind
``other`` requests keyed ``subgoals:<task id>`` and ``code:<task id>``; this backend answers those
from the environment's ground truth and passes every other request to the wrapped simulated model.
**Its outputs, and any number measured with it, are never an LLM's**: every answer carries
``Provenance(backend="simulated", simulated=True)`` with ``baseline test double`` in its source,
and ``describe()`` says TEST DOUBLE.

Ground truth (:class:`BaselineOracle`): per task its problem and a true high-level plan over the
ground-truth library (Mini Minecraft: ``ada.envs.minecraft.ground_truth().plan(task)``; ALFRED:
``alfred_baseline_oracle``, plans over ``ada.envs.alfred.ground_truth_library()``; a PDDL world:
``pddl_baseline_oracle``, plans over the world's ground-truth domain).

- ``subgoals:<id>`` — the true answer is one subgoal per plan step: the step's positive effects,
  grounded (``ada.prompts.baseline_subgoals.subgoals_from_plan``);
- ``code:<id>`` — the true answer is the plan as a skill program (``ada.baselines.minecraft_code``;
  ALFRED: ``ada.baselines.alfred_code``; a PDDL world: ``ada.baselines.pddl_code``). On ALFRED and
  the PDDL worlds ``wrong_tool_or_station`` finds nothing to change (it rewrites mine/craft calls
  only), so it never applies there; nor, on a PDDL world, do the modes that rewrite a skill
  (``infinite_loop``, ``forbidden_import``, ``syntax_error``): its true programs define none.

Error modes, each drawn once per completion (``rng.random() < rate``, in the table's order) and
applied if it finds something to change; the provenance lists those applied. Rates are guesses,
not measurements.

Subgoals (:class:`SubgoalErrorRates`):

=======================  =======  =============================================================
mode                     default  effect
=======================  =======  =============================================================
``coarse``               0.30     only the mine/craft steps' subgoals (movement and pick-up left
                                  to the low-level search, as an LLM abstracts them away)
``missing_step``         0.15     one subgoal (never the last) dropped
``wrong_arg_types``      0.10     one atom's arguments rotated
``ambiguous_object``     0.15     a type constant swapped for a sibling (``Wood`` -> ``WoodPlank``)
``invented_predicate``   0.15     an atom over a predicate not in P added to one subgoal
``redundant_variant``    0.15     one subgoal repeated
``truncated``            0.10     text cut at 30-90 %, no ``<END>``, ``finish_reason="length"``
=======================  =======  =============================================================

Code (:class:`CodeErrorRates`):

=========================  =======  ===========================================================
mode                       default  effect
=========================  =======  ===========================================================
``missing_precondition``   0.15     one call dropped (a ``fetch`` if there is one; never the last)
``wrong_arg_types``        0.10     one call's arguments rotated
``wrong_tool_or_station``  0.10     a mine/craft call names another object of the task
``invented_api``           0.10     one call uses a function that does not exist
``infinite_loop``          0.05     ``go_to`` waits in a ``while`` loop for a move it never makes
``forbidden_import``       0.05     a skill imports ``time`` and sleeps
``redundant_variant``      0.10     one call repeated
``syntax_error``           0.05     a ``def`` line loses its colon
``truncated``              0.10     text cut at 30-90 %, ``finish_reason="length"``
=========================  =======  ===========================================================
"""

from __future__ import annotations

import copy
import hashlib
import random
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

from ada.baselines.minecraft_code import Call, Program, program_from_plan
from ada.core import Library, PlanStep, Problem
from ada.core.env import Task
from ada.errors import ConfigError, LLMError
from ada.llm import LLM
from ada.llm.backend import BaseBackend
from ada.llm.simulated import SimAnswer, SimulatedBackend, corrupt, stable_rng
from ada.llm.simulated.model import simulated_reply
from ada.llm.simulated.rates import RateTable, draw_modes
from ada.llm.simulated.sexpr import dumps, parse
from ada.llm.types import ChatRequest, RequestTag, SampleReply, canonical_json
from ada.prompts.baseline_subgoals import subgoals_from_plan
from ada.prompts.text import END_MARKER

SUBGOAL_PREFIX = "subgoals:"
CODE_PREFIX = "code:"


@dataclass(frozen=True, slots=True)
class SubgoalErrorRates(RateTable):
    coarse: float = 0.30
    missing_step: float = 0.15
    wrong_arg_types: float = 0.10
    ambiguous_object: float = 0.15
    invented_predicate: float = 0.15
    redundant_variant: float = 0.15
    truncated: float = 0.10


@dataclass(frozen=True, slots=True)
class CodeErrorRates(RateTable):
    missing_precondition: float = 0.15
    wrong_arg_types: float = 0.10
    wrong_tool_or_station: float = 0.10
    invented_api: float = 0.10
    infinite_loop: float = 0.05
    forbidden_import: float = 0.05
    redundant_variant: float = 0.10
    syntax_error: float = 0.05
    truncated: float = 0.10


# ----------------------------------------------------------------------------- ground truth


@dataclass(frozen=True)
class BaselineOracle:
    """Per task: its problem and a true high-level plan over ``library`` (the ground truth)."""

    problems: Mapping[str, Problem]
    plans: Mapping[str, tuple[PlanStep, ...]]
    library: Library
    constants: Mapping[str, str]
    predicates: Mapping[str, Sequence[str]]
    movement: tuple[str, ...] = ("move-to", "pick-up", "place-down")
    name: str = "baseline-oracle"
    code_api: str = "minecraft"
    """Which code API the true programs are written for (``minecraft``, ``alfred`` or ``pddl``)."""

    def plan(self, task_id: str) -> tuple[PlanStep, ...] | None:
        return self.plans.get(task_id)


class _CorruptOracle:
    """Adapter: ``corrupt.*`` functions want ``predicates()`` and ``constants()`` methods."""

    def __init__(self, oracle: BaselineOracle):
        self._o = oracle

    def predicates(self) -> Mapping[str, Sequence[str]]:
        return self._o.predicates

    def constants(self) -> Mapping[str, str]:
        return self._o.constants


def minecraft_baseline_oracle(tasks: Sequence[Task], check_station: bool = True) -> BaselineOracle:
    """The Mini Minecraft ground truth for ``tasks`` (tasks without a true plan are left out)."""
    from ada.envs.minecraft import ground_truth
    from ada.envs.minecraft.rule_solver import UnsolvableTask

    gt = ground_truth(check_station)
    plans = {}
    for t in tasks:
        try:
            plans[t.id] = tuple(gt.plan(t))
        except UnsolvableTask:  # no ground-truth answer
            continue
    return BaselineOracle(
        problems={t.id: t.problem for t in tasks},
        plans=plans,
        library=gt.library,
        constants={c.name: c.type for c in gt.vocabulary.constants},
        predicates={p.name: p.types for p in gt.vocabulary.predicates},
        name=f"minecraft-baseline(check_station={check_station})",
    )


def alfred_baseline_oracle(tasks: Sequence[Task]) -> BaselineOracle:
    """The ALFRED ground truth for ``tasks``: plans over ``ground_truth_library()`` for the hidden
    goals (``ada.envs.alfred.learning.ground_truth_plans``); tasks without a plan are left out.
    "Movement" (what a ``coarse`` subgoal answer leaves to the low-level search): going, opening,
    closing, picking up and putting down."""
    from ada.envs.alfred.learning import ground_truth_plans
    from ada.envs.alfred.operators import ground_truth_library
    from ada.envs.alfred.vocabulary import alfred_vocabulary

    gt = ground_truth_library()
    vocab = alfred_vocabulary()
    movement = tuple(n for n in gt.names() if n.startswith(("GotoLocation", "OpenObject", "CloseObject", "Pickup", "Put")))
    return BaselineOracle(
        problems={t.id: t.problem for t in tasks},
        plans=ground_truth_plans(tasks, gt),
        library=gt,
        constants={c.name: c.type for c in vocab.constants},
        predicates={p.name: p.types for p in vocab.predicates},
        movement=movement,
        name="alfred-baseline",
        code_api="alfred",
    )


def pddl_baseline_oracle(tasks: Sequence[Task]) -> BaselineOracle:
    """A PDDL world's ground truth for ``tasks`` (``ada.envs.pddl``): plans over the world's
    ground-truth library for the hidden goals (``ada.envs.pddl.ground_truth_plans``; tasks without a
    plan are left out). "Movement" (what a ``coarse`` subgoal answer leaves to the low-level search):
    the world's given operators. Programs are written for the world's generated API
    (``ada.baselines.pddl_code``)."""
    from ada.envs.pddl import ground_truth_plans, pddl_world

    world = pddl_world(pddl_world_of(tasks) or "")
    vocab = world.vocabulary
    plans = ground_truth_plans(world, tasks)
    return BaselineOracle(
        problems={t.id: t.problem for t in tasks},
        plans={k: v for k, v in plans.items() if v is not None},
        library=world.ground_truth,
        constants={c.name: c.type for c in vocab.constants},
        predicates={p.name: p.types for p in vocab.predicates},
        movement=tuple(world.given),
        name=f"pddl-baseline:{world.name}",
        code_api="pddl",
    )


def pddl_world_of(tasks: Sequence[Task]) -> str | None:
    """The PDDL world ``tasks`` belong to (their metadata names it), or None."""
    worlds = {dict(t.metadata).get("world") for t in tasks}
    if len(worlds) == 1 and None not in worlds and tasks:
        return worlds.pop()
    return None


def is_alfred_tasks(tasks: Sequence[Task]) -> bool:
    """True if ``tasks`` are ALFRED tasks (their metadata names the ALFRED trial)."""
    return bool(tasks) and all("file_name" in dict(t.metadata) for t in tasks)


def _oracles(tasks: Sequence[Task], check_station: bool):
    """(the simulated model's TaskOracle, the BaselineOracle) for ``tasks``' environment."""
    world = pddl_world_of(tasks)
    if world is not None:
        from ada.envs.pddl import pddl_oracle, pddl_world

        return pddl_oracle(pddl_world(world), tasks), pddl_baseline_oracle(tasks)
    if is_alfred_tasks(tasks):
        from ada.envs.alfred.learning import alfred_oracle

        return alfred_oracle(tasks), alfred_baseline_oracle(tasks)
    from ada.envs.minecraft.learning import minecraft_oracle

    return minecraft_oracle(tasks, check_station), minecraft_baseline_oracle(tasks, check_station)


def _program(oracle: BaselineOracle, plan) -> Program:
    if oracle.code_api == "pddl":
        from ada.baselines.pddl_code import program_from_plan as pddl_program

        return pddl_program(plan, oracle.library)
    if oracle.code_api == "alfred":
        from ada.baselines.alfred_code import program_from_plan as alfred_program

        return alfred_program(plan, oracle.library)
    return program_from_plan(plan, oracle.library)


# ----------------------------------------------------------------------------- answers


BaselineAnswer = SimAnswer
"""One baseline test-double completion and the error modes applied to it (the simulated model's
:class:`~ada.llm.simulated.SimAnswer`)."""


_INVENTED_API = ("goto_object", "collect", "craft_item", "use_tool", "harvest", "get_item")


def subgoal_answer(oracle: BaselineOracle, task_id: str, rates: SubgoalErrorRates, rng: random.Random) -> BaselineAnswer:
    """The simulated subgoal completion for one task (pure given ``rng``)."""
    plan = oracle.plan(task_id)
    if plan is None:
        raise LLMError(f"baseline test double: no ground-truth plan for task {task_id!r}")
    wanted = draw_modes(rng, rates.as_dict())
    applied: list[str] = []
    steps = list(plan)
    if "coarse" in wanted:
        kept = [s for s in steps if s.action not in oracle.movement]
        if kept and len(kept) < len(steps):
            steps = kept
            applied.append("coarse")
    exprs = [parse(g.to_pddl()) for g in subgoals_from_plan(steps, oracle.library)]
    co = _CorruptOracle(oracle)
    if "missing_step" in wanted and len(exprs) >= 2:
        del exprs[rng.randrange(len(exprs) - 1)]
        applied.append("missing_step")
    for mode, fn in (("wrong_arg_types", corrupt.goal_wrong_arg_types),
                     ("ambiguous_object", corrupt.goal_ambiguous_object),
                     ("invented_predicate", corrupt.goal_invented_predicate)):
        if mode in wanted and exprs:
            i = rng.randrange(len(exprs))
            new, ok = fn(exprs[i], rng, co)
            if ok:
                exprs[i] = new
                applied.append(mode)
    if "redundant_variant" in wanted and exprs:
        i = rng.randrange(len(exprs))
        exprs.insert(i + 1, copy.deepcopy(exprs[i]))
        applied.append("redundant_variant")
    numbered = rng.random() < 0.3
    lines = []
    for i, e in enumerate(exprs, start=1):
        text = dumps(e)
        if not text.startswith("(and"):
            text = f"(and {text})"
        lines.append(f"{i}. {text}" if numbered else text)
    text = "\n".join(lines + [END_MARKER])
    text, finish, cut = corrupt.truncate_if_wanted(text, wanted, rng)
    return BaselineAnswer(text, finish, tuple(applied) + cut)


def _objects_of_other_type(problem: Problem, exclude: str) -> list[str]:
    types = {a.args[0]: a.args[1] for a in problem.init if a.predicate == "object-of-type" and len(a.args) == 2}
    t = types.get(exclude)
    return sorted((o for o, ot in types.items() if ot != t and ot != "Hypothetical"), key=lambda n: (len(n), n))


def code_answer(oracle: BaselineOracle, task_id: str, rates: CodeErrorRates, rng: random.Random) -> BaselineAnswer:
    """The simulated code completion for one task (pure given ``rng``)."""
    plan = oracle.plan(task_id)
    if plan is None:
        raise LLMError(f"baseline test double: no ground-truth plan for task {task_id!r}")
    wanted = draw_modes(rng, rates.as_dict())
    applied: list[str] = []
    program: Program = _program(oracle, plan)
    calls = program.calls
    if "missing_precondition" in wanted and len(calls) >= 2:
        fetches = [i for i, c in enumerate(calls[:-1]) if c.function == "fetch"]
        i = rng.choice(fetches) if fetches else rng.randrange(len(calls) - 1)
        del calls[i]
        applied.append("missing_precondition")
    if "wrong_arg_types" in wanted:
        idx = [i for i, c in enumerate(calls) if len(c.args) >= 2 and len(set(c.args)) >= 2]
        if idx:
            c = calls[rng.choice(idx)]
            c.args = c.args[1:] + c.args[:1]
            applied.append("wrong_arg_types")
    if "wrong_tool_or_station" in wanted:
        idx = [i for i, c in enumerate(calls) if c.function.startswith(("mine_", "craft_"))]
        problem = oracle.problems.get(task_id)
        if idx and problem is not None:
            c = calls[rng.choice(idx)]
            pos = 4 if c.function.startswith("mine_") and len(c.args) >= 5 else 0  # the tool, else site/station
            current = c.args[pos].strip("'\"")
            others = _objects_of_other_type(problem, current)
            if others:
                c.args[pos] = repr(rng.choice(others))
                applied.append("wrong_tool_or_station")
    if "invented_api" in wanted and calls:
        c = calls[rng.randrange(len(calls))]
        c.function = rng.choice(_INVENTED_API)
        applied.append("invented_api")
    if "infinite_loop" in wanted and "go_to" in program.skills:
        program.skills["go_to"] = (
            "def go_to(obj):\n"
            "    \"\"\"Wait until the agent is at obj's tile, then make sure it is.\"\"\"\n"
            "    tile = location_of(obj)\n"
            "    while tile is not None and agent_location() != tile:\n"
            "        pass\n"
        )
        applied.append("infinite_loop")
    if "forbidden_import" in wanted and program.skills:
        name = rng.choice(sorted(program.skills))
        src = program.skills[name]
        head, _, body = src.partition("\n")
        program.skills[name] = f"{head}\n    import time\n    time.sleep(0.1)\n{body}"
        applied.append("forbidden_import")
    if "redundant_variant" in wanted and calls:
        i = rng.randrange(len(calls))
        calls.insert(i + 1, Call(calls[i].function, list(calls[i].args)))
        applied.append("redundant_variant")
    if "syntax_error" in wanted and program.skills:
        name = rng.choice(sorted(program.skills))
        src = program.skills[name]
        head, _, body = src.partition("\n")
        program.skills[name] = head.rstrip(":") + "\n" + body
        applied.append("syntax_error")
    text = f"```python\n{program.render().rstrip()}\n```\n{END_MARKER}"
    text, finish, cut = corrupt.truncate_if_wanted(text, wanted, rng)
    return BaselineAnswer(text, finish, tuple(applied) + cut)


# ----------------------------------------------------------------------------- the backend


class BaselineSimulatedBackend(BaseBackend):
    """Answers ``subgoals:<id>`` / ``code:<id>`` requests (kind ``other``) from a
    :class:`BaselineOracle`; every other request goes to ``inner`` (the simulated model). TEST DOUBLE."""

    name = "simulated"
    keyed_by_tag = True
    simulated = True

    def __init__(self, oracle: BaselineOracle, inner: BaseBackend | None = None, *, seed: int = 0,
                 subgoal_rates: SubgoalErrorRates | None = None, code_rates: CodeErrorRates | None = None):
        self.oracle = oracle
        self.inner = inner
        self.seed = int(seed)
        self.subgoal_rates = subgoal_rates if subgoal_rates is not None else SubgoalErrorRates()
        self.code_rates = code_rates if code_rates is not None else CodeErrorRates()
        digest = hashlib.sha256(canonical_json([self.subgoal_rates.as_dict(), self.code_rates.as_dict()]).encode()).hexdigest()[:12]
        inner_ns = getattr(inner, "cache_namespace", "none")
        self.cache_namespace = f"baseline-simulated:seed={self.seed}:rates={digest}:oracle={oracle.name}|{inner_ns}"

    def describe(self) -> str:
        inner = f"; other requests: {self.inner.describe()}" if self.inner is not None else ""
        return f"baseline simulated responder (TEST DOUBLE, not an LLM) seed={self.seed}{inner}"

    def answer(self, tag: RequestTag, k: int) -> BaselineAnswer:
        """The completion for sample ``k`` of a ``subgoals:``/``code:`` request (pure, deterministic)."""
        rng = stable_rng(self.seed, "baseline-" + tag.kind, tag.key, tag.iteration, k)
        if tag.key.startswith(SUBGOAL_PREFIX):
            return subgoal_answer(self.oracle, tag.key[len(SUBGOAL_PREFIX):], self.subgoal_rates, rng)
        return code_answer(self.oracle, tag.key[len(CODE_PREFIX):], self.code_rates, rng)

    def sample(self, request: ChatRequest, k: int) -> SampleReply:
        tag = request.tag
        if tag is not None and tag.kind == "other" and tag.key.startswith((SUBGOAL_PREFIX, CODE_PREFIX)):
            return simulated_reply(request, k, self.answer(tag, k), f"baseline test double seed={self.seed}")
        if self.inner is None:
            raise ConfigError(f"the baseline test double answers only subgoals:/code: requests, not "
                              f"{tag.describe() if tag else 'an untagged request'} (pass inner=...)")
        return self.inner.sample(request, k)


def simulated_llm(
    tasks: Sequence[Task],
    seed: int = 0,
    *,
    check_station: bool = True,
    rates=None,
    subgoal_rates: SubgoalErrorRates | None = None,
    code_rates: CodeErrorRates | None = None,
    cache=None,
) -> LLM:
    """An :class:`LLM` over the baseline test double for Mini Minecraft or ALFRED ``tasks``: goals from
    the simulated model (``ada.llm.simulated``, error ``rates``), subgoals and code from the ground truth."""
    task_oracle, baseline_oracle = _oracles(tasks, check_station)
    inner = SimulatedBackend(task_oracle, seed=seed, rates=rates)
    backend = BaselineSimulatedBackend(baseline_oracle, inner, seed=seed,
                                       subgoal_rates=subgoal_rates, code_rates=code_rates)
    return LLM(backend, cache=cache)


def make_baseline_llm(spec: str, tasks: Sequence[Task], *, check_station: bool = True,
                      subgoal_rates: SubgoalErrorRates | None = None, code_rates: CodeErrorRates | None = None,
                      on_note: Callable[[str], None] | None = None, **kwargs) -> LLM:
    """``make_llm`` for the baselines: a ``simulated[:SEED][?...]`` spec gets the baseline test double
    around the simulated model (the Mini Minecraft or ALFRED ground truth, by the tasks); any other
    spec is ``ada.llm.make_llm``, and without a ``concurrency`` a real server's is measured as for
    ``ada learn`` (``ada.llm.measure_concurrency``; its line goes to ``on_note``)."""
    from ada.llm import make_backend, make_llm, measure_concurrency, parse_spec
    from ada.llm.cache import SqliteCache

    s = parse_spec(spec)
    if s.kind != "simulated":
        llm = make_llm(spec, **kwargs)
        note = measure_concurrency(llm, s) if kwargs.get("concurrency") is None else None
        if note is not None and on_note is not None:
            on_note(note)
        return llm
    cache = kwargs.pop("cache", None)
    run_dir = kwargs.pop("run_dir", None)
    task_oracle, baseline_oracle = _oracles(tasks, check_station)
    inner = make_backend(s, oracle=task_oracle, rates=kwargs.pop("rates", None))
    backend = BaselineSimulatedBackend(baseline_oracle, inner, seed=int(s.target or 0),
                                       subgoal_rates=subgoal_rates, code_rates=code_rates)
    if cache is None and run_dir is not None:
        cache = SqliteCache.for_run_dir(run_dir)
    elif cache is not None and not isinstance(cache, SqliteCache):
        cache = SqliteCache(cache)
    return LLM(backend, cache=cache, **{k: v for k, v in kwargs.items() if k in ("budget", "accountant")})


__all__ = [
    "BaselineAnswer", "BaselineOracle", "BaselineSimulatedBackend", "CodeErrorRates", "SubgoalErrorRates",
    "alfred_baseline_oracle", "code_answer", "is_alfred_tasks", "pddl_baseline_oracle", "pddl_world_of", "make_baseline_llm", "minecraft_baseline_oracle", "simulated_llm", "subgoal_answer",
]
