"""Benchmarks by name — the one facade over the environments: each environment package registers its
own (``register``), and the rest of ada looks them up here (``benchmark(name)``, or the by-name
helpers ``environment_for``, ``load_tasks``, ``oracle_for``) — no if/elif chains, no import of one
environment by another.

Built-in benchmarks: Mini Minecraft ``mining``, ``crafting``, ``crafting-exists``, ``compositional``,
``compositional-23`` (``ada.envs.minecraft.learning``); ALFRED ``alfred`` = ``alfred-223`` (the
paper's 223 training tasks), ``alfred-clean``, ``alfred-cot-250``, ``alfred-all``
(``ada.envs.alfred.learning``); the PDDL worlds ``pddl:NAME`` (``ada.envs.pddl.learning``).
``names()`` lists what is registered.

The built-in packages (``BUILTIN``) are imported on the first lookup; other packages can add
benchmarks through the ``ada.benchmarks`` entry-point group (an entry point names a module whose
import registers them).
"""

from __future__ import annotations

import importlib
import os
from collections import Counter
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Sequence

from ada.errors import ConfigError

if TYPE_CHECKING:
    from ada.core.env import Task
    from ada.envs.base import LearningEnvironment, TaskOracle

BUILTIN = ("ada.envs.minecraft.learning", "ada.envs.alfred.learning", "ada.envs.pddl.learning")
"""Modules whose import registers the built-in benchmarks."""

ENTRY_POINT_GROUP = "ada.benchmarks"

MINECRAFT_BENCHMARKS = ("mining", "crafting", "crafting-exists", "compositional", "compositional-23")
ALFRED_BENCHMARKS = ("alfred", "alfred-223", "alfred-clean", "alfred-cot-250", "alfred-all")
"""The built-in names (the registry may hold more: ``names()``)."""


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


_spec = benchmark  # (inside the by-name helpers, ``benchmark`` is the name argument)


def family(benchmark: str) -> str:
    """``minecraft`` | ``alfred`` | ... : the environment package a benchmark belongs to."""
    return _spec(benchmark).family


def environment_for(benchmark: str, **options) -> LearningEnvironment:
    """The learning environment of ``benchmark``. Options (each environment takes what applies to
    it and accepts the others' common ones): ``planner``, ``check_station``, ``distinct_parameters``,
    ``data_root``, ``budget``, ``max_arity``, ..."""
    return _spec(benchmark).environment(**options)


def load_tasks(
    benchmark: str, *, source: str = "reference", data_root: str | os.PathLike | None = None,
    splits: Sequence[str] | None = ("train",), seed: int = 0,
) -> tuple[Task, ...]:
    """The tasks of ``benchmark``: ``source`` ``reference`` (the authors' task lists) or ``generated``
    (a seeded generator, where the benchmark has one; ALFRED has only its reference lists). Splits
    that leave no task are a ``ConfigError`` naming the splits the benchmark has — never an empty
    evaluation that reports "0/0"."""
    tasks = _spec(benchmark).tasks(source=source, data_root=data_root, splits=splits, seed=seed)
    if not tasks and splits:
        every = _spec(benchmark).tasks(source=source, data_root=data_root, splits=None, seed=seed)
        has = Counter(t.split for t in every)
        listed = ", ".join(f"{s} {n}" for s, n in sorted(has.items())) or "none"
        raise ConfigError(f"{benchmark} ({source}) has no task in split(s) {', '.join(splits)}; "
                          f"without a split filter it has: {listed}")
    return tasks


def split_suffix(name: str) -> tuple[str, tuple[str, ...]]:
    """``alfred-clean:valid_seen`` -> (``alfred-clean``, (``valid_seen``,)); a registered name (which
    may contain ``:``, e.g. ``pddl:blocksworld``) or one without a ``:<split>`` suffix -> (name, ())."""
    base, sep, split = name.rpartition(":")
    if not sep or name in names() or base not in names():
        return name, ()
    if not split:
        raise ConfigError(f"benchmark {name!r}: empty split after ':'")
    return base, (split,)


def select_tasks(tasks: Sequence[Task], task_ids: Sequence[str] | None, benchmark: str) -> tuple[Task, ...]:
    """Only the tasks with these ids (in the benchmark's order); no ids: all of them. An id the
    benchmark does not have is a ``ConfigError`` that names a few it has."""
    tasks = tuple(tasks)
    if not task_ids:
        return tasks
    known = {t.id for t in tasks}
    unknown = [i for i in task_ids if i not in known]
    if unknown:
        raise ConfigError(f"unknown task id(s) for {benchmark}: {', '.join(unknown)} "
                          f"(e.g. {', '.join(t.id for t in tasks[:3])})")
    wanted = set(task_ids)
    return tuple(t for t in tasks if t.id in wanted)


def oracle_for(benchmark: str, tasks: Sequence[Task], check_station: bool = True, *, store=None,
               on_progress=None, planner: str | None = None) -> TaskOracle:
    """The simulated model's ground truth for ``tasks`` of ``benchmark``. ``store`` (a file to keep
    work in across runs, e.g. a run directory's ``oracle-plans.json``), ``on_progress(done, total)``
    and ``planner`` (the run's high-level planner; None: the default) are used by the benchmarks whose
    oracle must plan (the PDDL worlds); the others ignore them."""
    return _spec(benchmark).oracle(tasks, check_station=check_station, store=store, on_progress=on_progress,
                                   planner=planner)


__all__ = [
    "ALFRED_BENCHMARKS", "BUILTIN", "BenchmarkSpec", "ENTRY_POINT_GROUP", "MINECRAFT_BENCHMARKS", "benchmark",
    "default_budget", "environment_for", "families", "family", "load_tasks", "names",
    "oracle_for", "register", "select_tasks", "split_suffix",
]
