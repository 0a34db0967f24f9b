"""Unsolvability proofs by single-object projection (ada/planning/lifted/projection.py): sound
against brute force on random tasks, and the hopeless Mini Minecraft goal they were built for."""

from __future__ import annotations

import random

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ada.core.domain import Domain, Library, Operator, Predicate, TypeDecl, Vocabulary
from ada.core.formula import And, Atom, Literal, Not, Param
from ada.core.problem import Problem
from ada.planning.base import PlanStatus
from ada.planning.lifted import LiftedPlanner
from ada.planning.lifted.normalize import normalize
from ada.planning.lifted.pigeonhole import prune_never_applicable
from ada.planning.lifted.projection import refute
from ada.planning.lifted.relevance import relevant_operators

from test_planning_lifted import brute_force, random_task


def _refute(domain, problem, with_reachable: bool = False):
    task = prune_never_applicable(normalize(domain, problem))
    ops = relevant_operators(task)
    if not with_reachable:
        return refute(task, ops)
    # as the planner calls it: with the grounded task's relaxed-reachable atoms
    from ada.planning.budget import WorkMeter
    from ada.planning.lifted.grounding import ground

    gtask = ground(task, ops, WorkMeter("grounding", 10**9, float("inf")))
    return refute(task, ops, reachable=frozenset(gtask.atoms) | frozenset(gtask.static_true))


@settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_a_refuted_goal_has_no_plan(seed):
    domain, problem = random_task(random.Random(seed))
    for with_reachable in (False, True):
        refutation, work = _refute(domain, problem, with_reachable)
        assert work >= 0
        if refutation is not None:
            assert brute_force(domain, problem) is None, (with_reachable, refutation, domain.to_pddl(), problem.to_pddl())


def test_random_unsolvable_tasks_are_often_refuted():
    # the property above would pass for a prover that never proves anything: this one counts
    refuted = unsolvable = 0
    for seed in range(400):
        domain, problem = random_task(random.Random(seed))
        if brute_force(domain, problem) is None:
            unsolvable += 1
            refuted += _refute(domain, problem)[0] is not None
    assert unsolvable > 50
    assert refuted > unsolvable // 2, (refuted, unsolvable)


# A token world: a token is either unmade (``blank``) or made and held; making it deletes ``blank``,
# spending it adds ``blank`` back and drops it. "Hold the token while it is blank" is reachable in
# the delete relaxation, never in fact — the shape of Mini Minecraft's "hold o24 while o24 is
# Hypothetical".
TOKEN_VOCAB = Vocabulary(
    "tokens", (TypeDecl("token"), TypeDecl("hand")), (),
    (Predicate("blank", (Param("?t", "token"),)), Predicate("held", (Param("?h", "hand"), Param("?t", "token"))),
     Predicate("free", (Param("?h", "hand"),))),
    (":strips", ":typing", ":negative-preconditions"))
MAKE = Operator("make", (Param("?h", "hand"), Param("?t", "token")),
                And((Atom("blank", ("?t",)), Atom("free", ("?h",)))),
                (Literal(Atom("held", ("?h", "?t"))), Literal(Atom("blank", ("?t",)), False),
                 Literal(Atom("free", ("?h",)), False)))
SPEND = Operator("spend", (Param("?h", "hand"), Param("?t", "token")),
                 Atom("held", ("?h", "?t")),
                 (Literal(Atom("held", ("?h", "?t")), False), Literal(Atom("blank", ("?t",))),
                  Literal(Atom("free", ("?h",)))))


def _tokens(goal, n_tokens: int = 6, n_hands: int = 3):
    objects = tuple(Param(f"t{i}", "token") for i in range(n_tokens)) + tuple(Param(f"h{i}", "hand") for i in range(n_hands))
    init = frozenset({Atom("blank", (f"t{i}",)) for i in range(n_tokens)} | {Atom("free", (f"h{i}",)) for i in range(n_hands)})
    return Domain(TOKEN_VOCAB, Library((MAKE, SPEND))), Problem("p", "tokens", objects, init, goal)


def test_holding_a_blank_token_is_proved_unsolvable_after_the_first_slice():
    # without symmetry reduction the state space (each token blank or in one of four hands) is
    # far beyond the first slice
    domain, problem = _tokens(And((Atom("held", ("h0", "t0")), Atom("blank", ("t0",)))), n_tokens=7, n_hands=4)
    res = LiftedPlanner(symmetry=False).plan(domain, problem, timeout=120)
    assert res.status is PlanStatus.UNSOLVABLE
    assert "projection onto t0" in res.message
    assert res.evaluated == 128  # the FIFO search's first slice, then the proof
    plain = LiftedPlanner(symmetry=False, prove=False).plan(domain, problem, timeout=120)
    assert plain.status in (PlanStatus.UNSOLVABLE, PlanStatus.LIMIT) and plain.evaluated > 1000


def test_an_existential_goal_is_refuted_for_every_object():
    goal = And((Atom("held", ("h0", "?t")), Atom("blank", ("?t",))))
    from ada.core.formula import Exists

    domain, problem = _tokens(Exists((Param("?t", "token"),), goal))
    refutation, _ = _refute(domain, problem)
    assert refutation is not None and refutation.terms == ("?t",) or refutation.terms[0].startswith("?t")
    assert set(refutation.objects) == {f"t{i}" for i in range(6)}


def test_a_solvable_goal_is_not_refuted():
    domain, problem = _tokens(And((Atom("held", ("h0", "t0")), Not(Atom("blank", ("t0",))))))
    assert _refute(domain, problem)[0] is None
    assert LiftedPlanner().plan(domain, problem, timeout=60).status is PlanStatus.SOLVED


def test_the_proof_is_deterministic_work():
    domain, problem = _tokens(And((Atom("held", ("h1", "t3")), Atom("blank", ("t3",)))), n_tokens=9)
    a, b = _refute(domain, problem), _refute(domain, problem)
    assert a == b and a[0] is not None


def test_a_projection_over_its_state_bound_proves_nothing(monkeypatch):
    import ada.planning.lifted.projection as P

    domain, problem = _tokens(And((Atom("held", ("h0", "t0")), Atom("blank", ("t0",)))))
    monkeypatch.setattr(P, "MAX_STATES", 1)
    assert _refute(domain, problem)[0] is None


def test_reachable_atoms_and_inequalities_refute_a_recipe_needing_two_of_a_kind():
    # combine needs two *different* objects of kind x; only o0 is (and can ever be) of kind x.
    # Relaxed reachability joins ?a and ?b separately, so (made o0) is relaxed-reachable; the
    # projection onto o0 alone drops (kind-x ?b); with the reachable atoms and the inequality, no
    # instance of combine exists.
    vocab = Vocabulary("kinds", (TypeDecl("item"),), (),
                       (Predicate("kind-x", (Param("?o", "item"),)), Predicate("made", (Param("?o", "item"),))),
                       (":strips", ":typing", ":negative-preconditions", ":equality"))
    combine = Operator("combine", (Param("?a", "item"), Param("?b", "item")),
                       And((Atom("kind-x", ("?a",)), Atom("kind-x", ("?b",)), Not(Atom("=", ("?a", "?b"))))),
                       (Literal(Atom("made", ("?a",))),))
    # bless makes kind-x a fluent (so pigeonhole pruning, which reads static kinds, does not apply)
    bless = Operator("bless", (Param("?o", "item"),), Atom("made", ("?o",)), (Literal(Atom("kind-x", ("?o",))),))
    objects = tuple(Param(f"o{i}", "item") for i in range(3))
    problem = Problem("p", "kinds", objects, frozenset({Atom("kind-x", ("o0",))}), Atom("made", ("o0",)))
    domain = Domain(vocab, Library((combine, bless)))
    assert brute_force(domain, problem) is None
    assert _refute(domain, problem)[0] is None
    refutation, _ = _refute(domain, problem, with_reachable=True)
    assert refutation is not None and refutation.objects == ("o0",)
