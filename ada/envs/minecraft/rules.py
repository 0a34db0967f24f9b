"""The rules of Mini Minecraft as data: what can be mined where with which tool, and the recipes.

Matches the reference domain ``crafting_world_teleport/domain.pddl`` exactly: 11 mining rules
(three of them need no tool: potato, beetroot, sugar cane; wool has two rules, shears or sword)
and 15 crafting rules (shears and bowl have two recipes each). Object types are PascalCase
PDDL constants (``IronOre``); benchmark records and language use snake case (``iron_ore``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

HYPOTHETICAL = "Hypothetical"
"""The type of an object that does not exist yet (a mining/crafting product placeholder)."""


@dataclass(frozen=True, slots=True)
class MiningRule:
    """Standing at a ``location`` object, optionally holding a ``tool``, yields a ``product``."""

    name: str
    location: str
    tool: str | None
    product: str


@dataclass(frozen=True, slots=True)
class CraftingRule:
    """At a ``station``, holding the ``ingredients`` (consumed), yields a ``product``."""

    name: str
    station: str
    ingredients: tuple[str, ...]
    product: str


MINING_RULES: tuple[MiningRule, ...] = (
    MiningRule("mine-iron-ore", "IronOreVein", "Pickaxe", "IronOre"),
    MiningRule("mine-coal", "CoalOreVein", "Pickaxe", "Coal"),
    MiningRule("mine-cobblestone", "CobblestoneStash", "Pickaxe", "Cobblestone"),
    MiningRule("mine-wood", "Tree", "Axe", "Wood"),
    MiningRule("mine-feather", "Chicken", "Sword", "Feather"),
    MiningRule("mine-wool1", "Sheep", "Shears", "Wool"),
    MiningRule("mine-wool2", "Sheep", "Sword", "Wool"),
    MiningRule("mine-potato", "PotatoPlant", None, "Potato"),
    MiningRule("mine-beetroot", "BeetrootCrop", None, "Beetroot"),
    MiningRule("mine-gold-ore", "GoldOreVein", "Pickaxe", "GoldOre"),
    MiningRule("mine-sugar-cane", "SugarCanePlant", None, "SugarCane"),
)

CRAFTING_RULES: tuple[CraftingRule, ...] = (
    CraftingRule("craft-wood-plank", "WorkStation", ("Wood",), "WoodPlank"),
    CraftingRule("craft-stick", "WorkStation", ("WoodPlank",), "Stick"),
    CraftingRule("craft-arrow", "WeaponStation", ("Stick", "Feather"), "Arrow"),
    CraftingRule("craft-sword", "WeaponStation", ("Stick", "IronIngot"), "Sword"),
    CraftingRule("craft-shears1", "ToolStation", ("IronIngot",), "Shears"),
    CraftingRule("craft-shears2", "ToolStation", ("GoldIngot",), "Shears"),
    CraftingRule("craft-iron-ingot", "Furnace", ("IronOre", "Coal"), "IronIngot"),
    CraftingRule("craft-gold-ingot", "Furnace", ("GoldOre", "Coal"), "GoldIngot"),
    CraftingRule("craft-bed", "BedStation", ("WoodPlank", "Wool"), "Bed"),
    CraftingRule("craft-boat", "BoatStation", ("WoodPlank",), "Boat"),
    CraftingRule("craft-bowl1", "FoodStation", ("WoodPlank",), "Bowl"),
    CraftingRule("craft-bowl2", "FoodStation", ("IronIngot",), "Bowl"),
    CraftingRule("craft-cooked-potato", "Furnace", ("Potato", "Coal"), "CookedPotato"),
    CraftingRule("craft-beetroot-soup", "FoodStation", ("Beetroot", "Bowl"), "BeetrootSoup"),
    CraftingRule("craft-paper", "WorkStation", ("SugarCane",), "Paper"),
)

OBJECT_TYPES: tuple[str, ...] = (
    "Key", "WorkStation", "Pickaxe", "IronOreVein", "IronOre", "IronIngot", "CoalOreVein", "Coal",
    "GoldOreVein", "GoldOre", "GoldIngot", "CobblestoneStash", "Cobblestone", "Axe", "Tree", "Wood",
    "WoodPlank", "Stick", "WeaponStation", "Sword", "Chicken", "Feather", "Arrow", "ToolStation",
    "Shears", "Sheep", "Wool", "Bed", "BedStation", "BoatStation", "Boat", "SugarCanePlant",
    "SugarCane", "Paper", "Furnace", "FoodStation", "Bowl", "PotatoPlant", "Potato", "CookedPotato",
    "BeetrootCrop", "Beetroot", "BeetrootSoup", HYPOTHETICAL, "Trash",
)
"""The 45 ``object-type`` constants of the reference domain, in its order (Key and Trash are unused)."""

RULES: tuple[MiningRule | CraftingRule, ...] = MINING_RULES + CRAFTING_RULES


def rule_named(name: str) -> MiningRule | CraftingRule | None:
    for r in RULES:
        if r.name == name:
            return r
    return None


def _unique(items) -> tuple[str, ...]:
    return tuple(dict.fromkeys(items))


MINING_LOCATIONS: tuple[str, ...] = _unique(r.location for r in MINING_RULES)
"""The 10 resource sites, in the order the reference generators number them (o1..o10)."""

MINING_TOOLS: tuple[str, ...] = ("Pickaxe", "Axe", "Sword", "Shears")
"""The tools the Mining benchmark scatters on the map, in the reference numbering order."""

MINING_OUTCOMES: tuple[str, ...] = _unique(r.product for r in MINING_RULES)
"""The 10 minable items (wool once)."""

CRAFTING_STATIONS: tuple[str, ...] = (
    "WorkStation", "WeaponStation", "ToolStation", "Furnace", "BedStation", "BoatStation", "FoodStation",
)
"""The 7 stations, in the reference numbering order."""

CRAFTING_INGREDIENTS: tuple[str, ...] = (
    "Wood", "WoodPlank", "Stick", "Feather", "IronIngot", "GoldIngot", "IronOre", "Coal", "GoldOre",
    "Wool", "Potato", "Beetroot", "Bowl", "SugarCane",
)
"""Every recipe ingredient, in the order the Crafting benchmark numbers them on the map."""

CRAFTING_OUTCOMES: tuple[str, ...] = _unique(r.product for r in CRAFTING_RULES)
"""The 13 craftable items (shears and bowl once)."""

ALL_OUTCOMES: tuple[str, ...] = MINING_OUTCOMES + CRAFTING_OUTCOMES
"""The 23 obtainable items of the compositional benchmark."""

COMPOSITIONAL_TOOLS: tuple[str, ...] = ("Axe", "Pickaxe")
"""The tools the Compositional benchmark starts with, in its numbering order."""

LOCATION_TYPES: frozenset[str] = frozenset(MINING_LOCATIONS + CRAFTING_STATIONS)

assert len(MINING_RULES) == 11 and len(CRAFTING_RULES) == 15 and len(ALL_OUTCOMES) == 23
assert set(CRAFTING_INGREDIENTS) == {i for r in CRAFTING_RULES for i in r.ingredients}
assert all(t in OBJECT_TYPES for r in MINING_RULES for t in (r.location, r.tool, r.product) if t)
assert all(t in OBJECT_TYPES for r in CRAFTING_RULES for t in (r.station, r.product, *r.ingredients))


def mining_rules_for(product: str) -> tuple[MiningRule, ...]:
    return tuple(r for r in MINING_RULES if r.product == product)


def crafting_rules_for(product: str) -> tuple[CraftingRule, ...]:
    return tuple(r for r in CRAFTING_RULES if r.product == product)


def mining_rules_at(location_type: str) -> tuple[MiningRule, ...]:
    return tuple(r for r in MINING_RULES if r.location == location_type)


# --------------------------------------------------------------------------- names


def snake_to_pascal(name: str) -> str:
    """``iron_ore`` -> ``IronOre``."""
    return "".join(p[:1].upper() + p[1:] for p in name.split("_") if p)


def pascal_to_snake(name: str) -> str:
    """``IronOre`` -> ``iron_ore``."""
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).lower()


def pascal_to_words(name: str) -> str:
    """``IronOre`` -> ``iron ore`` (as in the benchmark's language goals)."""
    return pascal_to_snake(name).replace("_", " ")


def rule_for_operator_name(name: str) -> tuple[MiningRule | CraftingRule, ...]:
    """The rules an operator name stands for: an exact rule name, or a learned variant of one.

    Learned operators in the published runs are named ``<proposal>_<k>`` (``craft-stick_0``,
    ``mine-coal1_0``, ``craft-bowl_1``): the ``_k`` suffix is dropped, then trailing digits, and every
    rule whose name has that stem is returned (``craft-bowl`` -> bowl1 and bowl2, both making Bowl).
    """
    exact = rule_named(name)
    if exact is not None:
        return (exact,)
    stem = re.sub(r"_\d+$", "", name)
    exact = rule_named(stem)
    if exact is not None:
        return (exact,)
    stem = re.sub(r"\d+$", "", stem)
    return tuple(r for r in RULES if re.sub(r"\d+$", "", r.name) == stem)
