"""Cells: one system on one benchmark with one seed and one LLM source — the unit of work.

``expand_cells(config)`` turns an :class:`~ada.experiments.config.ExperimentConfig` into cells
(systems × benchmarks × LLM sources × seeds, after the ``[[cell]]`` overrides), checks that every
cell can be run offline as asked, and links Ada's Compositional cells to the Mining and Crafting
cells (same LLM source, same seed) whose learned libraries they evaluate. ``cell_key`` is the
content address of a cell's result: sha256 of its normalised settings, its dependencies' keys and
the code version.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass, field, replace
from typing import Mapping, Sequence

from ada.experiments.config import ExperimentConfig, ExperimentConfigError, datasets_for
from ada.planning.budget import DEFAULT_MAX_EVALUATIONS, DEFAULT_MAX_GROUNDING, DEFAULT_SAFETY_SECONDS, PlanningBudget

PUBLISHED_CELLS = {
    ("ada", "mining"), ("ada", "crafting"), ("ada", "compositional"),
    ("lowlevel", "mining"), ("lowlevel", "crafting"),
    ("ada", "alfred"), ("lowlevel", "alfred"),
}
"""Cells the authors' published GPT-3.5 outputs can fill: Ada's Mining and Crafting runs (and
Compositional from their union), and Low-level Planning Only from the same runs' goal proposals;
on ALFRED, Ada and Low-level Planning Only from the alfred-dev development run (one iteration, goal
proposals for 23 of the 223 tasks: the others are counted unsolved, see ``ada.runs.replay``). The
published runs hold no subgoal sequences, programs or compositional goals."""

COMPOSITIONAL_SOURCES = ("mining", "crafting")

VARIANTS = ("standard", "learn", "true-goals")
"""What a cell measures. ``standard``: the system's cell as in the paper (Ada on Compositional: the
union of the Mining and Crafting libraries with the tasks' true goals, no further learning);
``learn``: Ada learns on the benchmark itself, proposing the goals with its LLM source, like the
baselines (the like-for-like Compositional entry); ``true-goals``: no LLM calls — the library and
low-level policy Ada learned in the standard cell of the same benchmark, LLM source and seed,
evaluated with the tasks' true goals (``ada evaluate BENCH --run RUN``; ALFRED: what the published
outputs can say beyond the 23 tasks they cover)."""


@dataclass(frozen=True, slots=True)
class CellSpec:
    system: str
    benchmark: str
    dataset: str
    seed: int
    llm: str
    """As configured: ``published``, ``simulated[?...]``, ``cassette``, or another ``make_llm`` spec."""
    iterations: int
    limit: int | None = None
    source: str = "reference"
    check_station: bool | None = None
    """None: the benchmark's default (the published replay's setting for published cells, else True)."""
    depends: tuple[str, ...] = field(default=())
    """Ids of the cells whose results this one uses (Ada Compositional: the Mining and Crafting cells)."""
    max_evaluations: int = DEFAULT_MAX_EVALUATIONS
    max_grounding: int = DEFAULT_MAX_GROUNDING
    """The planner's work budget (part of the cell's key: a result found with one budget is never
    reused for another)."""
    safety_seconds: float = DEFAULT_SAFETY_SECONDS
    """The wall-clock safety net per planner call (not part of the key; hits are reported)."""
    variant: str = "standard"
    """One of ``VARIANTS``."""

    @property
    def planning(self) -> PlanningBudget:
        return PlanningBudget(max_evaluations=self.max_evaluations, max_grounding=self.max_grounding, safety_seconds=self.safety_seconds)

    @property
    def id(self) -> str:
        tail = "" if self.variant == "standard" else f"-{self.variant}"
        return f"{self.system}-{self.benchmark}-{llm_slug(self.llm)}-s{self.seed}{tail}"

    @property
    def llm_kind(self) -> str:
        return llm_kind(self.llm)

    @property
    def llm_spec(self) -> str | None:
        """The spec handed to the backend factory, with the replication seed filled in for the
        simulated model; None = the project's own cassette."""
        if self.llm == "cassette":
            return None
        if self.llm_kind == "simulated":
            head, sep, opts = self.llm.partition("?")
            if ":" not in head:
                head = f"{head}:{self.seed}"
            return head + sep + opts
        return self.llm

    @property
    def is_derived(self) -> bool:
        """True for cells that evaluate other cells' learned libraries instead of learning."""
        return self.is_union or self.variant == "true-goals"

    @property
    def is_union(self) -> bool:
        """Ada's standard Compositional cell: the union of the Mining and Crafting libraries."""
        return self.system == "ada" and self.benchmark == "compositional" and self.variant == "standard"

    def to_dict(self) -> dict:
        return {
            "id": self.id, "system": self.system, "benchmark": self.benchmark, "dataset": self.dataset,
            "seed": self.seed, "llm": self.llm, "llm_spec": self.llm_spec, "iterations": self.iterations,
            "limit": self.limit, "source": self.source, "check_station": self.check_station,
            "depends": list(self.depends), "max_evaluations": self.max_evaluations,
            "max_grounding": self.max_grounding, "safety_seconds": self.safety_seconds,
            **({} if self.variant == "standard" else {"variant": self.variant}),
        }

    @staticmethod
    def from_dict(d: Mapping) -> "CellSpec":
        return CellSpec(d["system"], d["benchmark"], d["dataset"], d["seed"], d["llm"], d["iterations"], d["limit"],
                        d["source"], d["check_station"], tuple(d["depends"]),
                        d.get("max_evaluations", DEFAULT_MAX_EVALUATIONS), d.get("max_grounding", DEFAULT_MAX_GROUNDING),
                        d.get("safety_seconds", DEFAULT_SAFETY_SECONDS), d.get("variant", "standard"))


def llm_kind(llm: str) -> str:
    """``published`` | ``simulated`` | ``cassette`` (the project's cassette of simulated answers) |
    ``live`` (an OpenAI-compatible endpoint) | ``other``."""
    if llm.startswith("published"):
        return "published"
    if llm.startswith("simulated"):
        return "simulated"
    if llm == "cassette":
        return "cassette"
    if llm.startswith("openai"):
        return "live"
    return "other"


def llm_slug(llm: str) -> str:
    if llm in ("published", "cassette") or re.fullmatch(r"simulated(:\d+)?", llm):
        return llm.split(":")[0]
    tail = hashlib.sha256(llm.encode()).hexdigest()[:8]
    return re.sub(r"[^A-Za-z0-9]+", "-", llm).strip("-")[:24] + "-" + tail


# ----------------------------------------------------------------------------- expansion


def expand_cells(config: ExperimentConfig) -> tuple[CellSpec, ...]:
    """All cells of the experiment, in Table 1 order (system, benchmark, LLM, seed); dependencies
    before the cells that need them. A file with ``llm = "command-line"`` must first get its LLM
    (``ada.experiments.override.with_llm``)."""
    from ada.experiments.override import require_llm

    require_llm(config)
    cells: list[CellSpec] = []
    for system in config.systems:
        for bench in config.benchmarks:
            s = _settings(config, system, bench)
            if s["skip"]:
                continue
            for llm in s["llm"]:
                for seed in s["seeds"]:
                    cells.append(_cell(config, system, bench, s["dataset"], seed, llm, s["iterations"], s["limit"],
                                       s["check_station"]))
    cells += _variant_cells(config)
    for c in cells:
        _check_supported(c, config)
    by_id = {c.id: c for c in cells}
    out = []
    for c in cells:
        if c.variant == "true-goals":
            dep = _ada_cell_id(c.benchmark, c)
            if dep not in by_id:
                raise ExperimentConfigError(
                    "cell", f"cell {c.id} (the library Ada learned on {c.benchmark}, evaluated with the true goals) "
                            f"needs the cell {dep}: Ada on {c.benchmark} with llm {c.llm!r} and seed {c.seed}", source="")
            c = replace(c, depends=(dep,))
        elif c.is_derived:
            deps = []
            for bench in COMPOSITIONAL_SOURCES:
                dep = _ada_cell_id(bench, c)
                if dep not in by_id:
                    raise ExperimentConfigError(
                        "experiment.benchmarks",
                        f"cell {c.id} (Ada Compositional = the union of the Mining and Crafting libraries, no further "
                        f"learning) needs the cell {dep}: add {bench!r} to the benchmarks with llm {c.llm!r} and seed {c.seed}",
                        source="")
                deps.append(dep)
            c = replace(c, depends=tuple(deps))
        out.append(c)
    # dependencies first (a stable order otherwise)
    return tuple(sorted(out, key=lambda c: (c.is_derived, _order(config, c))))


def _order(config: ExperimentConfig, c: CellSpec) -> tuple:
    return (config.systems.index(c.system), config.benchmarks.index(c.benchmark), VARIANTS.index(c.variant), c.llm,
            c.seed)


def _variant_cells(config: ExperimentConfig) -> list[CellSpec]:
    """The extra cells of ``[[cell]]`` tables with a ``variant`` other than ``standard``: each adds
    cells (it replaces nothing), with its own LLM sources, seeds and iterations (else the
    experiment's)."""
    out = []
    for o in config.cells:
        if o.variant in (None, "standard"):
            continue
        if o.system == "*" or o.benchmark == "*":
            raise ExperimentConfigError("cell.variant", f"variant {o.variant!r} needs a specific system and benchmark")
        if o.system != "ada":
            raise ExperimentConfigError("cell.variant", f"variant {o.variant!r} is a variant of Ada's cells, not of {o.system}")
        if o.system not in config.systems or o.benchmark not in config.benchmarks:
            continue
        base = _settings(config, o.system, o.benchmark)
        for llm in (o.llm or config.llm):
            for seed in (o.seeds or config.seeds):
                out.append(_cell(config, o.system, o.benchmark, o.dataset or base["dataset"], seed, llm,
                                 o.iterations or config.iterations, o.limit or config.limit,
                                 o.check_station if o.check_station is not None else base["check_station"], o.variant))
    return out


def _cell(config: ExperimentConfig, system: str, bench: str, dataset: str, seed: int, llm: str, iterations: int,
          limit, check_station, variant: str = "standard") -> CellSpec:
    """A cell of the experiment: its own settings, the experiment's task source, and the work budget:
    the benchmark's default (``default_budget``) with the fields the experiment sets."""
    from ada.envs.registry import default_budget

    p = default_budget(bench).updated(**{k: getattr(config.planning, k) for k in config.planning_set})
    return CellSpec(system, bench, dataset, seed, llm, iterations, limit, config.source, check_station, (),
                    p.max_evaluations, p.max_grounding, p.safety_seconds, variant)


def _ada_cell_id(bench: str, c: CellSpec) -> str:
    """The id of the Ada cell on ``bench`` with ``c``'s LLM and seed (what a derived cell depends on)."""
    return CellSpec("ada", bench, "", c.seed, c.llm, 1).id


def _settings(config: ExperimentConfig, system: str, bench: str) -> dict:
    s = {"llm": config.llm, "seeds": config.seeds, "iterations": config.iterations, "limit": config.limit,
         "dataset": datasets_for(bench)[0], "check_station": None, "skip": False}
    for o in config.cells:
        if not o.matches(system, bench):
            continue
        for k in s:
            v = getattr(o, k)
            if v is not None:
                s[k] = v
    return s


def _check_supported(c: CellSpec, config: ExperimentConfig) -> None:
    key = "cell" if config.cells else "experiment.llm"
    if c.llm_kind == "published":
        if (c.system, c.benchmark) not in PUBLISHED_CELLS:
            raise ExperimentConfigError(
                key, f"{c.id}: no published LLM outputs exist for {c.system} on {c.benchmark} (published outputs "
                     f"fill only: {', '.join(f'{s} {b}' for s, b in sorted(PUBLISHED_CELLS))}); give this cell "
                     f"another llm with a [[cell]] override")
        if c.benchmark == "crafting" and c.dataset != "crafting-exists":
            raise ExperimentConfigError(
                key, f"{c.id}: the published Crafting run used the crafting-exists dataset, not {c.dataset!r}")
    if c.llm_kind == "cassette" and c.system != "ada":
        raise ExperimentConfigError(key, f"{c.id}: the project cassettes hold Ada's prompts only; give {c.system} "
                                         f"another llm")


# ----------------------------------------------------------------------------- keys


LIKE_FOR_LIKE = ("dataset", "iterations", "limit", "source", "check_station", "max_evaluations", "max_grounding")
"""What a baseline cell must share with Ada's cell of the same benchmark, LLM source and seed."""


def like_for_like_mismatches(cells: Sequence[CellSpec]) -> list[str]:
    """Each difference between a baseline cell and Ada's cell of the same benchmark, LLM kind and seed
    (its standard or ``learn`` variant: the ones that propose goals as the baselines do), in the
    settings ``LIKE_FOR_LIKE`` names. Empty: every comparison in the table is like for like."""
    ada = {}
    for c in cells:
        if c.system == "ada" and c.variant in ("standard", "learn"):
            ada.setdefault((c.benchmark, llm_kind(c.llm), c.seed), []).append(c)
    out = []
    for c in cells:
        if c.system == "ada":
            continue
        for a in ada.get((c.benchmark, llm_kind(c.llm), c.seed), ()):
            if c.benchmark == "compositional" and a.variant == "standard" and llm_kind(a.llm) == "published":
                continue  # the union: evaluated with the true goals, no goal proposals to compare
            for f in LIKE_FOR_LIKE:
                if getattr(c, f) != getattr(a, f):
                    out.append(f"{c.id}: {f} = {getattr(c, f)!r}, but {a.id} has {getattr(a, f)!r}")
    return out


def canonical_json(data) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def cell_key(cell: CellSpec, dependency_keys: Sequence[str] = (), code: str = "") -> str:
    """Content address of the cell's result: its settings, its dependencies' results, the code."""
    d = cell.to_dict()
    d.pop("id")
    d.pop("safety_seconds")  # the safety net decides no result (a hit is reported as non-reproducible)
    d["depends"] = list(dependency_keys)
    return hashlib.sha256(canonical_json({"cell": d, "code": code}).encode()).hexdigest()


def cell_keys(cells: Sequence[CellSpec], code: str) -> dict[str, str]:
    """Keys of all cells (dependencies' keys feed their dependants')."""
    keys: dict[str, str] = {}
    pending = list(cells)
    while pending:
        progressed = False
        for c in list(pending):
            if all(d in keys for d in c.depends):
                keys[c.id] = cell_key(c, [keys[d] for d in c.depends], code)
                pending.remove(c)
                progressed = True
        if not progressed:
            raise ExperimentConfigError("cell", f"unresolvable dependencies: {', '.join(c.id for c in pending)}")
    return keys


__all__ = ["COMPOSITIONAL_SOURCES", "LIKE_FOR_LIKE", "VARIANTS", "CellSpec", "like_for_like_mismatches", "PUBLISHED_CELLS", "canonical_json", "cell_key", "cell_keys",
           "expand_cells", "llm_kind", "llm_slug"]
