"""Every reference problem and every published preprocessed operator parses and round-trips."""

from __future__ import annotations

import json

from ada.pddl import parse_domain, parse_operator, parse_problem, parse_vocabulary

DATASETS = [
    "crafting_world_v20230204_mining_only",
    "crafting_world_v20230829_crafting_only",
    "crafting_world_v20230829_crafting_only_exists",
    "crafting_world_v20230913_mixed",
]


def test_reference_domain_parses_and_roundtrips(reference_domain_text):
    d = parse_domain(reference_domain_text)
    assert len(d.library) == 29
    assert len(d.vocabulary.constants) == 45
    assert "object" in d.vocabulary.type_names()
    assert parse_domain(d.to_pddl()) == d


def test_every_reference_problem_roundtrips(shared_data):
    n = 0
    for name in DATASETS:
        data = json.loads((shared_data / f"ada-reference/data/dataset/{name}/dataset.json").read_text())
        for split in ("train", "valid"):
            for rec in data[split]:
                p = parse_problem(rec["problem_pddl"], source=f"{name}:{rec['problem_id']}")
                assert parse_problem(p.to_pddl()) == p
                n += 1
    assert n == 440


def test_every_published_preprocessed_operator_roundtrips(shared_data):
    files = sorted((shared_data / "ada-reference/generated").rglob("*preprocessed_operators.json"))
    assert files, "no preprocessed operator files found"
    n = 0
    for f in files:
        for name, body in json.loads(f.read_text()).items():
            op = parse_operator(body, source=f"{f.name}:{name}")
            assert parse_operator(op.to_pddl()) == op
            n += 1
    assert n >= 100


def test_alfred_vocabulary(shared_data):
    v = parse_vocabulary((shared_data / "ada-reference/data/domains/alfred_linearized.pddl").read_text())
    names = {p.name for p in v.predicates}
    assert {"atLocation", "inReceptacle", "isHot", "isSliced", "objectType"} <= names
