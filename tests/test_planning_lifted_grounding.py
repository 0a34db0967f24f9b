"""Relaxed reachability (``ada.planning.lifted.grounding``): the semi-naive fixpoint against a
brute-force one, and the join's delta term against a filtered full join."""

from __future__ import annotations

import itertools
import random

from hypothesis import given, settings
from hypothesis import strategies as st

from ada.pddl import parse_domain, parse_problem
from ada.planning.budget import WorkMeter
from ada.planning.lifted.grounding import FactIndex, _new_atoms, join, make_schema, relaxed_reachability
from ada.planning.lifted.normalize import normalize
from ada.planning.lifted.pigeonhole import prune_never_applicable
from ada.planning.lifted.relevance import relevant_operators
from tests.test_planning_lifted import random_task


def _meter() -> WorkMeter:
    return WorkMeter("grounding", 10**9, float("inf"))


def chain_task(rng: random.Random):
    """A random domain whose operators join two or three binary facts on shared variables and add
    new ones, so reachability takes several rounds and every literal of a component can be the one
    that meets a new fact."""
    preds = [f"q{i}" for i in range(3)]
    objs = [f"o{i}" for i in range(rng.randint(2, 4))]
    ops = []
    for k in range(rng.randint(1, 4)):
        n_vars = rng.randint(2, 4)
        vs = [f"?v{j}" for j in range(n_vars)]
        pre = []
        for _ in range(rng.randint(1, 3)):
            a, b = rng.choice(vs), rng.choice(vs)
            pre.append(f"({rng.choice(preds)} {a} {b})")
        if rng.random() < 0.5:  # two components (no shared variable), the effect joining them
            vs = ["?v0", "?v1", "?v2", "?v3"]
            pre = [f"({rng.choice(preds)} ?v0 ?v1)", f"({rng.choice(preds)} ?v2 ?v3)"]
            a, b = rng.choice(vs[:2]), rng.choice(vs[2:])
        else:
            a, b = rng.choice(vs), rng.choice(vs)
        add = f"({rng.choice(preds)} {a} {b})"
        ops.append(f"(:action a{k} :parameters ({' '.join(vs)}) :precondition (and {' '.join(pre)}) :effect {add})")
    domain = (f"(define (domain chain) (:requirements :strips) (:predicates {' '.join(f'({q} ?x ?y)' for q in preds)}) "
              + " ".join(ops) + ")")
    init = {f"({rng.choice(preds)} {rng.choice(objs)} {rng.choice(objs)})" for _ in range(rng.randint(1, 4))}
    problem = (f"(define (problem c) (:domain chain) (:objects {' '.join(objs)}) (:init {' '.join(sorted(init))}) "
               f"(:goal ({preds[0]} {objs[0]} {objs[-1]})))")
    return parse_domain(domain), parse_problem(problem)


def _schemas(seed: int, chains: bool = False):
    domain, problem = (chain_task if chains else random_task)(random.Random(seed))
    task = prune_never_applicable(normalize(domain, problem))
    ops = relevant_operators(task)
    return task, [make_schema(op, task) for op in ops]


def _inst(template, value):
    pred, args = template
    return (pred, *(a if isinstance(a, str) else value[a] for a in args))


def _brute_bindings(comp, domains, facts: set) -> set:
    """Every assignment of the component's variables (over their domains) whose literals hold."""
    out = set()
    for vals in itertools.product(*(domains[v] for v in comp.vars)):
        value = dict(zip(comp.vars, vals))
        if all(_inst(lit, value) in facts for lit in comp.literals):
            out.add(vals)
    return out


def _brute_instances(s, template, bindings) -> set:
    """The template's atoms over every combination of the components' bindings and free values."""
    out = set()
    for combo in itertools.product(*bindings, *(s.domains[v] for v in s.free)):
        value = {}
        for c, vals in zip(s.components, combo):
            value.update(zip(c.vars, vals))
        value.update(zip(s.free, combo[len(s.components):]))
        out.add(_inst(template, value))
    return out


def _brute_fixpoint(task, schemas):
    """Naive delete-relaxed reachability: every operator instance over full domains, to a fixpoint."""
    facts = set(task.init)
    while True:
        new = set()
        for s in schemas:
            comps = [_brute_bindings(c, s.domains, facts) for c in s.components]
            if not all(comps):
                continue
            for t in s.add:
                new.update(_brute_instances(s, t, comps) - facts)
        if not new:
            return facts, [[_brute_bindings(c, s.domains, facts) for c in s.components] for s in schemas]
        facts |= new


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1), st.booleans())
def test_semi_naive_reachability_equals_the_brute_force_fixpoint(seed, chains):
    task, schemas = _schemas(seed, chains)
    facts, bindings, rounds = relaxed_reachability(task, schemas, _meter())
    ref_facts, ref_bindings = _brute_fixpoint(task, schemas)
    assert set(facts.seen) == ref_facts
    for s, got, ref in zip(schemas, bindings, ref_bindings):
        if not all(ref):  # an operator never applicable: its other components may stay partial
            continue
        assert [set(b) for b in got] == ref
        assert all(b == sorted(b) and len(b) == len(set(b)) for b in got)  # sorted, no duplicates
    assert rounds >= 1


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 2**32 - 1), st.booleans())
def test_a_delta_term_finds_exactly_the_bindings_that_use_a_new_fact_there(seed, split_seed, chains):
    """``join(..., delta, i)``: the full join's bindings whose literal ``i`` is one of the new facts."""
    task, schemas = _schemas(seed, chains)
    facts, _, _ = relaxed_reachability(task, schemas, _meter())
    rng = random.Random(split_seed)
    delta = FactIndex()
    for atom in facts.seen:
        if rng.random() < 0.4:
            delta.add(atom)
    for s in schemas:
        for comp in s.components:
            full = join(comp.literals, comp.vars, s.domains, facts, _meter())
            for i, lit in enumerate(comp.literals):
                got = join(comp.literals, comp.vars, s.domains, facts, _meter(), delta, i)
                want = [b for b in full if _inst(lit, dict(zip(comp.vars, b))) in delta.seen]
                assert sorted(got) == sorted(want)


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 2**32 - 1))
def test_new_atoms_as_bindings_grow_add_up_to_every_instance(seed, growth_seed):
    """``_new_atoms`` over growing bindings: after each call, all atoms returned so far are exactly
    the atoms of every instance of the current bindings."""
    task, schemas = _schemas(seed, chains=True)
    _, bindings, _ = relaxed_reachability(task, schemas, _meter())
    rng = random.Random(growth_seed)
    for s, final in zip(schemas, bindings):
        if not all(final):
            continue
        cuts = [sorted(rng.randint(1, len(b)) for _ in range(2)) + [len(b)] for b in final]
        for t in s.add:
            done, got = None, set()
            for step in range(3):
                now = [b[: cut[step]] for b, cut in zip(final, cuts)]
                atoms, done = _new_atoms(s, t, now, done, _meter())
                got.update(atoms)
                assert got == _brute_instances(s, t, now)


def _effects_task(rng: random.Random):
    """A random typed domain whose effects mix variables of two types (one a subtype) and constants."""
    preds = [(f"p{i}", rng.randint(1, 2)) for i in range(3)]
    terms = ["?x", "?y", "k0", "k1"]
    ops = []
    for k in range(rng.randint(1, 4)):
        effs = []
        for _ in range(rng.randint(1, 3)):
            name, arity = rng.choice(preds)
            atom = f"({name} {' '.join(rng.choice(terms) for _ in range(arity))})"
            effs.append(atom if rng.random() < 0.6 else f"(not {atom})")
        ops.append(f"(:action a{k} :parameters (?x - {rng.choice(['t', 'u'])} ?y - {rng.choice(['t', 'u', 'object'])}) "
                   f":precondition (and) :effect (and {' '.join(effs)}))")
    decl = " ".join(f"({n} {' '.join(f'?a{j}' for j in range(a))})" for n, a in preds)
    domain = (f"(define (domain e) (:requirements :strips :typing) (:types t - object u - t) "
              f"(:constants k0 - t k1 - u) (:predicates {decl}) {' '.join(ops)})")
    objs = [f"o{i} - {rng.choice(['t', 'u', 'object'])}" for i in range(rng.randint(1, 3))]
    problem = f"(define (problem e) (:domain e) (:objects {' '.join(objs)}) (:init) (:goal (and)))"
    return parse_domain(domain), parse_problem(problem)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10**6))
def test_fluent_classifier_agrees_with_may_unify(seed):
    """The compiled fluent test says what ``may_unify`` against every effect says, for every ground
    atom over the task's objects and constants (constants and types in effects included)."""
    from ada.planning.lifted.grounding import fluent_classifier
    from ada.planning.lifted.relevance import constant_checker, may_unify

    domain, problem = _effects_task(random.Random(seed))
    task = normalize(domain, problem)
    const_ok = constant_checker(task)
    fluent = fluent_classifier(task.operators, const_ok)
    names = sorted({o for o, _ in task.objects} | {"k0", "k1"})
    for pred in ("p0", "p1", "p2"):
        for arity in (1, 2):
            for args in itertools.product(names, repeat=arity):
                atom = (pred, *args)
                want = any(may_unify(atom, {}, e, dict(zip(op.variables, op.var_types)), const_ok)
                           for op in task.operators for e in (*op.add, *op.delete))
                assert fluent(atom) == want, atom
