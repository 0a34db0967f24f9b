"""Tasks as data: JSON (de)serialisation with a documented schema (docs/minecraft.md).

::

    {
      "format": "ada.minecraft.tasks",
      "version": 1,
      "tasks": [
        {"id": "train_0", "language": "Mine wood from the map.", "split": "train",
         "benchmark": "mining", "metadata": {"goal_item": "wood", ...},
         "problem_pddl": "(define (problem ...) ...)"}
      ]
    }

The problem is stored as PDDL text (``Problem.to_pddl()``: canonical, sorted init) and parsed back
with ``ada.pddl.parse_problem``; the hidden goal is part of it. Metadata values are strings.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Iterable, Mapping

from ada.core.env import Task
from ada.errors import ParseError
from ada.io.files import read_text
from ada.pddl import parse_problem

FORMAT = "ada.minecraft.tasks"
VERSION = 1


def task_to_dict(task: Task) -> dict[str, Any]:
    return {
        "id": task.id,
        "language": task.language,
        "split": task.split,
        "benchmark": task.benchmark,
        "metadata": {k: v for k, v in task.metadata},
        "problem_pddl": task.problem.to_pddl(),
    }


def task_from_dict(data: Mapping[str, Any]) -> Task:
    missing = [k for k in ("id", "language", "problem_pddl") if k not in data]
    if missing:
        raise ParseError(f"task record lacks {missing}", source=str(data.get("id", "")))
    meta = data.get("metadata") or {}
    if not isinstance(meta, Mapping):
        raise ParseError("task metadata must be an object", source=str(data["id"]))
    return Task(
        id=str(data["id"]),
        language=str(data["language"]),
        problem=parse_problem(str(data["problem_pddl"]), source=str(data["id"])),
        split=str(data.get("split", "train")),
        benchmark=str(data.get("benchmark", "")),
        metadata=tuple(sorted((str(k), str(v)) for k, v in meta.items())),
    )


def tasks_to_json(tasks: Iterable[Task], indent: int | None = 1) -> str:
    doc = {"format": FORMAT, "version": VERSION, "tasks": [task_to_dict(t) for t in tasks]}
    return json.dumps(doc, indent=indent, sort_keys=False) + "\n"


def tasks_from_json(text: str) -> tuple[Task, ...]:
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise ParseError(f"not JSON: {e.msg}", line=e.lineno, column=e.colno) from None
    if isinstance(doc, list):  # a bare list of task records is accepted too
        records = doc
    elif isinstance(doc, dict) and doc.get("format") == FORMAT:
        if doc.get("version") != VERSION:
            raise ParseError(f"unsupported {FORMAT} version {doc.get('version')!r}")
        records = doc.get("tasks", [])
    else:
        raise ParseError(f"expected a {FORMAT} document")
    return tuple(task_from_dict(r) for r in records)


def save_tasks(tasks: Iterable[Task], path: str | os.PathLike) -> Path:
    p = Path(path)
    p.write_text(tasks_to_json(tasks))
    return p


def load_tasks(path: str | os.PathLike) -> tuple[Task, ...]:
    return tasks_from_json(read_text(path, "task file"))
