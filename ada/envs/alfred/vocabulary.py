"""The ALFRED predicate vocabulary P that operators and goals are written over.

Generated in code so the package works without the shared data; ``reference_vocabulary`` reads the
authors' ``alfred_linearized.pddl`` (whose actions are malformed PDDL, so only its vocabulary is
parsed) and a test checks the two agree. Object types are constants of type ``otype`` (``MugType``),
receptacle types constants of type ``rtype`` (``CounterTopType``), exactly as in the reference.
"""

from __future__ import annotations

import os
from functools import lru_cache
from pathlib import Path

from ada.core.domain import Predicate, TypeDecl, Vocabulary
from ada.core.formula import Param
from ada.errors import DataNotFound
from ada.io.files import read_text

DOMAIN_NAME = "alfred"
AGENT = "agent1"
TYPES = ("agent", "location", "receptacle", "object", "rtype", "otype")

# The reference domain's object-type and receptacle-type constants (ALFRED class names + "Type").
OBJECT_CLASSES = (
    "AlarmClock", "Apple", "BaseballBat", "BasketBall", "Bathtub", "Blinds", "Book", "Boots", "Bowl",
    "Box", "Bread", "ButterKnife", "CD", "Candle", "CellPhone", "Chair", "Cloth", "CreditCard", "Cup",
    "Curtains", "DeskLamp", "DishSponge", "Egg", "FloorLamp", "Footstool", "Fork", "Glassbottle",
    "HandTowel", "HousePlant", "Kettle", "KeyChain", "Knife", "Ladle", "Laptop", "LaundryHamperLid",
    "Lettuce", "LightSwitch", "Mirror", "Mug", "Newspaper", "Painting", "Pan", "PaperTowel",
    "PaperTowelRoll", "Pen", "Pencil", "PepperShaker", "Pillow", "Plate", "Plunger", "Poster", "Pot",
    "Potato", "RemoteControl", "SaltShaker", "ScrubBrush", "ShowerDoor", "ShowerGlass", "Sink",
    "SoapBar", "SoapBottle", "Spatula", "Spoon", "SprayBottle", "Statue", "StoveKnob", "TeddyBear",
    "Television", "TennisRacket", "TissueBox", "Toaster", "ToiletPaper", "ToiletPaperRoll", "Tomato",
    "Towel", "Vase", "Watch", "WateringCan", "Window", "WineBottle",
)
RECEPTACLE_CLASSES = (
    "ArmChair", "BathtubBasin", "Bed", "Cabinet", "Cart", "CoffeeMachine", "CoffeeTable", "CounterTop",
    "Desk", "DiningTable", "Drawer", "Dresser", "Fridge", "GarbageCan", "HandTowelHolder",
    "LaundryHamper", "Microwave", "Ottoman", "Safe", "Shelf", "SideTable", "SinkBasin", "Sofa",
    "StoveBurner", "Toilet", "ToiletPaperHanger", "TowelHolder",
)

_P = Param
PREDICATES = (
    Predicate("atLocation", (_P("?a", "agent"), _P("?l", "location"))),
    Predicate("receptacleAtLocation", (_P("?r", "receptacle"), _P("?l", "location"))),
    Predicate("objectAtLocation", (_P("?o", "object"), _P("?l", "location"))),
    Predicate("openable", (_P("?r", "receptacle"),)),
    Predicate("opened", (_P("?r", "receptacle"),)),
    Predicate("inReceptacle", (_P("?o", "object"), _P("?r", "receptacle"))),
    Predicate("isReceptacleObject", (_P("?o", "object"),)),
    Predicate("inReceptacleObject", (_P("?innerObject", "object"), _P("?outerObject", "object"))),
    Predicate("receptacleType", (_P("?r", "receptacle"), _P("?t", "rtype"))),
    Predicate("objectType", (_P("?o", "object"), _P("?t", "otype"))),
    Predicate("holds", (_P("?a", "agent"), _P("?o", "object"))),
    Predicate("holdsAny", (_P("?a", "agent"),)),
    Predicate("holdsAnyReceptacleObject", (_P("?a", "agent"),)),
    Predicate("isClean", (_P("?o", "object"),)),
    Predicate("cleanable", (_P("?o", "object"),)),
    Predicate("isHot", (_P("?o", "object"),)),
    Predicate("heatable", (_P("?o", "object"),)),
    Predicate("isCool", (_P("?o", "object"),)),
    Predicate("coolable", (_P("?o", "object"),)),
    Predicate("toggleable", (_P("?o", "object"),)),
    Predicate("isOn", (_P("?o", "object"),)),
    Predicate("isToggled", (_P("?o", "object"),)),
    Predicate("sliceable", (_P("?o", "object"),)),
    Predicate("isSliced", (_P("?o", "object"),)),
    Predicate("wasInReceptacle", (_P("?o", "object"), _P("?r", "receptacle"))),
)

# Predicates whose truth never changes in the simulator (facts of the scene).
STATIC_PREDICATES = frozenset({
    "receptacleAtLocation", "openable", "isReceptacleObject", "receptacleType", "objectType",
    "cleanable", "heatable", "coolable", "toggleable", "sliceable",
})

REQUIREMENTS = (":strips", ":typing", ":negative-preconditions", ":universal-preconditions")


def otype(cls: str) -> str:
    return f"{cls}Type"


def rtype(cls: str) -> str:
    return f"{cls}Type"


@lru_cache(maxsize=1)
def alfred_vocabulary() -> Vocabulary:
    """The reference ALFRED vocabulary: 6 types, 80 otype + 27 rtype constants, 25 predicates."""
    constants = tuple(Param(otype(c), "otype") for c in OBJECT_CLASSES) + tuple(
        Param(rtype(c), "rtype") for c in RECEPTACLE_CLASSES
    )
    return Vocabulary(DOMAIN_NAME, tuple(TypeDecl(t) for t in TYPES), constants, PREDICATES, REQUIREMENTS)


def reference_domain_path(data_root: str | os.PathLike | None = None) -> Path:
    from ada.envs.alfred.paths import shared_data_root

    return shared_data_root(data_root) / "ada-reference" / "data" / "domains" / "alfred_linearized.pddl"


def reference_vocabulary(data_root: str | os.PathLike | None = None) -> Vocabulary:
    """The vocabulary parsed from the authors' ``alfred_linearized.pddl`` (``parse_vocabulary``)."""
    from ada.pddl import parse_vocabulary

    path = reference_domain_path(data_root)
    if not path.exists():
        raise DataNotFound(f"reference ALFRED domain not found at {path}")
    return parse_vocabulary(read_text(path, "vocabulary"), source=str(path))
