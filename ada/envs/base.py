"""What the learning loop needs from an environment (``LearningEnvironment``) and what the simulated
model answers from (``TaskOracle``). Environment packages (``ada.envs.minecraft``, ``ada.envs.alfred``,
...) build these and register their benchmarks by name in ``ada.envs.registry``; nothing here
imports an environment package.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

from ada.core.domain import Library, Operator, Vocabulary
from ada.core.env import Simulator, Task
from ada.core.problem import PlanStep
from ada.planning.base import Planner
from ada.planning.budget import PlanningBudget
from ada.prompts.render import StateSpec


DirectAction = Callable[[Operator, tuple[str, ...]], PlanStep]
"""The one primitive action a high-level step names, bound as the step binds it (direct execution)."""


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
    """Low-level node budget per step while learning by search (``AdaConfig.learning_budget``
    overrides it); None: ``low_level_budget``."""
    direct_action: DirectAction | None = None
    """The one primitive action a high-level step names — the operator's name and its arguments as
    the step binds them (Mini Minecraft: the rule the name stands for, the argument roles from the
    parameter names). Raises ``SimulatorError`` for a step that names no primitive action. What
    *direct execution* runs (``learning_execution``)."""
    goal_placeholders: tuple[tuple[str, str], ...] = ()
    """Constants that mark a state of things rather than name one a goal can ask for, with the
    reason (Mini Minecraft: ``Hypothetical``, the type of an object that does not exist yet): goal
    repair rejects a candidate goal that requires one (``ada.learner.repair``, ``placeholder-in-goal``)."""
    learning_execution: str = "search"
    """How steps are executed while learning (the executions that score candidates;
    ``AdaConfig.learning_execution`` overrides it): ``direct`` — the action the step names, bound as
    the step binds it, must achieve the step's effects (needs ``direct_action``); ``search`` — the
    low-level search (learned policy, then BFS within ``learning_budget`` nodes) may reach them.
    Evaluation and the baselines always search."""

    def simulator(self, task: Task) -> Simulator:
        return self.make_simulator(task)

    def planner(self, budget: PlanningBudget | None = None) -> Planner:
        """The environment's high-level planner with ``budget`` (default: ``PlanningBudget()``)."""
        return self.make_planner(budget if budget is not None else PlanningBudget())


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


__all__ = ["LearningEnvironment", "TaskOracle"]
