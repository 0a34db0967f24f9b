from ada.cli import example_paths
from ada.pddl import parse_domain, parse_problem
from ada.pddl.up_convert import from_up, to_up


def test_up_roundtrip_example():
    d, p = example_paths()
    dom, prob = parse_domain(d.read_text()), parse_problem(p.read_text())
    d2, p2 = from_up(to_up(dom, prob))
    assert d2.library.names() == dom.library.names()
    for a, b in zip(dom.library, d2.library):
        assert a.parameters == b.parameters and set(a.effects) == set(b.effects)
    assert p2.init == prob.init
    assert p2.goal == prob.goal


def test_up_roundtrip_reference(reference_domain_text, shared_data):
    import json

    dom = parse_domain(reference_domain_text)
    data = json.loads((shared_data / "ada-reference/data/dataset/crafting_world_v20230204_mining_only/dataset.json").read_text())
    prob = parse_problem(data["train"][3]["problem_pddl"])
    d2, p2 = from_up(to_up(dom, prob))
    assert [o for o in d2.library] == [o for o in dom.library]
    assert p2.init == prob.init and p2.goal == prob.goal
