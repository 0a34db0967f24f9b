"""Seeded generators for the Mini Minecraft benchmarks (no shared data needed).

They reproduce the distributions of the reference datasets (studied from their records):

- a line map ``t1 .. tN`` (``tile-right t_k t_k+1`` / ``tile-left t_k+1 t_k``), the agent at ``t1``;
- *location* objects (resource sites and/or stations) on distinct tiles, numbered ``o1..``;
- *item* objects (tools or ingredients) on uniformly drawn tiles (several may share a tile);
- one hypothetical object per inventory slot, declared ``oK - object`` then ``iJ - inventory``;
- a goal item drawn uniformly from the benchmark's outcomes.

=================  =====  =====  ====================================  =========================  ============================
benchmark          tiles  slots  locations / items                     goal                       language
=================  =====  =====  ====================================  =========================  ============================
mining             15     3      10 resource sites / 4 tools           slot i3 holds o17 of type   "Mine {x} from the map."
crafting           15     3      7 stations / 14 ingredients           slot i3 holds o24 of type   "Craft a {x}."
crafting-exists    15     3      7 stations / 14 ingredients minus x   some slot holds some x      "Craft a {x}."
compositional      25     5      10 sites + 7 stations / axe, pickaxe  slot i5 holds o24 of type   "Mine or craft a {x}."
compositional-23   25     6      as compositional, one task per item   some slot holds some x      "Mine or craft a {x}."
=================  =====  =====  ====================================  =========================  ============================
"""

from __future__ import annotations

import random
from dataclasses import dataclass, replace
from typing import Any, Sequence

from ada.core.env import Task
from ada.envs.minecraft.datasets import records_to_tasks
from ada.envs.minecraft.rules import (
    ALL_OUTCOMES,
    COMPOSITIONAL_TOOLS,
    CRAFTING_INGREDIENTS,
    CRAFTING_OUTCOMES,
    CRAFTING_STATIONS,
    HYPOTHETICAL,
    MINING_LOCATIONS,
    MINING_OUTCOMES,
    MINING_TOOLS,
    pascal_to_snake,
    pascal_to_words,
)
from ada.errors import ConfigError

PROBLEM_DOMAIN = "crafting-world-v20230106"


@dataclass(frozen=True, slots=True)
class BenchmarkSpec:
    name: str
    n_tiles: int
    inventory_size: int
    locations: tuple[str, ...]
    items: tuple[str, ...]
    outcomes: tuple[str, ...]
    language: str
    exists_goal: bool = False
    drop_goal_item: bool = False


SPECS: dict[str, BenchmarkSpec] = {
    "mining": BenchmarkSpec("mining", 15, 3, MINING_LOCATIONS, MINING_TOOLS, MINING_OUTCOMES,
                            "Mine {} from the map."),
    "crafting": BenchmarkSpec("crafting", 15, 3, CRAFTING_STATIONS, CRAFTING_INGREDIENTS, CRAFTING_OUTCOMES,
                              "Craft a {}."),
    "crafting-exists": BenchmarkSpec("crafting-exists", 15, 3, CRAFTING_STATIONS, CRAFTING_INGREDIENTS,
                                     CRAFTING_OUTCOMES, "Craft a {}.", exists_goal=True, drop_goal_item=True),
    "compositional": BenchmarkSpec("compositional", 25, 5, MINING_LOCATIONS + CRAFTING_STATIONS,
                                   COMPOSITIONAL_TOOLS, ALL_OUTCOMES, "Mine or craft a {}."),
    "compositional-23": BenchmarkSpec("compositional-23", 25, 6, MINING_LOCATIONS + CRAFTING_STATIONS,
                                      COMPOSITIONAL_TOOLS, ALL_OUTCOMES, "Mine or craft a {}.", exists_goal=True),
}


def exists_goal_pddl(item: str) -> str:
    return (f"(exists (?i - inventory) (exists (?o - object) "
            f"(and (inventory-holding ?i ?o) (object-of-type ?o {item}))))")


def slot_goal_pddl(slot: str, obj: str, item: str) -> str:
    return f"(and (inventory-holding {slot} {obj}) (object-of-type {obj} {item}))"


def problem_pddl(
    problem_id: str,
    n_tiles: int,
    inventory_size: int,
    location_tiles: Sequence[tuple[str, int]],
    item_tiles: Sequence[tuple[str, int]],
    goal: str,
) -> str:
    """A problem in the reference layout. Tiles are 1-based indices; objects are numbered in order."""
    objects: list[str] = []
    init: list[str] = []
    k = 0
    for type_name, tile in list(location_tiles) + list(item_tiles):
        k += 1
        objects.append(f"o{k} - object")
        init += [f"(object-of-type o{k} {type_name})", f"(object-at o{k} t{tile})"]
    for j in range(1, inventory_size + 1):
        k += 1
        objects += [f"o{k} - object", f"i{j} - inventory"]
        init += [f"(object-of-type o{k} {HYPOTHETICAL})", f"(inventory-empty i{j})"]
    objects += [f"t{i} - tile" for i in range(1, n_tiles + 1)]
    for i in range(2, n_tiles + 1):
        init += [f"(tile-right t{i - 1} t{i})", f"(tile-left t{i} t{i - 1})"]
    init.append("(agent-at t1)")
    ind = "\n   "
    return (
        f"\n(define\n (problem {PROBLEM_DOMAIN}-p{problem_id})\n (:domain {PROBLEM_DOMAIN})\n"
        f" (:objects{ind}{ind.join(objects)}\n )\n (:init{ind}{ind.join(init)}\n )\n (:goal {goal})\n)\n"
    )


def make_record(
    spec: BenchmarkSpec,
    problem_id: str,
    split: str,
    goal_item: str,
    location_tiles: Sequence[int],
    item_tiles: Sequence[int],
    items: Sequence[str],
) -> dict[str, Any]:
    """A record with the reference dataset's fields; tiles are 0-based indices into the map."""
    n = spec.n_tiles
    map_location: list[Any] = [None] * n
    map_objects: list[list[Any]] = [[] for _ in range(n)]
    for k, (t, tile) in enumerate(zip(spec.locations, location_tiles), start=1):
        map_location[tile] = [k, pascal_to_snake(t)]
    for k, (t, tile) in enumerate(zip(items, item_tiles), start=len(spec.locations) + 1):
        map_objects[tile].append([k, pascal_to_snake(t)])
    nr_objects = len(spec.locations) + len(items) + spec.inventory_size
    if spec.exists_goal:
        goal = exists_goal_pddl(goal_item)
    else:
        goal = slot_goal_pddl(f"i{spec.inventory_size}", f"o{nr_objects}", goal_item)
    text = problem_pddl(
        problem_id, n, spec.inventory_size,
        [(t, tile + 1) for t, tile in zip(spec.locations, location_tiles)],
        [(t, tile + 1) for t, tile in zip(items, item_tiles)],
        goal,
    )
    return {
        "problem_id": problem_id,
        "split": split,
        "problem_pddl": text,
        "goal_nl": spec.language.format(pascal_to_words(goal_item)),
        "goal": pascal_to_snake(goal_item),
        "map_location": map_location,
        "map_objects": map_objects,
        "nr_objects": nr_objects,
        "inventory_size": spec.inventory_size,
    }


def sample_record(spec: BenchmarkSpec, problem_id: str, split: str, rng: random.Random,
                  goal_item: str | None = None, share_tiles: bool = False) -> dict[str, Any]:
    """One random record of ``spec``: the goal, then location tiles (distinct; with ``share_tiles``
    locations beyond the number of tiles are drawn uniformly too), then item tiles."""
    if goal_item is None:
        goal_item = rng.choice(spec.outcomes)
    if len(spec.locations) > spec.n_tiles and not share_tiles:
        raise ConfigError(f"{spec.name}: {len(spec.locations)} locations do not fit on {spec.n_tiles} tiles")
    n_distinct = min(len(spec.locations), spec.n_tiles)
    location_tiles = rng.sample(range(spec.n_tiles), n_distinct)
    location_tiles += [rng.randrange(spec.n_tiles) for _ in range(len(spec.locations) - n_distinct)]
    items = tuple(i for i in spec.items if not (spec.drop_goal_item and i == goal_item))
    item_tiles = [rng.randrange(spec.n_tiles) for _ in items]
    return make_record(spec, problem_id, split, goal_item, location_tiles, item_tiles, items)


def generate_records(name: str, seed: int = 0, n_train: int = 100, n_valid: int = 10) -> list[dict[str, Any]]:
    """Records of benchmark ``name`` (train then valid), deterministic in ``seed``."""
    if name == "compositional-23":
        return compositional_23_records(seed)
    spec = _spec(name)
    out: list[dict[str, Any]] = []
    for split, count in (("train", n_train), ("valid", n_valid)):
        rng = random.Random(f"ada-minecraft:{name}:{seed}:{split}")
        out.extend(sample_record(spec, f"{split}_{k}", split, rng) for k in range(count))
    return out


def compositional_23_records(seed: int = 0, inventory_size: int | None = None) -> list[dict[str, Any]]:
    """One record per obtainable item (10 mined, 13 crafted), from raw resources, an axe and a pickaxe."""
    spec = SPECS["compositional-23"]
    if inventory_size is not None:
        spec = replace(spec, inventory_size=inventory_size)
    rng = random.Random(f"ada-minecraft:compositional-23:{seed}")
    return [sample_record(spec, f"test_{k}_{pascal_to_snake(item)}", "test", rng, goal_item=item)
            for k, item in enumerate(spec.outcomes)]


def scaled_records(n_tiles: int, copies: int = 1, *, seed: int = 0, n_tasks: int = 20,
                   base: str = "compositional") -> list[dict[str, Any]]:
    """Records of ``base`` on a map of ``n_tiles`` tiles with ``copies`` copies of every location and
    item (the planner's growth benchmark: more tiles and proportionally more objects). Locations that
    outnumber the tiles share tiles. The default benchmarks are unchanged (they never call this)."""
    spec = _spec(base)
    spec = replace(spec, name=f"{base}-{n_tiles}x{copies}", n_tiles=n_tiles,
                   locations=spec.locations * copies, items=spec.items * copies)
    rng = random.Random(f"ada-minecraft:scaled:{base}:{n_tiles}:{copies}:{seed}")
    return [sample_record(spec, f"test_{k}", "test", rng, share_tiles=True) for k in range(n_tasks)]


def _spec(name: str) -> BenchmarkSpec:
    if name not in SPECS:
        raise ConfigError(f"unknown Mini Minecraft benchmark {name!r}; known: {sorted(SPECS)}")
    return SPECS[name]


def generate_benchmark(name: str, seed: int = 0, n_train: int = 100, n_valid: int = 10) -> tuple[Task, ...]:
    """Tasks of benchmark ``name`` from our generator (train then valid; compositional-23: 23 test tasks)."""
    _spec(name)
    records = generate_records(name, seed, n_train, n_valid)
    return records_to_tasks(records, name, "generated", f"generated:{name}:seed={seed}")


def compositional_23(seed: int = 0, inventory_size: int | None = None) -> tuple[Task, ...]:
    """The 23-outcome compositional tasks (default 6 slots, as in the authors' check)."""
    records = compositional_23_records(seed, inventory_size)
    return records_to_tasks(records, "compositional-23", "generated", f"generated:compositional-23:seed={seed}")
