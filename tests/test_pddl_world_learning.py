"""Ada on the built-in PDDL worlds with the simulated model (a TEST DOUBLE, not an LLM): it learns
the operators that are not given and solves >= 95 % of the training problems; the audit reports the
learned operators' precision and recall against the world's ground truth; ``evaluate_library``
takes the worlds too."""

from __future__ import annotations

import pytest

from ada.audit import audit_run
from ada.audit.truth import ground_truth
from ada.envs.pddl import builtin_world
from ada.envs.pddl.domains import BUILTIN_DOMAINS
from ada.runs.learning import evaluate_library, learn_benchmark
from ada.learner.state import base_name

WORLDS = tuple(BUILTIN_DOMAINS)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """One learning run per built-in world (simulated model, seed 0, every training problem)."""
    out = {}
    for world in WORLDS:
        d = tmp_path_factory.mktemp(world) / "run"
        state, setup = learn_benchmark(world, d, llm="simulated:0", source="generated")
        out[world] = (d, state, setup)
    return out


@pytest.mark.parametrize("world", WORLDS)
def test_learns_the_operators_not_given_and_solves_the_training_problems(world, runs):
    _, state, setup = runs[world]
    assert setup.simulated and "SIMULATED" in setup.llm_label
    learned = {base_name(n) for n in state.library.names() if n not in setup.env.initial_library}
    assert learned == set(builtin_world(world).to_learn)
    assert len(state.solved_ids) >= 0.95 * len(setup.tasks), sorted(set(t.id for t in setup.tasks) - state.solved_ids)


@pytest.mark.parametrize("world", WORLDS)
def test_audit_reports_precision_and_recall_of_the_learned_operators(world, runs):
    run_dir, state, _ = runs[world]
    audit = audit_run(run_dir)
    assert audit.against == ground_truth(world).label and "PDDL world" in audit.against
    assert set(audit.given) == set(BUILTIN_DOMAINS[world].given)
    s = audit.library_summary
    assert s.n == len([n for n in state.library.names() if n not in BUILTIN_DOMAINS[world].given])
    for section in (s.micro.pre, s.micro.add, s.micro.delete):
        assert 0.0 <= section.precision <= 1.0 and 0.0 <= section.recall <= 1.0
    assert {a.truth for a in audit.library if a.status != "given"} == set(builtin_world(world).to_learn)


def test_evaluate_library_on_a_world(runs):
    _, state, _ = runs["logistics"]
    res = evaluate_library(state.library, "logistics", splits=("train",))
    assert res.n_tasks == len(BUILTIN_DOMAINS["logistics"].train) and res.rate >= 0.95
    gt = evaluate_library(builtin_world("logistics").ground_truth, "logistics", splits=("test",), limit=3)
    assert gt.rate == 1.0
