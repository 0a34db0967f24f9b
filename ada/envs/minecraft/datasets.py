"""Loaders for the reference Mini Minecraft benchmarks and the benchmark registry.

Reference ``dataset.json`` files (``{"train": [record, ...], "valid": [...]}``) hold records with
``problem_id``, ``split``, ``problem_pddl``, ``goal_nl``, ``goal`` (snake-case item), ``map_location``,
``map_objects``, ``nr_objects``, ``inventory_size``. A record becomes a ``Task`` with id =
``problem_id``, language = ``goal_nl``, problem = ``parse_problem(problem_pddl)``.
"""

from __future__ import annotations

import json
import os
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping, Sequence

from ada.core.env import Task
from ada.envs.minecraft.paths import reference_file, shared_data_root
from ada.errors import ConfigError, DataNotFound
from ada.io.files import read_text
from ada.pddl import parse_problem

REFERENCE_DATASETS: Mapping[str, str] = {
    "mining": "crafting_world_v20230204_mining_only",
    "crafting": "crafting_world_v20230829_crafting_only",
    "crafting-exists": "crafting_world_v20230829_crafting_only_exists",
    "compositional": "crafting_world_v20230913_mixed",
}

BENCHMARKS: tuple[str, ...] = ("mining", "crafting", "crafting-exists", "compositional", "compositional-23")
SPLITS: tuple[str, ...] = ("train", "valid")


def dataset_path(name: str, data_root: str | os.PathLike | None = None) -> Path:
    if name not in REFERENCE_DATASETS:
        raise ConfigError(f"no reference dataset for benchmark {name!r}; known: {sorted(REFERENCE_DATASETS)}")
    return reference_file(f"data/dataset/{REFERENCE_DATASETS[name]}/dataset.json", data_root)


def load_reference_records(name: str, data_root: str | os.PathLike | None = None) -> dict[str, list[dict[str, Any]]]:
    """The raw records of a reference dataset, per split."""
    path = dataset_path(name, data_root)
    data = json.loads(read_text(path, "task records"))
    if not isinstance(data, dict):
        raise DataNotFound(f"{path}: expected an object with 'train'/'valid' lists")
    return {split: list(records) for split, records in data.items()}


def record_metadata(record: Mapping[str, Any], source: str, dataset: str) -> tuple[tuple[str, str], ...]:
    meta = {
        "goal_item": str(record.get("goal", "")),
        "inventory_size": str(record.get("inventory_size", "")),
        "nr_objects": str(record.get("nr_objects", "")),
        "n_tiles": str(len(record.get("map_location") or ())),
        "source": source,
        "dataset": dataset,
    }
    return tuple(sorted(meta.items()))


def record_to_task(record: Mapping[str, Any], benchmark: str, source: str = "reference", dataset: str = "") -> Task:
    pid = str(record["problem_id"])
    problem = parse_problem(record["problem_pddl"], source=f"{dataset or benchmark}:{pid}")
    return Task(
        id=pid,
        language=str(record["goal_nl"]),
        problem=problem,
        split=str(record.get("split", "train")),
        benchmark=benchmark,
        metadata=record_metadata(record, source, dataset),
    )


def records_to_tasks(records: Sequence[Mapping[str, Any]], benchmark: str, source: str, dataset: str) -> tuple[Task, ...]:
    return tuple(record_to_task(r, benchmark, source, dataset) for r in records)


@lru_cache(maxsize=16)
def _load_reference_cached(name: str, root: str) -> tuple[Task, ...]:
    records = load_reference_records(name, root)
    out: list[Task] = []
    for split in SPLITS:
        out.extend(records_to_tasks(records.get(split, []), name, "reference", REFERENCE_DATASETS[name]))
    for split in sorted(set(records) - set(SPLITS)):
        out.extend(records_to_tasks(records[split], name, "reference", REFERENCE_DATASETS[name]))
    return tuple(out)


def load_reference(name: str, data_root: str | os.PathLike | None = None) -> tuple[Task, ...]:
    """All tasks of a reference dataset, train then valid (raises ``DataNotFound`` if absent)."""
    dataset_path(name, data_root)  # fail early with the path
    return _load_reference_cached(name, str(shared_data_root(data_root)))


def load_benchmark(
    name: str,
    data_root: str | os.PathLike | None = None,
    source: str = "reference",
    seed: int = 0,
    splits: Sequence[str] | None = None,
) -> tuple[Task, ...]:
    """The tasks of benchmark ``name`` (mining, crafting, crafting-exists, compositional, compositional-23).

    ``source="reference"`` reads the authors' dataset files (for compositional-23: the 23 problems
    reconstructed from the authors' ``_cw_final_solutions.txt``, which need ``check_station=False``);
    ``source="generated"`` runs our seeded generator (no shared data needed). ``splits`` filters.
    """
    if name not in BENCHMARKS:
        raise ConfigError(f"unknown Mini Minecraft benchmark {name!r}; known: {list(BENCHMARKS)}")
    if source == "reference":
        if name == "compositional-23":
            from ada.envs.minecraft.solutions import reference_composition_tasks

            tasks = reference_composition_tasks(data_root)
        else:
            tasks = load_reference(name, data_root)
    elif source == "generated":
        from ada.envs.minecraft.generator import generate_benchmark

        tasks = generate_benchmark(name, seed=seed)
    else:
        raise ConfigError(f"source must be 'reference' or 'generated', got {source!r}")
    if splits is not None:
        keep = set(splits)
        tasks = tuple(t for t in tasks if t.split in keep)
    return tasks
