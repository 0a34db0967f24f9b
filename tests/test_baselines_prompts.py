from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from ada.baselines.code_api import api_doc
from ada.core import And, Atom, Not
from ada.envs.minecraft import generate_benchmark, ground_truth_library, vocabulary
from ada.prompts.baseline_code import build_code_messages, parse_code_completion
from ada.prompts.baseline_subgoals import (
    build_subgoal_messages,
    parse_subgoal_completion,
    render_facts,
    render_subgoals,
    subgoals_from_plan,
)
from ada.prompts.text import CHATTER, DUPLICATE, LENIENT, NO_BLOCK, OVER_LIMIT, TRUNCATED


def _kinds(p):
    return {i.kind for i in p.issues}


# ----------------------------------------------------------------------------- subgoals


def test_subgoal_parser_reads_lines_blocks_and_numbering():
    text = (
        "Here are the subgoals:\n"
        "1. (and (agent-at t3))\n"
        "Step 2: (and (inventory-holding i1 o5) (object-at o5 t3))\n"
        "- (agent-at t7) ; a comment\n"
        "(and\n   (inventory-holding i2 o9)\n   (object-of-type o9 Wood))\n"
        "<END>\n(and (ignored x))"
    )
    p = parse_subgoal_completion(text)
    assert [g.to_pddl() for g in p.subgoals] == [
        "(agent-at t3)",
        "(and (inventory-holding i1 o5) (object-at o5 t3))",
        "(agent-at t7)",
        "(and (inventory-holding i2 o9) (object-of-type o9 Wood))",
    ]
    assert CHATTER in _kinds(p)


def test_subgoal_parser_truncation_duplicates_limits_and_new_example():
    p = parse_subgoal_completion("(and (a x))\n(and (a x))\n(and (b y)\n")
    assert [g.to_pddl() for g in p.subgoals] == ["(a x)"]
    assert {TRUNCATED, DUPLICATE} <= _kinds(p)
    p = parse_subgoal_completion("(p a) (q b)\n(r c)\n(s d)", max_subgoals=2)
    assert p.subgoals[0] == And((Atom("p", ("a",)), Atom("q", ("b",))))
    assert len(p.subgoals) == 2 and {LENIENT, OVER_LIMIT} <= _kinds(p)
    p = parse_subgoal_completion("(agent-at t1)\n;; Goal: Mine wood.\n(agent-at t2)")
    assert [g.to_pddl() for g in p.subgoals] == ["(agent-at t1)"]
    p = parse_subgoal_completion("(not (agent-at t1))")
    assert p.subgoals == (Not(Atom("agent-at", ("t1",))),)
    assert NO_BLOCK in _kinds(parse_subgoal_completion("I cannot help with that."))


def test_render_then_parse_is_identity():
    task = generate_benchmark("mining", seed=3)[0]
    from ada.envs.minecraft import solve_with_rules

    subgoals = subgoals_from_plan(solve_with_rules(task), ground_truth_library())
    assert subgoals
    parsed = parse_subgoal_completion(render_subgoals(subgoals))
    assert tuple(And(tuple(g.args)) if isinstance(g, And) else And((g,)) for g in parsed.subgoals) == tuple(
        g if isinstance(g, And) else And((g,)) for g in subgoals)


def test_subgoal_prompt_hides_the_goal_and_is_deterministic():
    task = generate_benchmark("mining", seed=3)[0]
    state = render_facts(task.problem, ("tile-up", "tile-down", "tile-left", "tile-right"))
    a = build_subgoal_messages(task.language, state, vocabulary(), ())
    b = build_subgoal_messages(task.language, state, vocabulary(), ())
    assert a == b
    assert task.language in a[-1].content and "(agent-at" in a[-1].content
    assert task.problem.goal.to_pddl() not in "".join(m.content for m in a)
    assert "tile-left t" not in a[-1].content


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet=st.sampled_from(list("()andot- ?xyz12\n;:.<>END")), max_size=120))
def test_subgoal_parser_never_raises(text):
    p = parse_subgoal_completion(text)
    assert isinstance(p.subgoals, tuple)


# ----------------------------------------------------------------------------- code


def test_code_parser_splits_skills_and_main():
    text = (
        "Sure! Here is the code:\n```python\nimport math\n\ndef go(o):\n    \"\"\"Go.\"\"\"\n    move_to(location_of(o))\n\n"
        "def go(o):\n    move_to(location_of(o))\n    return 1\n\ngo('o3')\nprint(math.pi)\n```\nThat is all.\n<END>"
    )
    p = parse_code_completion(text)
    assert [s.name for s in p.skills] == ["go"] and "return 1" in p.skills[0].source
    assert p.main.split("\n") == ["import math", "go('o3')", "print(math.pi)"]
    assert DUPLICATE in _kinds(p)


def test_code_parser_without_fences_and_truncated():
    p = parse_code_completion("def a():\n    return 1\n\ndef b():\n    return (2,\n")
    assert [s.name for s in p.skills] == ["a"] and TRUNCATED in _kinds(p)
    p = parse_code_completion("```python\ndef a():\n    return 1\na()\n")  # unclosed fence
    assert [s.name for s in p.skills] == ["a"] and p.main == "a()"
    p = parse_code_completion("def a()\n    return 1\n\nx = 3\n")  # broken first block
    assert p.main == "x = 3" and not p.skills
    assert parse_code_completion("   ").empty
    p = parse_code_completion("if x:\n    y()\nelse:\n    z()\n")
    assert p.main.startswith("if x:") and "else:" in p.main


@settings(max_examples=150, deadline=None)
@given(st.text(max_size=300))
def test_code_parser_never_raises(text):
    p = parse_code_completion(text)
    if not p.empty:
        compile(p.source, "<t>", "exec")  # what it returns always compiles


def test_code_prompt_shows_api_library_and_task():
    from ada.prompts.baseline_code import SkillSource

    msgs = build_code_messages("Mine wood.", "(agent-at t1)", api_doc("minecraft"),
                               (SkillSource("go", "def go(o):\n    pass\n"),), ())
    system = msgs[0].content
    assert "def move_to(tile):" in system and "def objects_of_type(type_name):" in system
    assert "def go(o):" in system and msgs[-1].content.startswith("# Goal: Mine wood.")
    assert api_doc("alfred").count("def ") >= 15


def test_regression_starred_expression_that_parses_but_does_not_compile():
    p = parse_code_completion("*0")
    assert p.empty or compile(p.source, "<t>", "exec")
