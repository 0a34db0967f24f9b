"""Benchmarks by name: each environment package registers its own (``register``), and the rest of ada
looks them up here (``benchmark(name)``) — no if/elif chains, no import of one environment by another.

The built-in packages (``BUILTIN``) are imported on the first lookup; other packages can add
benchmarks through the ``ada.benchmarks`` entry-point group (an entry point names a module whose
import registers them).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Any, Callable

from ada.errors import ConfigError

BUILTIN = ("ada.envs.minecraft.learning", "ada.envs.alfred.learning", "ada.envs.pddl.learning")
"""Modules whose import registers the built-in benchmarks."""

ENTRY_POINT_GROUP = "ada.benchmarks"


@dataclass(frozen=True)
class BenchmarkSpec:
    """One named benchmark: how to build its learning environment, load its tasks and the simulated
    model's oracle. ``environment(**options)`` accepts the environment's options (unknown ones are a
    ``TypeError``); ``tasks(source=, data_root=, splits=, seed=)``; ``oracle(tasks, **options)``."""

    name: str
    family: str
    environment: Callable[..., Any]
    tasks: Callable[..., tuple]
    oracle: Callable[..., Any]
    sources: tuple[str, ...] = ("reference",)
    """Task sources it has: ``reference`` (the authors' task lists), ``generated`` (seeded generator)."""
    aliases: tuple[str, ...] = ()
    description: str = ""
    config_defaults: dict = field(default_factory=dict)
    """Learning settings this benchmark changes from ``AdaConfig``'s defaults (e.g. ALFRED's repair
    ``balance``); an explicit configuration wins."""
    planning_defaults: dict = field(default_factory=dict)
    """Work-budget fields (``ada.planning.budget.PlanningBudget``) this benchmark changes from the
    global defaults, each with its measured reason beside it (e.g. ALFRED's ``max_evaluations``);
    a budget the user sets wins. See :func:`default_budget`."""


def default_budget(name: str):
    """The planner's work budget for benchmark ``name`` when the user sets none: the global defaults
    (``ada.planning.budget``) with the benchmark's ``planning_defaults``."""
    from ada.planning.budget import PlanningBudget

    return PlanningBudget(**benchmark(name).planning_defaults)


_REGISTRY: dict[str, BenchmarkSpec] = {}
_loaded = False


def register(spec: BenchmarkSpec, *, replace: bool = False) -> BenchmarkSpec:
    """Register ``spec`` under its name and aliases; a name taken by another spec is a ``ConfigError``."""
    for n in (spec.name, *spec.aliases):
        old = _REGISTRY.get(n)
        if old is not None and not replace and old.name != spec.name:
            raise ConfigError(f"benchmark name {n!r} is already registered (by {old.family}:{old.name})")
        _REGISTRY[n] = spec
    return spec


def _load() -> None:
    global _loaded
    if _loaded:
        return
    _loaded = True
    for mod in BUILTIN:
        importlib.import_module(mod)
    from importlib.metadata import entry_points

    for ep in entry_points(group=ENTRY_POINT_GROUP):
        importlib.import_module(ep.value.split(":")[0])


def benchmark(name: str) -> BenchmarkSpec:
    """The benchmark called ``name`` (or one of its aliases); unknown: a ``ConfigError`` listing the known."""
    _load()
    spec = _REGISTRY.get(name)
    if spec is None:
        raise ConfigError(f"unknown benchmark {name!r} (known: {', '.join(names())})")
    return spec


def names(family: str | None = None) -> tuple[str, ...]:
    """Registered names (aliases included), in registration order; only ``family``'s if given."""
    _load()
    return tuple(n for n, s in _REGISTRY.items() if family is None or s.family == family)


def families() -> tuple[str, ...]:
    _load()
    return tuple(dict.fromkeys(s.family for s in _REGISTRY.values()))


__all__ = ["BUILTIN", "BenchmarkSpec", "ENTRY_POINT_GROUP", "benchmark", "default_budget", "families", "names", "register"]
