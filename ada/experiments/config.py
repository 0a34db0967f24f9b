"""The experiment file: systems × benchmarks × replications (seeds) × LLM backend, read from TOML.

::

    [experiment]
    name = "table1-offline"          # required: letters, digits, '.', '_', '-'
    description = "..."              # optional
    systems = ["ada", "lowlevel", "subgoals", "codepolicy"]
    benchmarks = ["mining", "crafting", "compositional", "alfred"]
    seeds = [0, 1, 2]                # replications (default [0])
    iterations = 2                   # learning iterations / baseline rounds (default 2)
    llm = "simulated"                # or a list; "published", "simulated[?...]", "cassette", any make_llm spec;
                                     # "command-line": the spec given with --llm (ada.experiments.override)
    limit = 5                        # optional: only the first N tasks of every benchmark
    source = "reference"             # tasks: the authors' datasets, or "generated" (ours, no data needed)
    engine = "local"                 # local (processes) | sequential | dask | ray
    workers = 2
    max_evaluations = 20000          # the planner's work budgets (default: each benchmark's, ada.envs.registry)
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
from pathlib import Path
from typing import Literal, Annotated, Any, Mapping

from pydantic import BeforeValidator, ValidationError, model_validator

from ada.errors import DataNotFound, FileFormatError
from ada.io.files import read_text
from ada.planning.budget import PlanningBudget
from ada.core.settings import Settings, SettingsError, settings_error
from ada.baselines.systems import ALIASES, SYSTEMS, system_id

SYSTEM_ALIASES = ALIASES
"""(The one table of system names: ``ada.baselines.systems``.)"""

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

LLM_FROM_COMMAND_LINE = "command-line"
"""``[experiment] llm = "command-line"``: every cell asks the LLM given with ``ada experiment run
FILE --llm SPEC`` (``ada.experiments.override``); such a file runs only with ``--llm``, and no
``[[cell]]`` of it may name its own LLM source."""
SOURCES = ("reference", "generated")

_NAME = re.compile(r"^[A-Za-z0-9._-]+$")


class ExperimentConfigError(SettingsError):
    """An invalid experiment file; ``key`` is the dotted path of the offending value."""


def _fail(message: str, key: str = "") -> SettingsError:
    """A keyed error from inside a validator (``key`` relative to the field: ``[1]``)."""
    return ExperimentConfigError(key, message) if key else ValueError(message)


def _names(canonical):
    def check(value: Any) -> tuple[str, ...]:
        if not isinstance(value, list) or not value:
            raise ValueError(f"must be a non-empty list of strings, got {value!r}")
        out: list[str] = []
        for i, item in enumerate(value):
            if not isinstance(item, str):
                raise _fail(f"must be a string, got {type(item).__name__} {item!r}", f"[{i}]")
            try:
                n = canonical(item)
            except ValueError as e:
                raise _fail(str(e), f"[{i}]") from None
            if n in out:
                raise _fail(f"{n!r} is listed twice", f"[{i}]")
            out.append(n)
        return tuple(out)
    return check


def _seeds(value: Any) -> tuple[int, ...]:
    if not isinstance(value, list) or not value:
        raise ValueError(f"must be a non-empty list of integers, got {value!r}")
    out: list[int] = []
    for i, x in enumerate(value):
        if isinstance(x, bool) or not isinstance(x, int) or x < 0:
            raise _fail(f"a seed must be a non-negative integer, got {x!r}", f"[{i}]")
        if x in out:
            raise _fail(f"seed {x} is listed twice", f"[{i}]")
        out.append(x)
    return tuple(out)


def _llms(value: Any) -> tuple[str, ...]:
    items = [value] if isinstance(value, str) else value
    if not isinstance(items, list) or not items:
        raise ValueError(f"must be an LLM spec or a non-empty list of them, got {value!r}")
    out: list[str] = []
    for i, x in enumerate(items):
        key = "" if isinstance(value, str) else f"[{i}]"
        if not isinstance(x, str):
            raise _fail(f"must be a string, got {type(x).__name__} {x!r}", key)
        x = x.strip()
        if not x:
            raise _fail("an LLM spec must not be empty", key)
        if x in out:
            raise _fail(f"{x!r} is listed twice", key)
        out.append(x)
    return tuple(out)


def _positive(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"must be an integer, got {type(value).__name__} {value!r}")
    if value < 1:
        raise ValueError(f"must be at least 1, got {value}")
    return value


def _boolean(value: Any) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"must be true or false, got {value!r}")
    return value


def _string(value: Any) -> str:
    if not isinstance(value, str):
        raise ValueError(f"must be a string, got {type(value).__name__} {value!r}")
    return value


def _choice(allowed: tuple[str, ...]):
    def check(value: Any) -> str:
        s = _string(value)
        if s not in allowed:
            raise ValueError(f"{s!r} is not one of {', '.join(allowed)}")
        return s
    return check


def _seconds(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise ValueError(f"must be a positive number of seconds, got {value!r}")
    return float(value)


def _one(canonical):
    def check(value: Any) -> str:
        s = _string(value)
        if s == "*":
            return s
        return canonical(s)
    return check


Positive = Annotated[int, BeforeValidator(_positive)]
Bool = Annotated[bool, BeforeValidator(_boolean)]
Text = Annotated[str, BeforeValidator(_string)]


class CellOverride(Settings):
    """One ``[[cell]]`` table: settings for the cells it matches (``*`` matches all)."""

    system: Annotated[str, BeforeValidator(_one(lambda s: system_name(s)))] = "*"
    benchmark: Annotated[str, BeforeValidator(_one(lambda s: benchmark_name(s)))] = "*"
    llm: Annotated[tuple[str, ...], BeforeValidator(_llms)] | None = None
    seeds: Annotated[tuple[int, ...], BeforeValidator(_seeds)] | None = None
    iterations: Positive | None = None
    limit: Positive | None = None
    dataset: Text | None = None
    check_station: Bool | None = None
    skip: Bool | None = None
    variant: Literal["standard", "learn", "true-goals"] | None = None
    """``learn`` / ``true-goals`` add Ada cells of that variant (``ada.experiments.cells.VARIANTS``)
    beside the standard ones; such a table changes no other cell."""

    def matches(self, system: str, benchmark: str) -> bool:
        if self.variant not in (None, "standard"):
            return False  # a variant table adds its own cells (cells._variant_cells)
        return self.system in ("*", system) and self.benchmark in ("*", benchmark)

    @model_validator(mode="after")
    def _dataset_fits(self) -> "CellOverride":
        if self.dataset is not None:
            if self.benchmark == "*":
                raise ExperimentConfigError("dataset", "a dataset override needs a specific benchmark")
            allowed = datasets_for(self.benchmark)
            if self.dataset not in allowed:
                raise ExperimentConfigError("dataset", f"{self.dataset!r} cannot fill the {self.benchmark} column "
                                                       f"(allowed: {', '.join(allowed)})")
        return self


class ExperimentConfig(Settings):
    """The ``[experiment]`` table and the ``[[cell]]`` overrides of an experiment file."""

    name: Text
    systems: Annotated[tuple[str, ...], BeforeValidator(_names(lambda s: system_name(s)))]
    benchmarks: Annotated[tuple[str, ...], BeforeValidator(_names(lambda s: benchmark_name(s)))]
    seeds: Annotated[tuple[int, ...], BeforeValidator(_seeds)] = (0,)
    iterations: Positive = 2
    llm: Annotated[tuple[str, ...], BeforeValidator(_llms)] = ("simulated",)
    limit: Positive | None = None
    source: Annotated[str, BeforeValidator(_choice(SOURCES))] = "reference"
    engine: Annotated[str, BeforeValidator(_choice(ENGINES))] = "local"
    workers: Positive = 2
    scheduler: Text | None = None
    description: Text = ""
    cells: tuple[CellOverride, ...] = ()
    planning: PlanningBudget = PlanningBudget()
    """The high-level planner's work budget and safety net (``ada.planning.budget``): the fields named
    in ``planning_set`` apply to every cell; the others are each benchmark's default
    (``ada.envs.registry.default_budget``: ALFRED's evaluation budget is its own)."""
    planning_set: tuple[str, ...] = ()
    """The budget fields the experiment file sets (``max_evaluations``, ``max_grounding``, ``safety_seconds``)."""

    @model_validator(mode="after")
    def _consistent(self) -> "ExperimentConfig":
        if not _NAME.match(self.name):
            raise ExperimentConfigError("name", f"{self.name!r} may hold only letters, digits, '.', '_' and '-'")
        for i, c in enumerate(self.cells):
            if c.system != "*" and c.system not in self.systems:
                raise ExperimentConfigError(f"cell[{i}].system", f"{c.system!r} is not in experiment.systems "
                                                                f"({', '.join(self.systems)})")
            if c.benchmark != "*" and c.benchmark not in self.benchmarks:
                raise ExperimentConfigError(f"cell[{i}].benchmark", f"{c.benchmark!r} is not in experiment.benchmarks "
                                                                   f"({', '.join(self.benchmarks)})")
        if LLM_FROM_COMMAND_LINE in self.llm and len(self.llm) > 1:
            raise ExperimentConfigError("llm", f"{LLM_FROM_COMMAND_LINE!r} (the LLM given with --llm) must be the "
                                               f"only LLM source")
        for i, c in enumerate(self.cells):
            if c.llm is not None and (LLM_FROM_COMMAND_LINE in self.llm or LLM_FROM_COMMAND_LINE in c.llm):
                raise ExperimentConfigError(f"cell[{i}].llm", f"every cell of an experiment with llm = "
                                                             f"{LLM_FROM_COMMAND_LINE!r} asks the LLM given with "
                                                             f"--llm: a [[cell]] table may not name one")
        return self

    @property
    def llm_from_command_line(self) -> bool:
        """True if the cells ask the LLM given with ``--llm`` (``llm = "command-line"``)."""
        return self.llm == (LLM_FROM_COMMAND_LINE,)

    def to_dict(self) -> dict:
        def ov(c: CellOverride) -> dict:
            return {k: (list(v) if isinstance(v, tuple) else v) for k in CellOverride.model_fields
                    if (v := getattr(c, k)) is not None}

        return {
            "name": self.name, "description": self.description, "systems": list(self.systems),
            "benchmarks": list(self.benchmarks), "seeds": list(self.seeds), "iterations": self.iterations,
            "llm": list(self.llm), "limit": self.limit, "source": self.source, "engine": self.engine,
            "workers": self.workers, "scheduler": self.scheduler, "cell": [ov(c) for c in self.cells],
            **{k: getattr(self.planning, k) for k in self.planning_set},
        }


# ----------------------------------------------------------------------------- reading


def load_config(path: str | os.PathLike) -> ExperimentConfig:
    """Read and validate an experiment TOML file."""
    p = Path(path)
    try:
        text = read_text(p, "experiment file")
    except DataNotFound:
        raise ExperimentConfigError("<file>", f"experiment file not found: {p}") from None
    except FileFormatError as e:
        raise ExperimentConfigError("<file>", e.message, source=str(p)) from None
    return parse_config_text(text, source=str(p))


def parse_config_text(text: str, *, source: str = "") -> ExperimentConfig:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ExperimentConfigError("<toml>", f"not valid TOML: {e}", source=source) from None
    return parse_config(data, source=source)


_PLANNING_KEYS = ("max_evaluations", "max_grounding", "safety_seconds")


def parse_config(data: Mapping[str, Any], *, source: str = "") -> ExperimentConfig:
    """Validate the parsed TOML (a dict with ``experiment`` and optional ``cell``)."""
    def err(key: str, message: str) -> ExperimentConfigError:
        return ExperimentConfigError(key, message, source=source)

    for k in data:
        if k not in ("experiment", "cell"):
            raise err(k, "unknown key (allowed here: cell, experiment)")
    exp = data.get("experiment")
    if exp is None:
        raise err("experiment", "missing [experiment] table")
    if not isinstance(exp, Mapping):
        raise err("experiment", "must be a table ([experiment])")
    raw_cells = data.get("cell", [])
    if isinstance(raw_cells, Mapping):  # [cell] instead of [[cell]]
        raise err("cell", "write per-cell overrides as [[cell]] (an array of tables)")
    if not isinstance(raw_cells, list):
        raise err("cell", "must be an array of tables ([[cell]])")
    for i, c in enumerate(raw_cells):
        if not isinstance(c, Mapping):
            raise err(f"cell[{i}]", "must be a table")
    table = {k: v for k, v in exp.items() if k not in _PLANNING_KEYS}
    planning: dict[str, Any] = {}
    for k in _PLANNING_KEYS:
        if k in exp:
            try:
                planning[k] = _seconds(exp[k]) if k == "safety_seconds" else _positive(exp[k])
            except ValueError as e:
                raise err(f"experiment.{k}", str(e)) from None
    table["planning"] = PlanningBudget(**planning)
    table["planning_set"] = tuple(k for k in _PLANNING_KEYS if k in planning)
    table["cells"] = list(raw_cells)
    try:
        return ExperimentConfig.model_validate(table)
    except ValidationError as e:
        raise _keyed(e, source) from None


def _keyed(e: ValidationError, source: str) -> ExperimentConfigError:
    err = settings_error(e, cls=ExperimentConfigError)
    key = err.key
    if key.startswith("cells["):  # the TOML spells the overrides [[cell]]
        key = "cell" + key[len("cells"):]
    elif not key.startswith("cell["):
        key = "experiment" if key == "<root>" else f"experiment.{key}"
    msg = err.message
    if msg.startswith("Field required"):
        msg = "missing (required)"
    elif msg == "unknown key":
        where = CellOverride.model_fields if key.startswith("cell[") else (*ExperimentConfig.model_fields, *_PLANNING_KEYS)
        allowed = sorted(k for k in where if k not in ("cells", "planning", "planning_set"))
        msg = f"unknown key (allowed here: {', '.join(allowed)})"
    msg = re.sub(r" \(got .*\)$", "", msg) if "(got" in msg and "must" in msg else msg
    return ExperimentConfigError(key, msg, source=source)


def system_name(name: str) -> str:
    return system_id(name)


def benchmark_name(name: str) -> str:
    """A Table 1 column (``mining`` ... ``alfred``), or any other registered benchmark (its own column)."""
    key = name.strip().lower()
    if key in BENCHMARKS:
        return key
    from ada.envs.registry import names

    if key in names() and key not in {d for ds in DATASETS.values() for d in ds}:
        return key
    raise ValueError(f"unknown benchmark {name!r} (known: {', '.join(BENCHMARKS)}, or a registered benchmark: "
                     f"{', '.join(n for n in names() if n not in {d for ds in DATASETS.values() for d in ds})})")


def datasets_for(benchmark: str) -> tuple[str, ...]:
    """The task sets that may fill a column (the first is the default); another registered
    benchmark fills its own column."""
    return DATASETS.get(benchmark, (benchmark,))


__all__ = [
    "BENCHMARKS", "CellOverride", "DATASETS", "ENGINES", "ExperimentConfig", "ExperimentConfigError", "LLM_FROM_COMMAND_LINE", "SOURCES",
    "SYSTEMS", "SYSTEM_ALIASES", "benchmark_name", "datasets_for", "load_config", "parse_config",
    "parse_config_text", "system_name",
]
