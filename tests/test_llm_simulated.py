"""The simulated model: a deterministic test double answering from ground truth."""

from __future__ import annotations

import json
import subprocess
import sys
from collections import Counter

import pytest

from ada.errors import ConfigError, LLMError
from ada.llm import LLM, ChatRequest, ErrorRates, RequestTag, SimulatedBackend
from ada.llm.simulated import MODES, DictOracle, GroundTruthOracle
from ada.llm.simulated.formats import goal_formula, parse_operator
from ada.llm.simulated.sexpr import parse
from ada.llm.simulated.toy import toy_oracle


class TinyOracle:
    """A hand-rolled oracle (not a DictOracle) to show the protocol is all that is needed."""

    name = "tiny"

    def goal_pddl(self, task_id):
        return {"g1": "(and (holding a Red) (at a Box))"}.get(task_id)

    def plan_sketch(self, task_id):
        return {"g1": [("pick", ("a", "Red")), ("go", ("box", "room")), ("drop", ("a", "Box"))]}.get(task_id)

    def operator_pddl(self, name):
        if name != "pick":
            return None
        return "(:action pick :parameters (?x - thing ?c - color) :precondition (and (free) (colored ?x ?c)) :effect (and (holding ?x ?c) (not (free))))"

    def predicates(self):
        return {"holding": ("thing", "color"), "at": ("thing", "place"), "free": (), "colored": ("thing", "color")}

    def constants(self):
        return {"Red": "color", "Blue": "color", "Green": "color", "Box": "place", "Shelf": "place"}


def _req(kind, key, it=0, n=1):
    return ChatRequest.from_prompt("gpt-3.5-turbo-16k", "ignored by the simulated model", tag=RequestTag(kind, key, it), n=n)


def test_oracles_satisfy_protocol():
    assert isinstance(TinyOracle(), GroundTruthOracle)
    assert isinstance(toy_oracle(), GroundTruthOracle)


def test_zero_rates_give_ground_truth_in_published_formats():
    b = SimulatedBackend(TinyOracle(), seed=0, rates=ErrorRates.none())
    goal = b.sample(_req("goal", "g1"), 0).completion.text
    assert "(:goal (and" in goal
    assert goal_formula(goal[goal.index("(:goal"):]) == parse("(and (holding a Red) (at a Box))")
    plan = b.sample(_req("decompose", "g1"), 0).completion.text
    assert plan == "(pick a Red)\n(go box room)\n(drop a Box)\n<END>"
    op = b.sample(_req("operator", "pick"), 0).completion.text
    assert op.startswith(";; Parameter Reasoning:")
    assert op.endswith("\n\n<END>")
    block = op[op.index("(:action"): op.rindex("<END>")]
    ast = parse_operator(block)
    assert ast.name == "pick" and ast.params == [("?x", "thing"), ("?c", "color")]
    assert ast.pre == [["free"], ["colored", "?x", "?c"]]


def test_provenance_is_labelled_simulated():
    b = SimulatedBackend(toy_oracle(), seed=1)
    reply = b.sample(_req("goal", "t-stick"), 0)
    assert reply.provenance.simulated is True
    assert reply.provenance.backend == "simulated"
    assert "errors=[" in reply.provenance.source
    assert "TEST DOUBLE" in b.describe()
    llm = LLM(b)
    resp = llm.complete(_req("goal", "t-stick", n=3))
    assert resp.provenance.simulated and all(p.simulated for p in resp.sample_provenance)
    assert llm.usage().simulated and "SIMULATED" in llm.usage().render()
    assert "SIMULATED" in llm.describe()


def test_determinism_across_instances_and_sample_addressing():
    a = SimulatedBackend(toy_oracle(), seed=7)
    b = SimulatedBackend(toy_oracle(), seed=7)
    for kind, key in [("goal", "t-stick"), ("goal", "t-potato"), ("decompose", "t-wood"), ("operator", "craft-stick"), ("operator", "mine-x")]:
        for k in range(6):
            assert a.sample(_req(kind, key), k) == b.sample(_req(kind, key), k)
    # complete() sample k == sample(k) alone
    resp = LLM(a).complete(_req("operator", "craft-stick", n=4))
    assert resp.completions == tuple(LLM(b).sample(_req("operator", "craft-stick"), k) for k in range(4))
    # another seed differs somewhere
    c = SimulatedBackend(toy_oracle(), seed=8)
    texts = lambda be: [be.sample(_req("operator", "craft-stick"), k).completion.text for k in range(8)]
    assert texts(a) != texts(c)


def test_byte_identical_across_processes():
    code = (
        "from ada.llm import SimulatedBackend, ChatRequest, RequestTag\n"
        "from ada.llm.simulated.toy import toy_oracle\n"
        "import json\n"
        "b = SimulatedBackend(toy_oracle(), seed=11)\n"
        "out = [b.sample(ChatRequest.from_prompt('m', 'p', tag=RequestTag(kind, key, 1)), k).completion.text\n"
        "       for kind, key in [('goal','t-stick'),('decompose','t-wood'),('operator','chop-wood')] for k in range(4)]\n"
        "print(json.dumps(out))\n"
    )
    runs = [
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                       env={"PYTHONHASHSEED": seed, "PATH": ""}).stdout
        for seed in ("1", "2")
    ]
    assert runs[0] == runs[1]
    b = SimulatedBackend(toy_oracle(), seed=11)
    here = [b.sample(ChatRequest.from_prompt("m", "p", tag=RequestTag(kind, key, 1)), k).completion.text
            for kind, key in [("goal", "t-stick"), ("decompose", "t-wood"), ("operator", "chop-wood")] for k in range(4)]
    assert json.loads(runs[0]) == here


def test_iteration_changes_the_draw():
    b = SimulatedBackend(toy_oracle(), seed=0)
    t0 = [b.sample(_req("operator", "craft-stick", it=0), k).completion.text for k in range(8)]
    t1 = [b.sample(_req("operator", "craft-stick", it=1), k).completion.text for k in range(8)]
    assert t0 != t1


@pytest.mark.parametrize("mode", MODES)
def test_error_mode_rates_roughly_as_configured(mode):
    rate = 0.3
    rates = ErrorRates(**{m: (rate if m == mode else 0.0) for m in MODES})
    b = SimulatedBackend(toy_oracle(), seed=123, rates=rates)
    kind = "goal" if mode == "ambiguous_goal_object" else "operator"
    key = "t-stick" if kind == "goal" else "craft-stick"
    n = 600
    hits = 0
    for k in range(n):
        ans = b.answer(RequestTag(kind, key, 0), k)
        assert set(ans.errors) <= {mode}
        hits += mode in ans.errors
    # deterministic seed: this is a fixed number, the bound only documents "roughly"
    assert abs(hits / n - rate) < 0.06, (mode, hits / n)


def test_each_mode_changes_output_the_way_it_says():
    oracle = TinyOracle()
    truth_op = parse_operator(oracle.operator_pddl("pick"))

    def first_with(mode, kind, key):
        b = SimulatedBackend(oracle, seed=5, rates=ErrorRates(**{m: (1.0 if m == mode else 0.0) for m in MODES}))
        return b.answer(RequestTag(kind, key, 0), 0)

    a = first_with("missing_precondition", "operator", "pick")
    op = parse_operator(a.text[a.text.index("(:action"): a.text.rindex("<END>")])
    assert len(op.pre) == len(truth_op.pre) - 1

    a = first_with("invented_predicate", "operator", "pick")
    op = parse_operator(a.text[a.text.index("(:action"): a.text.rindex("<END>")])
    assert any(atom[0] not in oracle.predicates() for atom in op.pre)

    a = first_with("wrong_arg_types", "operator", "pick")
    op = parse_operator(a.text[a.text.index("(:action"): a.text.rindex("<END>")])
    assert op.params != truth_op.params and [v for v, _ in op.params] == [v for v, _ in truth_op.params]

    a = first_with("ambiguous_goal_object", "goal", "g1")
    assert "Red" not in a.text or "Box" not in a.text

    a = first_with("truncated", "decompose", "g1")
    assert a.finish_reason == "length" and not a.text.endswith("<END>")

    a = first_with("redundant_variant", "decompose", "g1")
    lines = a.text.splitlines()
    assert len(lines) == 5 and len(set(lines)) == 4

    a = first_with("missing_precondition", "decompose", "g1")
    assert a.text.splitlines()[-2] == "(drop a Box)" and len(a.text.splitlines()) == 3


def test_wrong_tool_or_station_swaps_a_sibling_constant():
    oracle = toy_oracle()
    b = SimulatedBackend(oracle, seed=2, rates=ErrorRates(**{m: (1.0 if m == "wrong_tool_or_station" else 0.0) for m in MODES}))
    truth = oracle.operator_pddl("craft-stick")
    counts = Counter()
    for k in range(20):
        a = b.answer(RequestTag("operator", "craft-stick", 0), k)
        assert a.errors == ("wrong_tool_or_station",)
        block = a.text[a.text.index("(:action"): a.text.rindex("<END>")]
        assert parse_operator(block) != parse_operator(truth)
        counts["WorkStation" in block] += 1
    assert counts[False] > 0  # sometimes the station itself is swapped


def test_unknown_operator_is_made_up_and_unknown_task_raises():
    b = SimulatedBackend(toy_oracle(), seed=0, rates=ErrorRates.none())
    r = b.sample(_req("operator", "smelt-iron"), 0)
    assert "(:action smelt-iron" in r.completion.text and "made-up" in r.provenance.source
    with pytest.raises(LLMError):
        b.sample(_req("goal", "no-such-task"), 0)


def test_other_kind_and_missing_oracle():
    b = SimulatedBackend(None)
    assert "OK" in b.sample(_req("other", "probe"), 0).completion.text
    with pytest.raises(ConfigError):
        b.sample(_req("goal", "t"), 0)


def test_rates_validated():
    with pytest.raises(ConfigError):
        ErrorRates(truncated=1.5)


def test_dict_oracle_siblings_and_goal_wrapper():
    o = DictOracle(goals={"x": "(:goal (and (p A)))"}, constant_types={"A": "t", "B": "t", "C": "u"})
    from ada.llm.simulated.oracle import siblings

    assert siblings(o, "A") == ["B"]
    b = SimulatedBackend(o, rates=ErrorRates.none())
    assert "(p A)" in b.sample(_req("goal", "x"), 0).completion.text


from hypothesis import given, settings
from hypothesis import strategies as st

_rate = st.floats(min_value=0.0, max_value=1.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), k=st.integers(0, 50), rates=st.builds(ErrorRates, *([_rate] * len(MODES))),
       case=st.sampled_from([("goal", "t-stick"), ("goal", "t-potato"), ("decompose", "t-wood"),
                             ("operator", "craft-stick"), ("operator", "chop-wood"), ("operator", "made-up")]))
def test_any_rates_never_crash_and_untruncated_outputs_parse(seed, k, rates, case):
    kind, key = case
    ans = SimulatedBackend(toy_oracle(), seed=seed, rates=rates).answer(RequestTag(kind, key, 0), k)
    assert ans.finish_reason in ("stop", "length")
    assert set(ans.errors) <= set(MODES)
    if ans.finish_reason == "length":
        assert ans.errors[-1] == "truncated"
        return
    if kind == "goal":
        goal_formula(ans.text[ans.text.index("(:goal"):])
    elif kind == "decompose":
        assert ans.text.endswith("<END>")
        for line in ans.text.splitlines()[:-1]:
            assert isinstance(parse(line), list)
    else:
        parse_operator(ans.text[ans.text.index("(:action"): ans.text.rindex("<END>")])


def test_simulated_reply_is_labelled_a_test_double_with_its_errors_and_note():
    from ada.llm.simulated import SimAnswer
    from ada.llm.simulated.model import simulated_reply

    req = _req("goal", "x")
    r = simulated_reply(req, 2, SimAnswer("(:goal", "length", ("invented_predicate", "truncated"), "a note"), "L s=1")
    assert r.provenance.backend == "simulated" and r.provenance.simulated
    assert r.provenance.source == f"L s=1 {req.tag.describe()}#2 errors=[invented_predicate,truncated] (a note)"
    assert (r.completion.text, r.completion.sample_index, r.completion.finish_reason) == ("(:goal", 2, "length")
    plain = simulated_reply(req, 0, SimAnswer("ok", "stop", ()), "L")
    assert plain.provenance.source == f"L {req.tag.describe()}#0 errors=[]"
