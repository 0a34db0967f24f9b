"""The paper's Table 1 (Wong et al., ICLR 2024): best-of accuracy, % of tasks solved — and the
titles the report gives every benchmark, including those the paper has no numbers for (the PDDL
worlds, a user's own domain: ``paper_number`` is None, the report shows "—", never a made-up value)."""

from __future__ import annotations

from ada.baselines.run import PAPER_RESULTS

SYSTEM_TITLES = {
    "ada": "Ada",
    "lowlevel": "Low-level Planning Only",
    "subgoals": "Subgoal Prediction",
    "codepolicy": "Code Policy Prediction",
}

BENCHMARK_TITLES = {
    "mining": "Mini Minecraft Mining",
    "crafting": "Mini Minecraft Crafting",
    "compositional": "Mini Minecraft Compositional",
    "alfred": "ALFRED",
}

SHORT_TITLES = {"mining": "Mining", "crafting": "Crafting", "compositional": "Compositional", "alfred": "ALFRED"}

PAPER_TABLE1: dict[str, dict[str, int]] = {
    "ada": {"mining": 100, "crafting": 100, "compositional": 100, "alfred": 79},
    "lowlevel": dict(PAPER_RESULTS["lowlevel-only"]),
    "subgoals": dict(PAPER_RESULTS["subgoals"]),
    "codepolicy": dict(PAPER_RESULTS["code-policy"]),
}
"""Only the paper's four columns: any other benchmark has no paper number."""

PAPER_BENCHMARKS = tuple(SHORT_TITLES)
"""The benchmarks the paper reports (Table 1's columns, in its order)."""

OTHER_TITLES = {"blocksworld": "Blocksworld", "gripper": "Gripper", "logistics": "Logistics"}
"""The built-in PDDL worlds (``ada.envs.pddl``): not in the paper."""


def short_title(benchmark: str) -> str:
    """A column title: the paper's (``Mining``), a built-in PDDL world's (``Blocksworld``), or the
    benchmark's own name for anything else (``pddl:keys``)."""
    return SHORT_TITLES.get(benchmark) or OTHER_TITLES.get(benchmark) or benchmark


def benchmark_title(benchmark: str) -> str:
    """A long title: ``Mini Minecraft Mining``, ``Blocksworld (PDDL world)``, ``pddl:keys``."""
    if benchmark in BENCHMARK_TITLES:
        return BENCHMARK_TITLES[benchmark]
    if benchmark in OTHER_TITLES:
        return f"{OTHER_TITLES[benchmark]} (PDDL world)"
    return benchmark


def system_title(system: str) -> str:
    return SYSTEM_TITLES.get(system, system)


def has_paper_numbers(benchmark: str) -> bool:
    return benchmark in PAPER_BENCHMARKS


def paper_number(system: str, benchmark: str) -> int | None:
    """The paper's Table 1 entry, or None (not in the paper: a benchmark or system it did not run)."""
    return PAPER_TABLE1.get(system, {}).get(benchmark)


__all__ = ["BENCHMARK_TITLES", "OTHER_TITLES", "PAPER_BENCHMARKS", "PAPER_TABLE1", "SHORT_TITLES", "SYSTEM_TITLES",
           "benchmark_title", "has_paper_numbers", "paper_number", "short_title", "system_title"]
