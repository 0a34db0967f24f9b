"""The paper's Table 1 (Wong et al., ICLR 2024): best-of accuracy, % of tasks solved."""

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

__all__ = ["BENCHMARK_TITLES", "PAPER_TABLE1", "SHORT_TITLES", "SYSTEM_TITLES"]
