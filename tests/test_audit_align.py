"""Parameter and operator alignment."""

from __future__ import annotations

from ada.audit.align import align_parameters, learned_base, match_operator, name_score
from ada.audit.normal import normalize
from ada.audit.truth import ground_truth
from ada.core import Library
from ada.pddl import parse_operator

MC = ground_truth("mining")
V = MC.vocabulary


def n(text: str):
    return normalize(parse_operator(text), V)


def test_renamed_parameters_map_back_bijectively():
    truth = MC.library.get("mine-wood")
    text = truth.to_pddl(indent="")
    for old, new in (("?toolinv", "?a"), ("?targetinv", "?b"), ("?tool", "?c"), ("?target", "?d"), ("?x", "?e"), ("?t", "?f")):
        text = text.replace(old + " ", new + " ").replace(old + ")", new + ")")
    al = align_parameters(n(text), normalize(truth, V))
    assert dict(al.mapping) == {"?a": "?toolinv", "?b": "?targetinv", "?c": "?tool", "?d": "?target", "?e": "?x", "?f": "?t"}
    assert al.matched == normalize(truth, V).size() and al.exhaustive and al.near == 0


def test_second_pass_pairs_a_parameter_up_to_constants():
    truth = normalize(parse_operator("(:action m :parameters (?t - tile ?x - object) :precondition (and (agent-at ?t) "
                                     "(object-at ?x ?t) (object-of-type ?x Tree)) :effect (and (not (agent-at ?t))))"), V)
    learned = n("(:action m :parameters (?t - tile ?y - object) :precondition (and (agent-at ?t) "
                "(object-of-type ?y Sheep)) :effect (and (not (agent-at ?t))))")
    al = align_parameters(learned, truth)
    assert dict(al.mapping) == {"?t": "?t", "?y": "?x"} and al.matched == 2 and al.near == 1


def test_search_limit_is_a_count_and_is_reported():
    truth = normalize(MC.library.get("craft-bed"), V)
    learned = truth
    full = align_parameters(learned, truth)
    cut = align_parameters(learned, truth, max_nodes=3)
    assert full.exhaustive and not cut.exhaustive
    assert cut == align_parameters(learned, truth, max_nodes=3)  # deterministic


def test_names():
    assert learned_base("mine-wood_2") == "mine-wood" and learned_base("mine-wood#it0.def1") == "mine-wood"
    assert learned_base("mine-wool1") == "mine-wool1"
    assert name_score("mine-wool1_0", "mine-wool1") == 2 and name_score("mine-wool_0", "mine-wool2") == 1
    assert name_score("chop-wood_0", "mine-wood") == 0


def test_alignment_by_what_it_produces_then_preconditions_then_name():
    lib = MC.library
    # the sword rule for wool, proposed as "mine-wool1": it stands for mine-wool2
    m = match_operator(lib.get("mine-wool2").renamed("mine-wool1_0"), lib, V)
    assert m.truth == "mine-wool2" and m.basis == "effects" and m.scores.perfect
    # no tool at all: both wool rules are as good; the name decides
    from ada.core import And, Operator, conjuncts

    w = lib.get("mine-wool2")
    pre = And(tuple(c for c in conjuncts(w.precondition) if "Sword" not in c.to_pddl()))
    toolless = Operator("mine-wool2_0", w.parameters, pre, w.effects)
    assert match_operator(toolless, lib, V).truth == "mine-wool2"
    assert match_operator(toolless.renamed("mine-wool1_0"), lib, V).truth == "mine-wool1"
    assert match_operator(toolless.renamed("shear_0"), lib, V).truth == "mine-wool1"  # then the truth's order


def test_no_shared_effect_aligns_by_name_or_not_at_all():
    lib = Library((MC.library.get("move-to"),))
    odd = parse_operator("(:action move-to_0 :parameters (?t - tile) :precondition (and (agent-at ?t)) "
                         ":effect (and (inventory-empty ?t)))")
    m = match_operator(odd, lib, V)
    assert m.truth == "move-to" and m.basis == "name"
    assert match_operator(odd.renamed("jump_0"), lib, V).truth is None
