"""ALFRED's type tables (which receptacle classes accept which object classes, which classes can be
heated, cooled, cleaned, sliced, toggled), read from ``alfred/metadata/alfred_constants.json``.

Also the simulator's own constants that ALFRED leaves to the 3D engine: how many pieces slicing
produces, and which classes count as knives.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from functools import lru_cache

from ada.envs.alfred.paths import constants_path, require
from ada.io.files import read_text

# Slicing replaces an object by pieces ``<id>|<Class>Sliced_k`` (an egg cracks into one
# ``EggCracked_0``). AI2-THOR's piece counts are engine data; these are the smallest counts that
# cover every piece index ALFRED's expert trajectories refer to (max index seen + 1).
SLICE_PIECES = {"Apple": 3, "Bread": 9, "Lettuce": 8, "Potato": 9, "Tomato": 7, "Egg": 1}


def sliced_class(cls: str) -> str:
    return "EggCracked" if cls == "Egg" else f"{cls}Sliced"


def is_knife(cls: str) -> bool:
    """ALFRED slices with any held object whose class contains "Knife" (Knife, ButterKnife)."""
    return "Knife" in cls


@dataclass(frozen=True, slots=True)
class AlfredTables:
    receptacle_objects: tuple[tuple[str, tuple[str, ...]], ...]  # VAL_RECEPTACLE_OBJECTS
    heatable: frozenset[str]
    coolable: frozenset[str]
    cleanable: frozenset[str]
    sliceable: frozenset[str]
    toggleable: frozenset[str]
    openable: frozenset[str]
    movable_receptacles: frozenset[str]

    def can_contain_pairs(self) -> frozenset[tuple[str, str]]:
        return frozenset((r, o) for r, objs in self.receptacle_objects for o in objs)


def tables_from_json(data: dict) -> AlfredTables:
    val = data["VAL_ACTION_OBJECTS"]
    return AlfredTables(
        receptacle_objects=tuple(
            (r, tuple(sorted(objs))) for r, objs in sorted(data["VAL_RECEPTACLE_OBJECTS"].items())
        ),
        heatable=frozenset(val["Heatable"]),
        coolable=frozenset(val["Coolable"]),
        cleanable=frozenset(val["Cleanable"]),
        sliceable=frozenset(val["Sliceable"]),
        toggleable=frozenset(val["Toggleable"]),
        openable=frozenset(data["OPENABLE_CLASS_LIST"]),
        movable_receptacles=frozenset(data["MOVABLE_RECEPTACLES"]),
    )


@lru_cache(maxsize=4)
def load_tables(data_root: str | os.PathLike | None = None) -> AlfredTables:
    path = require(constants_path(data_root), "ALFRED constants (alfred_constants.json)")
    return tables_from_json(json.loads(read_text(path, "ALFRED tables")))
