"""ALFRED operator libraries: valid PDDL over the vocabulary, well typed."""

from __future__ import annotations

import pytest

from ada.core.formula import Atom
from ada.envs.alfred.operators import alfred_domain, ground_truth_library, initial_library, reference_skill_library
from ada.envs.alfred.vocabulary import alfred_vocabulary
from ada.pddl import parse_domain

LIBS = {"initial": initial_library, "gt": ground_truth_library, "reference": reference_skill_library}


@pytest.mark.parametrize("name", sorted(LIBS))
def test_library_round_trips_through_pddl(name):
    dom = alfred_domain(LIBS[name]())
    back = parse_domain(dom.to_pddl())
    assert back.library == dom.library
    assert back.vocabulary.predicates == dom.vocabulary.predicates


@pytest.mark.parametrize("name", sorted(LIBS))
def test_operators_are_well_typed_over_the_vocabulary(name):
    v = alfred_vocabulary()
    for op in LIBS[name]():
        types = {p.name: p.type for p in op.parameters}
        atoms = list(op.precondition.atoms()) + [e.atom for e in op.effects]
        bound = dict(types)
        from ada.core.formula import Forall, Exists

        def collect(f):
            if isinstance(f, (Forall, Exists)):
                bound.update({p.name: p.type for p in f.variables})
                collect(f.body)
            elif hasattr(f, "args") and not isinstance(f, Atom):
                for a in (f.args if isinstance(f.args, tuple) else ()):
                    collect(a)
            elif hasattr(f, "arg"):
                collect(f.arg)

        collect(op.precondition)
        for a in atoms:
            pred = v.predicate(a.predicate)
            assert pred is not None, (op.name, a)
            assert len(a.args) == pred.arity, (op.name, a)
            for arg, t in zip(a.args, pred.types):
                got = bound[arg] if arg.startswith("?") else v.constant(arg).type
                assert v.is_subtype(got, t), (op.name, a, arg, got, t)
        assert op.effects, op.name


def test_library_contents():
    assert initial_library().names() == ("GotoLocation", "PickupObjectInReceptacle", "PickupObjectNotInReceptacle",
                                         "PutObjectInReceptacle", "PutReceptacleObjectInReceptacle")
    gt = ground_truth_library().names()
    for skill in ("CleanObject", "HeatObject", "CoolObject", "SliceObject", "ToggleObject"):
        assert skill in gt and skill in reference_skill_library().names()
