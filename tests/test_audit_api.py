"""The audit's entry points: ground truth against itself, a learner state, run directories."""

from __future__ import annotations

import json

import pytest

from ada.audit import AUDIT_FILE, LibraryAudit, audit_library, audit_operator, audit_state, write_iteration_audit
from ada.audit.api import read_iteration_audits
from ada.audit.truth import ground_truth, reference_domain
from ada.core import Library
from ada.envs.registry import environment_for
from ada.learner.state import Candidate, initial_state


@pytest.mark.parametrize("benchmark", ["mining", "alfred"])
def test_ground_truth_against_itself_is_perfect(benchmark):
    truth = ground_truth(benchmark)
    audit = audit_library(truth.library, truth)
    s = audit.library_summary
    assert s.n == len(truth.library) == s.n_aligned == s.n_exact == s.n_as_written
    assert not s.errors
    for section in ("pre", "add", "del"):
        sc = s.micro.section(section)
        assert sc.precision == sc.recall == 1.0 and sc.matched == sc.truth == sc.learned
        assert s.macro.p(section) == s.macro.r(section) == 1.0
    for a in audit.library:
        assert a.truth == a.name and a.exact and not a.errors
        assert a.mapping == tuple((p, p) for p, _ in a.mapping)


def test_alfred_reference_domain_against_itself_is_perfect():
    truth = reference_domain("alfred")
    audit = audit_library(truth.library, truth)
    assert audit.library_summary.n_exact == len(truth.library) and not audit.library_summary.errors


def test_renamed_operator_aligns_by_effects_not_name():
    truth = ground_truth("mining")
    wool2 = truth.library.get("mine-wool2")  # the sword rule, proposed under the shears rule's name
    a = audit_operator(wool2.renamed("mine-wool1_0"), truth.library, truth.vocabulary)
    assert a.truth == "mine-wool2" and a.exact and a.base == "mine-wool1"


def test_audit_state_scores_learned_operators_and_candidates():
    env = environment_for("mining")
    truth = ground_truth("mining")
    state = initial_state(env)
    wood = truth.library.get("mine-wood").renamed("mine-wood_0")
    station_less = truth.library.get("mine-coal")
    from ada.core import And, conjuncts

    pre = And(tuple(c for c in conjuncts(station_less.precondition) if "Pickaxe" not in c.to_pddl()))
    bad = type(station_less)("mine-coal_0", station_less.parameters, pre, station_less.effects)
    cands = (
        Candidate("mine-wood_0", "mine-wood", 0, wood, "accepted", "accepted: subgoal achieved 2 of 2 times", 2, 2),
        Candidate("mine-coal_0", "mine-coal", 0, bad, "rejected", "failing: subgoal achieved 0 of 1 times", 1, 0),
        Candidate("mine-coal#it0.def1", "mine-coal", 0, None, "rejected", "repair: no-valid-effect"),
    )
    from dataclasses import replace

    state = replace(state, iteration=1, library=state.library.with_operators([wood]), candidates=cands)
    audit = audit_state(state, env, subject="test")
    assert [a.name for a in audit.learned] == ["mine-wood_0"] and audit.learned[0].exact
    assert set(audit.given) == set(env.initial_library.names())
    assert audit.iteration == 0
    by = {a.name: a for a in audit.candidates}
    assert by["mine-coal_0"].kinds() == ("missing-precondition",)
    assert by["mine-coal_0"].scores.pre.recall < 1.0 and by["mine-coal_0"].scores.pre.precision == 1.0
    assert audit.unaudited == (("mine-coal#it0.def1", "repair: no-valid-effect"),)
    verdicts = dict(audit.by_verdict())
    assert verdicts["accepted"].n_exact == 1 and verdicts["failing"].n_exact == 0
    comp = {c.truth: c for c in audit.by_truth()}
    assert comp["mine-wood"].exact_accepted and comp["mine-coal"].failing == ("mine-coal_0",)
    # JSON round trip, deterministic text
    d = audit.to_json()
    assert LibraryAudit.from_json(json.loads(json.dumps(d))) == audit
    assert json.dumps(d, sort_keys=True) == json.dumps(audit_state(state, env, subject="test").to_json(), sort_keys=True)


def test_write_iteration_audit_next_to_state(tmp_path):
    env = environment_for("mining")
    from dataclasses import replace

    state = replace(initial_state(env), iteration=1)
    (tmp_path / "iterations" / "0").mkdir(parents=True)
    path = write_iteration_audit(tmp_path, state, env)
    assert path == tmp_path / "iterations" / "0" / AUDIT_FILE
    back = LibraryAudit.from_json(json.loads(path.read_text()))
    assert back.iteration == 0 and back.library_summary.n == 0 and len(back.library) == len(env.initial_library)


def test_unknown_against_is_a_typed_error():
    from ada.errors import ConfigError

    env = environment_for("mining")
    with pytest.raises(ConfigError):
        audit_state(initial_state(env), env, against="nope")  # type: ignore[arg-type]


def test_against_a_bare_library():
    env = environment_for("mining")
    truth = ground_truth("mining")
    only_move = Library((truth.library.get("move-to"),))
    audit = audit_state(initial_state(env), env, against=only_move)
    by = {a.name: a for a in audit.library}
    assert by["move-to"].exact
    assert by["mine-iron-ore"].truth is None and by["mine-iron-ore"].kinds() == ("no-counterpart",)


def test_read_iteration_audits_computes_missing_files(tmp_path):
    from ada.runs.learning import learn_benchmark

    learn_benchmark("mining", tmp_path / "r", llm="simulated:0", limit=3, iterations=1, source="generated")
    stored = tmp_path / "r" / "iterations" / "0" / AUDIT_FILE
    assert stored.exists()  # ada learn writes it
    written = read_iteration_audits(tmp_path / "r")
    stored.unlink()  # a run from before the audit existed: computed from the library on demand
    audits = read_iteration_audits(tmp_path / "r")
    assert len(audits) == 1 and audits[0].iteration == 0
    import dataclasses

    assert [dataclasses.replace(a, subject='') for a in audits] == [dataclasses.replace(a, subject='') for a in written]
    assert not stored.exists()


def test_operators_are_compared_by_their_effect_on_states():
    """IPC rovers' ground truth deletes and re-adds ``(available ?r)``, which it requires: under PDDL's
    semantics (delete, then add) that is no effect, so a learned operator leaving it alone is exact."""
    from ada.pddl import parse_domain, parse_operator

    truth = parse_domain("""(define (domain r) (:requirements :strips :typing) (:types rover waypoint)
      (:predicates (available ?r - rover) (at ?r - rover ?w - waypoint) (sent ?w - waypoint))
      (:action send :parameters (?r - rover ?w - waypoint)
        :precondition (and (at ?r ?w) (available ?r))
        :effect (and (not (available ?r)) (sent ?w) (available ?r))))""")
    learned = parse_operator("""(:action send_0 :parameters (?x - rover ?y - waypoint)
      :precondition (and (available ?x) (at ?x ?y)) :effect (sent ?y))""")
    a = audit_operator(learned, truth.library, truth.vocabulary)
    assert a.truth == "send" and a.exact and not a.errors, a.errors
    # an atom deleted and added but not required: the add is an effect, the delete is not
    truth2 = parse_domain(str(truth).replace("(and (at ?r ?w) (available ?r))", "(at ?r ?w)"))
    b = audit_operator(parse_operator("""(:action send_0 :parameters (?x - rover ?y - waypoint)
      :precondition (at ?x ?y) :effect (and (sent ?y) (available ?x)))"""), truth2.library, truth2.vocabulary)
    assert b.exact and not b.errors, b.errors
    # the IPC run's case: the learned operator only re-adds the required (available ?x), the truth
    # deletes and re-adds it: both leave it true
    c = audit_operator(parse_operator("""(:action send_0 :parameters (?x - rover ?y - waypoint)
      :precondition (and (available ?x) (at ?x ?y)) :effect (and (sent ?y) (available ?x)))"""),
        truth.library, truth.vocabulary)
    assert c.exact and not c.errors, c.errors
    # an add that is not required stays an effect: learned adds (at ?x ?y) it does not require
    d = audit_operator(parse_operator("""(:action send_0 :parameters (?x - rover ?y - waypoint)
      :precondition (available ?x) :effect (and (sent ?y) (at ?x ?y)))"""), truth.library, truth.vocabulary)
    assert not d.exact and d.errors
