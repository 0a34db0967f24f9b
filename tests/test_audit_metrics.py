"""Precision and recall: the definitions, and hypothesis properties of the audit's metrics.

- deleting a precondition lowers precondition recall by exactly that literal (precision stays 1);
- adding one lowers precondition precision (recall stays 1);
- renaming parameters or reordering literals changes nothing.
"""

from __future__ import annotations

import random

from hypothesis import given, settings, strategies as st

from ada.audit import audit_operator
from ada.audit.metrics import MacroScores, OperatorScores, Score, macro, micro
from ada.audit.truth import ground_truth
from ada.core import And, Atom, Library, Not, Operator, Param, conjuncts

MC = ground_truth("mining")
AL = ground_truth("alfred")
OPS = [(MC, o) for o in MC.library] + [(AL, o) for o in AL.library]


def test_score_conventions():
    assert Score(2, 4, 5).precision == 0.5 and Score(2, 4, 5).recall == 0.4
    assert Score(0, 0, 3).precision == 1.0 and Score(0, 0, 3).recall == 0.0
    assert Score(0, 2, 0).recall == 1.0 and Score(0, 2, 0).precision == 0.0
    assert (Score(1, 2, 3) + Score(1, 1, 1)) == Score(2, 3, 4)


def test_micro_sums_and_macro_averages():
    a = OperatorScores(Score(1, 2, 2), Score(1, 1, 1), Score(0, 0, 0))
    b = OperatorScores(Score(3, 3, 4), Score(1, 1, 1), Score(1, 1, 1))
    m = micro([a, b])
    assert m.pre == Score(4, 5, 6)
    mac = macro([a, b])
    assert isinstance(mac, MacroScores) and mac.n == 2
    assert abs(mac.p("pre") - (0.5 + 1.0) / 2) < 1e-12 and abs(mac.r("pre") - (0.5 + 0.75) / 2) < 1e-12


def _rebuild(op: Operator, pre: list, effects: list, params=None) -> Operator:
    return Operator(op.name, tuple(params if params is not None else op.parameters), And(tuple(pre)), tuple(effects))


def _one(truth, op, learned):
    """Audit ``learned`` against the single true operator ``op`` (so alignment cannot move)."""
    return audit_operator(learned, Library((op,)), truth.vocabulary)


ops = st.sampled_from(OPS)


@settings(max_examples=60, deadline=None)
@given(ops, st.data())
def test_deleting_a_precondition_lowers_recall_by_exactly_that_literal(pair, data):
    truth, op = pair
    pre = list(conjuncts(op.precondition))
    i = data.draw(st.integers(0, len(pre) - 1))
    dropped = pre.pop(i)
    a = _one(truth, op, _rebuild(op, pre, list(op.effects)))
    n = len(pre) + 1
    assert a.scores.pre.matched == n - 1 and a.scores.pre.truth == n and a.scores.pre.learned == n - 1
    assert a.scores.pre.precision == 1.0 and abs(a.scores.pre.recall - (n - 1) / n) < 1e-12
    assert a.scores.add.perfect and a.scores.delete.perfect
    missing = [ex for e in a.errors for ex in e.examples]
    assert missing == [_norm(dropped)], a.errors


def _norm(f) -> str:
    from ada.audit.normal import complex_item

    if isinstance(f, Atom) or (isinstance(f, Not) and isinstance(f.arg, Atom)):
        return f.to_pddl()
    return complex_item(f).to_pddl()


def _new_literal(op: Operator, truth, rnd: random.Random) -> Atom | Not | None:
    """A well-typed literal over ``op``'s parameters that its precondition does not have, and not an
    atom it adds (requiring one would make that add no effect on states: ``state_effects``)."""
    have = {c.to_pddl() for c in conjuncts(op.precondition)} | {e.atom.to_pddl() for e in op.effects if e.positive}
    options = []
    for p in truth.vocabulary.predicates:
        if p.name in ("tile-up", "tile-down", "tile-left", "tile-right"):
            continue
        pools = [[q.name for q in op.parameters if q.type == t] + [c.name for c in truth.vocabulary.constants if c.type == t][:3]
                 for t in p.types]
        if any(not pool for pool in pools):
            continue
        for _ in range(4):
            args = tuple(rnd.choice(pool) for pool in pools)
            for lit in (Atom(p.name, args), Not(Atom(p.name, args))):
                if lit.to_pddl() not in have and Not(Atom(p.name, args)).to_pddl() not in have \
                        and Atom(p.name, args).to_pddl() not in have:
                    options.append(lit)
    return rnd.choice(options) if options else None


@settings(max_examples=60, deadline=None)
@given(ops, st.integers(0, 10_000))
def test_adding_a_precondition_lowers_precision(pair, seed):
    truth, op = pair
    extra = _new_literal(op, truth, random.Random(seed))
    if extra is None:
        return
    pre = list(conjuncts(op.precondition)) + [extra]
    a = _one(truth, op, _rebuild(op, pre, list(op.effects)))
    n = len(pre) - 1
    assert a.scores.pre.recall == 1.0 and abs(a.scores.pre.precision - n / (n + 1)) < 1e-12
    assert a.scores.add.perfect and a.scores.delete.perfect
    assert not a.exact and a.errors


def _renamed(op: Operator, rnd: random.Random, mutate: int | None) -> Operator:
    names = [p.name for p in op.parameters]
    fresh = [f"?v{i}" for i in range(len(names))]
    rnd.shuffle(fresh)
    binding = dict(zip(names, fresh))
    params = [Param(binding[p.name], p.type) for p in op.parameters]
    rnd.shuffle(params)
    pre = [c.substitute(binding) for c in conjuncts(op.precondition)]
    eff = [e.substitute(binding) for e in op.effects]
    if mutate is not None and pre:
        pre.pop(mutate % len(pre))
    rnd.shuffle(pre)
    rnd.shuffle(eff)
    return Operator(f"{op.name}_7", tuple(params), And(tuple(pre)), tuple(eff))


@settings(max_examples=80, deadline=None)
@given(ops, st.integers(0, 10_000), st.one_of(st.none(), st.integers(0, 50)))
def test_renaming_parameters_and_reordering_literals_change_nothing(pair, seed, mutate):
    truth, op = pair
    rnd = random.Random(seed)
    base = op
    if mutate is not None:
        pre = list(conjuncts(op.precondition))
        pre.pop(mutate % len(pre))
        base = _rebuild(op, pre, list(op.effects))
    ref = audit_operator(base, truth.library, truth.vocabulary)
    other = audit_operator(_renamed(op, rnd, mutate), truth.library, truth.vocabulary)
    assert other.truth == ref.truth
    assert other.scores == ref.scores
    assert sorted(e.kind for e in other.errors) == sorted(e.kind for e in ref.errors)
    if mutate is None:
        assert other.exact and other.truth == op.name
