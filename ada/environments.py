"""What the learning loop needs from an environment, and the registry of benchmarks.

A ``LearningEnvironment`` bundles the domain vocabulary the learner writes operators over, the
operators it starts with, how to build a simulator for a task, the high-level planner, the
low-level budget and the prompt rendering of initial states. Benchmarks are looked up by name
(``mining``, ``crafting``, ``crafting-exists``, ``compositional``, ``compositional-23``; ALFRED:
``alfred`` = ``alfred-223``, the paper's 223 training tasks, and ``alfred-clean``, ``alfred-all`` —
see ``ada.envs.alfred.learning``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

from ada.core.domain import Library, Vocabulary
from ada.core.env import Simulator, Task
from ada.errors import ConfigError
from ada.planning.base import Planner
from ada.planning.budget import PlanningBudget
from ada.prompts.render import MINECRAFT_STATE, StateSpec


@dataclass(frozen=True)
class LearningEnvironment:
    name: str
    vocabulary: Vocabulary
    initial_library: Library
    """Operators the learner is given (and the only ones prompt examples may use)."""
    static_predicates: frozenset[str]
    state_spec: StateSpec
    make_simulator: Callable[[Task], Simulator]
    make_planner: Callable[[PlanningBudget], Planner]
    """The high-level planner with the given work budget (``planner(budget)`` is the entry point)."""
    low_level_budget: int
    """Node budget of the low-level search per step (evaluation, baselines, and learning unless
    ``learning_budget`` says otherwise)."""
    max_arity: int
    ground_truth_library: Library | None = None
    """For oracle checks, the simulated model and reports; never shown to the learner."""
    example_problems: tuple = ()
    """Problems (not from the benchmark) to construct decomposition examples from."""
    hide_types: tuple[str, ...] = ()
    notes: tuple[str, ...] = field(default=())
    learning_budget: int | None = None
    """Low-level node budget per step while learning (``AdaConfig.learning_budget`` overrides it);
    None: ``low_level_budget``. Mini Minecraft learns with 1, direct execution (see
    ``MINECRAFT_LEARNING_BUDGET``)."""

    def simulator(self, task: Task) -> Simulator:
        return self.make_simulator(task)

    def planner(self, budget: PlanningBudget | None = None) -> Planner:
        """The environment's high-level planner with ``budget`` (default: ``PlanningBudget()``)."""
        return self.make_planner(budget if budget is not None else PlanningBudget())


# ----------------------------------------------------------------------------- Mini Minecraft

MINECRAFT_BENCHMARKS = ("mining", "crafting", "crafting-exists", "compositional", "compositional-23")

# The operators the authors' published runs started from (their command_args.txt): the learner is
# given the movement operators plus one example skill per benchmark, never the skills to learn.
MINECRAFT_INITIAL = {
    "mining": ("move-to", "pick-up", "place-down", "mine-iron-ore"),
    "crafting": ("move-to", "pick-up", "place-down", "craft-wood-plank", "craft-arrow"),
    "crafting-exists": ("move-to", "pick-up", "place-down", "craft-wood-plank", "craft-arrow"),
    "compositional": ("move-to", "pick-up", "place-down"),
    "compositional-23": ("move-to", "pick-up", "place-down"),
}


MINECRAFT_MAX_ARITY = {"mining": 7}

MINECRAFT_LEARNING_BUDGET = 1
"""While learning, each Mini Minecraft step is executed directly: its subgoal counts as achieved
only if the one primitive action the step names achieves it. The authors' published runs did so
(their motion-plan records hold no sampled low-level trajectory for any step), and it is what lets
scoring reject a definition that leaves out a precondition: with the 1000-node search, a recipe
without its coal was repaired in the small training maps, accepted, and then failed on the larger
compositional maps (docs/reproduction.md). Evaluation and the baselines keep the search budget."""


def minecraft_environment(
    benchmark: str = "mining",
    *,
    check_station: bool = True,
    planner: str = "lifted",
    budget: int = 1000,
    max_arity: int | None = None,
    distinct_parameters: bool = True,
    learning_budget: int | None = MINECRAFT_LEARNING_BUDGET,
) -> LearningEnvironment:
    """Mini Minecraft. ``check_station=False`` reproduces the authors' crafting simulator, which
    did not check the station type."""
    from ada.envs.minecraft import MinecraftSimulator, generate_benchmark, ground_truth_library, vocabulary

    if benchmark not in MINECRAFT_INITIAL:
        raise ConfigError(f"unknown Mini Minecraft benchmark {benchmark!r} (known: {', '.join(MINECRAFT_BENCHMARKS)})")
    gt = ground_truth_library(check_station)
    initial = Library(tuple(gt.get(n) for n in MINECRAFT_INITIAL[benchmark]))
    examples = tuple(t.problem for t in generate_benchmark("mining", seed=12345)[:3])
    if max_arity is None:  # the authors' limits: 7 for their Mining run, 9 for Crafting
        max_arity = MINECRAFT_MAX_ARITY.get(benchmark, 9)
    return LearningEnvironment(
        name=f"minecraft:{benchmark}",
        vocabulary=vocabulary(),
        initial_library=initial,
        static_predicates=frozenset({"tile-up", "tile-down", "tile-left", "tile-right"}),
        state_spec=MINECRAFT_STATE,
        make_simulator=lambda task: MinecraftSimulator(task.problem, check_station=check_station),
        make_planner=lambda b: _planner(planner, distinct_parameters, b),
        low_level_budget=budget,
        max_arity=max_arity,
        ground_truth_library=gt,
        example_problems=examples,
        notes=() if check_station else ("station type not checked (the authors' published crafting setting)",),
        learning_budget=learning_budget,
    )


def _planner(name: str, distinct: bool, budget: PlanningBudget) -> Planner:
    from ada.planning import make_planner
    from ada.planning.distinct import DistinctParametersPlanner

    p = make_planner(name, budget)
    return DistinctParametersPlanner(p) if distinct else p


ALFRED_BENCHMARKS = ("alfred", "alfred-223", "alfred-clean", "alfred-cot-250", "alfred-all")
"""ALFRED learning benchmarks (``ada.envs.alfred.learning.ALFRED_TASK_SETS``)."""

KNOWN_BENCHMARKS = MINECRAFT_BENCHMARKS + ALFRED_BENCHMARKS


def alfred_environment(benchmark: str = "alfred", **kwargs) -> LearningEnvironment:
    """ALFRED (``ada.envs.alfred.learning.alfred_environment``): initial pick-and-place library,
    Fast Downward on pruned problems, budget 50, heat/cool/clean macros on by default."""
    from ada.envs.alfred.learning import alfred_environment as build

    return build(benchmark, **kwargs)


def load_tasks(
    benchmark: str, *, source: str = "reference", data_root: str | os.PathLike | None = None,
    splits: Sequence[str] | None = ("train",), seed: int = 0,
) -> tuple[Task, ...]:
    if benchmark in ALFRED_BENCHMARKS:
        # ALFRED has only the authors' task lists on the real scenes (no generator): ``source``, a
        # Mini Minecraft choice, does not apply
        from ada.envs.alfred.learning import load_alfred_tasks

        return load_alfred_tasks(benchmark, data_root=data_root, splits=splits)
    if benchmark in MINECRAFT_INITIAL:
        from ada.envs.minecraft import load_benchmark

        tasks = load_benchmark(benchmark, data_root=data_root, source=source, seed=seed)
        return tuple(t for t in tasks if splits is None or t.split in splits or benchmark == "compositional-23")
    raise ConfigError(f"unknown benchmark {benchmark!r} (known: {', '.join(KNOWN_BENCHMARKS)})")


def environment_for(benchmark: str, **kwargs) -> LearningEnvironment:
    if benchmark in ALFRED_BENCHMARKS:
        return alfred_environment(benchmark, **kwargs)
    if benchmark in MINECRAFT_INITIAL:
        return minecraft_environment(benchmark, **kwargs)
    raise ConfigError(f"unknown benchmark {benchmark!r} (known: {', '.join(KNOWN_BENCHMARKS)})")


def oracle_for(benchmark: str, tasks: Sequence[Task], check_station: bool = True) -> "TaskOracle":
    """The simulated model's ground truth for ``tasks`` of ``benchmark``."""
    if benchmark in ALFRED_BENCHMARKS:
        return alfred_oracle(tasks)
    return minecraft_oracle(tasks, check_station)


# ----------------------------------------------------------------------------- simulated-model oracle


@dataclass(frozen=True)
class TaskOracle:
    """The ground truth the simulated model (a test double) answers from: per task id its true goal
    and plan sketch, per operator name its true definition."""

    goals: Mapping[str, str]
    plans: Mapping[str, tuple[tuple[str, tuple[str, ...]], ...]]
    operators: Mapping[str, str]
    vocabulary: Vocabulary

    def goal_pddl(self, task_id: str) -> str | None:
        return self.goals.get(task_id)

    def plan_sketch(self, task_id: str):
        return self.plans.get(task_id)

    def operator_pddl(self, name: str) -> str | None:
        return self.operators.get(name)

    def predicates(self) -> Mapping[str, Sequence[str]]:
        return {p.name: p.types for p in self.vocabulary.predicates}

    def constants(self) -> Mapping[str, str]:
        return {c.name: c.type for c in self.vocabulary.constants}


def minecraft_oracle(tasks: Sequence[Task], check_station: bool = True) -> TaskOracle:
    from ada.envs.minecraft import ground_truth

    gt = ground_truth(check_station)
    plans = {}
    for t in tasks:
        try:
            plans[t.id] = tuple((s.action, s.args) for s in gt.plan(t))
        except Exception:  # an unsolvable task: the simulated model has no sketch for it
            continue
    return TaskOracle(
        goals={t.id: gt.goal_pddl(t) for t in tasks},
        plans=plans,
        operators={o.name: o.to_pddl(indent="") for o in gt.library},
        vocabulary=gt.vocabulary,
    )


def alfred_oracle(tasks: Sequence[Task]) -> TaskOracle:
    """ALFRED ground truth for the simulated model: hidden goals, plan sketches over the ground-truth
    library, its operator definitions (``ada.envs.alfred.learning.alfred_oracle``)."""
    from ada.envs.alfred.learning import alfred_oracle as build

    return build(tasks)
