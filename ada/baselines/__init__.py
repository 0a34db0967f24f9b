"""The paper's three comparison systems, with Ada's task interface and result records.

- ``lowlevel-only`` — Low-level Planning Only (LLM+P-like): LLM goals, low-level search to them;
- ``subgoals`` — Subgoal Prediction (SayCan-like): LLM subgoal sequences, low-level search through them;
- ``code-policy`` — Code Policy Prediction (Voyager-like): LLM-written Python skills over an
  environment API, run in a sandboxed process, verified skills kept in a library.

``run_baseline(name, tasks, env, llm, config) -> BaselineResult``. See docs/baselines.md.
"""

from ada.baselines.config import BaselineConfig
from ada.baselines.results import BaselineIteration, BaselineResult, Skill, SolvedRecord
from ada.baselines.run import ALIASES, BASELINES, PAPER_RESULTS, baseline_name, run_baseline
from ada.baselines.sandbox import SandboxLimits, SandboxResult, run_program
from ada.baselines.simulated import (
    BaselineSimulatedBackend,
    CodeErrorRates,
    SubgoalErrorRates,
    make_baseline_llm,
    simulated_llm,
)

__all__ = [
    "ALIASES", "BASELINES", "BaselineConfig", "BaselineIteration", "BaselineResult", "BaselineSimulatedBackend",
    "CodeErrorRates", "PAPER_RESULTS", "SandboxLimits", "SandboxResult", "Skill", "SolvedRecord",
    "SubgoalErrorRates", "baseline_name", "make_baseline_llm", "run_baseline", "run_program", "simulated_llm",
]
