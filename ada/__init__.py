"""ada: learn planning operator libraries from natural language (Ada, Wong et al., ICLR 2024).

``import ada`` gives the public API (``docs/api.md``): :func:`learn`, :func:`evaluate`, :func:`plan`,
:func:`audit_run`, :func:`environment`, :func:`tasks`, :func:`make_llm`, the PDDL readers and the
typed values and errors they use (``ada.audit`` and ``ada.llm`` stay the packages). Names are imported on first use, so ``import ada`` itself stays cheap.
"""

from __future__ import annotations

__version__ = "0.1.0"

_EXPORTS = {
    # entry points (ada/api.py)
    "learn": "ada.api", "evaluate": "ada.api", "plan": "ada.api", "environment": "ada.api", "tasks": "ada.api",
    "audit_run": "ada.audit.api", "make_llm": "ada.llm",
    # PDDL text <-> values
    "parse_domain": "ada.pddl", "parse_problem": "ada.pddl", "parse_operators": "ada.pddl",
    # values
    "Domain": "ada.core.domain", "Library": "ada.core.domain", "Operator": "ada.core.domain",
    "Vocabulary": "ada.core.domain", "Problem": "ada.core.problem", "Plan": "ada.core.problem",
    "Task": "ada.core.env", "AdaConfig": "ada.learner.config", "PlanningBudget": "ada.planning.budget",
    "PlanResult": "ada.planning.base", "PlanStatus": "ada.planning.base", "LearnerState": "ada.learner.state",
    "EvaluationResult": "ada.runs.learning", "LearnSetup": "ada.runs.learning", "LibraryAudit": "ada.audit.report",
    "LearningEnvironment": "ada.envs.base",
    # errors
    "AdaError": "ada.errors", "ConfigError": "ada.errors", "ParseError": "ada.errors",
    "PlannerError": "ada.errors", "LLMError": "ada.errors", "DataNotFound": "ada.errors",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'ada' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
