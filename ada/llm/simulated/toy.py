"""A tiny hand-written oracle (a 3-task crafting toy) for tests, demos and ``ada llm check``.

It is not any benchmark's ground truth; environment packages provide real oracles.
"""

from __future__ import annotations

from ada.llm.simulated.oracle import DictOracle

_TYPES = ("Wood", "WoodPlank", "Stick", "Axe", "Pickaxe", "Tree", "WorkStation", "ToolStation", "Potato")

_CRAFT_STICK = """(:action craft-stick
  :parameters (?ingredientinv - inventory ?targetinv - inventory ?station - object ?ingredient - object ?target - object ?t - tile)
  :precondition (and
    (agent-at ?t)
    (object-at ?station ?t)
    (object-of-type ?station WorkStation)
    (inventory-holding ?ingredientinv ?ingredient)
    (object-of-type ?ingredient WoodPlank)
    (inventory-empty ?targetinv)
    (object-of-type ?target Hypothetical)
  )
  :effect (and
    (not (inventory-empty ?targetinv))
    (inventory-holding ?targetinv ?target)
    (not (object-of-type ?target Hypothetical))
    (object-of-type ?target Stick)
    (not (inventory-holding ?ingredientinv ?ingredient))
    (inventory-empty ?ingredientinv)
  )
 )"""

_CHOP_WOOD = """(:action chop-wood
  :parameters (?t - tile ?x - object ?toolinv - inventory ?tool - object ?targetinv - inventory ?target - object)
  :precondition (and
    (agent-at ?t)
    (object-at ?x ?t)
    (object-of-type ?x Tree)
    (inventory-holding ?toolinv ?tool)
    (object-of-type ?tool Axe)
    (inventory-empty ?targetinv)
    (object-of-type ?target Hypothetical)
  )
  :effect (and
    (not (inventory-empty ?targetinv))
    (inventory-holding ?targetinv ?target)
    (not (object-of-type ?target Hypothetical))
    (object-of-type ?target Wood)
  )
 )"""


def toy_oracle() -> DictOracle:
    """Three tasks (``t-stick``, ``t-wood``, ``t-potato``) and two operators over a crafting toy."""
    return DictOracle(
        goals={
            "t-stick": "(and (inventory-holding i2 o9) (object-of-type o9 Stick))",
            "t-wood": "(and (inventory-holding i2 o9) (object-of-type o9 Wood))",
            "t-potato": "(:goal (exists (?i - inventory) (exists (?o - object) "
            "(and (inventory-holding ?i ?o) (object-of-type ?o Potato)))))",
        },
        plans={
            "t-stick": [("move-to", ("t1", "t3")), ("pick-up", ("i1", "o4", "t3")),
                        ("move-to", ("t3", "t5")), ("craft-stick", ("i1", "i2", "o2", "o4", "o9", "t5"))],
            "t-wood": [("move-to", ("t1", "t2")), ("pick-up", ("i1", "o3", "t2")),
                       ("move-to", ("t2", "t7")), ("chop-wood", ("t7", "o5", "i1", "o3", "i2", "o9"))],
            "t-potato": [("move-to", ("t1", "t4")), ("harvest-potato", ("t4", "o6", "i2", "o9"))],
        },
        operators={"craft-stick": _CRAFT_STICK, "chop-wood": _CHOP_WOOD},
        predicate_types={
            "agent-at": ("tile",),
            "object-at": ("object", "tile"),
            "inventory-holding": ("inventory", "object"),
            "inventory-empty": ("inventory",),
            "object-of-type": ("object", "object-type"),
        },
        constant_types={**{t: "object-type" for t in _TYPES}, "Hypothetical": "object-type"},
        name="toy-crafting",
    )
