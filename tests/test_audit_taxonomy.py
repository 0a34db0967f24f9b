"""Error kinds, each on a hand-made Mini Minecraft or ALFRED definition, and their labels."""

from __future__ import annotations

from ada.audit import audit_operator, label
from ada.audit.truth import ground_truth
from ada.pddl import parse_operator

MC = ground_truth("crafting")
AL = ground_truth("alfred")

SWORD = """(:action craft-sword_0
  :parameters (?i1 - inventory ?i2 - inventory ?out - inventory ?st - object ?a - object ?b - object ?new - object ?t - tile)
  :precondition (and (agent-at ?t) (object-at ?st ?t) (object-of-type ?st WeaponStation)
    (inventory-holding ?i1 ?a) (object-of-type ?a Stick) (inventory-holding ?i2 ?b) (object-of-type ?b IronIngot)
    (inventory-empty ?out) (object-of-type ?new Hypothetical))
  :effect (and (not (inventory-empty ?out)) (inventory-holding ?out ?new) (not (object-of-type ?new Hypothetical))
    (object-of-type ?new Sword)
    (not (inventory-holding ?i1 ?a)) (inventory-empty ?i1) (not (object-of-type ?a Stick)) (object-of-type ?a Hypothetical)
    (not (inventory-holding ?i2 ?b)) (inventory-empty ?i2) (not (object-of-type ?b IronIngot)) (object-of-type ?b Hypothetical)))"""


def audit(text: str, truth=MC, **kw):
    return audit_operator(parse_operator(text), truth.library, truth.vocabulary, **kw)


def kinds(a, repaired=False):
    return set(a.kinds(repaired=repaired))


def test_the_correct_sword_is_exact():
    a = audit(SWORD)
    assert a.truth == "craft-sword" and a.exact and not a.errors


def test_wrong_station_is_a_wrong_required_constant():
    a = audit(SWORD.replace("?st WeaponStation", "?st WorkStation"))
    assert a.truth == "craft-sword" and kinds(a) == {"wrong-required-constant"}
    assert "WorkStation instead of WeaponStation" in a.errors[0].detail
    assert label("wrong-required-constant", "minecraft") == "wrong station, tool or resource site"
    assert a.scores.pre.precision < 1 and a.scores.pre.recall < 1 and a.scores.effects.perfect


def test_wrong_ingredient_is_a_wrong_affected_constant_with_its_effect():
    a = audit(SWORD.replace("Stick", "Feather"))
    assert kinds(a) == {"wrong-affected-constant"}
    (e,) = a.errors
    assert len(e.examples) == 2  # the precondition and the delete effect: one error
    assert label(e.kind, "minecraft") == "wrong ingredient"


def test_wrong_product_is_a_wrong_effect_constant():
    # a product no rule makes: the recipe still stands for the sword, with a wrong product
    a = audit(SWORD.replace("(object-of-type ?new Sword)", "(object-of-type ?new Key)"))
    assert a.truth == "craft-sword" and kinds(a) == {"wrong-effect-constant"}
    assert "Key instead of Sword" in a.errors[0].detail
    # a product another rule makes: it stands for that rule (alignment by what it produces)
    b = audit(SWORD.replace("(object-of-type ?new Sword)", "(object-of-type ?new Bed)"))
    assert b.truth == "craft-bed" and "wrong-affected-constant" in kinds(b)


def test_missing_ingredient():
    text = SWORD.replace(" (inventory-holding ?i2 ?b) (object-of-type ?b IronIngot)", "").replace(
        "\n    (not (inventory-holding ?i2 ?b)) (inventory-empty ?i2) (not (object-of-type ?b IronIngot)) (object-of-type ?b Hypothetical)", "")
    text = text.replace("?i2 - inventory ", "").replace("?b - object ", "")
    a = audit(text)
    assert a.truth == "craft-sword" and kinds(a) == {"missing-affected-argument"}
    assert label("missing-affected-argument", "minecraft") == "missing ingredient"


def test_missing_station_and_extra_tool():
    no_station = SWORD.replace(" (object-at ?st ?t) (object-of-type ?st WeaponStation)", "").replace("?st - object ", "")
    assert kinds(audit(no_station)) == {"missing-required-argument"}
    with_tool = SWORD.replace("(inventory-empty ?out)", "(inventory-empty ?out) (inventory-holding ?ti ?tool) (object-of-type ?tool Axe)", 1)
    a = audit(with_tool)
    assert kinds(a) == {"extra-argument"} and "?ti, ?tool" in a.errors[0].detail


def test_one_object_for_two_ingredients_is_an_inequality_absent():
    text = SWORD.replace("?b - object ", "").replace("?b", "?a")  # one ?a held in both slots
    a = audit(text)
    assert "inequality-absent" in kinds(a), a.errors
    (e,) = [e for e in a.errors if e.kind == "inequality-absent"]
    assert "?a plays both" in e.detail
    assert label(e.kind, "minecraft").startswith("inequality needed but absent")


def test_plain_missing_and_extra_preconditions_and_effects():
    a = audit(SWORD.replace("(agent-at ?t) ", ""))
    assert kinds(a) == {"missing-precondition"}
    a = audit(SWORD.replace("(agent-at ?t)", "(agent-at ?t) (not (agent-at ?st))", 1))
    assert kinds(a) == {"extra-precondition"}
    a = audit(SWORD.replace("(object-of-type ?a Hypothetical)", ""))
    assert kinds(a) == {"missing-effect"}
    a = audit(SWORD.replace("(object-of-type ?new Sword)", "(object-of-type ?new Sword) (object-at ?new ?t)"))
    assert kinds(a) == {"extra-effect"}
    # adding an atom the precondition requires is no effect on any state: not an extra effect
    a = audit(SWORD.replace("(object-of-type ?new Sword)", "(object-of-type ?new Sword) (agent-at ?t)"))
    assert a.exact and not a.errors, a.errors


def test_invented_predicate_as_written_and_repaired():
    a = audit(SWORD.replace("(agent-at ?t)", "(agent-at ?t) (has-recipe ?st)"))
    assert kinds(a) == {"invented-predicate"} and a.scores.pre.precision < 1
    b = audit(SWORD, repairs=("unknown-predicate: (has-recipe ?st) (precondition: has-recipe is not a predicate)",))
    assert b.exact and kinds(b, repaired=True) == {"invented-predicate"} and not b.as_written


def test_invented_constant():
    a = audit(SWORD.replace("?st WeaponStation", "?st Anvil"))
    assert "invented-constant" in kinds(a)


def test_type_facts_are_set_aside():
    a = audit(SWORD.replace("(agent-at ?t)", "(agent-at ?t) (tile ?t) (inventory ?out)"))
    assert a.exact and not a.errors
    b = audit(SWORD, repairs=("unknown-predicate: (tile ?t) (precondition: tile is not a predicate)",))
    assert b.as_written


def test_wrong_argument_type_as_written_and_repaired():
    a = audit(SWORD.replace("?t - tile", "?t - object"))
    assert kinds(a) == {"wrong-argument-type"}
    b = audit(SWORD, repairs=("parameter-retyped: ?t (object -> tile)",))
    assert b.exact and kinds(b, repaired=True) == {"wrong-argument-type"}


def test_no_counterpart():
    a = audit("(:action dance :parameters (?t - tile) :precondition (and (agent-at ?t)) :effect (and (tile-up ?t ?t)))")
    assert a.truth is None and kinds(a) == {"no-counterpart"} and a.scores.effects.precision == 0.0


def test_alfred_wrong_appliance():
    heat = AL.library.get("HeatObject")
    text = heat.to_pddl(indent="").replace("MicrowaveType", "FridgeType")
    a = audit(text, AL)
    assert a.truth == "HeatObject" and kinds(a) == {"wrong-required-constant"}
    assert label("wrong-required-constant", "alfred") == "wrong receptacle or tool type"


def test_explicit_inequality_when_semantics_are_not_injective():
    from ada.audit import AuditConfig
    from ada.core import Library

    truth = parse_operator("(:action swap :parameters (?a - object ?b - object) :precondition (and (p ?a) (p ?b) "
                           "(not (= ?a ?b))) :effect (and (q ?a) (q ?b)))")
    learned = parse_operator("(:action swap_0 :parameters (?x - object ?y - object) :precondition (and (p ?x) (p ?y)) "
                             ":effect (and (q ?x) (q ?y)))")
    from ada.core import Param, Predicate, TypeDecl, Vocabulary

    v = Vocabulary("t", (TypeDecl("object"),), (), (Predicate("p", (Param("?x"),)), Predicate("q", (Param("?x"),))))
    plain = audit_operator(learned, Library((truth,)), v, config=AuditConfig(injective=False))
    assert plain.kinds() == ("inequality-absent",)
    injective = audit_operator(learned, Library((truth,)), v, config=AuditConfig(injective=True))
    assert injective.exact
