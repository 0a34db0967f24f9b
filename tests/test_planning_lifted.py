"""The lifted planner on random small typed STRIPS tasks (against brute force) and targeted cases."""

from __future__ import annotations

import itertools
import os
import random
import subprocess
import sys
from collections import deque

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ada.core.domain import Domain, Library, Operator, Predicate, TypeDecl, Vocabulary
from ada.core.evaluate import holds
from ada.core.formula import And, Atom, Exists, Formula, Literal, Not, Param
from ada.core.problem import Plan, PlanStep, Problem
from ada.pddl import parse_domain, parse_problem
from ada.planning.base import PlanStatus
from ada.planning.lifted import LiftedPlanner
from ada.planning.validate import apply_step, typed_objects, validate_plan

TYPES = (TypeDecl("ta"), TypeDecl("tb"), TypeDecl("tc", "ta"))


def _pick_args(rng: random.Random, pred: Predicate, terms: list[Param], vocab: Vocabulary):
    args = []
    for p in pred.params:
        cands = [t for t in terms if t.type == p.type or vocab.is_subtype(t.type, p.type)]
        if not cands:
            return None
        args.append(rng.choice(cands).name)
    return tuple(args)


def random_task(rng: random.Random, *, exists_goal: bool | None = None) -> tuple[Domain, Problem]:
    """A random typed STRIPS domain (negative preconditions, equalities, a constant) and problem."""
    n_preds = rng.randint(2, 4)
    type_names = ["ta", "tb", "tc"]
    preds = []
    for i in range(n_preds):
        arity = rng.choice([0, 1, 1, 2, 2])
        preds.append(Predicate(f"p{i}", tuple(Param(f"?a{j}", rng.choice(type_names[:2])) for j in range(arity))))
    constants = (Param("k0", "tb"),) if rng.random() < 0.3 else ()
    vocab = Vocabulary("rand", TYPES, constants, tuple(preds), (":strips", ":typing", ":negative-preconditions"))
    ops = []
    for oi in range(rng.randint(2, 5)):
        params = tuple(Param(f"?x{j}", rng.choice(type_names)) for j in range(rng.randint(0, 3)))
        terms = list(params) + list(constants)
        pre: list[Formula] = []
        for _ in range(rng.choice([0, 1, 1, 2, 2, 3])):
            p = rng.choice(preds)
            args = _pick_args(rng, p, terms, vocab)
            if args is None:
                continue
            a = Atom(p.name, args)
            pre.append(a if rng.random() < 0.6 else Not(a))
        if len(params) >= 2 and rng.random() < 0.2:
            eq = Atom("=", (params[0].name, params[1].name))
            pre.append(eq if rng.random() < 0.5 else Not(eq))
        effs = []
        for _ in range(rng.randint(1, 3)):
            p = rng.choice(preds)
            args = _pick_args(rng, p, list(params), vocab)
            if args is None:
                continue
            effs.append(Literal(Atom(p.name, args), rng.random() < 0.7 or not effs))
        if not effs:
            continue
        ops.append(Operator(f"op{oi}", params, And(tuple(pre)), tuple(dict.fromkeys(effs))))
    domain = Domain(vocab, Library(tuple(ops)))
    obj_types = ["ta", "tb", "tc"][: rng.randint(2, 3)] + [rng.choice(type_names) for _ in range(rng.randint(0, 2))]
    objects = tuple(Param(f"o{i}", t) for i, t in enumerate(obj_types))
    all_objs = list(objects) + list(constants)
    ground_atoms = []
    for p in preds:
        doms = [[o.name for o in all_objs if o.type == q.type or vocab.is_subtype(o.type, q.type)] for q in p.params]
        for combo in itertools.product(*doms):
            ground_atoms.append(Atom(p.name, combo))
    init = frozenset(a for a in ground_atoms if rng.random() < 0.5)
    problem = Problem("rand-p", "rand", objects, init, And(()))
    # most goals are read off the end of a random walk (solvable, usually not trivially), the rest
    # are random literals (often unsolvable)
    final = set(init)
    if rng.random() < 0.85:
        steps = ground_steps(domain, problem)
        objs = typed_objects(domain, problem)
        state = frozenset(init)
        for _ in range(rng.randint(2, 10)):
            succ = [nxt for st in steps if (nxt := apply_step(domain, objs, state, st)[0]) is not None]
            succ = [x for x in succ if x != state]
            if not succ:
                break
            state = rng.choice(succ)
        final = set(state)
        pool = sorted(final - init) or ground_atoms
        negatives = sorted(set(ground_atoms) - final)
    else:
        pool = ground_atoms
        negatives = ground_atoms
    use_exists = rng.random() < 0.25 if exists_goal is None else exists_goal
    goal: Formula = And(())
    lits: list[Formula] = []
    for _ in range(rng.randint(1, 3)):
        if pool:
            lits.append(rng.choice(pool))
    if negatives and rng.random() < 0.3:
        lits.append(Not(rng.choice(negatives)))
    goal = And(tuple(dict.fromkeys(lits)))
    if use_exists:
        with_args = [a for a in lits if isinstance(a, Atom) and a.args]
        if with_args:
            a = with_args[0]
            o = a.args[0]
            t = next(x.type for x in all_objs if x.name == o)
            body = And(tuple(l.substitute({o: "?g"}) for l in lits))
            goal = Exists((Param("?g", t),), body)
    return domain, Problem("rand-p", "rand", objects, init, goal)


def ground_steps(domain: Domain, problem: Problem) -> list[PlanStep]:
    objs = typed_objects(domain, problem)
    vocab = domain.vocabulary
    out = []
    for op in domain.library:
        doms = [[o for o, t in objs.items() if t == p.type or vocab.is_subtype(t, p.type)] for p in op.parameters]
        for combo in itertools.product(*doms):
            out.append(PlanStep(op.name, tuple(combo)))
    return out


def brute_force(domain: Domain, problem: Problem, max_states: int = 20000) -> Plan | None | str:
    """Shortest plan by breadth-first search over ground states; None if unsolvable; "unknown" if too big."""
    objs = typed_objects(domain, problem)
    steps = ground_steps(domain, problem)
    start = frozenset(problem.init)
    sub = domain.vocabulary.is_subtype
    if holds(problem.goal, start, objs, sub):
        return Plan(())
    parent: dict[frozenset, tuple[frozenset, PlanStep] | None] = {start: None}
    queue = deque([start])
    while queue:
        s = queue.popleft()
        for st in steps:
            nxt, _ = apply_step(domain, objs, s, st)
            if nxt is None or nxt in parent:
                continue
            parent[nxt] = (s, st)
            if holds(problem.goal, nxt, objs, sub):
                plan = []
                cur = nxt
                while parent[cur] is not None:
                    prev, step = parent[cur]  # type: ignore[misc]
                    plan.append(step)
                    cur = prev
                return Plan(tuple(reversed(plan)))
            if len(parent) > max_states:
                return "unknown"
            queue.append(nxt)
    return None


# ----------------------------------------------------------------------------- against brute force

# the second interleaves FIFO and LIFO from the first evaluation (these small tasks rarely reach the
# default first slice), so both tie-breaking rules and their interleaving meet brute force
PLANNERS = [LiftedPlanner(), LiftedPlanner(symmetry=False, dual_heuristic=False, first_slice=1)]


def check_against_brute_force(domain: Domain, problem: Problem) -> None:
    expected = brute_force(domain, problem)
    if expected == "unknown":
        return
    for planner in PLANNERS:
        res = planner.plan(domain, problem, timeout=30)
        if expected is None:
            assert res.status is PlanStatus.UNSOLVABLE, (res, domain.to_pddl(), problem.to_pddl())
        else:
            assert res.status is PlanStatus.SOLVED, (res, domain.to_pddl(), problem.to_pddl())
            report = validate_plan(domain, problem, res.plan)
            assert report.valid, (report.reason, res.plan.to_pddl(), domain.to_pddl(), problem.to_pddl())


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_random_tasks_agree_with_brute_force(seed):
    domain, problem = random_task(random.Random(seed))
    check_against_brute_force(domain, problem)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_random_exists_goals_agree_with_brute_force(seed):
    domain, problem = random_task(random.Random(seed), exists_goal=True)
    check_against_brute_force(domain, problem)


# ----------------------------------------------------------------------------- targeted cases

COUNTER = """
(define (domain counter)
  (:requirements :strips :typing :negative-preconditions)
  (:types slot item)
  (:predicates (free ?s - slot) (holding ?s - slot ?i - item) (at-base ?i - item) (done))
  (:action take :parameters (?s - slot ?i - item)
    :precondition (and (free ?s) (at-base ?i))
    :effect (and (holding ?s ?i) (not (free ?s)) (not (at-base ?i))))
  (:action drop :parameters (?s - slot ?i - item)
    :precondition (and (holding ?s ?i))
    :effect (and (free ?s) (at-base ?i) (not (holding ?s ?i))))
  (:action finish :parameters ()
    :precondition (and (not (done)))
    :effect (and (done)))
)
"""


def counter_problem(n_items: int, n_slots: int, goal: str) -> Problem:
    items = " ".join(f"x{i}" for i in range(n_items))
    slots = " ".join(f"s{i}" for i in range(n_slots))
    init = " ".join(f"(at-base x{i})" for i in range(n_items)) + " " + " ".join(f"(free s{i})" for i in range(n_slots))
    return parse_problem(f"(define (problem c) (:domain counter) (:objects {items} - item {slots} - slot)"
                         f" (:init {init}) (:goal {goal}))")


def test_solves_and_validates_with_symmetric_objects():
    d = parse_domain(COUNTER)
    p = counter_problem(4, 3, "(and (holding s2 x3) (exists (?s - slot) (holding ?s x1)))")
    res = LiftedPlanner().plan(d, p)
    assert res.solved and validate_plan(d, p, res.plan).valid
    assert dict(res.timings).keys() >= {"prune", "ground", "search"}
    assert res.expanded is not None and res.expanded >= 1


def test_unsolvable_by_exhaustion_is_reported():
    # relaxed-reachable (every item can be taken) but three items cannot be held in two slots
    d = parse_domain(COUNTER)
    p = counter_problem(3, 2, "(and (holding s0 x0) (holding s1 x1) (exists (?s - slot) (holding ?s x2)))")
    for planner in PLANNERS:
        res = planner.plan(d, p, timeout=30)
        assert res.status is PlanStatus.UNSOLVABLE and res.plan is None


def test_relaxed_unreachable_goal_is_unsolvable():
    d = parse_domain(COUNTER)
    p = counter_problem(2, 2, "(and (holding s0 x0) (not (at-base x0)) (holding s1 x0))")
    assert LiftedPlanner().plan(d, p).status is PlanStatus.UNSOLVABLE


def test_negative_precondition_blocks_second_finish():
    d = parse_domain(COUNTER)
    p = counter_problem(1, 1, "(and (done) (holding s0 x0))")
    res = LiftedPlanner().plan(d, p)
    assert res.solved and validate_plan(d, p, res.plan).valid
    assert sum(1 for s in res.plan if s.action == "finish") == 1


def test_disjunctive_and_universal_goals():
    d = parse_domain(COUNTER)
    p = counter_problem(3, 3, "(or (holding s0 x9-missing) (forall (?i - item) (not (at-base ?i))))")
    res = LiftedPlanner().plan(d, p)
    assert res.solved and validate_plan(d, p, res.plan).valid


def test_empty_goal_gives_empty_plan():
    d = parse_domain(COUNTER)
    p = counter_problem(1, 1, "(and)")
    res = LiftedPlanner().plan(d, p)
    assert res.solved and len(res.plan) == 0


def test_timeout_is_reported_not_raised():
    d = parse_domain(COUNTER)
    p = counter_problem(6, 3, "(and (holding s0 x0) (holding s1 x1) (holding s2 x2))")
    res = LiftedPlanner().plan(d, p, timeout=0.0)
    assert res.status is PlanStatus.TIMEOUT and res.plan is None


def test_unsupported_effect_variable_is_an_error_result():
    d = parse_domain(COUNTER)
    bad = Operator("bad", (Param("?s", "slot"),), And(()), (Literal(Atom("free", ("?nope",)), True),))
    d2 = d.with_library(d.library.with_operators([bad]))
    p = counter_problem(1, 1, "(and (free s0) (done))")
    res = LiftedPlanner().plan(d2, p)
    assert res.status is PlanStatus.ERROR and "nope" in res.message


def test_equality_preconditions():
    d = parse_domain("""
    (define (domain eq) (:types thing)
      (:predicates (marked ?x - thing) (pair ?x - thing ?y - thing))
      (:action mark-other :parameters (?x - thing ?y - thing)
        :precondition (and (marked ?x) (not (= ?x ?y)))
        :effect (and (marked ?y)))
      (:action pair-self :parameters (?x - thing ?y - thing)
        :precondition (and (marked ?x) (= ?x ?y))
        :effect (and (pair ?x ?y))))""")
    p = parse_problem("(define (problem e) (:domain eq) (:objects a b - thing) (:init (marked a))"
                      " (:goal (and (pair b b))))")
    res = LiftedPlanner().plan(d, p)
    assert res.solved and validate_plan(d, p, res.plan).valid
    assert [s.action for s in res.plan] == ["mark-other", "pair-self"]


def _plan_in_subprocess(seed: str) -> str:
    code = (
        "import random, sys; sys.path.insert(0, 'tests');"
        "from test_planning_lifted import random_task, counter_problem, COUNTER;"
        "from ada.pddl import parse_domain; from ada.planning.lifted import LiftedPlanner;"
        "d = parse_domain(COUNTER);"
        "p = counter_problem(5, 3, '(and (holding s2 x4) (exists (?s - slot) (holding ?s x1)))');"
        "print(LiftedPlanner().plan(d, p).plan.to_pddl());"
        "outs = []\n"
        "for k in range(40):\n"
        "    dd, pp = random_task(random.Random(k))\n"
        "    r = LiftedPlanner().plan(dd, pp, timeout=20)\n"
        "    outs.append(r.status.value + ':' + (r.plan.to_pddl() if r.plan else ''))\n"
        "print('|'.join(outs))"
    )
    env = {**os.environ, "PYTHONHASHSEED": seed}
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    return subprocess.run([sys.executable, "-c", code], cwd=root, env=env, capture_output=True,
                          text=True, check=True, timeout=120).stdout


def test_deterministic_across_hash_seeds():
    assert _plan_in_subprocess("1") == _plan_in_subprocess("12345")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(1, 4), st.integers(1, 3), st.lists(st.tuples(st.integers(0, 3), st.integers(0, 3), st.integers(0, 4)),
                                                      min_size=1, max_size=3))
def test_symmetric_counter_tasks_agree_with_brute_force(n_items, n_slots, specs):
    # many interchangeable items and slots: exercises the symmetry reduction's completeness
    lits = []
    for kind, i, s in specs:
        i, s = i % n_items, s % n_slots
        lits.append([f"(holding s{s} x{i})", f"(at-base x{i})", f"(not (free s{s}))",
                     f"(exists (?s - slot) (holding ?s x{i}))", "(done)"][kind])
    p = counter_problem(n_items, n_slots, "(and " + " ".join(lits) + ")")
    check_against_brute_force(parse_domain(COUNTER), p)


def test_operators_with_disjunctive_and_existential_preconditions():
    d = parse_domain("""
    (define (domain q) (:types box key)
      (:predicates (has ?k - key) (open ?b - box) (red ?b - box) (blue ?b - box) (won))
      (:action open-any :parameters (?b - box)
        :precondition (and (exists (?k - key) (has ?k)) (or (red ?b) (blue ?b)))
        :effect (and (open ?b)))
      (:action win :parameters ()
        :precondition (forall (?b - box) (open ?b))
        :effect (and (won))))""")
    p = parse_problem("(define (problem q1) (:domain q) (:objects b1 b2 - box k1 k2 - key)"
                      " (:init (has k2) (red b1) (blue b2)) (:goal (and (won))))")
    res = LiftedPlanner().plan(d, p)
    assert res.solved and validate_plan(d, p, res.plan).valid
    assert all(len(s.args) == (1 if s.action == "open-any" else 0) for s in res.plan)
    p2 = parse_problem("(define (problem q2) (:domain q) (:objects b1 b2 - box k1 - key)"
                       " (:init (has k1) (red b1)) (:goal (and (won))))")
    assert LiftedPlanner().plan(d, p2).status is PlanStatus.UNSOLVABLE


# ----------------------------------------------------------------------------- the heuristic


def _heuristic_at(domain: Domain, problem: Problem):
    """(h, helpful) of the problem's initial state, INF when grounding already proves the goal
    relaxed-unreachable (as the planner does)."""
    from ada.planning.budget import WorkMeter
    from ada.planning.lifted.grounding import ground
    from ada.planning.lifted.heuristic import INF, FFHeuristic
    from ada.planning.lifted.normalize import normalize
    from ada.planning.lifted.pigeonhole import prune_never_applicable
    from ada.planning.lifted.relevance import relevant_operators

    task = prune_never_applicable(normalize(domain, problem))
    ops = relevant_operators(task)
    if not any(o.is_goal for o in ops):
        return INF
    gtask = ground(task, ops, WorkMeter("grounding", 10**9, float("inf")))
    if gtask.goal_id < 0 or not any(g.schema.op.is_goal for g in gtask.operators):
        return INF
    return FFHeuristic(gtask, levels=(0, 1, 2)).evaluate(gtask.init_mask)[0]


def _walk_states(domain: Domain, problem: Problem, rng: random.Random, n: int) -> list[frozenset]:
    objs = typed_objects(domain, problem)
    steps = ground_steps(domain, problem)
    state = frozenset(problem.init)
    out = [state]
    for _ in range(n):
        succ = [nxt for st_ in steps if (nxt := apply_step(domain, objs, state, st_)[0]) is not None]
        if not succ:
            break
        state = rng.choice(succ)
        out.append(state)
    return out


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_heuristic_is_infinite_only_on_true_dead_ends(seed):
    # all three relaxed plans (h_FF, h_1, h_cc; the portfolio uses h_FF and h_cc) are finite exactly when the goal is relaxed reachable;
    # an infinite value must mean no plan exists from that state (brute force), on states along a
    # random walk, not only initial states
    from ada.planning.lifted.heuristic import INF

    rng = random.Random(seed)
    domain, problem = random_task(rng)
    for state in _walk_states(domain, problem, rng, 6)[::2]:
        p = Problem(problem.name, problem.domain_name, problem.objects, state, problem.goal)
        h = _heuristic_at(domain, p)
        if h == INF:
            assert brute_force(domain, p) is None, (domain.to_pddl(), p.to_pddl())
        else:
            assert len(h) == 3 and all(0 <= v < INF for v in h)


RECIPES = """
(define (domain recipes)
  (:requirements :strips :typing)
  (:types thing)
  (:predicates (raw ?x - thing) (wood ?x - thing) (stick ?x - thing) (sword) (arrow))
  (:action chop :parameters (?x - thing)
    :precondition (and (raw ?x))
    :effect (and (wood ?x) (not (raw ?x))))
  (:action carve :parameters (?x - thing)
    :precondition (and (wood ?x))
    :effect (and (stick ?x) (not (wood ?x))))
  (:action forge :parameters (?x - thing)
    :precondition (and (stick ?x))
    :effect (and (sword) (not (stick ?x))))
  (:action fletch :parameters (?x - thing)
    :precondition (and (stick ?x) (sword))
    :effect (and (arrow) (not (stick ?x)))))
"""


RECIPES_LONG = RECIPES.replace("(domain recipes)", "(domain recipes-long)").replace(
    "(raw ?x - thing) (wood ?x - thing)", "(raw ?x - thing) (log ?x - thing) (wood ?x - thing)").replace(
    ":effect (and (wood ?x) (not (raw ?x))))",
    ":effect (and (log ?x) (not (raw ?x))))\n  (:action saw :parameters (?x - thing)"
    " :precondition (and (log ?x)) :effect (and (wood ?x) (not (log ?x))))")
"""RECIPES with a longer way to a stick: raw, log (chop), wood (saw), stick (carve)."""


@pytest.mark.parametrize("domain, init, want, length", [
    # the sword and the arrow each eat a stick: the delete relaxation lets one stick (one chop,
    # one carve) serve both (h_FF = 4); consumption counting produces a second one down to its raw
    # material (h_cc = 6 = the real plan's length; h_1 too here: one repair level suffices)
    (RECIPES, "(raw a) (raw b)", (4, 6, 6), 6),
    # one stick in hand, a raw thing three steps from a second one: the goal's h_add is 2 (forge
    # and fletch with the same stick), so the propagation stops before the second stick has a cost
    # (3); h_cc resumes it and pays for that stick (2 + 3 = 5, the real plan's length), h_FF and
    # h_1 (a repair bounded by the goal's cost) keep 2. Before 2026-12-24 h_cc said 2 as well.
    (RECIPES_LONG, "(stick a) (raw b)", (2, 2, 5), 5),
])
def test_consumption_counting_produces_a_consumed_resource_once_per_consumer(domain, init, want, length):
    d = parse_domain(domain)
    p = parse_problem(f"(define (problem r) (:domain {d.name}) (:objects a b - thing) (:init {init})"
                      " (:goal (and (arrow))))")
    assert _heuristic_at(d, p) == want
    res = LiftedPlanner().plan(d, p)
    assert res.solved and len(res.plan) == length and validate_plan(d, p, res.plan).valid


def test_consumption_counting_is_not_a_dead_end_test():
    # one raw thing only: a second stick cannot be made; h_cc still finite, and the search proves
    # the task unsolvable
    d = parse_domain(RECIPES)
    p1 = parse_problem("(define (problem r) (:domain recipes) (:objects a - thing) (:init (raw a))"
                       " (:goal (and (arrow))))")
    assert _heuristic_at(d, p1) != float("inf")
    assert LiftedPlanner().plan(d, p1).status is PlanStatus.UNSOLVABLE


def _ground(domain: Domain, problem: Problem):
    from ada.planning.budget import WorkMeter
    from ada.planning.lifted.grounding import ground
    from ada.planning.lifted.normalize import normalize
    from ada.planning.lifted.pigeonhole import prune_never_applicable
    from ada.planning.lifted.relevance import relevant_operators

    task = prune_never_applicable(normalize(domain, problem))
    gtask = ground(task, relevant_operators(task), WorkMeter("grounding", 10**9, float("inf")))
    return gtask if gtask.goal_id >= 0 else None


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_resumed_propagation_gives_what_a_complete_one_gives(compiled, seed):
    """h_cc computes costs above the goal's only when it needs them (``propagation.py``): its
    value must equal the one computed after propagating every cost first, on states along random
    walks; and the portfolio's other members must not depend on whether h_cc ran before them."""
    from ada.planning.lifted import heuristic as H
    from ada.planning.lifted import propagation as P

    cls = P.CompiledPropagation if compiled else P.PythonPropagation
    lazy_run = cls.run
    for gtask in _walked_ground_tasks(seed):
        lazy = H.FFHeuristic(gtask, levels=(2,), compiled=compiled).evaluate(gtask.init_mask)
        try:
            cls.run = lambda self, goal, last=H.INF: lazy_run(self, -1, last)  # never stop at the goal
            complete = H.FFHeuristic(gtask, levels=(2,), compiled=compiled).evaluate(gtask.init_mask)
        finally:
            cls.run = lazy_run
        assert lazy == complete
        default = H.FFHeuristic(gtask, compiled=compiled).evaluate(gtask.init_mask)
        if default[0] != H.INF:
            reordered = H.FFHeuristic(gtask, levels=(2, 1, 0), compiled=compiled).evaluate(gtask.init_mask)[0]
            assert reordered == tuple(reversed(default[0]))


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_compiled_and_reference_propagation_give_the_same_heuristic(seed):
    """The portfolio's values and helpful atoms do not depend on which propagation computed the
    costs (``propagation.py``), on states along random walks."""
    from ada.planning.lifted import heuristic as H

    for gtask in _walked_ground_tasks(seed):
        ref = H.FFHeuristic(gtask, compiled=False).evaluate(gtask.init_mask)
        assert H.FFHeuristic(gtask, compiled=True).evaluate(gtask.init_mask) == ref


RECIPES_DRY = RECIPES_LONG.replace("recipes-long", "recipes-dry").replace(
    "(sword) (arrow))", "(sword) (arrow) (wet ?x - thing) (damp ?x - thing) (dry ?x - thing))").replace(
    ":precondition (and (stick ?x))", ":precondition (and (stick ?x) (dry ?x))").replace(
    ":precondition (and (stick ?x) (sword))", ":precondition (and (stick ?x) (dry ?x) (sword))").replace(
    "(:action chop", "(:action wring :parameters (?x - thing) :precondition (and (wet ?x))"
    " :effect (and (damp ?x) (not (wet ?x))))\n  (:action air :parameters (?x - thing)"
    " :precondition (and (damp ?x)) :effect (and (dry ?x) (not (damp ?x))))\n  (:action chop")
"""RECIPES_LONG where forging and fletching also need the stick dry (two steps from wet): a
binding of two atoms whose cost is a sum, so an alternative's cost can be final before a cheaper
one's is computed."""


def _walked_ground_tasks(seed: int):
    """The grounded tasks of the states along a random walk (6 steps) in a random task (30 %) or a
    recipe task, from ``seed``; states whose goal grounding proves unreachable are left out."""
    rng = random.Random(seed)
    domain, problem = random_task(rng) if rng.random() < 0.3 else _recipe_task(rng)
    for state in _walk_states(domain, problem, rng, 6):
        gtask = _ground(domain, Problem(problem.name, problem.domain_name, problem.objects, state, problem.goal))
        if gtask is not None:
            yield gtask


def evaluate_in_full(h, state: int):
    """What ``FFHeuristic.evaluate`` gives with every level's relaxed plan extracted (no sharing of
    h_FF's with the levels that would repeat it): the reference for the shortcut."""
    from ada.planning.lifted.heuristic import INF

    rest = h.graph.start(state)
    rest.run(h.goal)
    if rest.cost[h.goal] == INF:
        return INF, 0
    out: list = [None] * len(h.levels)
    for j in h._order:
        out[j] = h._extract(rest, h.levels[j])
    return tuple(r[0] for r in out), out[0][1]


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_the_portfolio_shares_h_ffs_relaxed_plan_only_where_the_others_would_repeat_it(seed):
    """``evaluate`` takes h_FF's relaxed plan for h_1 and h_cc when h_FF's extraction met no choice
    they could make differently (``_extract``'s ``forks``): the values and helpful atoms must be
    those of the three extractions in full, on states along random walks."""
    from ada.planning.lifted import heuristic as H

    for gtask in _walked_ground_tasks(seed):
        assert H.FFHeuristic(gtask).evaluate(gtask.init_mask) == evaluate_in_full(H.FFHeuristic(gtask), gtask.init_mask)


@pytest.mark.parametrize("init, extractions", [
    # two sticks in hand: the arrow's stick, eaten by the sword, has a free alternative; no level
    # could choose otherwise, and h_FF's relaxed plan serves all three
    ("(stick a) (stick b)", 1),
    # two raw things: the second stick must be paid for (h_FF 4, h_1 and h_cc 6): all three extracted
    ("(raw a) (raw b)", 3),
])
def test_the_portfolio_extracts_again_only_after_a_choice_the_levels_make_differently(init, extractions, monkeypatch):
    from ada.planning.lifted import heuristic as H

    d = parse_domain(RECIPES)
    p = parse_problem(f"(define (problem r) (:domain recipes) (:objects a b - thing) (:init {init})"
                      " (:goal (and (arrow))))")
    gtask = _ground(d, p)
    calls = []
    real = H.FFHeuristic._extract
    monkeypatch.setattr(H.FFHeuristic, "_extract", lambda self, *a, **k: calls.append(a[1]) or real(self, *a, **k))
    h = H.FFHeuristic(gtask)
    value = h.evaluate(gtask.init_mask)
    assert len(calls) == extractions
    monkeypatch.setattr(H.FFHeuristic, "_extract", real)
    assert value == evaluate_in_full(h, gtask.init_mask)


def _recipe_task(rng: random.Random) -> tuple[Domain, Problem]:
    """RECIPES_LONG or RECIPES_DRY with a random stock — one stick and things raw, logs, wood or
    sticks, wet, damp or dry — and a random goal: a second supply often costs more than the rest
    of the plan."""
    dry = rng.random() < 0.5
    d = parse_domain(RECIPES_DRY if dry else RECIPES_LONG)
    names = [f"t{i}" for i in range(rng.randint(2, 4))]
    facts = [f"({'stick' if i == 0 else rng.choice(['raw', 'raw', 'log', 'wood', 'stick'])} {n})"
             for i, n in enumerate(names)]
    if dry:
        facts += [f"({rng.choice(['wet', 'damp', 'dry'])} {n})" for n in names]
    goal = rng.choice(["(arrow)", "(arrow)", "(sword)", "(arrow) (sword)"])
    p = parse_problem(f"(define (problem r) (:domain {d.name}) (:objects {' '.join(names)} - thing)"
                      f" (:init {' '.join(facts)}) (:goal (and {goal})))")
    return d, p


def test_the_default_portfolio_is_h_ff_h_1_and_consumption_counting():
    from ada.planning.budget import WorkMeter
    from ada.planning.lifted.grounding import ground
    from ada.planning.lifted.heuristic import PORTFOLIO, FFHeuristic
    from ada.planning.lifted.normalize import normalize
    from ada.planning.lifted.relevance import relevant_operators

    d = parse_domain(RECIPES)
    p = parse_problem("(define (problem r) (:domain recipes) (:objects a b - thing) (:init (raw a) (raw b))"
                      " (:goal (and (arrow))))")
    task = normalize(d, p)
    gtask = ground(task, relevant_operators(task), WorkMeter("grounding", 10**9, float("inf")))
    assert PORTFOLIO == (0, 1, 2)
    assert FFHeuristic(gtask).evaluate(gtask.init_mask)[0] == (4, 6, 6)
    assert FFHeuristic(gtask, levels=(0, 2)).evaluate(gtask.init_mask)[0] == (4, 6)
    assert FFHeuristic(gtask, dual=False).evaluate(gtask.init_mask)[0] == 4


def test_the_garbage_collector_is_paused_only_during_a_call():
    import gc

    domain, problem = random_task(random.Random(7))
    assert gc.isenabled()
    LiftedPlanner().plan(domain, problem, timeout=30)
    assert gc.isenabled()
    gc.disable()
    try:
        LiftedPlanner().plan(domain, problem, timeout=30)
        assert not gc.isenabled()  # a caller's own choice is left as it was
    finally:
        gc.enable()
