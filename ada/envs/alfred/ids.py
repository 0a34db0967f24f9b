"""ALFRED object ids <-> the PDDL names ALFWorld writes for them.

ALFRED names an object ``Type|x|y|z`` (a receptacle inside an object adds ``|Part``, a slice adds
``|TypeSliced_k``); ALFWorld's ``initial_state.pddl`` spells the same id with ``|`` -> ``_bar_``,
``-`` -> ``_minus_``, ``.`` -> ``_dot_``, ``+`` -> ``_plus_``. Both directions are pure string maps.
"""

from __future__ import annotations

import math
import re

_ENCODE = (("|", "_bar_"), ("-", "_minus_"), (".", "_dot_"), ("+", "_plus_"))
_DECODE_RE = re.compile(r"_bar_|_minus_|_dot_|_plus_")
_DECODE = {enc: raw for raw, enc in _ENCODE}


def encode_id(alfred_id: str) -> str:
    """``Tomato|+00.76|+00.95|-01.62`` -> ``Tomato_bar__plus_00_dot_76_bar__plus_00_dot_95_bar__minus_01_dot_62``."""
    out = alfred_id
    for raw, enc in _ENCODE:
        out = out.replace(raw, enc)
    return out


def decode_name(name: str) -> str:
    """The inverse of ``encode_id``."""
    return _DECODE_RE.sub(lambda m: _DECODE[m.group(0)], name)


def id_class(alfred_id: str) -> str:
    """The ALFRED class of an id: ``Tomato|...|TomatoSliced_3`` -> ``TomatoSliced``,
    ``Sink|...|SinkBasin`` -> ``SinkBasin``, ``Mug|...`` -> ``Mug``."""
    parts = alfred_id.split("|")
    if len(parts) > 4:
        return parts[-1].split("_")[0]
    return parts[0]


def name_class(name: str) -> str:
    """``id_class`` of an encoded PDDL name."""
    return id_class(decode_name(name))


def position(name_or_id: str) -> tuple[float, float, float] | None:
    """The x, y, z coordinates in an id or encoded name, or None if it has none."""
    parts = decode_name(name_or_id).split("|")
    if len(parts) < 4:
        return None
    try:
        return float(parts[1]), float(parts[2]), float(parts[3])
    except ValueError:
        return None


def distance(a: tuple[float, float, float], b: tuple[float, float, float]) -> float:
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


def slice_suffix(alfred_id: str) -> tuple[str, str, int] | None:
    """``Apple|..|..|..|AppleSliced_2`` -> (parent id, ``AppleSliced``, 2); None for other ids."""
    parts = alfred_id.split("|")
    if len(parts) != 5:
        return None
    m = re.fullmatch(r"([A-Za-z]+(?:Sliced|Cracked))_(\d+)", parts[4])
    if not m:
        return None
    return "|".join(parts[:4]), m.group(1), int(m.group(2))
