"""ALFRED benchmarks: the Ada authors' task lists joined with the scenes.

Each record of an Ada JSON (``goal`` = a human annotation, lower-cased; ``file_name`` = the trial;
``goal_prefix``; ``operator_sequence`` = the expert's high-level plan) becomes a ``Task``: the
language is the annotation, the hidden goal comes from the trial's task descriptor
(``traj_data.json``: task type + ``pddl_params``, see ``goals``), the problem's init is Φ of the
scene's initial state.

Benchmark names (``load_benchmark``), each optionally suffixed ``:<split>``:

* ``alfred-223`` = ``alfred-filtered:train`` — the paper's 223 training tasks, the authors' filtered
  file as it is: 151 distinct trials (72 records are repeats, kept as tasks ``<file_name>#k``) and 36
  records whose annotation the authors' own annotator rejected;
* ``alfred-clean`` — built from the raw file (636 trials) and the accept/reject labels: every raw
  record that was accepted, once (train 232, valid_seen 145, valid_unseen 155);
* ``alfred-raw``, ``alfred-cot-250`` (the unfiltered 578-record file), ``alfred-linearized-100``;
* ``alfred-all`` — every trial with a scene on disk, once, with the first annotation found in the
  clean, raw, cot-250 and filtered files (543: train 366, valid_seen 177).

Without a split suffix a benchmark is its ``train`` split, except ``alfred-all`` (every split).
Records whose trial has no scene (the whole ``valid_unseen`` split) are not tasks; they are listed in
``Benchmark.missing``.
"""

from __future__ import annotations

import json
import os
from collections import Counter
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Iterator

from ada.core.env import Task
from ada.envs.alfred.goals import hidden_goal
from ada.envs.alfred.paths import ada_dataset_dir, require
from ada.envs.alfred.problem import scene_problem
from ada.envs.alfred.simulator import AlfredSimulator
from ada.envs.alfred.trials import SPLITS, Trial, has_trial, list_trials, load_trial
from ada.errors import ConfigError
from ada.io.files import read_text

FILES = {
    "filtered": "alfred-cot-250-filtered-NLgoals-operators.json",
    "raw": "alfred-cot-250-filtered-NLgoals-operators_raw.json",
    "labels": "alfred-cot-250-filtered-NLgoals-operators.json_temp.json",
    "cot-250": "alfred-cot-250-NLgoals-operators.json",
    "linearized-100": "alfred-linearized-100-NLgoals-operators.json",
}
BENCHMARKS = ("alfred-223", "alfred-filtered", "alfred-clean", "alfred-raw", "alfred-cot-250", "alfred-linearized-100", "alfred-all")


@dataclass(frozen=True, slots=True)
class AdaRecord:
    split: str
    file_name: str
    goal: str
    goal_prefix: str
    operator_sequence: tuple[tuple[str, tuple[str, ...]], ...]
    cot: str = ""

    def plan_text(self) -> str:
        return " ".join("(" + " ".join((a, *args)) + ")" for a, args in self.operator_sequence)


def _record(split: str, r: dict) -> AdaRecord:
    seq = tuple((s["action"], tuple(s.get("args", ()))) for s in r.get("operator_sequence", ()))
    return AdaRecord(split, r["file_name"], r.get("goal", ""), r.get("goal_prefix", ""), seq, r.get("cot", ""))


@lru_cache(maxsize=16)
def load_records(which: str, data_root: str | None = None) -> tuple[AdaRecord, ...]:
    """The records of one Ada JSON (``filtered``, ``raw``, ``cot-250``, ``linearized-100``), in file order."""
    if which not in FILES or which == "labels":
        raise ConfigError(f"unknown Ada ALFRED file {which!r}; known: filtered, raw, cot-250, linearized-100")
    path = require(ada_dataset_dir(data_root) / FILES[which], f"Ada ALFRED task file {FILES[which]}")
    data = json.loads(read_text(path, "ALFRED records"))
    return tuple(_record(split, r) for split in SPLITS for r in data.get(split, ()))


@lru_cache(maxsize=4)
def load_labels(data_root: str | None = None) -> dict[tuple[str, str], str]:
    """(``file_name``, annotation) -> ``accepted`` | ``rejected`` (the authors' manual check of
    each raw record's annotation)."""
    path = require(ada_dataset_dir(data_root) / FILES["labels"], "accept/reject labels")
    data = json.loads(read_text(path, "ALFRED records"))
    out: dict[str, str] = {}
    for label in ("accepted", "rejected"):
        for split, groups in data.get(label, {}).items():
            for recs in groups.values():
                for r in recs:
                    out[(r["file_name"], r.get("goal", ""))] = label
    return out


def clean_records(data_root: str | None = None) -> tuple[AdaRecord, ...]:
    labels = load_labels(data_root)
    seen: set[str] = set()
    out = []
    for r in load_records("raw", data_root):
        if labels.get((r.file_name, r.goal)) == "accepted" and r.file_name not in seen:
            seen.add(r.file_name)
            out.append(r)
    return tuple(out)


def all_records(data_root: str | None = None) -> tuple[AdaRecord, ...]:
    """One record per trial with a scene on disk, first found in clean, raw, cot-250, filtered."""
    best: dict[str, AdaRecord] = {}
    for recs in (clean_records(data_root), load_records("raw", data_root), load_records("cot-250", data_root),
                 load_records("filtered", data_root)):
        for r in recs:
            best.setdefault(r.file_name, r)
    on_disk = set(list_trials(data_root=data_root))
    return tuple(best[f] for f in sorted(best) if f in on_disk) + tuple(
        best[f] for f in sorted(best) if f not in on_disk
    )


@dataclass(frozen=True)
class Benchmark:
    name: str
    tasks: tuple[Task, ...]
    missing: tuple[str, ...] = ()  # records whose trial has no scene
    records: int = 0
    repeats: int = 0  # records naming a trial an earlier record named
    rejected: int = 0  # records the authors' annotator rejected
    notes: tuple[str, ...] = field(default=())

    def __iter__(self) -> Iterator[Task]:
        return iter(self.tasks)

    def __len__(self) -> int:
        return len(self.tasks)

    def __getitem__(self, i):
        return self.tasks[i]

    def summary(self) -> str:
        return (f"{self.name}: {len(self.tasks)} tasks from {self.records} records "
                f"({self.repeats} repeats, {self.rejected} rejected annotations, {len(self.missing)} without a scene)")


def parse_benchmark_name(name: str) -> tuple[str, tuple[str, ...]]:
    base, _, split = name.partition(":")
    if base == "alfred-223":
        if split and split != "train":
            raise ConfigError("alfred-223 is the training split only")
        return "filtered", ("train",)
    if not base.startswith("alfred-") or base not in BENCHMARKS:
        raise ConfigError(f"unknown ALFRED benchmark {name!r}; known: {', '.join(BENCHMARKS)} (optionally :<split>)")
    if split and split not in SPLITS:
        raise ConfigError(f"unknown split {split!r}; known: {', '.join(SPLITS)}")
    which = base.removeprefix("alfred-")
    splits = (split,) if split else (SPLITS if which == "all" else ("train",))
    return which, splits


def task_for_record(record: AdaRecord, task_id: str, benchmark: str, data_root: str | None = None,
                    label: str = "") -> Task:
    trial = load_trial(record.file_name, data_root)
    return task_from_trial(trial, record.goal, task_id, benchmark, record=record, label=label)


def task_from_trial(trial: Trial, language: str, task_id: str = "", benchmark: str = "",
                    record: AdaRecord | None = None, label: str = "") -> Task:
    sim = simulator_for_trial(trial)
    goal = hidden_goal(trial.traj.task_type, trial.traj.params)
    problem = scene_problem(sim, goal, task_id or trial.id)
    meta = {
        "file_name": trial.id,
        "task_type": trial.traj.task_type,
        "goal_prefix": trial.goal_prefix,
        "scene": trial.traj.floor_plan,
    }
    if record is not None:
        meta["record_goal_prefix"] = record.goal_prefix
        meta["operator_sequence"] = record.plan_text()
    if label:
        meta["label"] = label
    return Task(task_id or trial.id, language, problem, trial.split, benchmark, tuple(sorted(meta.items())))


def load_benchmark(name: str, data_root: str | os.PathLike | None = None, *, limit: int | None = None) -> Benchmark:
    """Tasks of a named benchmark (see the module doc); ``limit`` keeps the first n records."""
    root = str(data_root) if data_root is not None else None
    which, splits = parse_benchmark_name(name)
    if which == "clean":
        recs = clean_records(root)
    elif which == "all":
        recs = all_records(root)
    else:
        recs = load_records(which, root)
    recs = tuple(r for r in recs if r.split in splits)
    labels = load_labels(root)
    if limit is not None:
        recs = recs[:limit]
    tasks: list[Task] = []
    missing: list[str] = []
    seen: Counter[str] = Counter()
    for r in recs:
        seen[r.file_name] += 1
        if not has_trial(r.file_name, root):
            missing.append(r.file_name)
            continue
        k = seen[r.file_name]
        tid = r.file_name if k == 1 else f"{r.file_name}#{k}"
        tasks.append(task_for_record(r, tid, name, root, labels.get((r.file_name, r.goal), "")))
    repeats = sum(c - 1 for c in seen.values())
    rejected = sum(1 for r in recs if labels.get((r.file_name, r.goal)) == "rejected")
    return Benchmark(name, tuple(tasks), tuple(missing), len(recs), repeats, rejected)


def task_trial_id(task: Task) -> str:
    meta = dict(task.metadata)
    if "file_name" not in meta:
        raise ConfigError(f"task {task.id} is not an ALFRED task (no file_name in its metadata)")
    return meta["file_name"]


@lru_cache(maxsize=16)
def simulator_for_trial(trial: Trial, macros: bool = False) -> AlfredSimulator:
    return AlfredSimulator(trial.scene, macros=macros)


def simulator_for(task: Task, data_root: str | os.PathLike | None = None, *, macros: bool = False) -> AlfredSimulator:
    """The simulator of an ALFRED task's scene (``macros``: with heat/cool/clean macro actions)."""
    return simulator_for_trial(load_trial(task_trial_id(task), data_root), macros)
