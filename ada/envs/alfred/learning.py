"""ALFRED as a learning environment: what ``ada learn alfred``, the baselines and Table 1 use.

``alfred_environment()`` bundles, for the learning loop (``ada.envs.base.LearningEnvironment``):

- the vocabulary P (``alfred_vocabulary``: the reference domain's 25 predicates and type constants);
- the **initial library** the learner is given — the paper's pick-and-place operators
  (``initial_library``: ``GotoLocation``, ``PickupObjectInReceptacle``, ``PickupObjectNotInReceptacle``,
  ``PutObjectInReceptacle``, ``PutReceptacleObjectInReceptacle``), never the skills to learn;
- the static predicates (facts of the scene: repair drops them from effects);
- ``ALFRED_STATE``: an initial state in a prompt shows object categories and ``*-able`` flags only;
- per task the scene's ``AlfredSimulator`` — **with the heat/cool/clean macro actions by default**
  (``macros=True``): the reference semantics the LLM proposes ("heat the mug you hold at the
  microwave") need 4-8 primitive actions per step, which a 50-node BFS cannot reach (docs/alfred.md,
  "Why the macros"); ``macros=False`` gives the primitive-only simulator;
- the lifted planner on the relevance-pruned problem (``DEFAULT_PLANNER``), behind an in-memory plan
  cache shared by every planner the environment makes (optionally a directory: ``plan_cache_dir`` or
  ``$ADA_PLAN_CACHE``); ``planner="fd"`` swaps in Fast Downward; its work budget per call is
  ``ALFRED_MAX_EVALUATIONS`` evaluations unless the user sets one;
- the low-level budget 50 (``ALFRED_BUDGET``) and an arity limit (``ALFRED_MAX_ARITY``);
- decomposition examples constructed on the hand-written toy kitchen (``ada.envs.alfred.toy``), so
  no benchmark task leaks into a prompt.

``alfred_oracle(tasks)`` is the ground truth the simulated model (a TEST DOUBLE) answers from: each
task's hidden goal, a plan sketch over ``ground_truth_library()`` (planned with the lifted planner on
the pruned problem, ~20 ms a task), and the ground-truth operator definitions. The learner never
sees it.
"""

from __future__ import annotations

import os
from functools import lru_cache
from pathlib import Path
from typing import Sequence

from ada.core.domain import Domain, Library
from ada.core.env import Task
from ada.core.problem import Problem
from ada.errors import ConfigError

ALFRED_BENCHMARK = "alfred"
"""The Table 1 column: the paper's 223 training tasks (``alfred-223``)."""

ALFRED_TASK_SETS = {"alfred": "alfred-223", "alfred-223": "alfred-223", "alfred-clean": "alfred-clean",
                    "alfred-cot-250": "alfred-cot-250", "alfred-all": "alfred-all"}
"""Learning-environment names -> ``ada.envs.alfred.load_benchmark`` names."""

ALFRED_MAX_ARITY = 6
"""Operators with more parameters are rejected by repair. The ground-truth operators have at most 5
(a slice: agent, location, object, knife, receptacle); the published GPT-3.5 definitions at most 5."""


DEFAULT_PLANNER = "lifted"
"""ALFRED's high-level planner: ada's lifted planner on the relevance-pruned problem. Its outcome is
decided by its work budget (``ada.planning.budget``); Fast Downward (``planner="fd"``, what the
authors used) has no deterministic limit — only a wall-clock one, which a loaded machine can reach.
Both solve all 223 tasks with the ground-truth library at 20,000 evaluations
(``benchmarks/alfred_planning.py --planner lifted`` / ``--planner fd``; their times: docs/planner.md);
at ALFRED's own 2,000 (``ALFRED_MAX_EVALUATIONS``) the lifted planner solves 219 (docs/planner.md,
"Weak spots")."""


ALFRED_MAX_EVALUATIONS = 2_000
"""ALFRED's default work budget per planner call (``max_evaluations``), instead of the global 20,000:
chosen by the rule the global default follows — ten times the most any solved call needed —
applied to ALFRED's own calls when, with the ground-truth library, every one of the 223 tasks was
solved within 199 evaluations. Since the lifted planner compiles negative preconditions into
complement atoms, 219 of them are (the largest solved call needs 1,276), and four cool-then-slice
tasks need more than 2,000 (all 223 within 20,000; ``benchmarks/planner_budgets.py --sources
alfred``, ``docs/planner.md``, "Weak spots"): the rule no longer holds for the ground truth, while
the simulated model's learning run needs at most 198. ALFRED states are large (a scene's objects and
receptacles), so an evaluation costs ~10-40 ms with a learned library, and a hopeless call — a
wrong candidate goal that the relaxation still reaches — would spend minutes at 20,000
(``docs/alfred.md``, "Budgets")."""


def is_alfred(benchmark: str) -> bool:
    return benchmark in ALFRED_TASK_SETS


def _planner_factory(planner: str, plan_cache_dir: str | os.PathLike | None):
    from ada.planning.cache import CachedPlanner, PlanCache

    cache_dir = plan_cache_dir if plan_cache_dir is not None else os.environ.get("ADA_PLAN_CACHE") or None
    cache = PlanCache(Path(cache_dir) if cache_dir else None)

    def make(budget):
        from ada.envs.alfred.pruning import PrunedPlanner
        from ada.planning import make_planner

        inner = make_planner("fd" if planner in ("fd", "fast-downward") else planner, budget)
        # cache the call on the pruned problem (small text, so the key is cheap)
        return PrunedPlanner(CachedPlanner(inner, cache))

    make.cache = cache  # type: ignore[attr-defined]
    return make


@lru_cache(maxsize=2)
def alfred_example_problems(macros: bool = True) -> tuple[Problem, ...]:
    """Problems to construct decomposition examples from: the toy kitchen (not a benchmark scene)."""
    from ada.core.formula import Atom, Exists, Param
    from ada.envs.alfred.problem import scene_problem
    from ada.envs.alfred.simulator import AlfredSimulator
    from ada.envs.alfred.toy import toy_scene

    sim = AlfredSimulator(toy_scene(), macros=macros)
    goal = Exists((Param("?o", "object"),), Atom("holdsAny", ("agent1",)))
    return (scene_problem(sim, goal, "toy_kitchen"),)


def alfred_environment(
    benchmark: str = ALFRED_BENCHMARK,
    *,
    macros: bool = True,
    planner: str | None = None,
    budget: int | None = None,
    max_arity: int | None = None,
    data_root: str | os.PathLike | None = None,
    plan_cache_dir: str | os.PathLike | None = None,
    check_station: bool | None = None,
    distinct_parameters: bool | None = None,
):
    """The ALFRED learning environment (see the module doc). ``check_station`` and
    ``distinct_parameters`` are Mini Minecraft settings, accepted and ignored so that callers can pass
    the same keywords for every benchmark."""
    from ada.envs.base import LearningEnvironment
    from ada.envs.alfred.operators import ground_truth_library, initial_library
    from ada.envs.alfred.bilevel import ALFRED_BUDGET
    from ada.envs.alfred.tasks import simulator_for
    from ada.envs.alfred.vocabulary import STATIC_PREDICATES, alfred_vocabulary
    from ada.prompts.render import ALFRED_STATE

    if not is_alfred(benchmark):
        raise ConfigError(f"unknown ALFRED learning benchmark {benchmark!r} (known: {', '.join(ALFRED_TASK_SETS)})")
    name = planner or DEFAULT_PLANNER
    if name == "lifted-distinct":
        name = "lifted"
    root = str(data_root) if data_root is not None else None
    notes = [f"ALFRED {ALFRED_TASK_SETS[benchmark]}; high-level planner: "
             f"{'Fast Downward (lama-first; no work budget: its limit is the wall-clock safety net)' if name in ('fd', 'fast-downward') else 'the lifted planner (work-budgeted)' if name.startswith('lifted') else name} on the relevance-pruned problem"]
    notes.append("simulator with heat/cool/clean macro actions (ALFRED's expert procedures as one action; "
                 "docs/alfred.md)" if macros else "primitive actions only (no heat/cool/clean macros)")
    return LearningEnvironment(
        name=f"alfred:{benchmark}",
        vocabulary=alfred_vocabulary(),
        initial_library=initial_library(),
        static_predicates=frozenset(STATIC_PREDICATES),
        state_spec=ALFRED_STATE,
        make_simulator=lambda task: simulator_for(task, root, macros=macros),
        make_planner=_planner_factory(name, plan_cache_dir),
        low_level_budget=ALFRED_BUDGET if budget is None else budget,
        max_arity=ALFRED_MAX_ARITY if max_arity is None else max_arity,
        ground_truth_library=ground_truth_library(),
        example_problems=alfred_example_problems(macros),
        notes=tuple(notes),
    )


def load_alfred_tasks(
    benchmark: str = ALFRED_BENCHMARK, *, data_root: str | os.PathLike | None = None,
    splits: Sequence[str] | None = ("train",),
) -> tuple[Task, ...]:
    """``alfred`` = ``alfred-223``: the paper's 223 training tasks (repeated records are tasks
    ``<file_name>#k``). ``splits``: the task set's splits to load (``alfred-clean`` with
    ``("valid_seen",)`` is ``alfred-clean:valid_seen``); ``None``: the task set as its name gives it
    (its ``train`` split; ``alfred-all``: every split)."""
    from ada.envs.alfred.tasks import load_benchmark

    if not is_alfred(benchmark):
        raise ConfigError(f"unknown ALFRED learning benchmark {benchmark!r} (known: {', '.join(ALFRED_TASK_SETS)})")
    name = ALFRED_TASK_SETS[benchmark]
    if splits is None or name == "alfred-all" or tuple(splits) == ("train",):
        tasks = load_benchmark(name, data_root).tasks
        return tuple(t for t in tasks if splits is None or t.split in splits)
    out: list[Task] = []
    for split in splits:
        b = load_benchmark(name if split == "train" else f"{name}:{split}", data_root)
        if not b.tasks and b.missing:
            raise ConfigError(f"{name}:{split} has {len(b.missing)} records but no task: none of their trials has "
                              f"a scene in the data (ALFRED's data ships no {split} scenes)")
        out.extend(b.tasks)
    return tuple(out)


# ----------------------------------------------------------------------------- ground truth


def ground_truth_plans(tasks: Sequence[Task], library: Library | None = None, *, planner=None,
                       timeout: float | None = None) -> dict[str, tuple]:
    """Task id -> a high-level plan (``PlanStep``s) over ``library`` (default: the ground-truth
    library) for the task's hidden goal, from its initial state; unsolvable tasks are left out."""
    from ada.envs.alfred.operators import ground_truth_library
    from ada.envs.alfred.pruning import PrunedPlanner
    from ada.envs.alfred.vocabulary import alfred_vocabulary
    from ada.planning import make_planner

    lib = library if library is not None else ground_truth_library()
    domain = Domain(alfred_vocabulary(), lib)
    p = planner if planner is not None else PrunedPlanner(make_planner("lifted"))
    out: dict[str, tuple] = {}
    for t in tasks:
        r = p.plan(domain, t.problem, timeout)
        if r.plan is not None and r.status.value == "solved":
            out[t.id] = tuple(r.plan.steps)
    return out


def alfred_oracle(tasks: Sequence[Task]):
    """The simulated model's ground truth for ALFRED ``tasks`` (``ada.envs.base.TaskOracle``)."""
    from ada.envs.base import TaskOracle
    from ada.envs.alfred.operators import ground_truth_library
    from ada.envs.alfred.vocabulary import alfred_vocabulary

    gt = ground_truth_library()
    plans = ground_truth_plans(tasks, gt)
    return TaskOracle(
        goals={t.id: t.problem.goal.to_pddl() for t in tasks},
        plans={k: tuple((s.action, s.args) for s in v) for k, v in plans.items()},
        operators={o.name: o.to_pddl(indent="") for o in gt},
        vocabulary=alfred_vocabulary(),
    )


def _register() -> None:
    from ada.envs.registry import BenchmarkSpec, register

    for name in ALFRED_TASK_SETS:
        register(BenchmarkSpec(
            name=name, family="alfred",
            environment=lambda _n=name, **kw: alfred_environment(_n, **kw),
            tasks=lambda *, _n=name, source="reference", seed=0, **kw: load_alfred_tasks(_n, **kw),
            oracle=lambda tasks, **_: alfred_oracle(tasks),
            sources=("reference",),
            description="ALFRED " + ALFRED_TASK_SETS[name] + " (the authors' task lists on the real scenes)",
            # repair keeps unrequired deletes: ALFRED's reference operators delete atoms their
            # preconditions do not require (holdsAny; a slice deletes isHot)
            config_defaults={"balance": "off"},
            planning_defaults={"max_evaluations": ALFRED_MAX_EVALUATIONS},
        ))


_register()


__all__ = [
    "ALFRED_BENCHMARK", "ALFRED_MAX_ARITY", "ALFRED_TASK_SETS", "alfred_environment", "alfred_example_problems",
    "alfred_oracle", "ground_truth_plans", "is_alfred", "load_alfred_tasks",
]
