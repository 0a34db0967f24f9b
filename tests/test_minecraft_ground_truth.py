"""The ground-truth library: generated from the rules, equal to the reference domain, agreeing with the simulator."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ada.core import And, Atom, Literal, Operator, Param
from ada.core.evaluate import holds
from ada.envs.minecraft import (
    CRAFTING_RULES,
    MINING_RULES,
    MinecraftSimulator,
    generate_benchmark,
    ground_step_for,
    ground_truth,
    ground_truth_library,
    operators_equivalent,
    reference_vocabulary,
    vocabulary,
)
from ada.envs.minecraft.paths import has_reference_data, reference_file, shared_data_root
from ada.pddl import parse_domain, parse_operator

needs_data = pytest.mark.skipif(not has_reference_data(), reason=f"shared data not found at {shared_data_root()}")


def test_library_shape():
    lib = ground_truth_library()
    assert len(lib) == 29
    assert lib.names()[:3] == ("move-to", "pick-up", "place-down")
    assert lib.names()[3:14] == tuple(r.name for r in MINING_RULES)
    assert lib.names()[14:] == tuple(r.name for r in CRAFTING_RULES)
    toolless = {o.name for o in lib if o.name.startswith("mine-") and o.arity == 4}
    assert toolless == {"mine-potato", "mine-beetroot", "mine-sugar-cane"}
    sword = lib.get("craft-sword")
    assert sword is not None and sword.arity == 8


def test_check_station_false_drops_only_the_station_type():
    strict, loose = ground_truth_library(True), ground_truth_library(False)
    for a, b in zip(strict, loose):
        if a.name.startswith("craft-"):
            diff = set(a.precondition.args) - set(b.precondition.args)
            assert len(diff) == 1 and next(iter(diff)).args[0] == "?station"
        else:
            assert a == b


@needs_data
def test_equivalent_to_the_reference_domain():
    path = reference_file("data/domains/crafting_world_teleport/domain.pddl")
    ref = parse_domain(Path(path).read_text())
    ours = ground_truth_library()
    assert set(ref.library.names()) == set(ours.names())
    for op in ref.library:
        mine = ours.get(op.name)
        assert mine is not None and operators_equivalent(op, mine), op.name
    assert reference_vocabulary() == vocabulary()


def _shuffled(op: Operator) -> Operator:
    ren = {p.name: f"?v{k}" for k, p in enumerate(reversed(op.parameters))}
    params = tuple(Param(ren[p.name], p.type) for p in reversed(op.parameters))
    pre = And(tuple(reversed(op.precondition.substitute(ren).args)))
    eff = tuple(reversed([e.substitute(ren) for e in op.effects]))
    return Operator(op.name, params, pre, eff)


def test_operator_equivalence_is_up_to_renaming_and_detects_changes():
    for op in ground_truth_library():
        assert operators_equivalent(op, _shuffled(op))
    arrow = ground_truth_library().get("craft-arrow")
    broken = Operator(arrow.name, arrow.parameters, arrow.precondition, arrow.effects[:-1])
    assert not operators_equivalent(arrow, broken)
    swapped = ground_truth_library().get("craft-sword")
    assert not operators_equivalent(arrow, swapped)  # same shape, different ingredient
    # a renaming must be consistent: swapping two same-typed parameters in one literal only is not one
    pick = ground_truth_library().get("pick-up")
    bad = Operator(pick.name, pick.parameters, pick.precondition,
                   (Literal(Atom("inventory-holding", ("?x", "?i"))),) + pick.effects[1:])
    assert not operators_equivalent(pick, bad)


def test_ground_truth_helper():
    gt = ground_truth()
    task = generate_benchmark("compositional", seed=1, n_train=3, n_valid=0)[2]
    plan = gt.plan(task)
    sketch = gt.plan_sketch(task)
    assert sketch and all(s.action.startswith(("mine-", "craft-")) for s in sketch)
    assert set(gt.skill_names(task)) <= set(gt.operator_names())
    assert gt.goal_pddl(task) == task.problem.goal.to_pddl()
    for name in gt.operator_names():
        assert parse_operator(gt.definition(name)) == gt.operator(name)
    assert gt.definition("fly-to-the-moon") is None
    assert len(plan) >= len(sketch)


# --------------------------------------------------------------------------- simulator ≡ operators under Φ

_TASKS = generate_benchmark("compositional", seed=5, n_train=5, n_valid=0) + \
    generate_benchmark("crafting", seed=5, n_train=3, n_valid=0)


def _apply(op: Operator, args, atoms: frozenset[Atom]) -> frozenset[Atom] | None:
    binding = {p.name: a for p, a in zip(op.parameters, args)}
    if not holds(op.precondition.substitute(binding), atoms):
        return None
    eff = [e.substitute(binding) for e in op.effects]
    out = set(atoms) - {e.atom for e in eff if not e.positive}
    return frozenset(out | {e.atom for e in eff if e.positive})


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(task_index=st.integers(0, len(_TASKS) - 1), check_station=st.booleans(),
       choices=st.lists(st.integers(0, 10_000), min_size=1, max_size=40))
def test_every_primitive_step_is_a_ground_truth_operator_step_under_phi(task_index, check_station, choices):
    task = _TASKS[task_index]
    sim = MinecraftSimulator(task.problem, check_station=check_station)
    lib = ground_truth_library(check_station)
    state = sim.initial_state()
    for c in choices:
        acts = sim.actions(state)
        prim = acts[c % len(acts)]
        out = sim.step(state, prim)
        assert out.ok
        step = ground_step_for(state, prim, out.reason)
        after = _apply(lib.get(step.action), step.args, sim.abstract(state))
        assert after is not None, f"precondition of {step} fails"
        assert after == sim.abstract(out.state), step
        state = out.state
