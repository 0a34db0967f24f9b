"""The ALFRED vocabulary generated in code agrees with the authors' reference domain."""

from __future__ import annotations

from ada.envs.alfred.vocabulary import STATIC_PREDICATES, alfred_vocabulary, reference_vocabulary
from ada.pddl import parse_domain
from ada.core.domain import Domain


def test_generated_vocabulary_shape():
    v = alfred_vocabulary()
    assert v.type_names() == ("agent", "location", "receptacle", "object", "rtype", "otype")
    assert len(v.predicates) == 25
    assert sum(c.type == "otype" for c in v.constants) == 80
    assert sum(c.type == "rtype" for c in v.constants) == 27
    assert STATIC_PREDICATES <= {p.name for p in v.predicates}


def test_generated_vocabulary_prints_as_parseable_pddl():
    v = alfred_vocabulary()
    back = parse_domain(Domain(v).to_pddl()).vocabulary
    assert back.predicates == v.predicates and set(back.constants) == set(v.constants)


def test_matches_reference(shared_data):
    ref = reference_vocabulary(shared_data)
    v = alfred_vocabulary()
    assert {p.name: p.types for p in ref.predicates} == {p.name: p.types for p in v.predicates}
    assert {(c.name, c.type) for c in ref.constants} == {(c.name, c.type) for c in v.constants}
    assert set(ref.type_names()) == set(v.type_names())
