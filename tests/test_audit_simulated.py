"""The audit against the simulated model (a TEST DOUBLE that knows which errors it injected).

The double corrupts ground-truth definitions by named modes (``ada.llm.simulated.corrupt``); each
mode must show up in the audit as an error of the matching kind, and an uncorrupted definition
(or one that is only renamed and repeats a precondition) must audit as exact.
"""

from __future__ import annotations

import pytest

from ada.audit.normal import conjuncts
from ada.audit import audit_operator, audit_run
from ada.audit.truth import ground_truth
from ada.envs.minecraft.learning import minecraft_oracle
from ada.envs.registry import environment_for
from ada.envs.minecraft import generate_benchmark, ground_truth_library
from ada.llm.simulated.model import SimulatedBackend
from ada.llm.simulated.rates import ErrorRates
from ada.llm.types import RequestTag
from ada.prompts import parse_operator_completions
from ada.prompts.canonical import definition_key
from ada.learner.repair import repair_operator

EXPECTED = {
    "missing_precondition": {"missing-precondition", "missing-required-argument", "missing-affected-argument"},
    "wrong_arg_types": {"wrong-argument-type"},
    "wrong_tool_or_station": {"wrong-required-constant", "wrong-affected-constant", "wrong-effect-constant"},
    "invented_predicate": {"invented-predicate"},
}
"""Injected mode -> the audit kinds that report it (``redundant_variant`` changes no meaning)."""


@pytest.fixture(scope="module")
def oracle():
    return minecraft_oracle(generate_benchmark("mining", seed=1)[:2])


def _repaired(text: str, name: str, env):
    defs = parse_operator_completions([text], name).definitions
    if not defs:
        return None, ()
    r = repair_operator(defs[0], env.vocabulary, static_predicates=env.static_predicates, max_arity=12, balance="drop")
    return r.operator, tuple(str(d) for d in r.drops) + tuple(str(f) for f in r.fixes)


def _audit(backend, name, k, env, truth):
    ans = backend.answer(RequestTag("operator", name, 0), k)
    op, notes = _repaired(ans.text, name, env)
    if op is None:
        return ans, None
    return ans, audit_operator(op, truth.library, truth.vocabulary, repairs=notes)


@pytest.mark.parametrize("mode", sorted(EXPECTED) + ["redundant_variant"])
def test_each_injected_mode_is_found_by_kind(mode, oracle):
    env, truth = environment_for("crafting"), ground_truth("crafting")
    rates = ErrorRates(**{m: (1.0 if m == mode else 0.0) for m in ErrorRates.none().as_dict()})
    backend = SimulatedBackend(oracle, seed=3, rates=rates)
    applied = 0
    for name in ground_truth_library().names():
        for k in range(3):
            ans, a = _audit(backend, name, k, env, truth)
            assert a is not None, (name, k, ans.text)
            kinds = set(a.kinds(repaired=None))
            if mode not in ans.errors:  # nothing to change (move-to has no constant to swap)
                assert a.exact and not a.errors, (name, k, a.errors)
                continue
            applied += 1
            if mode == "redundant_variant":
                assert a.exact and not a.errors, (name, k, a.errors)
            else:
                assert kinds & (EXPECTED[mode] | _vacuous(ans.text, name, env, mode)), (name, k, mode, kinds)
    assert applied >= 50


def _vacuous(text: str, name: str, env, mode: str) -> set[str]:
    """A product swapped for a type the precondition already requires (``Hypothetical``) makes that
    add no effect on states (``ada.audit.normal.state_effects``): the operator then misses the true
    product's add, which the audit reports as ``missing-effect``."""
    op, _ = _repaired(text, name, env)
    if mode != "wrong_tool_or_station" or op is None:
        return set()
    required = {c.to_pddl() for c in conjuncts(op.precondition)}
    return {"missing-effect"} if any(e.positive and e.atom.to_pddl() in required for e in op.effects) else set()


def test_default_rates_every_applied_mode_is_found(oracle):
    """The double at its default rates (several modes per completion): every applied mode is found;
    completions with no meaningful mode audit as exact."""
    env, truth = environment_for("crafting"), ground_truth("crafting")
    backend = SimulatedBackend(oracle, seed=0, rates=ErrorRates())
    seen = set()
    for name in ground_truth_library().names():
        for k in range(4):
            ans, a = _audit(backend, name, k, env, truth)
            if "truncated" in ans.errors or a is None:
                continue
            kinds = set(a.kinds(repaired=None))
            meaningful = [m for m in ans.errors if m in EXPECTED]
            if not meaningful:
                assert a.exact and not a.errors, (name, k, ans.errors, a.errors)
            for m in meaningful:
                seen.add(m)
                assert kinds & EXPECTED[m], (name, k, m, kinds)
    assert seen == set(EXPECTED)


def test_audit_of_a_simulated_run_matches_its_injected_modes(tmp_path, oracle):
    """A learning run with the double (live): each audited candidate is traced back to the sample
    it came from, and that sample's injected modes are found in the candidate's audit."""
    from ada.runs.learning import learn_benchmark

    out = tmp_path / "sim"
    learn_benchmark("mining", out, llm="simulated:0", limit=12, iterations=1, source="generated")
    audit = audit_run(out)
    env = environment_for("mining")
    backend = SimulatedBackend(oracle, seed=0, rates=ErrorRates())
    traced = 0
    from ada.runs.directory import RunDirectory

    by_name = {c.name: c for c in RunDirectory(out).last_state().candidates}
    for a in audit.candidates:
        cand = by_name[a.name]
        samples = []
        for k in range(3):
            ans = backend.answer(RequestTag("operator", cand.base, cand.iteration), k)
            defs = parse_operator_completions([ans.text], cand.base).definitions
            if not defs:
                continue
            r = repair_operator(defs[0], env.vocabulary, static_predicates=env.static_predicates,
                                max_arity=env.max_arity, balance="drop")
            if r.operator is not None and definition_key(r.operator) == definition_key(cand.operator):
                samples.append(ans.errors)
        assert samples, f"{a.name}: no simulated sample gives this candidate"
        traced += 1
        kinds = set(a.kinds(repaired=None))
        # identical definitions from several samples: the modes common to all of them must be found
        common = set(samples[0]).intersection(*map(set, samples[1:]))
        for m in common & set(EXPECTED):
            assert kinds & EXPECTED[m], (a.name, m, kinds)
        if not any(m in EXPECTED for s in samples for m in s):
            assert a.exact, (a.name, a.errors)
    assert traced == len(audit.candidates) >= 10
