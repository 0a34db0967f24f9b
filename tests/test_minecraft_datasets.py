"""Loaders of the reference Mini Minecraft datasets and the benchmark registry."""

from __future__ import annotations

import re
from collections import Counter

import pytest

from ada.core import Exists
from ada.envs.minecraft import BENCHMARKS, MinecraftSimulator, load_benchmark
from ada.envs.minecraft.paths import has_reference_data, shared_data_root
from ada.errors import ConfigError, DataNotFound

needs_data = pytest.mark.skipif(not has_reference_data(), reason=f"shared data not found at {shared_data_root()}")

EXPECTED = {
    # name: (train, valid, tiles, slots, language pattern)
    "mining": (100, 10, 15, 3, r"Mine [a-z ]+ from the map\."),
    "crafting": (100, 10, 15, 3, r"Craft a [a-z ]+\."),
    "crafting-exists": (100, 10, 15, 3, r"Craft a [a-z ]+\."),
    "compositional": (100, 10, 25, 5, r"Mine or craft a [a-z ]+\."),
}


@needs_data
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_reference_counts_and_fields(name):
    n_train, n_valid, tiles, slots, pattern = EXPECTED[name]
    tasks = load_benchmark(name)
    splits = Counter(t.split for t in tasks)
    assert splits == {"train": n_train, "valid": n_valid}
    assert len({(t.split, t.id) for t in tasks}) == len(tasks)
    assert tasks[0].id == "train_0" and tasks[n_train].id == "valid_0"
    for t in tasks:
        assert t.benchmark == name
        assert re.fullmatch(pattern, t.language), t.language
        meta = dict(t.metadata)
        assert meta["source"] == "reference" and meta["inventory_size"] == str(slots)
        assert meta["goal_item"].replace("_", " ") in t.language
        kinds = Counter(o.type for o in t.problem.objects)
        assert kinds["tile"] == tiles and kinds["inventory"] == slots
        assert isinstance(t.problem.goal, Exists) == (name == "crafting-exists")
        sim = MinecraftSimulator(t.problem)
        assert sim.abstract(sim.initial_state()) == t.problem.init
        assert not sim.goal_satisfied(sim.initial_state())
    assert load_benchmark(name, splits=["valid"]) == tasks[n_train:]


@needs_data
def test_reference_compositional_23_is_rebuilt_from_the_solutions_file():
    tasks = load_benchmark("compositional-23")
    assert len(tasks) == 23
    assert len({dict(t.metadata)["goal_item"] for t in tasks}) == 23
    assert all(dict(t.metadata)["check_station"] == "false" for t in tasks)


def test_registry_errors(tmp_path):
    assert BENCHMARKS == ("mining", "crafting", "crafting-exists", "compositional", "compositional-23")
    with pytest.raises(ConfigError):
        load_benchmark("nether")
    with pytest.raises(ConfigError):
        load_benchmark("mining", source="internet")
    with pytest.raises(DataNotFound) as e:
        load_benchmark("mining", data_root=tmp_path)
    assert str(tmp_path) in str(e.value)


def test_generated_source_needs_no_data(tmp_path):
    for name in BENCHMARKS:
        tasks = load_benchmark(name, data_root=tmp_path, source="generated", seed=4)
        assert len(tasks) == (23 if name == "compositional-23" else 110)
        assert all(dict(t.metadata)["source"] == "generated" for t in tasks)
