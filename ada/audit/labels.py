"""Per-environment names for the domain-independent error kinds (labels only: no logic here).

The kinds are defined on literal diffs (``ada.audit.taxonomy``); what a "constant of an object the
operator only requires" is called depends on the environment — in Mini Minecraft it is a station,
a tool or a resource site, in ALFRED a receptacle or tool type. Reports print these labels.
"""

from __future__ import annotations

from typing import Mapping

from ada.audit import taxonomy as k

GENERIC: Mapping[str, str] = {
    k.MISSING_PRECONDITION: "missing precondition",
    k.EXTRA_PRECONDITION: "extra precondition",
    k.WRONG_REQUIRED_CONSTANT: "wrong constant (required object)",
    k.WRONG_AFFECTED_CONSTANT: "wrong constant (changed object)",
    k.WRONG_EFFECT_CONSTANT: "wrong constant in an effect",
    k.MISSING_REQUIRED_ARGUMENT: "missing required object",
    k.MISSING_AFFECTED_ARGUMENT: "missing changed object",
    k.EXTRA_ARGUMENT: "extra object",
    k.WRONG_ARGUMENT_TYPE: "wrong argument type",
    k.MISSING_EFFECT: "missing effect",
    k.EXTRA_EFFECT: "extra effect",
    k.INVENTED_PREDICATE: "invented predicate",
    k.INVENTED_CONSTANT: "invented constant",
    k.INEQUALITY_ABSENT: "inequality needed but absent",
    k.NO_COUNTERPART: "no ground-truth counterpart",
}

LABELS: Mapping[str, Mapping[str, str]] = {
    "generic": GENERIC,
    "minecraft": {
        **GENERIC,
        k.WRONG_REQUIRED_CONSTANT: "wrong station, tool or resource site",
        k.WRONG_AFFECTED_CONSTANT: "wrong ingredient",
        k.WRONG_EFFECT_CONSTANT: "wrong product",
        k.MISSING_REQUIRED_ARGUMENT: "missing station or tool",
        k.MISSING_AFFECTED_ARGUMENT: "missing ingredient",
        k.EXTRA_ARGUMENT: "extra tool, station or ingredient",
        k.INEQUALITY_ABSENT: "inequality needed but absent (one object for two ingredients)",
    },
    "alfred": {
        **GENERIC,
        k.WRONG_REQUIRED_CONSTANT: "wrong receptacle or tool type",
        k.WRONG_AFFECTED_CONSTANT: "wrong object type",
        k.MISSING_REQUIRED_ARGUMENT: "missing receptacle, tool or location it needs",
        k.MISSING_AFFECTED_ARGUMENT: "missing object or receptacle it changes",
        k.EXTRA_ARGUMENT: "extra object, receptacle or location",
        k.INEQUALITY_ABSENT: "inequality needed but absent (one object in two roles)",
    },
}
"""Family -> kind -> label. Families: ``minecraft``, ``alfred``, ``generic``."""


def label(kind: str, family: str = "generic") -> str:
    """The label of ``kind`` in ``family`` (the kind itself if unknown)."""
    return LABELS.get(family, GENERIC).get(kind, kind)


def labels(family: str = "generic") -> dict[str, str]:
    return dict(LABELS.get(family, GENERIC))
