"""Per-model price tables for the cost accounting, from a JSON or TOML file.

A file maps a model name (exact, or a prefix: the longest matching prefix wins; ``"*"`` = any
other model) to its USD prices per 1,000 (``input_per_1k``/``output_per_1k``) or per 1,000,000
(``input_per_1m``/``output_per_1m``) prompt and completion tokens::

    # prices.toml                              // prices.json
    ["gpt-4o-mini"]                            {"gpt-4o-mini": {"input_per_1m": 0.15, "output_per_1m": 0.6},
    input_per_1m = 0.15                         "*": {"input_per_1k": 0, "output_per_1k": 0}}
    output_per_1m = 0.6

Entries may also sit under a top-level ``prices`` table. A file's entries are merged over
:data:`~ada.llm.accounting.DEFAULT_PRICES` (so the 2023 list prices stay unless overridden); a
mapping given in Python replaces the defaults, as before.
"""

from __future__ import annotations

import json
import os
import tomllib
from pathlib import Path
from typing import Any, Mapping

from ada.errors import ConfigError, DataNotFound
from ada.io.files import read_text
from ada.llm.accounting import DEFAULT_PRICES, Price

PricesArg = Mapping[str, Price] | str | os.PathLike[str] | None


def _price(model: str, entry: Any, source: str) -> Price:
    if not isinstance(entry, Mapping):
        raise ConfigError(f"price table {source}: entry {model!r} must be a table of prices, got {entry!r}")
    try:
        if "input_per_1k" in entry or "output_per_1k" in entry:
            return Price(float(entry.get("input_per_1k", 0.0)), float(entry.get("output_per_1k", 0.0)))
        if "input_per_1m" in entry or "output_per_1m" in entry:
            return Price(float(entry.get("input_per_1m", 0.0)) / 1000, float(entry.get("output_per_1m", 0.0)) / 1000)
    except (TypeError, ValueError):
        raise ConfigError(f"price table {source}: prices of {model!r} must be numbers, got {dict(entry)!r}") from None
    raise ConfigError(
        f"price table {source}: entry {model!r} needs input_per_1k/output_per_1k or input_per_1m/output_per_1m"
    )


def load_prices(path: str | os.PathLike[str]) -> dict[str, Price]:
    """The entries of a price file (``.toml`` or ``.json``), *not* merged with the defaults."""
    p = Path(path)
    if not p.exists():
        raise DataNotFound(f"price table not found: {p}")
    text = read_text(p, "price table")
    try:
        data = tomllib.loads(text) if p.suffix.lower() == ".toml" else json.loads(text)
    except (ValueError, tomllib.TOMLDecodeError) as err:
        raise ConfigError(f"price table {p} is not valid {'TOML' if p.suffix.lower() == '.toml' else 'JSON'}: {err}") from None
    if isinstance(data, Mapping) and isinstance(data.get("prices"), Mapping):
        data = data["prices"]
    if not isinstance(data, Mapping):
        raise ConfigError(f"price table {p} must map model names to prices")
    return {str(model): _price(str(model), entry, str(p)) for model, entry in data.items()}


def price_table(prices: PricesArg) -> dict[str, Price]:
    """``None`` -> the defaults; a path -> the defaults updated with the file; a mapping -> itself."""
    if prices is None:
        return dict(DEFAULT_PRICES)
    if isinstance(prices, (str, os.PathLike)):
        return {**DEFAULT_PRICES, **load_prices(prices)}
    return dict(prices)
