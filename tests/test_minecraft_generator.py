"""Our seeded benchmark generators: deterministic, shaped like the reference datasets, solvable."""

from __future__ import annotations

from collections import Counter

import pytest

from ada.core import Exists
from ada.envs.minecraft import (
    ALL_OUTCOMES,
    CRAFTING_OUTCOMES,
    MINING_OUTCOMES,
    MinecraftSimulator,
    generate_benchmark,
    generate_records,
    load_benchmark,
    solve_with_rules,
)
from ada.envs.minecraft.generator import SPECS
from ada.envs.minecraft.paths import has_reference_data, shared_data_root
from ada.envs.minecraft.rules import pascal_to_snake

needs_data = pytest.mark.skipif(not has_reference_data(), reason=f"shared data not found at {shared_data_root()}")

NAMES = ("mining", "crafting", "crafting-exists", "compositional")


@pytest.mark.parametrize("name", NAMES + ("compositional-23",))
def test_deterministic_in_the_seed(name):
    a, b = generate_benchmark(name, seed=7), generate_benchmark(name, seed=7)
    assert a == b
    assert generate_records(name, seed=7) == generate_records(name, seed=7)
    assert generate_benchmark(name, seed=8) != a


@pytest.mark.parametrize("name", NAMES)
def test_records_follow_the_spec(name):
    spec = SPECS[name]
    records = generate_records(name, seed=0, n_train=300, n_valid=10)
    assert Counter(r["split"] for r in records) == {"train": 300, "valid": 10}
    outcomes = {"mining": MINING_OUTCOMES, "crafting": CRAFTING_OUTCOMES, "crafting-exists": CRAFTING_OUTCOMES,
                "compositional": ALL_OUTCOMES}[name]
    assert {r["goal"] for r in records} == {pascal_to_snake(o) for o in outcomes}  # every outcome is drawn
    for r in records:
        assert len(r["map_location"]) == spec.n_tiles and r["inventory_size"] == spec.inventory_size
        locs = [x for x in r["map_location"] if x]
        assert len(locs) == len(spec.locations)  # distinct tiles
        items = [x for tile in r["map_objects"] for x in tile]
        dropped = spec.drop_goal_item and r["goal"] in {pascal_to_snake(i) for i in spec.items}
        assert len(items) == len(spec.items) - dropped
        assert r["nr_objects"] == len(locs) + len(items) + spec.inventory_size


@needs_data
@pytest.mark.parametrize("name", NAMES)
def test_same_shape_as_the_reference(name):
    ref = load_benchmark(name)
    gen = generate_benchmark(name, seed=0)
    assert [t.id for t in gen] == [t.id for t in ref]
    assert Counter(t.split for t in gen) == Counter(t.split for t in ref)

    def shape(task):
        objs = tuple(o.name for o in task.problem.objects)
        types = Counter(a.args[1] for a in task.problem.init if a.predicate == "object-of-type")
        goal_form = task.problem.goal.to_pddl().replace(dict(task.metadata)["goal_item"].title().replace("_", ""), "X")
        preds = Counter(a.predicate for a in task.problem.init)
        return objs, goal_form, frozenset(types), preds["tile-right"], preds["agent-at"]

    ref_shapes = {shape(t) for t in ref}
    for t in gen:
        assert shape(t) in ref_shapes, t.id
    spec = SPECS[name]
    allowed = {spec.language.format(pascal_to_snake(o).replace("_", " ")) for o in spec.outcomes}
    assert {t.language for t in ref} <= allowed and {t.language for t in gen} <= allowed


@pytest.mark.parametrize("name", NAMES)
def test_generated_tasks_are_valid_and_solvable(name):
    for seed in (0, 1):
        for task in generate_benchmark(name, seed=seed):
            sim = MinecraftSimulator(task.problem)
            assert sim.abstract(sim.initial_state()) == task.problem.init
            assert not sim.goal_satisfied(sim.initial_state())
            solve_with_rules(task)  # raises UnsolvableTask otherwise (and replays the plan)


def test_compositional_23_one_task_per_outcome():
    tasks = generate_benchmark("compositional-23", seed=0)
    assert [dict(t.metadata)["goal_item"] for t in tasks] == [pascal_to_snake(o) for o in ALL_OUTCOMES]
    for t in tasks:
        assert isinstance(t.problem.goal, Exists) and t.split == "test"
        kinds = Counter(a.args[1] for a in t.problem.init if a.predicate == "object-of-type")
        assert kinds["Axe"] == 1 and kinds["Pickaxe"] == 1 and kinds["Hypothetical"] == 6
        assert solve_with_rules(t, check_station=True)


def test_compositional_23_needs_four_hypothetical_objects():
    """With 3 slots (3 hypothetical objects) arrow and bed cannot be made: a sword (or shears) and a
    feather (or wool) exist while wood and a plank are needed at once. From 4 slots every item can."""
    from ada.envs.minecraft import UnsolvableTask
    from ada.envs.minecraft.generator import compositional_23

    failing = []
    for t in compositional_23(seed=0, inventory_size=3):
        try:
            solve_with_rules(t)
        except UnsolvableTask as e:
            assert "no hypothetical object left" in str(e)
            failing.append(dict(t.metadata)["goal_item"])
    assert failing == ["arrow", "bed"]
    for t in compositional_23(seed=0, inventory_size=4):
        solve_with_rules(t)
