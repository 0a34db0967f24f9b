"""The experiment file: systems × benchmarks × replications (seeds) × LLM backend, read from TOML.

::

    [experiment]
    name = "table1-offline"          # required: letters, digits, '.', '_', '-'
    description = "..."              # optional
    systems = ["ada", "lowlevel", "subgoals", "codepolicy"]
    benchmarks = ["mining", "crafting", "compositional", "alfred"]
    seeds = [0, 1, 2]                # replications (default [0])
    iterations = 2                   # learning iterations / baseline rounds (default 2)
    llm = "simulated"                # or a list; "published", "simulated[?...]", "cassette", any make_llm spec
    limit = 5                        # optional: only the first N tasks of every benchmark
    source = "reference"             # tasks: the authors' datasets, or "generated" (ours, no data needed)
    engine = "local"                 # local (processes) | sequential | dask | ray
    workers = 2
    max_evaluations = 20000          # the planner's work budgets (default: ada.planning.budget)
    max_grounding = 20000000
    safety_seconds = 600             # wall-clock safety net per planner call (hits: non-reproducible)
    scheduler = "tcp://host:8786"    # dask only: an existing scheduler (default: a local cluster)

    [[cell]]                         # overrides, applied in file order (a later one wins)
    system = "ada"                   # a system, or "*" (the default)
    benchmark = "mining"             # a benchmark, or "*"
    llm = "published"
    seeds = [0]
    iterations = 2
    # also: limit, dataset, check_station, skip = true

Every mistake is an :class:`ExperimentConfigError` (a ``ConfigError``) that names the key, e.g.
``cell[2].benchmark: unknown benchmark 'minig' (known: mining, crafting, compositional, alfred)``.
"""

from __future__ import annotations

import os
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from ada.errors import ConfigError
from ada.planning.budget import DEFAULT_MAX_EVALUATIONS, DEFAULT_MAX_GROUNDING, DEFAULT_SAFETY_SECONDS, PlanningBudget

SYSTEMS = ("ada", "lowlevel", "subgoals", "codepolicy")
"""Table 1's rows, in the paper's order."""

SYSTEM_ALIASES = {
    "lowlevel-only": "lowlevel", "low-level-planning-only": "lowlevel", "llm+p": "lowlevel", "llmp": "lowlevel",
    "subgoal-prediction": "subgoals", "saycan": "subgoals",
    "code-policy": "codepolicy", "code-policy-prediction": "codepolicy", "voyager": "codepolicy", "code": "codepolicy",
}

BENCHMARKS = ("mining", "crafting", "compositional", "alfred")
"""Table 1's columns, in the paper's order."""

DATASETS = {
    "mining": ("mining",),
    "crafting": ("crafting-exists", "crafting"),
    "compositional": ("compositional", "compositional-23"),
    "alfred": ("alfred",),
}
"""Per column the task sets that may fill it; the first is the default. The Crafting column
defaults to crafting-exists, the dataset of the authors' published Crafting run."""

ENGINES = ("local", "sequential", "dask", "ray")
SOURCES = ("reference", "generated")

_NAME = re.compile(r"^[A-Za-z0-9._-]+$")


class ExperimentConfigError(ConfigError):
    """An invalid experiment file; ``key`` is the dotted path of the offending value."""

    def __init__(self, key: str, message: str, *, source: str = ""):
        self.key = key
        self.message = message
        self.source = source
        where = f"{source}: " if source else ""
        super().__init__(f"{where}{key}: {message}")


@dataclass(frozen=True, slots=True)
class CellOverride:
    """One ``[[cell]]`` table: settings for the cells it matches (``*`` matches all)."""

    system: str = "*"
    benchmark: str = "*"
    llm: tuple[str, ...] | None = None
    seeds: tuple[int, ...] | None = None
    iterations: int | None = None
    limit: int | None = None
    dataset: str | None = None
    check_station: bool | None = None
    skip: bool | None = None

    def matches(self, system: str, benchmark: str) -> bool:
        return self.system in ("*", system) and self.benchmark in ("*", benchmark)


@dataclass(frozen=True, slots=True)
class ExperimentConfig:
    name: str
    systems: tuple[str, ...]
    benchmarks: tuple[str, ...]
    seeds: tuple[int, ...] = (0,)
    iterations: int = 2
    llm: tuple[str, ...] = ("simulated",)
    limit: int | None = None
    source: str = "reference"
    engine: str = "local"
    workers: int = 2
    scheduler: str | None = None
    description: str = ""
    cells: tuple[CellOverride, ...] = field(default=())
    planning: PlanningBudget = PlanningBudget()
    """The high-level planner's work budget and safety net for every cell (``ada.planning.budget``)."""

    def to_dict(self) -> dict:
        def ov(c: CellOverride) -> dict:
            return {k: (list(v) if isinstance(v, tuple) else v) for k in CellOverride.__slots__
                    if (v := getattr(c, k)) is not None}

        return {
            "name": self.name, "description": self.description, "systems": list(self.systems),
            "benchmarks": list(self.benchmarks), "seeds": list(self.seeds), "iterations": self.iterations,
            "llm": list(self.llm), "limit": self.limit, "source": self.source, "engine": self.engine,
            "workers": self.workers, "scheduler": self.scheduler, "cell": [ov(c) for c in self.cells],
            "max_evaluations": self.planning.max_evaluations, "max_grounding": self.planning.max_grounding,
            "safety_seconds": self.planning.safety_seconds,
        }


# ----------------------------------------------------------------------------- reading


def load_config(path: str | os.PathLike) -> ExperimentConfig:
    """Read and validate an experiment TOML file."""
    p = Path(path)
    try:
        text = p.read_text()
    except FileNotFoundError:
        raise ExperimentConfigError("<file>", f"experiment file not found: {p}") from None
    return parse_config_text(text, source=str(p))


def parse_config_text(text: str, *, source: str = "") -> ExperimentConfig:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ExperimentConfigError("<toml>", f"not valid TOML: {e}", source=source) from None
    return parse_config(data, source=source)


def parse_config(data: Mapping[str, Any], *, source: str = "") -> ExperimentConfig:
    """Validate the parsed TOML (a dict with ``experiment`` and optional ``cell``)."""
    v = _Validator(source)
    v.keys("", data, {"experiment", "cell"})
    exp = data.get("experiment")
    if exp is None:
        raise v.error("experiment", "missing [experiment] table")
    if not isinstance(exp, Mapping):
        raise v.error("experiment", "must be a table ([experiment])")
    v.keys("experiment", exp, {"name", "description", "systems", "benchmarks", "seeds", "iterations", "llm",
                               "limit", "source", "engine", "workers", "scheduler", "max_evaluations",
                               "max_grounding", "safety_seconds"})
    name = v.string("experiment.name", exp.get("name"), required=True)
    if not _NAME.match(name):
        raise v.error("experiment.name", f"{name!r} may hold only letters, digits, '.', '_' and '-'")
    systems = v.names("experiment.systems", exp.get("systems"), system_name, required=True)
    benchmarks = v.names("experiment.benchmarks", exp.get("benchmarks"), benchmark_name, required=True)
    seeds = v.seeds("experiment.seeds", exp.get("seeds", [0]))
    iterations = v.positive("experiment.iterations", exp.get("iterations", 2))
    llm = v.llms("experiment.llm", exp.get("llm", "simulated"))
    limit = None if exp.get("limit") is None else v.positive("experiment.limit", exp["limit"])
    src = v.choice("experiment.source", exp.get("source", "reference"), SOURCES)
    engine = v.choice("experiment.engine", exp.get("engine", "local"), ENGINES)
    workers = v.positive("experiment.workers", exp.get("workers", 2))
    scheduler = None if exp.get("scheduler") is None else v.string("experiment.scheduler", exp["scheduler"])
    description = v.string("experiment.description", exp.get("description", ""))
    planning = PlanningBudget(
        v.positive("experiment.max_evaluations", exp.get("max_evaluations", DEFAULT_MAX_EVALUATIONS)),
        v.positive("experiment.max_grounding", exp.get("max_grounding", DEFAULT_MAX_GROUNDING)),
        v.seconds("experiment.safety_seconds", exp.get("safety_seconds", DEFAULT_SAFETY_SECONDS)))

    raw_cells = data.get("cell", [])
    if isinstance(raw_cells, Mapping):  # [cell] instead of [[cell]]
        raise v.error("cell", "write per-cell overrides as [[cell]] (an array of tables)")
    if not isinstance(raw_cells, list):
        raise v.error("cell", "must be an array of tables ([[cell]])")
    cells = []
    for i, c in enumerate(raw_cells):
        k = f"cell[{i}]"
        if not isinstance(c, Mapping):
            raise v.error(k, "must be a table")
        v.keys(k, c, set(CellOverride.__slots__))
        sys_ = c.get("system", "*")
        sys_ = "*" if sys_ == "*" else v.name(f"{k}.system", sys_, system_name)
        bench = c.get("benchmark", "*")
        bench = "*" if bench == "*" else v.name(f"{k}.benchmark", bench, benchmark_name)
        if sys_ != "*" and sys_ not in systems:
            raise v.error(f"{k}.system", f"{sys_!r} is not in experiment.systems ({', '.join(systems)})")
        if bench != "*" and bench not in benchmarks:
            raise v.error(f"{k}.benchmark", f"{bench!r} is not in experiment.benchmarks ({', '.join(benchmarks)})")
        dataset = None
        if c.get("dataset") is not None:
            dataset = v.string(f"{k}.dataset", c["dataset"])
            allowed = DATASETS.get(bench, ()) if bench != "*" else ()
            if bench == "*":
                raise v.error(f"{k}.dataset", "a dataset override needs a specific benchmark")
            if dataset not in allowed:
                raise v.error(f"{k}.dataset", f"{dataset!r} cannot fill the {bench} column (allowed: {', '.join(allowed)})")
        cells.append(CellOverride(
            system=sys_, benchmark=bench,
            llm=None if c.get("llm") is None else v.llms(f"{k}.llm", c["llm"]),
            seeds=None if c.get("seeds") is None else v.seeds(f"{k}.seeds", c["seeds"]),
            iterations=None if c.get("iterations") is None else v.positive(f"{k}.iterations", c["iterations"]),
            limit=None if c.get("limit") is None else v.positive(f"{k}.limit", c["limit"]),
            dataset=dataset,
            check_station=None if c.get("check_station") is None else v.boolean(f"{k}.check_station", c["check_station"]),
            skip=None if c.get("skip") is None else v.boolean(f"{k}.skip", c["skip"]),
        ))
    return ExperimentConfig(name, systems, benchmarks, seeds, iterations, llm, limit, src, engine, workers,
                            scheduler, description, tuple(cells), planning)


def system_name(name: str) -> str:
    key = name.strip().lower().replace("_", "-").replace(" ", "-")
    key = SYSTEM_ALIASES.get(key, key)
    if key not in SYSTEMS:
        raise ValueError(f"unknown system {name!r} (known: {', '.join(SYSTEMS)}; aliases: {', '.join(sorted(SYSTEM_ALIASES))})")
    return key


def benchmark_name(name: str) -> str:
    key = name.strip().lower()
    if key not in BENCHMARKS:
        raise ValueError(f"unknown benchmark {name!r} (known: {', '.join(BENCHMARKS)})")
    return key


class _Validator:
    def __init__(self, source: str):
        self.source = source

    def error(self, key: str, message: str) -> ExperimentConfigError:
        return ExperimentConfigError(key, message, source=self.source)

    def keys(self, where: str, table: Mapping, allowed: set[str]) -> None:
        for k in table:
            if k not in allowed:
                key = f"{where}.{k}" if where else k
                raise self.error(key, f"unknown key (allowed here: {', '.join(sorted(allowed))})")

    def string(self, key: str, value: Any, *, required: bool = False) -> str:
        if value is None and required:
            raise self.error(key, "missing (required)")
        if not isinstance(value, str):
            raise self.error(key, f"must be a string, got {type(value).__name__} {value!r}")
        return value

    def boolean(self, key: str, value: Any) -> bool:
        if not isinstance(value, bool):
            raise self.error(key, f"must be true or false, got {value!r}")
        return value

    def positive(self, key: str, value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"must be an integer, got {type(value).__name__} {value!r}")
        if value < 1:
            raise self.error(key, f"must be at least 1, got {value}")
        return value

    def seconds(self, key: str, value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
            raise self.error(key, f"must be a positive number of seconds, got {value!r}")
        return float(value)

    def choice(self, key: str, value: Any, allowed: tuple[str, ...]) -> str:
        s = self.string(key, value)
        if s not in allowed:
            raise self.error(key, f"{s!r} is not one of {', '.join(allowed)}")
        return s

    def name(self, key: str, value: Any, canonical) -> str:
        s = self.string(key, value)
        try:
            return canonical(s)
        except ValueError as e:
            raise self.error(key, str(e)) from None

    def names(self, key: str, value: Any, canonical, *, required: bool = False) -> tuple[str, ...]:
        if value is None and required:
            raise self.error(key, "missing (required)")
        if not isinstance(value, list) or not value:
            raise self.error(key, f"must be a non-empty list of strings, got {value!r}")
        out = []
        for i, item in enumerate(value):
            n = self.name(f"{key}[{i}]", item, canonical)
            if n in out:
                raise self.error(f"{key}[{i}]", f"{n!r} is listed twice")
            out.append(n)
        return tuple(out)

    def seeds(self, key: str, value: Any) -> tuple[int, ...]:
        if not isinstance(value, list) or not value:
            raise self.error(key, f"must be a non-empty list of integers, got {value!r}")
        out = []
        for i, s in enumerate(value):
            if isinstance(s, bool) or not isinstance(s, int) or s < 0:
                raise self.error(f"{key}[{i}]", f"a seed must be a non-negative integer, got {s!r}")
            if s in out:
                raise self.error(f"{key}[{i}]", f"seed {s} is listed twice")
            out.append(s)
        return tuple(out)

    def llms(self, key: str, value: Any) -> tuple[str, ...]:
        items = [value] if isinstance(value, str) else value
        if not isinstance(items, list) or not items:
            raise self.error(key, f"must be an LLM spec or a non-empty list of them, got {value!r}")
        out = []
        for i, s in enumerate(items):
            k = key if isinstance(value, str) else f"{key}[{i}]"
            s = self.string(k, s).strip()
            if not s:
                raise self.error(k, "an LLM spec must not be empty")
            if s in out:
                raise self.error(k, f"{s!r} is listed twice")
            out.append(s)
        return tuple(out)


__all__ = [
    "BENCHMARKS", "CellOverride", "DATASETS", "ENGINES", "ExperimentConfig", "ExperimentConfigError", "SOURCES",
    "SYSTEMS", "SYSTEM_ALIASES", "benchmark_name", "load_config", "parse_config", "parse_config_text", "system_name",
]
