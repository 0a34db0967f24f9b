"""Repair of operators and goals: the rules, idempotence, robustness, the reference operators."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ada.core import And, Atom, Exists, Forall, Literal, Not, Operator, Or, Param, Predicate, TypeDecl, Vocabulary
from ada.envs.minecraft.ground_truth import ground_truth_library
from ada.envs.minecraft.vocabulary import STATIC_PREDICATES, vocabulary
from ada.pddl import parse_domain, parse_formula, parse_operator, parse_problem
from ada.learner.repair import (
    DROP_REASONS,
    FIX_REASONS,
    REJECT_REASONS,
    Drop,
    repair_goal,
    repair_operator,
)

MC = vocabulary()
TILES = tuple(STATIC_PREDICATES)


def op(text: str) -> Operator:
    return parse_operator(text)


def reasons(result) -> list[str]:
    return [d.reason for d in result.drops]


def fix_reasons(result) -> list[str]:
    return [f.reason for f in result.fixes]


# a small vocabulary with a type hierarchy: part, tool < item
WORKSHOP = Vocabulary(
    "workshop",
    types=(TypeDecl("room"), TypeDecl("kind"), TypeDecl("item"), TypeDecl("part", "item"), TypeDecl("tool", "item")),
    constants=(Param("Gear", "kind"), Param("Spring", "kind"), Param("Hall", "room")),
    predicates=(
        Predicate("at-robot", (Param("?r", "room"),)),
        Predicate("at", (Param("?x", "item"), Param("?r", "room"))),
        Predicate("holding", (Param("?x", "item"),)),
        Predicate("hand-empty", ()),
        Predicate("connected", (Param("?a", "room"), Param("?b", "room"))),
        Predicate("kind-of", (Param("?x", "part"), Param("?k", "kind"))),
        Predicate("sharp", (Param("?t", "tool"),)),
    ),
)


# --------------------------------------------------------------------------- operators: rules


def test_clean_operator_is_unchanged():
    o = op("""(:action pick :parameters (?x - item ?r - room)
        :precondition (and (at-robot ?r) (at ?x ?r) (hand-empty))
        :effect (and (holding ?x) (not (at ?x ?r)) (not (hand-empty))))""")
    r = repair_operator(o, WORKSHOP)
    assert r.ok and r.operator == o and not r.changed and r.rejected_reason is None


def test_unknown_predicate_wrong_arity_and_unknown_constant_are_dropped():
    o = op("""(:action a :parameters (?x - item ?r - room)
        :precondition (and (at-robot ?r) (teleporter ?r) (at ?x) (kind-of ?x Widget) (at ?x ?r))
        :effect (and (holding ?x) (not (at ?x ?r))))""")
    r = repair_operator(o, WORKSHOP)
    assert r.ok
    assert reasons(r) == ["unknown-predicate", "wrong-arity", "unknown-constant"]
    assert r.operator.precondition == And((Atom("at-robot", ("?r",)), Atom("at", ("?x", "?r"))))
    assert all(d.item and d.detail for d in r.drops)


def test_case_is_mapped_to_canonical_spelling():
    o = op("""(:action a :parameters (?x - part ?r - room)
        :precondition (and (AT-ROBOT ?r) (at ?x ?r) (Kind-Of ?x gear))
        :effect (and (holding ?x) (not (at ?x ?r))))""")
    r = repair_operator(o, WORKSHOP)
    assert r.ok and not r.drops
    assert sorted(fix_reasons(r)) == ["constant-case", "predicate-case", "predicate-case"]
    assert Atom("kind-of", ("?x", "Gear")) in r.operator.precondition.args
    assert Atom("at-robot", ("?r",)) in r.operator.precondition.args


def test_ill_typed_constant_is_dropped():
    o = op("""(:action a :parameters (?x - part ?r - room)
        :precondition (and (at ?x ?r) (kind-of ?x Hall))
        :effect (and (holding ?x) (not (at ?x ?r))))""")
    r = repair_operator(o, WORKSHOP)
    assert reasons(r) == ["ill-typed"]
    assert "Hall" in r.drops[0].item


def test_type_conflict_drops_the_later_literal_first_use_wins():
    # ?t is a room by its first use; (holding ?t) needs an item -> that literal goes
    o = op("""(:action a :parameters (?t - room ?x - item)
        :precondition (and (at-robot ?t) (holding ?t) (at ?x ?t))
        :effect (and (holding ?x) (not (at ?x ?t))))""")
    r = repair_operator(o, WORKSHOP)
    assert reasons(r) == ["type-conflict"]
    assert r.drops[0].item == "(holding ?t)"
    assert r.operator.parameters == (Param("?t", "room"), Param("?x", "item"))


def test_parameters_recomputed_retyped_added_and_unused_dropped():
    # declared: ?r wrongly typed, ?unused unused; ?x used but not declared
    o = op("""(:action a :parameters (?r - item ?unused - room ?r - room)
        :precondition (and (at-robot ?r) (at ?x ?r))
        :effect (and (holding ?x) (not (at ?x ?r))))""")
    r = repair_operator(o, WORKSHOP)
    assert r.ok
    assert r.operator.parameters == (Param("?r", "room"), Param("?x", "item"))
    assert sorted(reasons(r)) == ["duplicate-parameter", "unused-parameter"]
    assert sorted(fix_reasons(r)) == ["parameter-added", "parameter-retyped"]


def test_declared_subtype_is_kept_and_types_get_more_specific():
    # (at ?x ?r) makes ?x an item, (kind-of ?x Gear) narrows it to part
    o = op("""(:action a :parameters (?x ?r - room)
        :precondition (and (at ?x ?r) (kind-of ?x Gear))
        :effect (and (holding ?x) (not (at ?x ?r))))""")
    r = repair_operator(o, WORKSHOP)
    assert r.operator.parameters[0] == Param("?x", "part")
    # a declared tool where item is needed is more specific: kept
    o2 = op("""(:action b :parameters (?x - tool ?r - room)
        :precondition (and (at ?x ?r)) :effect (and (holding ?x) (not (at ?x ?r))))""")
    r2 = repair_operator(o2, WORKSHOP)
    assert r2.operator == o2 and not r2.changed


def test_part_and_tool_uses_conflict():
    o = op("""(:action a :parameters (?x - item)
        :precondition (and (kind-of ?x Gear) (sharp ?x)) :effect (and (holding ?x)))""")
    r = repair_operator(o, WORKSHOP)
    assert reasons(r) == ["type-conflict"] and r.drops[0].item == "(sharp ?x)"


def test_static_predicates_in_effects_are_dropped_only_when_named():
    o = op("""(:action a :parameters (?a - room ?b - room)
        :precondition (and (at-robot ?a)) :effect (and (at-robot ?b) (not (at-robot ?a)) (connected ?a ?b)))""")
    assert repair_operator(o, WORKSHOP).operator == o
    r = repair_operator(o, WORKSHOP, static_predicates={"CONNECTED"})
    assert reasons(r) == ["static-in-effect"]
    assert Literal(Atom("connected", ("?a", "?b"))) not in r.operator.effects


def test_minecraft_object_of_type_is_not_static_but_tiles_are():
    # crafting changes object-of-type (Hypothetical -> product): it must stay in effects
    gt = ground_truth_library()
    craft = gt.get("craft-wood-plank")
    r = repair_operator(craft, MC, static_predicates=STATIC_PREDICATES, max_arity=9)
    assert r.operator == craft
    assert "object-of-type" not in STATIC_PREDICATES and "tile-up" in STATIC_PREDICATES


def test_duplicate_and_contradictory_effects():
    o = op("""(:action a :parameters (?x - item ?r - room)
        :precondition (and (at ?x ?r) (holding ?x))
        :effect (and (holding ?x) (holding ?x) (not (holding ?x)) (not (at ?x ?r))))""")
    r = repair_operator(o, WORKSHOP)
    assert sorted(reasons(r)) == ["contradictory-effect", "duplicate-effect"]
    assert r.operator.effects == (Literal(Atom("holding", ("?x",))), Literal(Atom("at", ("?x", "?r")), False))


def test_no_valid_effect_is_rejected():
    o = op("""(:action a :parameters (?a - room ?b - room)
        :precondition (at-robot ?a) :effect (and (connected ?a ?b) (flies ?a)))""")
    r = repair_operator(o, WORKSHOP, static_predicates={"connected"})
    assert not r.ok and r.rejected_reason == "no-valid-effect"
    assert sorted(reasons(r)) == ["static-in-effect", "unknown-predicate", "unused-parameter"]


def test_arity_limit_is_configurable():
    params = " ".join(f"?x{i} - item" for i in range(8))
    eff = " ".join(f"(holding ?x{i})" for i in range(8))
    o = op(f"(:action big :parameters ({params}) :precondition (and) :effect (and {eff}))")
    r7 = repair_operator(o, WORKSHOP)
    assert r7.rejected_reason == "over-arity" and "8 parameters > 7" in r7.rejected_detail
    assert repair_operator(o, WORKSHOP, max_arity=8).ok


def test_unbalanced_delete_reject_drop_or_off():
    o = op("""(:action a :parameters (?x - item ?r - room)
        :precondition (and (at-robot ?r)) :effect (and (holding ?x) (not (at ?x ?r))))""")
    r = repair_operator(o, WORKSHOP)
    assert r.rejected_reason == "unbalanced" and "(not (at ?x ?r))" in r.rejected_detail
    d = repair_operator(o, WORKSHOP, balance="drop")
    assert d.ok and reasons(d) == ["unbalanced-delete"] and d.operator.effects == (Literal(Atom("holding", ("?x",))),)
    assert repair_operator(o, WORKSHOP, balance="off").operator == o
    with pytest.raises(ValueError):
        repair_operator(o, WORKSHOP, balance="maybe")


def test_contradictory_precondition_is_rejected():
    o = op("""(:action a :parameters (?x - item)
        :precondition (and (holding ?x) (not (holding ?x))) :effect (and (hand-empty)))""")
    assert repair_operator(o, WORKSHOP).rejected_reason == "contradictory-precondition"


def test_quantified_precondition_kept_when_well_typed():
    o = op("""(:action a :parameters (?r - room)
        :precondition (and (at-robot ?r) (forall (?y - item) (not (at ?y ?r))) (exists (?q) (connected ?r ?q)))
        :effect (and (hand-empty)))""")
    r = repair_operator(o, WORKSHOP)
    assert r.ok
    pre = r.operator.precondition
    assert isinstance(pre.args[1], Forall) and pre.args[1].variables == (Param("?y", "item"),)
    # the untyped exists variable is typed from its use
    assert isinstance(pre.args[2], Exists) and pre.args[2].variables == (Param("?q", "room"),)
    assert fix_reasons(r) == ["variable-retyped"]


def test_quantifier_losing_its_body_or_variables():
    o = op("""(:action a :parameters (?r - room)
        :precondition (and (at-robot ?r) (exists (?y - item) (glows ?y)) (exists (?z - item) (at-robot ?r)))
        :effect (and (hand-empty)))""")
    r = repair_operator(o, WORKSHOP)
    assert r.operator.precondition == And((Atom("at-robot", ("?r",)), Atom("at-robot", ("?r",))))
    assert sorted(reasons(r)) == ["unknown-predicate", "unused-variable"]


def test_negation_and_disjunction_lose_dropped_parts():
    o = op("""(:action a :parameters (?x - item ?r - room)
        :precondition (and (not (glows ?x)) (or (hand-empty) (shiny ?x)) (or (shiny ?r)) (at ?x ?r))
        :effect (and (holding ?x) (not (at ?x ?r))))""")
    r = repair_operator(o, WORKSHOP)
    assert r.operator.precondition == And((Or((Atom("hand-empty"),)), Atom("at", ("?x", "?r"))))
    assert reasons(r) == ["unknown-predicate"] * 3


def test_equality_only_with_the_requirement():
    o = op("""(:action a :parameters (?a - room ?b - room)
        :precondition (and (at-robot ?a) (not (= ?a ?b))) :effect (and (at-robot ?b) (not (at-robot ?a))))""")
    assert reasons(repair_operator(o, WORKSHOP)) == ["unknown-predicate"]
    eq = Vocabulary(WORKSHOP.name, WORKSHOP.types, WORKSHOP.constants, WORKSHOP.predicates, (":strips", ":equality"))
    r = repair_operator(o, eq)
    assert r.operator == o and not r.changed


def test_published_style_empty_parameters_get_recomputed():
    # the published Mining run: ":parameters ()" with variables used in the body
    o = op("""(:action move-right :parameters ()
        :precondition (and (agent-at ?t1) (tile-right ?t1 ?t2))
        :effect (and (agent-at ?t2) (not (agent-at ?t1))))""")
    r = repair_operator(o, MC, static_predicates=STATIC_PREDICATES)
    assert r.ok and r.operator.parameters == (Param("?t1", "tile"), Param("?t2", "tile"))
    assert fix_reasons(r) == ["parameter-added", "parameter-added"]


# --------------------------------------------------------------------------- the reference operators


def test_generated_ground_truth_passes_unchanged():
    for o in ground_truth_library():
        r = repair_operator(o, MC, static_predicates=STATIC_PREDICATES, max_arity=9)
        assert r.ok and r.operator == o and not r.changed, (o.name, r)


def test_reference_29_operators_pass_unchanged(reference_domain_text):
    domain = parse_domain(reference_domain_text)
    assert len(domain.library) == 29
    max_params = max(o.arity for o in domain.library)
    assert max_params == 8  # within the crafting run's limit of 9, over the mining run's 7
    for o in domain.library:
        r = repair_operator(o, domain.vocabulary, static_predicates=STATIC_PREDICATES, max_arity=9)
        assert r.ok and r.operator == o and not r.changed, (o.name, r)
    over = [o.name for o in domain.library if repair_operator(o, domain.vocabulary).rejected_reason == "over-arity"]
    assert over and all(o.startswith("craft-") for o in over)


def test_crafting_run_used_arity_limit_9(shared_data):
    run = shared_data / "ada-reference/generated/_cw_v20230829_crafting_only_final_generated"
    assert "--maximum_operator_arity 9" in (run / "command_args.txt").read_text()


# --------------------------------------------------------------------------- goals


MINING_OBJECTS = {"o4": "object", "o17": "object", "i3": "inventory", "t1": "tile"}


def test_goal_clean_is_unchanged():
    g = parse_formula("(and (inventory-holding i3 o17) (object-of-type o17 Wood))")
    r = repair_goal(g, MC, MINING_OBJECTS)
    assert r.ok and r.goal == g and not r.changed


def test_goal_unknown_object_ill_typed_and_case():
    g = parse_formula("(and (inventory-holding i4 o17) (object-of-type o17 wood) (agent-at o4) (inventory-holding I3 o17))")
    r = repair_goal(g, MC, MINING_OBJECTS)
    assert reasons(r) == ["unknown-constant", "ill-typed"]
    assert r.goal == And((Atom("object-of-type", ("o17", "Wood")), Atom("inventory-holding", ("i3", "o17"))))
    assert sorted(fix_reasons(r)) == ["constant-case", "constant-case"]


def test_goal_exists_variables_typed_and_free_variables_closed():
    g = parse_formula("(exists (?i ?o) (and (inventory-holding ?i ?o) (object-of-type ?o Paper)))")
    r = repair_goal(g, MC, MINING_OBJECTS)
    assert r.goal.variables == (Param("?i", "inventory"), Param("?o", "object"))
    free = parse_formula("(and (inventory-holding ?i ?o) (object-of-type ?o Paper))")
    rf = repair_goal(free, MC, MINING_OBJECTS)
    assert isinstance(rf.goal, Exists) and rf.goal.variables == (Param("?i", "inventory"), Param("?o", "object"))
    assert fix_reasons(rf) == ["existential-closure"]
    rn = repair_goal(free, MC, MINING_OBJECTS, close_free_variables=False)
    assert rn.rejected_reason == "empty-goal" and reasons(rn) == ["free-variable", "free-variable"]


def test_goal_empty_or_contradictory_is_rejected():
    r = repair_goal(parse_formula("(and (holding-magic o17) (has i3 o17))"), MC, MINING_OBJECTS)
    assert not r.ok and r.rejected_reason == "empty-goal" and len(r.drops) == 2
    assert repair_goal(parse_formula("(and)"), MC, MINING_OBJECTS).rejected_reason == "empty-goal"
    c = repair_goal(parse_formula("(and (inventory-empty i3) (not (inventory-empty i3)))"), MC, MINING_OBJECTS)
    assert c.rejected_reason == "contradictory-goal"


def test_goal_objects_from_a_problem():
    problem = parse_problem("""(define (problem p) (:domain d) (:objects o1 - object i1 - inventory t1 - tile)
        (:init (agent-at t1)) (:goal (inventory-holding i1 o1)))""")
    assert repair_goal(problem.goal, MC, problem).goal == problem.goal
    assert repair_goal(problem.goal, MC, problem.objects).goal == problem.goal


# --------------------------------------------------------------------------- properties

PREDICATE_NAMES = [p.name for p in MC.predicates] + ["glows", "Agent-At", "OBJECT-AT"]
TERMS = ["?t", "?x", "?i", "?target", "?new", "Wood", "wood", "Hypothetical", "o17", "Teleporter"]


@st.composite
def corrupted_operators(draw):
    base = draw(st.sampled_from(ground_truth_library().operators))
    params = list(base.parameters)
    pre = list(base.precondition.args) if isinstance(base.precondition, And) else [base.precondition]
    effects = list(base.effects)
    for _ in range(draw(st.integers(0, 6))):
        kind = draw(st.integers(0, 9))
        if kind == 0 and pre:  # delete a precondition conjunct
            pre.pop(draw(st.integers(0, len(pre) - 1)))
        elif kind == 1 and effects:
            effects.pop(draw(st.integers(0, len(effects) - 1)))
        elif kind == 2:  # a random atom in the precondition
            n = draw(st.integers(0, 3))
            pre.append(Atom(draw(st.sampled_from(PREDICATE_NAMES)), tuple(draw(st.sampled_from(TERMS)) for _ in range(n))))
        elif kind == 3:  # a random effect
            n = draw(st.integers(0, 3))
            a = Atom(draw(st.sampled_from(PREDICATE_NAMES)), tuple(draw(st.sampled_from(TERMS)) for _ in range(n)))
            effects.append(Literal(a, draw(st.booleans())))
        elif kind == 4 and params:  # retype a parameter
            i = draw(st.integers(0, len(params) - 1))
            params[i] = Param(params[i].name, draw(st.sampled_from(["tile", "object", "inventory", "object-type", "gizmo"])))
        elif kind == 5 and params:
            params.pop(draw(st.integers(0, len(params) - 1)))
        elif kind == 6:
            params.append(Param(draw(st.sampled_from(TERMS[:5])), draw(st.sampled_from(["tile", "object"]))))
        elif kind == 7 and pre:  # wrap a conjunct in a quantifier / negation / disjunction
            i = draw(st.integers(0, len(pre) - 1))
            wrap = draw(st.integers(0, 2))
            if wrap == 0:
                pre[i] = Exists((Param("?x", draw(st.sampled_from(["object", "tile"]))),), pre[i])
            elif wrap == 1:
                pre[i] = Not(pre[i])
            else:
                pre[i] = Or((pre[i], Atom("glows", ("?x",))))
        elif kind == 8 and effects:  # swap the arguments of an effect
            i = draw(st.integers(0, len(effects) - 1))
            e = effects[i]
            effects[i] = Literal(Atom(e.atom.predicate, tuple(reversed(e.atom.args))), e.positive)
        elif kind == 9:
            effects.append(Literal(Atom("tile-up", ("?t", "?new")), True))
    return Operator(base.name, tuple(params), And(tuple(pre)), tuple(effects))


SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(corrupted_operators(), st.sampled_from(["reject", "drop", "off"]), st.integers(2, 9))
def test_operator_repair_never_crashes_records_reasons_and_is_idempotent(o, balance, max_arity):
    kw = dict(static_predicates=STATIC_PREDICATES, max_arity=max_arity, balance=balance)
    r = repair_operator(o, MC, **kw)
    assert all(isinstance(d, Drop) and d.reason in DROP_REASONS and d.item for d in r.drops)
    assert all(f.reason in FIX_REASONS and f.item for f in r.fixes)
    assert (r.rejected_reason is None) == r.ok
    if r.rejected_reason is not None:
        assert r.rejected_reason in REJECT_REASONS and r.rejected_detail
    else:
        again = repair_operator(r.operator, MC, **kw)
        assert again.operator == r.operator and not again.changed
        # the result is well formed: parameters are exactly the free variables, each once
        from ada.core import free_variables
        used = set(free_variables(r.operator.precondition))
        for e in r.operator.effects:
            used.update(a for a in e.atom.args if a.startswith("?"))
        assert {p.name for p in r.operator.parameters} == used
        assert len(r.operator.parameters) <= max_arity and r.operator.effects


@st.composite
def corrupted_goals(draw):
    n = draw(st.integers(1, 5))
    atoms = []
    for _ in range(n):
        k = draw(st.integers(0, 3))
        atoms.append(Atom(draw(st.sampled_from(PREDICATE_NAMES)),
                          tuple(draw(st.sampled_from(TERMS + ["i3", "t1", "o4", "I3"])) for _ in range(k))))
    body = And(tuple(atoms))
    if draw(st.booleans()):
        body = Exists((Param("?x", draw(st.sampled_from(["object", "inventory", "thing"]))),), body)
    return body


@SETTINGS
@given(corrupted_goals(), st.booleans())
def test_goal_repair_never_crashes_and_is_idempotent(g, close):
    r = repair_goal(g, MC, MINING_OBJECTS, close_free_variables=close)
    assert all(d.reason in DROP_REASONS for d in r.drops) and all(f.reason in FIX_REASONS for f in r.fixes)
    if r.ok:
        again = repair_goal(r.goal, MC, MINING_OBJECTS, close_free_variables=close)
        assert again.goal == r.goal and not again.changed
    else:
        assert r.rejected_reason in REJECT_REASONS


# --------------------------------------------------------------------------- the published completions


def _published(shared_data: Path, run: str, kind: str):
    root = shared_data / "ada-reference/generated" / run
    for it in sorted(p for p in root.iterdir() if p.is_dir()):
        for f in it.glob(f"*_codex_{kind}.json"):
            yield it.name, json.loads(f.read_text())


def test_repair_of_published_operator_definitions(shared_data):
    """Every published Mining/Crafting definition parses; repair accepts most and explains the rest."""
    from ada.prompts.operators import parse_operator_completion

    counts: dict[str, int] = {}
    for run, limit in (("_cw_v20230204_mining_only_final_generated", 7), ("_cw_v20230829_crafting_only_final_generated", 9)):
        for _, data in _published(shared_data, run, "operators"):
            for name, entry in data.items():
                for text in entry["codex_output"]:
                    for d in parse_operator_completion(text, name).definitions:
                        r = repair_operator(d, MC, static_predicates=STATIC_PREDICATES, max_arity=limit)
                        counts[r.rejected_reason or "ok"] = counts.get(r.rejected_reason or "ok", 0) + 1
                        again = repair_operator(r.value, MC, static_predicates=STATIC_PREDICATES, max_arity=limit) if r.ok else None
                        assert again is None or not again.changed
    assert sum(counts.values()) == 138
    assert counts["ok"] >= 100
    assert set(counts) <= {"ok"} | REJECT_REASONS


def test_reference_alfred_operators_need_balance_off(shared_data):
    """The reference ALFRED domain's Put operators delete (holdsAny ?a) without requiring it (it is
    implied by (holds ?a ?o) only through an invariant), so ALFRED runs repair with balance="off":
    then all 12 reference operators pass unchanged."""
    from ada.pddl import parse_vocabulary
    from ada.prompts.operators import read_operator_blocks

    text = (shared_data / "ada-reference/data/domains/alfred_linearized.pddl").read_text()
    vocab = parse_vocabulary(text)
    ops, errors = read_operator_blocks(text)
    assert len(ops) == 12 and not errors
    for o, _ in ops:
        r = repair_operator(o, vocab, max_arity=9, balance="off")
        assert r.ok and r.operator == o and not r.changed, o.name
    rejected = sorted(o.name for o, _ in ops if repair_operator(o, vocab, max_arity=9).rejected_reason == "unbalanced")
    assert rejected == ["PutObjectInReceptacle", "PutObjectInReceptacleObject"]


# ----------------------------------------------------------------------------- placeholders in goals

def test_a_goal_requiring_a_placeholder_constant_is_rejected_with_its_reason():
    from ada.envs.minecraft.vocabulary import vocabulary
    from ada.pddl import parse_formula
    from ada.learner.repair import PLACEHOLDER_IN_GOAL

    vocab = vocabulary()
    objects = {"i5": "inventory", "o24": "object"}
    marks = {"Hypothetical": "is the type of an object that does not exist yet"}
    bad = parse_formula("(and (inventory-holding i5 o24) (object-of-type o24 Hypothetical))")
    r = repair_goal(bad, vocab, objects, placeholders=marks)
    assert r.goal is None and r.rejected_reason == PLACEHOLDER_IN_GOAL
    assert "Hypothetical" in r.rejected_detail and "does not exist" in r.rejected_detail
    # without the environment's placeholders the goal is well-formed (Hypothetical is declared)
    assert repair_goal(bad, vocab, objects).goal is not None
    # requiring that an object is *not* a placeholder is fine, inside an existential too
    ok = parse_formula("(exists (?o - object) (and (inventory-holding i5 ?o) (not (object-of-type ?o Hypothetical))))")
    assert repair_goal(ok, vocab, objects, placeholders=marks).goal is not None
    nested = parse_formula("(exists (?o - object) (and (inventory-holding i5 ?o) (object-of-type ?o Hypothetical)))")
    assert repair_goal(nested, vocab, objects, placeholders=marks).rejected_reason == PLACEHOLDER_IN_GOAL


def test_a_disjunction_requires_a_placeholder_only_when_every_disjunct_does():
    from ada.envs.minecraft.vocabulary import vocabulary
    from ada.pddl import parse_formula
    from ada.learner.repair import PLACEHOLDER_IN_GOAL

    vocab = vocabulary()
    objects = {"i5": "inventory", "o24": "object", "o3": "object"}
    marks = {"Hypothetical": "is the type of an object that does not exist yet"}

    def reason(text: str) -> str | None:
        return repair_goal(parse_formula(text), vocab, objects, placeholders=marks).rejected_reason

    # (or A P): may hold through A
    assert reason("(or (inventory-holding i5 o3) (object-of-type o24 Hypothetical))") is None
    # every disjunct needs a placeholder
    assert reason("(or (object-of-type o3 Hypothetical) (object-of-type o24 Hypothetical))") == PLACEHOLDER_IN_GOAL
    # De Morgan: (not (and (not P) A)) is (or P (not A)), which may hold through (not A)
    assert reason("(not (and (not (object-of-type o24 Hypothetical)) (inventory-holding i5 o3)))") is None
    # (not (or (not P) A)) is (and P (not A)): P is required
    assert reason("(not (or (not (object-of-type o24 Hypothetical)) (inventory-holding i5 o3)))") == PLACEHOLDER_IN_GOAL


def test_the_minecraft_environment_declares_hypothetical_a_placeholder():
    from ada.envs.registry import environment_for

    assert dict(environment_for("compositional").goal_placeholders).keys() == {"Hypothetical"}
