"""Tasks as JSON: round trips, schema checks."""

from __future__ import annotations

import json

import pytest

from ada.envs.minecraft import generate_benchmark, load_benchmark, load_tasks, save_tasks, tasks_from_json, tasks_to_json
from ada.envs.minecraft.paths import has_reference_data
from ada.errors import ParseError


def _sample():
    tasks = []
    for name in ("mining", "crafting-exists", "compositional", "compositional-23"):
        tasks.extend(generate_benchmark(name, seed=2)[:5])
    if has_reference_data():
        tasks.extend(load_benchmark("crafting")[:5])
        tasks.extend(load_benchmark("compositional-23")[:3])
    return tuple(tasks)


def test_round_trip(tmp_path):
    tasks = _sample()
    assert tasks_from_json(tasks_to_json(tasks)) == tasks
    path = save_tasks(tasks, tmp_path / "tasks.json")
    assert load_tasks(path) == tasks
    doc = json.loads(path.read_text())
    assert doc["format"] == "ada.minecraft.tasks" and doc["version"] == 1
    rec = doc["tasks"][0]
    assert set(rec) == {"id", "language", "split", "benchmark", "metadata", "problem_pddl"}
    assert tasks_from_json(json.dumps(doc["tasks"])) == tasks  # a bare list is accepted


@pytest.mark.parametrize("text", [
    "not json",
    json.dumps({"format": "something-else"}),
    json.dumps({"format": "ada.minecraft.tasks", "version": 99, "tasks": []}),
    json.dumps([{"id": "x", "language": "y"}]),
    json.dumps([{"id": "x", "language": "y", "problem_pddl": "(define (problem p) (:domain d) (:init)"}]),
])
def test_bad_documents_raise_parse_errors(text):
    with pytest.raises(ParseError):
        tasks_from_json(text)
