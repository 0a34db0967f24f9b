"""Mini Minecraft as a learning environment: what ``ada learn mining|crafting|...`` uses.

``minecraft_environment(benchmark)`` bundles the vocabulary, the operators the learner is given
(the authors' initial libraries: movement plus one example skill), the simulator, the lifted planner
(work-budgeted, injective parameters), the low-level budgets (1000 nodes; 1 = direct execution while
learning) and the arity limit; ``minecraft_oracle(tasks)`` is the simulated model's ground truth.
The benchmarks register themselves in ``ada.envs.registry``.
"""

from __future__ import annotations

import os
from typing import Sequence

from ada.core.domain import Library
from ada.core.env import Task
from ada.envs.base import LearningEnvironment, TaskOracle
from ada.envs.registry import BenchmarkSpec, register
from ada.envs.minecraft.rule_solver import UnsolvableTask
from ada.envs.minecraft.rules import HYPOTHETICAL
from ada.errors import ConfigError
from ada.lowlevel.search import DEFAULT_BUDGET as LOWLEVEL_NODES
from ada.planning.base import Planner
from ada.planning.budget import PlanningBudget
from ada.prompts.render import MINECRAFT_STATE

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

MINECRAFT_LEARNING_EXECUTION = "direct"
"""While learning, each Mini Minecraft step is executed directly: its subgoal counts as achieved
only if the one primitive action the step names — the rule of the operator's name, with the
arguments the step binds (``minecraft_direct_action``) — achieves it. The authors' published runs
did so (their motion-plan records hold no sampled low-level trajectory for any step, and their
solutions name each step's bindings), and it is what lets scoring reject a definition that leaves
out a precondition: with the 1000-node search, a recipe without its coal was repaired in the small
training maps, accepted, and then failed on the larger compositional maps (docs/reproduction.md).
Evaluation and the baselines keep the search."""

MINECRAFT_LEARNING_BUDGET = 1
"""Low-level nodes per step when learning by search instead (``--learning-execution search``): 1 —
any single primitive action (or a learned trajectory) that reaches the step's effects counts."""


def minecraft_environment(
    benchmark: str = "mining",
    *,
    check_station: bool = True,
    planner: str = "lifted",
    budget: int = LOWLEVEL_NODES,
    max_arity: int | None = None,
    distinct_parameters: bool = True,
    learning_budget: int | None = MINECRAFT_LEARNING_BUDGET,
    learning_execution: str = MINECRAFT_LEARNING_EXECUTION,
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
        direct_action=minecraft_direct_action,
        learning_execution=learning_execution,
        goal_placeholders=((HYPOTHETICAL, "is the type of an object that does not exist yet (mined or crafted "
                                          "objects start as it, consumed ones return to it): no state has a held, "
                                          "placed or used object of it"),),
    )


def minecraft_direct_action(operator, args: tuple[str, ...]):
    """The primitive action a step of ``operator`` names: the rule its (base) name stands for, its
    arguments' roles read from the parameter names (``?t``, ``?x``, ``?tool``, ``?targetinv``,
    ``?ingredientK``, ...) — how the authors' runs executed a learned operator. ``SimulatorError``
    when the step names no primitive action (an unknown rule, a missing role)."""
    from ada.envs.minecraft.reference_plans import bind_step, primitive_for
    from ada.core.problem import PlanStep

    return primitive_for(operator.name, bind_step(PlanStep(operator.name, tuple(args)), operator))


def _planner(name: str, distinct: bool, budget: PlanningBudget) -> Planner:
    from ada.planning import make_planner
    from ada.planning.distinct import DistinctParametersPlanner

    p = make_planner(name, budget)
    return DistinctParametersPlanner(p) if distinct else p


def load_minecraft_tasks(benchmark: str, *, source: str = "reference", data_root: str | os.PathLike | None = None,
                         splits: Sequence[str] | None = ("train",), seed: int = 0) -> tuple[Task, ...]:
    """The benchmark's tasks: the authors' datasets (``reference``) or ours (``generated``, seeded)."""
    from ada.envs.minecraft import load_benchmark

    tasks = load_benchmark(benchmark, data_root=data_root, source=source, seed=seed)
    return tuple(t for t in tasks if splits is None or t.split in splits or benchmark == "compositional-23")


def minecraft_oracle(tasks: Sequence[Task], check_station: bool = True) -> TaskOracle:
    from ada.envs.minecraft import ground_truth

    gt = ground_truth(check_station)
    plans = {}
    for t in tasks:
        try:
            plans[t.id] = tuple((s.action, s.args) for s in gt.plan(t))
        except UnsolvableTask:  # the simulated model has no sketch for it
            continue
    return TaskOracle(
        goals={t.id: gt.goal_pddl(t) for t in tasks},
        plans=plans,
        operators={o.name: o.to_pddl(indent="") for o in gt.library},
        vocabulary=gt.vocabulary,
    )


def _environment(benchmark: str):
    def build(*, check_station: bool = True, planner: str | None = None, budget: int = LOWLEVEL_NODES,
              max_arity: int | None = None, distinct_parameters: bool = True,
              learning_budget: int | None = MINECRAFT_LEARNING_BUDGET,
              learning_execution: str = MINECRAFT_LEARNING_EXECUTION, data_root=None) -> LearningEnvironment:
        return minecraft_environment(benchmark, check_station=check_station, planner=planner or "lifted",
                                     budget=budget, max_arity=max_arity, distinct_parameters=distinct_parameters,
                                     learning_budget=learning_budget, learning_execution=learning_execution)
    return build


for _name in MINECRAFT_BENCHMARKS:
    register(BenchmarkSpec(
        name=_name, family="minecraft", environment=_environment(_name),
        tasks=lambda *, _b=_name, **kw: load_minecraft_tasks(_b, **kw),
        oracle=lambda tasks, check_station=True, **_: minecraft_oracle(tasks, check_station),
        sources=("reference", "generated"),
    ))


__all__ = [
    "MINECRAFT_BENCHMARKS", "MINECRAFT_INITIAL", "MINECRAFT_LEARNING_BUDGET", "MINECRAFT_LEARNING_EXECUTION",
    "MINECRAFT_MAX_ARITY", "minecraft_direct_action",
    "load_minecraft_tasks", "minecraft_environment", "minecraft_oracle",
]
