"""Prompt builders and completion parsers for the three LLM steps of Ada, one module per step.

- :mod:`ada.prompts.decompose` — language goal -> plan sketch (``build_decompose_messages``,
  ``parse_decomposition``, ``new_operator_usages``);
- :mod:`ada.prompts.operators` — new action name -> up to N distinct definitions
  (``build_operator_messages``, ``parse_operator_completion``);
- :mod:`ada.prompts.goals` — language goal -> up to K candidate goals (``build_goal_messages``,
  ``parse_goal_completion``, ``supervised_goal_examples``).

Builders are pure and return ``tuple[ChatMessage, ...]`` (``ada.llm.types``); parsers are pure,
never raise on model output, and return what they read plus the issues they found.
"""

from ada.prompts.canonical import (
    canonical_formula,
    canonical_operator,
    definition_key,
    distinct_definitions,
    formula_key,
    same_definition,
)
from ada.prompts.decompose import (
    PlanSketch,
    build_decompose_messages,
    decompose_examples,
    new_operator_usages,
    parse_decomposition,
    usage_counts,
)
from ada.prompts.examples import (
    DecompositionExample,
    constructed_examples,
    example_from_solved,
    sample_examples,
)
from ada.prompts.goals import (
    GoalExample,
    GoalParse,
    build_goal_messages,
    goal_examples,
    parse_goal_completion,
    supervised_goal_examples,
)
from ada.prompts.operators import (
    BlockError,
    OperatorExample,
    OperatorParse,
    build_operator_messages,
    parse_operator_completion,
    parse_operator_completions,
)
from ada.prompts.render import ALFRED_STATE, MINECRAFT_STATE, StateSpec, render_objects, render_state, render_vocabulary
from ada.prompts.text import ParseIssue

__all__ = [
    "ALFRED_STATE", "BlockError", "DecompositionExample", "GoalExample", "GoalParse", "MINECRAFT_STATE",
    "OperatorExample", "OperatorParse", "ParseIssue", "PlanSketch", "StateSpec",
    "build_decompose_messages", "build_goal_messages", "build_operator_messages", "canonical_formula",
    "canonical_operator", "constructed_examples", "decompose_examples", "definition_key",
    "distinct_definitions", "example_from_solved", "formula_key", "goal_examples", "new_operator_usages",
    "parse_decomposition", "parse_goal_completion", "parse_operator_completion",
    "parse_operator_completions", "render_objects", "render_state", "render_vocabulary",
    "same_definition", "sample_examples", "supervised_goal_examples", "usage_counts",
]
