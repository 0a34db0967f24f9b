"""Mini Minecraft (the Ada paper's crafting world): rules, simulator, Φ, benchmarks, ground truth.

Quick use::

    from ada.envs.minecraft import load_benchmark, MinecraftSimulator, solve_with_rules
    task = load_benchmark("mining")[0]                     # or source="generated"
    sim = MinecraftSimulator(task.problem)                 # check_station=True by default
    plan = solve_with_rules(task)                          # ground-truth high-level plan
    result = execute_reference_plan(sim, plan)
    assert result.goal_reached

See docs/minecraft.md for the primitive action encoding and the task JSON schema.
"""

from ada.envs.minecraft.datasets import BENCHMARKS, REFERENCE_DATASETS, load_benchmark, load_reference
from ada.envs.minecraft.generator import SPECS, compositional_23, generate_benchmark, generate_records
from ada.envs.minecraft.ground_truth import (
    GroundTruth,
    crafting_operator,
    ground_truth,
    ground_truth_domain,
    ground_truth_library,
    mining_operator,
    operators_equivalent,
)
from ada.envs.minecraft.reference_plans import (
    NamedStep,
    PlanExecution,
    execute_reference_plan,
    ground_step_for,
    primitive_for,
    step_to_primitive,
)
from ada.envs.minecraft.rules import (
    ALL_OUTCOMES,
    CRAFTING_OUTCOMES,
    CRAFTING_RULES,
    HYPOTHETICAL,
    MINING_OUTCOMES,
    MINING_RULES,
    OBJECT_TYPES,
    CraftingRule,
    MiningRule,
)
from ada.envs.minecraft.simulator import PRIMITIVE_ACTIONS, MinecraftSimulator
from ada.envs.minecraft.rule_solver import GoalTarget, UnsolvableTask, goal_target, solve_with_rules
from ada.envs.minecraft.state import CraftingState, initial_state_from_problem, state_atoms, static_atoms
from ada.envs.minecraft.task_io import load_tasks, save_tasks, task_from_dict, task_to_dict, tasks_from_json, tasks_to_json
from ada.envs.minecraft.vocabulary import domain_vocabulary, reference_vocabulary, vocabulary


__all__ = [
    "ALL_OUTCOMES", "BENCHMARKS", "CRAFTING_OUTCOMES", "CRAFTING_RULES", "CraftingRule", "CraftingState",
    "GoalTarget", "GroundTruth", "HYPOTHETICAL", "MINING_OUTCOMES", "MINING_RULES", "MinecraftSimulator",
    "MiningRule", "NamedStep", "OBJECT_TYPES", "PRIMITIVE_ACTIONS", "PlanExecution", "REFERENCE_DATASETS",
    "SPECS", "UnsolvableTask", "compositional_23", "crafting_operator", "domain_vocabulary", "execute_reference_plan",
    "generate_benchmark", "generate_records", "goal_target", "ground_step_for", "ground_truth", "ground_truth_domain",
    "ground_truth_library", "initial_state_from_problem", "load_benchmark", "load_reference", "load_tasks",
    "mining_operator", "operators_equivalent", "primitive_for", "reference_vocabulary", "save_tasks",
    "solve_with_rules", "state_atoms", "static_atoms", "step_to_primitive", "task_from_dict", "task_to_dict", "tasks_from_json",
    "tasks_to_json", "vocabulary",
]
