"""The Mini Minecraft predicate vocabulary, generated in code and (optionally) read from the reference file.

Types ``tile object inventory object-type`` (``object`` is declared as a type of its own, as in the
reference), the 45 object-type constants, and nine predicates: ``tile-up/down/left/right``,
``agent-at``, ``object-at``, ``inventory-holding``, ``inventory-empty``, ``object-of-type``.
"""

from __future__ import annotations

import os
from functools import lru_cache

from ada.core import Param, Predicate, TypeDecl, Vocabulary
from ada.errors import DataNotFound
from ada.envs.minecraft.paths import reference_file
from ada.envs.minecraft.rules import OBJECT_TYPES
from ada.io.files import read_text

DOMAIN_NAME = "crafting-world-v20230404-teleport"
REFERENCE_DOMAIN = "data/domains/crafting_world_teleport/domain.pddl"

TILE_PREDICATES = ("tile-up", "tile-down", "tile-left", "tile-right")
STATIC_PREDICATES = frozenset(TILE_PREDICATES)


def _p(name: str, *params: tuple[str, str]) -> Predicate:
    return Predicate(name, tuple(Param(n, t) for n, t in params))


@lru_cache(maxsize=1)
def vocabulary() -> Vocabulary:
    """The domain vocabulary, generated from the rules (no shared data needed)."""
    predicates = (
        _p("tile-up", ("?t1", "tile"), ("?t2", "tile")),
        _p("tile-down", ("?t1", "tile"), ("?t2", "tile")),
        _p("tile-left", ("?t1", "tile"), ("?t2", "tile")),
        _p("tile-right", ("?t1", "tile"), ("?t2", "tile")),
        _p("agent-at", ("?t", "tile")),
        _p("object-at", ("?x", "object"), ("?t", "tile")),
        _p("inventory-holding", ("?i", "inventory"), ("?x", "object")),
        _p("inventory-empty", ("?i", "inventory")),
        _p("object-of-type", ("?x", "object"), ("?ot", "object-type")),
    )
    return Vocabulary(
        name=DOMAIN_NAME,
        types=tuple(TypeDecl(t) for t in ("tile", "object", "inventory", "object-type")),
        constants=tuple(Param(c, "object-type") for c in OBJECT_TYPES),
        predicates=predicates,
        requirements=(":strips",),
    )


def reference_vocabulary(data_root: str | os.PathLike | None = None) -> Vocabulary:
    """The vocabulary parsed from the reference domain file (raises ``DataNotFound`` if absent)."""
    from ada.pddl import parse_vocabulary

    path = reference_file(REFERENCE_DOMAIN, data_root)
    return parse_vocabulary(read_text(path, "vocabulary"), source=str(path))


def domain_vocabulary(data_root: str | os.PathLike | None = None, prefer_reference: bool = True) -> Vocabulary:
    """The reference file's vocabulary when present (and ``prefer_reference``), else the generated one."""
    if prefer_reference:
        try:
            return reference_vocabulary(data_root)
        except DataNotFound:  # no authors' data here: the vocabulary written in code (a damaged file is an error)
            pass
    return vocabulary()
