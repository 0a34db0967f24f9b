"""ALFRED household tasks: a symbolic simulator on real scenes, the vocabulary, tasks and operators.

See docs/alfred.md. Data is read from ``$ADA_DATA`` or ``../shared/data`` (never copied).
"""

from ada.envs.alfred.goals import TASK_TYPES, UnknownTaskType, hidden_goal
from ada.envs.alfred.operators import (
    alfred_domain,
    ground_truth_library,
    initial_library,
    reference_skill_library,
)
from ada.envs.alfred.problem import scene_objects, scene_problem
from ada.envs.alfred.pruning import PrunedPlanner, prune_problem, relevant_types
from ada.envs.alfred.replay import ReplayResult, replay_expert
from ada.envs.alfred.scene import Scene, load_scene, parse_scene, scene_from_json, scene_to_json
from ada.envs.alfred.simulator import AlfredSimulator, AlfredState
from ada.envs.alfred.bilevel import ALFRED_BUDGET, default_planner, solve
from ada.envs.alfred.tasks import BENCHMARKS, Benchmark, load_benchmark, simulator_for
from ada.envs.alfred.trials import Trial, list_trials, load_trial
from ada.envs.alfred.vocabulary import alfred_vocabulary, reference_vocabulary

__all__ = [
    "ALFRED_BUDGET", "AlfredSimulator", "AlfredState", "BENCHMARKS", "Benchmark", "PrunedPlanner",
    "ReplayResult", "Scene", "TASK_TYPES", "Trial", "UnknownTaskType", "alfred_domain",
    "alfred_vocabulary", "default_planner", "ground_truth_library", "hidden_goal", "initial_library",
    "list_trials", "load_benchmark", "load_scene", "load_trial", "parse_scene", "prune_problem",
    "reference_skill_library", "reference_vocabulary", "relevant_types", "replay_expert",
    "scene_from_json", "scene_objects", "scene_problem", "scene_to_json", "simulator_for", "solve",
]
