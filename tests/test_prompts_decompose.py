"""Decomposition prompt, plan-sketch parser, new-operator extraction, constructed examples."""

from __future__ import annotations

import json
import random

from hypothesis import given, settings
from hypothesis import strategies as st

from ada.core import Library, PlanStep
from ada.envs.minecraft.ground_truth import ground_truth_library
from ada.envs.minecraft.vocabulary import vocabulary
from ada.llm.types import ChatMessage
from ada.pddl import parse_problem
from ada.prompts.decompose import (
    HEADER,
    PlanSketch,
    build_decompose_messages,
    decompose_examples,
    new_operator_usages,
    parse_decomposition,
    usage_counts,
)
from ada.prompts.examples import (
    DecompositionExample,
    constructed_examples,
    describe_step,
    example_from_solved,
    reachable_plans,
    sample_examples,
    uses_only,
    words,
)
from ada.prompts.render import ALFRED_STATE, MINECRAFT_STATE, render_state

MC = vocabulary()
INITIAL = Library(tuple(o for o in ground_truth_library() if o.name in ("move-to", "pick-up", "place-down")))
SKILLS = {o.name for o in ground_truth_library()} - set(INITIAL.names())

PROBLEM = parse_problem("""
(define (problem tiny) (:domain crafting-world-v20230404-teleport)
 (:objects o1 - object o2 - object o3 - object i1 - inventory i2 - inventory t1 - tile t2 - tile t3 - tile)
 (:init (object-of-type o1 Tree) (object-at o1 t2) (object-of-type o2 Axe) (object-at o2 t3)
        (object-of-type o3 Hypothetical) (inventory-empty i1) (inventory-empty i2) (agent-at t1)
        (tile-right t1 t2) (tile-right t2 t3) (tile-left t2 t1) (tile-left t3 t2))
 (:goal (and (inventory-holding i2 o3) (object-of-type o3 Wood))))
""")


def steps(*texts: str) -> tuple[PlanStep, ...]:
    out = []
    for t in texts:
        parts = t.strip("()").split()
        out.append(PlanStep(parts[0], tuple(parts[1:])))
    return tuple(out)


# --------------------------------------------------------------------------- state rendering


def test_state_lists_unary_facts_only():
    text = render_state(PROBLEM, MINECRAFT_STATE)
    lines = text.split("\n")
    assert ";; o1: Tree" in lines and ";; o2: Axe" in lines and ";; o3: Hypothetical" in lines
    assert ";; i1: (inventory-empty)" in lines and ";; t1: (agent-at)" in lines
    assert ";; tile: t2 t3" in lines
    assert "object-at" not in text and "tile-right" not in text


def test_alfred_state_shows_categories_and_able_flags():
    p = parse_problem("""(define (problem a) (:domain alfred)
      (:objects agent1 - agent apple_1 - object counter_1 - receptacle loc_1 - location)
      (:init (objectType apple_1 AppleType) (pickupable apple_1) (sliceable apple_1) (isHot apple_1)
             (receptacleType counter_1 CounterTopType) (objectAtLocation apple_1 loc_1))
      (:goal (isHot apple_1)))""")
    lines = render_state(p, ALFRED_STATE).split("\n")
    assert ";; apple_1: AppleType (pickupable, sliceable)" in lines
    assert ";; counter_1: CounterTopType" in lines
    assert ";; agent: agent1" in lines and ";; location: loc_1" in lines


# --------------------------------------------------------------------------- prompt


def test_prompt_shape_examples_and_hidden_goal():
    ex = [DecompositionExample("Pick up the axe.", steps("(move-to t1 t3)", "(pick-up i1 o2 t3)"), "")]
    msgs = build_decompose_messages("Mine wood from the map.", PROBLEM, ex, spec=MINECRAFT_STATE)
    assert all(isinstance(m, ChatMessage) for m in msgs)
    assert [m.role for m in msgs] == ["system", "user", "assistant", "user"]
    assert msgs[0].content.startswith(HEADER)
    assert HEADER == ";;;; Given natural language goals, predict a sequence of PDDL actions."
    assert msgs[2].content == "(move-to t1 t3)\n(pick-up i1 o2 t3)\n<END>"
    assert ";; Goal: Mine wood from the map." in msgs[3].content and ";; o1: Tree" in msgs[3].content
    everything = "\n".join(m.content for m in msgs)
    assert "Wood" not in everything.replace("wood", "")  # the hidden goal (object-of-type o3 Wood) is not shown
    assert build_decompose_messages("Mine wood from the map.", PROBLEM, ex, spec=MINECRAFT_STATE) == msgs


def test_examples_carry_their_own_state():
    solved = example_from_solved("Mine wood.", steps("(mine-wood i1 i2 o1 o2 o3 t2)"), PROBLEM, MINECRAFT_STATE)
    msgs = build_decompose_messages("Craft a stick.", None, [solved], spec=MINECRAFT_STATE)
    assert ";; Initial state:\n;; o1: Tree" in msgs[1].content
    assert "Initial state" not in msgs[-1].content


def test_decompose_examples_sample_solved_with_rng():
    constructed = [DecompositionExample(f"c{i}", ()) for i in range(2)]
    solved = [DecompositionExample(f"s{i}", ()) for i in range(10)]
    a = decompose_examples(constructed, solved, n_solved=3, rng=random.Random(4))
    b = decompose_examples(constructed, solved, n_solved=3, rng=random.Random(4))
    assert a == b and a[:2] == tuple(constructed) and len(a) == 5
    assert len({e.goal for e in a[2:]}) == 3
    assert sample_examples(solved, 50, random.Random(0)) and len(sample_examples(solved, 50, random.Random(0))) == 10
    assert sample_examples(solved, 0, random.Random(0)) == ()


# --------------------------------------------------------------------------- parser


def test_parse_plain_and_end():
    sk = parse_decomposition("(move-to t1 t7)\n(pick-up i1 o12 t7)\n(mine-wood i1 i3 o4 o12 o17 t7)\n<END>\n(junk)")
    assert sk.steps == steps("(move-to t1 t7)", "(pick-up i1 o12 t7)", "(mine-wood i1 i3 o4 o12 o17 t7)")
    assert sk.ended and not sk.truncated and not sk.issues


def test_parse_numbering_fences_chatter_and_comments():
    text = (
        "Sure! Here is the plan:\n```pddl\n1. (move-to t1 t2)\n2) (pick-up i1 o2 t2) ; grab the axe\n"
        "- (move-right )\nStep 4: (place-down i1 o2 t3)\n```\n"
    )
    sk = parse_decomposition(text)
    assert sk.steps == steps("(move-to t1 t2)", "(pick-up i1 o2 t2)", "(move-right)", "(place-down i1 o2 t3)")
    assert [i.kind for i in sk.issues] == ["chatter"]
    assert not sk.ended


def test_parse_truncated_last_step_is_dropped_and_reported():
    sk = parse_decomposition("(move-to t1 t2)\n(pick-up i1 o2 t2)\n(mine-wood i1 i3 o4")
    assert sk.steps == steps("(move-to t1 t2)", "(pick-up i1 o2 t2)")
    assert sk.truncated and sk.issues[-1].kind == "truncated"


def test_parse_multiline_step_and_new_example_cut():
    sk = parse_decomposition("(craft-bed\n  i1 i2 o3)\n(move-to t1 t2)\n\n;; Goal: Mine gold.\n(mine-gold i1)")
    assert sk.steps == steps("(craft-bed i1 i2 o3)", "(move-to t1 t2)")
    assert any(i.kind == "chatter" for i in sk.issues)


def test_parse_rejects_non_steps():
    sk = parse_decomposition("(move-to t1 t2)\n((nested))\n(:action x)\n(ok a, b,)\n(bad arg:)")
    assert sk.steps == steps("(move-to t1 t2)", "(ok a b)")
    assert [i.kind for i in sk.issues] == ["not-a-step", "not-a-step", "not-a-step"]


def test_parse_empty():
    sk = parse_decomposition("I cannot help with that.")
    assert sk.steps == () and {i.kind for i in sk.issues} == {"chatter", "empty"}


NAMES = st.from_regex(r"[a-z][a-z0-9]{0,6}(-[a-z0-9]{1,5}){0,2}", fullmatch=True)
ARGS = st.from_regex(r"[a-z][a-z0-9_]{0,4}", fullmatch=True)
PLANS = st.lists(st.builds(lambda n, a: PlanStep(n, tuple(a)), NAMES, st.lists(ARGS, max_size=5)), min_size=1, max_size=8)


@settings(max_examples=100, deadline=None)
@given(PLANS, st.lists(st.sampled_from(["", "1. ", "- ", "Step 2: "]), min_size=8, max_size=8), st.booleans(), st.booleans())
def test_emit_then_parse_is_identity(plan, prefixes, fence, end):
    lines = [prefixes[i % len(prefixes)] + s.to_pddl() for i, s in enumerate(plan)]
    text = "\n".join(lines)
    if fence:
        text = f"```\n{text}\n```"
    if end:
        text += "\n<END>"
    sk = parse_decomposition(text)
    assert sk.steps == tuple(plan) and not sk.truncated and sk.ended == end


@settings(max_examples=100, deadline=None)
@given(PLANS, st.data())
def test_truncation_keeps_a_prefix(plan, data):
    text = "\n".join(s.to_pddl() for s in plan)
    cut = data.draw(st.integers(0, len(text)))
    sk = parse_decomposition(text[:cut])
    k = len(sk.steps)
    assert sk.steps == tuple(plan[:k])
    inside = text[:cut].count("(") > text[:cut].count(")")
    assert sk.truncated == inside


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=300))
def test_parser_never_raises(text):
    sk = parse_decomposition(text)
    assert isinstance(sk, PlanSketch)


# --------------------------------------------------------------------------- new operators


def test_new_operator_usages_and_counts():
    a = PlanSketch(steps("(move-to t1 t2)", "(mine-wood i1 o4 t2)", "(Mine-Wood i1 o4 t2)", "(mine-wood i2 o4 t2)"))
    b = steps("(MOVE-TO t2 t3)", "(craft-stick i1 o5)", "(mine-wood i3 o9 t3)")
    usages = new_operator_usages([a, b], INITIAL)
    assert list(usages) == ["mine-wood", "craft-stick"]
    assert usages["mine-wood"] == [("i1", "o4", "t2"), ("i2", "o4", "t2"), ("i3", "o9", "t3")]
    assert new_operator_usages([a, b], ["move-to"], max_examples=1)["mine-wood"] == [("i1", "o4", "t2")]
    assert dict(usage_counts([a, b], INITIAL)) == {"mine-wood": 2, "craft-stick": 1}


# --------------------------------------------------------------------------- constructed examples


def test_constructed_examples_use_only_the_initial_library():
    ex = constructed_examples([PROBLEM], INITIAL, MC, spec=MINECRAFT_STATE, rng=random.Random(0), n=3,
                              hide_types=("inventory",))
    assert len(ex) == 3
    assert all(uses_only(e, INITIAL.names()) for e in ex)
    assert not any(s.action in SKILLS for e in ex for s in e.plan)
    assert {e.plan[-1].action for e in ex} == {"move-to", "pick-up", "place-down"}
    assert ex[0].plan[-1].action == "place-down"  # the most instructive first
    assert all(e.state.startswith(";; o1: Tree") for e in ex)
    again = constructed_examples([PROBLEM], INITIAL, MC, spec=MINECRAFT_STATE, rng=random.Random(0), n=3,
                                 hide_types=("inventory",))
    assert again == ex


def test_constructed_plans_are_valid_shortest_plans():
    plans = reachable_plans(PROBLEM, INITIAL, MC, max_steps=3)
    assert steps("(move-to t1 t3)", "(pick-up i1 o2 t3)") in plans
    assert all(len(p) <= 3 for p in plans)
    # every plan reaches a new state: picking up o2 needs the agent at t3 first
    assert steps("(pick-up i1 o2 t3)") not in plans


def test_describe_step_words():
    assert words("IronOreVein") == "iron ore vein" and words("AppleType") == "apple" and words("pick-up") == "pick up"
    s = describe_step(PlanStep("pick-up", ("i1", "o2", "t3")), PROBLEM, MINECRAFT_STATE, ("inventory",))
    assert s == "Pick up the axe at t3."
    assert describe_step(PlanStep("move-to", ("t1", "t3")), PROBLEM, MINECRAFT_STATE) == "Move to t3."


# --------------------------------------------------------------------------- published completions


def _completions(shared_data, run: str, kind: str):
    root = shared_data / "ada-reference/generated" / run
    for it in sorted(p for p in root.iterdir() if p.is_dir()):
        for f in sorted(it.glob(f"*_codex_{kind}.json")):
            for key, entry in json.loads(f.read_text()).items():
                for text in entry["codex_output"]:
                    yield it.name, key, text


def test_every_published_decomposition_parses(shared_data):
    runs = {
        "_cw_v20230204_mining_only_final_generated": 485,
        "_cw_v20230829_crafting_only_final_generated": 117,
        "alfred_cot_250_ground_truth_080123": 51,
    }
    for run, expected in runs.items():
        n = 0
        for _, key, text in _completions(shared_data, run, "plans"):
            sk = parse_decomposition(text)
            n += 1
            assert sk.steps and not sk.truncated, (run, key, sk.issues)
            assert not any(i.kind in ("not-a-step", "truncated") for i in sk.issues), (run, key)
            # the parse agrees with the lines that look like steps, up to the first <END>
            body = text.split("<END>")[0]
            assert len(sk.steps) == sum(1 for line in body.split("\n") if line.strip().startswith("(")), (run, key)
        assert n == expected, run


def test_describe_step_leaves_out_constants():
    s = describe_step(PlanStep("put-in", ("i1", "o2", "Wood", "t3")), PROBLEM, MINECRAFT_STATE, ("inventory",))
    assert s == "Put in the axe at t3."
