"""The systems of Table 1 by name: one table of canonical ids, the baselines' module names, and every
spelling the docs and users use (``lowlevel``, ``lowlevel-only``, ``llm+p``, ``codepolicy``,
``code-policy``, ``voyager``, ...)."""

from __future__ import annotations

SYSTEMS = ("ada", "lowlevel", "subgoals", "codepolicy")
"""Table 1's rows, in the paper's order (canonical ids)."""

BASELINE_NAMES = {"lowlevel": "lowlevel-only", "subgoals": "subgoals", "codepolicy": "code-policy"}
"""Canonical id -> the baselines' own name (``ada.baselines.run.BASELINES``)."""

ALIASES = {
    "lowlevel-only": "lowlevel", "low-level-planning-only": "lowlevel", "low-level": "lowlevel", "llm+p": "lowlevel",
    "llmp": "lowlevel", "subgoal": "subgoals", "subgoal-prediction": "subgoals", "saycan": "subgoals",
    "code-policy": "codepolicy", "code-policy-prediction": "codepolicy", "voyager": "codepolicy", "code": "codepolicy",
}


def system_id(name: str) -> str:
    """The canonical id of a system name or alias; ``ValueError`` naming the known ones."""
    key = name.strip().lower().replace("_", "-").replace(" ", "-")
    key = ALIASES.get(key, key)
    if key not in SYSTEMS:
        raise ValueError(f"unknown system {name!r} (known: {', '.join(SYSTEMS)}; aliases: {', '.join(sorted(ALIASES))})")
    return key


def baseline_id(name: str) -> str:
    """The baselines' name (``lowlevel-only``, ``subgoals``, ``code-policy``) of a baseline name or alias."""
    sid = system_id(name)
    if sid == "ada":
        raise ValueError("'ada' is not a baseline (use ada learn)")
    return BASELINE_NAMES[sid]


__all__ = ["ALIASES", "BASELINE_NAMES", "SYSTEMS", "baseline_id", "system_id"]
