"""ada.pddl.requirements: the requirement flags a text uses, and the ones it does not declare."""

from __future__ import annotations

from ada.core.domain import Domain, Library, Operator, Predicate, TypeDecl, Vocabulary
from ada.core.formula import And, Atom, Exists, Forall, Not, Or, Param
from ada.core.problem import Problem
from ada.pddl.requirements import expand, missing_requirements, used_requirements

P = Param
VOCAB = Vocabulary("d", (TypeDecl("t"),), (), (Predicate("p", (P("?x", "t"),)), Predicate("q")), (":strips",))


def _domain(pre, requirements=(":strips",)) -> Domain:
    v = Vocabulary(VOCAB.name, VOCAB.types, VOCAB.constants, VOCAB.predicates, requirements)
    return Domain(v, Library((Operator("o", (P("?a", "t"), P("?b", "t")), pre, ()),)))


def test_each_construct_needs_its_flag():
    a = Atom("p", ("?a",))
    cases = {
        a: (":strips", ":typing"),
        Not(a): (":strips", ":typing", ":negative-preconditions"),
        Not(And((a, Atom("q")))): (":strips", ":typing", ":disjunctive-preconditions"),
        Or((a, Atom("q"))): (":strips", ":typing", ":disjunctive-preconditions"),
        Not(Atom("=", ("?a", "?b"))): (":strips", ":typing", ":negative-preconditions", ":equality"),
        Exists((P("?z", "t"),), Atom("p", ("?z",))): (":strips", ":typing", ":existential-preconditions"),
        Forall((P("?z", "t"),), Atom("p", ("?z",))): (":strips", ":typing", ":universal-preconditions"),
    }
    for pre, want in cases.items():
        assert used_requirements(_domain(pre)) == want, pre


def test_requirements_of_the_text_as_written():
    # (or (not (exists () (q)))) is written (not (q)): no disjunction, no quantifier
    assert used_requirements(_domain(Or((Not(Exists((), Atom("q"))),)))) == (":strips", ":typing", ":negative-preconditions")


def test_problems_count_and_untyped_vocabularies_need_no_typing():
    bare = Domain(Vocabulary("d", (), (), (Predicate("q"),), ()))
    assert used_requirements(bare) == (":strips",)
    goal = Forall((P("?z", "t"),), Atom("p", ("?z",)))
    prob = Problem("pr", "d", (P("o", "t"),), frozenset(), goal)
    assert used_requirements(bare, [prob]) == (":strips", ":typing", ":universal-preconditions")


def test_missing_requirements_know_what_adl_and_quantified_imply():
    pre = And((Not(Atom("=", ("?a", "?b"))), Exists((P("?z", "t"),), Atom("p", ("?z",)))))
    assert missing_requirements(_domain(pre)) == (":typing", ":negative-preconditions", ":equality",
                                                  ":existential-preconditions")
    assert missing_requirements(_domain(pre, (":adl",))) == ()
    assert missing_requirements(_domain(pre, (":STRIPS", ":Typing", ":negative-preconditions", ":equality",
                                              ":quantified-preconditions"))) == ()
    assert missing_requirements(_domain(Atom("q"), ())) == (":typing",)  # :strips is implied by nothing
    assert expand([":adl"]) >= {":typing", ":existential-preconditions", ":universal-preconditions"}
