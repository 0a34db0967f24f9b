"""Goal-proposal prompt, supervision sample and goal parser (published completions included)."""

from __future__ import annotations

import json
import random

from hypothesis import given, settings
from hypothesis import strategies as st

from ada.core import And, Atom, Exists, Not, Param
from ada.core.env import Task
from ada.envs.minecraft.vocabulary import vocabulary
from ada.llm.types import ChatMessage
from ada.pddl import parse_formula, parse_problem
from ada.prompts.canonical import formula_key
from ada.prompts.goals import (
    HEADER,
    GoalExample,
    GoalParse,
    build_goal_messages,
    goal_examples,
    parse_goal_completion,
    supervised_goal_examples,
)
from ada.prompts.render import MINECRAFT_STATE, render_vocabulary
from ada.learner.repair import repair_goal

MC = vocabulary()

PROBLEM = parse_problem("""
(define (problem tiny) (:domain crafting-world-v20230404-teleport)
 (:objects o1 - object o2 - object o3 - object i1 - inventory i2 - inventory t1 - tile t2 - tile)
 (:init (object-of-type o1 Tree) (object-at o1 t2) (object-of-type o2 Axe) (object-of-type o3 Hypothetical)
        (inventory-empty i1) (inventory-empty i2) (agent-at t1))
 (:goal (and (inventory-holding i2 o3) (object-of-type o3 Wood))))
""")


def task(i: int) -> Task:
    goal = parse_formula(f"(and (inventory-holding i1 o{i}) (object-of-type o{i} Wood))")
    return Task(f"train_{i}", f"Mine wood number {i}.", PROBLEM.with_goal(goal))


def test_supervised_sample_is_a_seeded_ten_percent():
    tasks = [task(i) for i in range(100)]
    a = supervised_goal_examples(tasks, 0.1, random.Random(0))
    assert len(a) == 10 and len({e.language for e in a}) == 10
    assert a == supervised_goal_examples(list(reversed(tasks)), 0.1, random.Random(0))  # order-independent
    assert a != supervised_goal_examples(tasks, 0.1, random.Random(1))
    by_lang = {t.language: t.problem.goal for t in tasks}
    assert all(e.goal == by_lang[e.language] for e in a)
    assert len(supervised_goal_examples(tasks[:3], 0.1, random.Random(0))) == 1
    assert supervised_goal_examples(tasks, 0.0, random.Random(0)) == ()
    assert supervised_goal_examples([], 0.1) == ()


def test_goal_examples_add_sampled_solved_goals():
    sup = supervised_goal_examples([task(i) for i in range(20)], 0.1, random.Random(0))
    solved = [GoalExample(f"s{i}", parse_formula("(inventory-empty i1)")) for i in range(6)]
    a = goal_examples(sup, solved, n_solved=3, rng=random.Random(2))
    assert a[:2] == sup and len(a) == 5 and len({e.language for e in a[2:]}) == 3
    assert a == goal_examples(sup, solved, n_solved=3, rng=random.Random(2))
    assert goal_examples(sup, [], n_solved=3, rng=random.Random(2)) == sup


def test_prompt_shape_and_hidden_goal():
    ex = [GoalExample("Mine iron ore.", parse_formula("(and (inventory-holding i3 o17) (object-of-type o17 IronOre))"))]
    msgs = build_goal_messages("Mine wood from the map.", PROBLEM, MC, ex, n_goals=4, spec=MINECRAFT_STATE)
    assert all(isinstance(m, ChatMessage) for m in msgs)
    assert [m.role for m in msgs] == ["system", "user", "assistant", "user"]
    assert msgs[0].content.startswith(HEADER) and render_vocabulary(MC) in msgs[0].content
    assert msgs[1].content == ";; Goal: Mine iron ore.\n;; PDDL Goal:"
    assert msgs[2].content == "(:goal (and (inventory-holding i3 o17) (object-of-type o17 IronOre)))\n<END>"
    last = msgs[-1].content
    assert "o1 - object ; Tree" in last and "i1 i2 - inventory" in last and "t1 t2 - tile" in last
    assert ";; Goal: Mine wood from the map." in last and "up to 4 different PDDL goals" in last
    assert "(inventory-holding i2 o3)" not in "\n".join(m.content for m in msgs)
    assert parse_goal_completion(msgs[2].content).goals == (ex[0].goal,)
    assert build_goal_messages("Mine wood from the map.", PROBLEM, MC, ex, n_goals=4, spec=MINECRAFT_STATE) == msgs


def test_parse_several_goals_deduplicated():
    text = """;; PDDL Goal:
(:goal (exists (?i - inventory) (exists (?o - object) (and (inventory-holding ?i ?o) (object-of-type ?o Wood)))))
(:goal (exists (?x - inventory) (exists (?y - object) (and (object-of-type ?y Wood) (inventory-holding ?x ?y)))))
(:goal (and (inventory-holding i2 o3) (object-of-type o3 WoodPlank)))
<END>
(:goal (and (inventory-holding i1 o1)))"""
    p = parse_goal_completion(text)
    assert len(p.goals) == 2 and [i.kind for i in p.issues] == ["duplicate"]
    assert isinstance(p.goals[0], Exists)


def test_parse_limit_prefixes_and_bare_formulas():
    goals = "\n".join(f"(:goal (inventory-holding i{k} o1))" for k in range(6))
    p = parse_goal_completion(goals, max_goals=4)
    assert len(p.goals) == 4 and p.issues[-1].kind == "over-limit"
    for prefix in ("", ";; PDDL Goal: \n", "PDDL Goal: \n", "```pddl\n"):
        bare = parse_goal_completion(prefix + "(and (inventory-holding i3 o17) (object-of-type o17 Potato))")
        assert bare.goals == (And((Atom("inventory-holding", ("i3", "o17")), Atom("object-of-type", ("o17", "Potato")))),)


def test_parse_lenient_quantifiers_and_conjunction_of_bodies():
    text = """(:goal
    (exists (?a - agent) (?l - location) (?o - object)
        (and (atLocation ?a ?l) (objectType ?o StatueType))))"""
    p = parse_goal_completion(text)
    (g,) = p.goals
    assert isinstance(g, Exists) and [v.name for v in g.variables] == ["?a", "?l", "?o"]
    assert {i.kind for i in p.issues} == {"lenient"}
    two = parse_goal_completion("(:goal (isHot ?o) (isClean ?o))").goals
    assert two == (And((Atom("isHot", ("?o",)), Atom("isClean", ("?o",)))),)


def test_parse_truncated_and_missing():
    t = parse_goal_completion("(:goal (and (inventory-holding i3 o17) (object-of-type o17")
    assert t.goals == () and t.issues[0].kind == "truncated"
    n = parse_goal_completion("pick_and_place_simple-Statue-None-FloorLamp")
    assert n.goals == () and n.issues[-1].kind == "no-block"
    bad = parse_goal_completion("(:goal (and (p (f x)) (q a)))")
    assert bad.goals == (And((Atom("q", ("a",)),)),) and bad.issues[0].kind == "lenient"


ATOMS = st.builds(
    lambda p, a: Atom(p, tuple(a)),
    st.sampled_from([p.name for p in MC.predicates]),
    st.lists(st.sampled_from(["o1", "o2", "i1", "t1", "Wood", "?x"]), max_size=3),
)
GOALS = st.recursive(
    ATOMS,
    lambda inner: st.one_of(
        st.builds(lambda xs: And(tuple(xs)), st.lists(inner, min_size=1, max_size=4)),
        st.builds(Not, inner),
        st.builds(lambda b: Exists((Param("?x", "object"),), b), inner),
    ),
    max_leaves=8,
)


@settings(max_examples=150, deadline=None)
@given(GOALS, st.sampled_from(["", ";; PDDL Goal: \n", "PDDL Goal: \n"]), st.booleans())
def test_emit_then_parse_is_identity(goal, prefix, end):
    text = f"{prefix}(:goal {goal.to_pddl()})" + ("\n<END>" if end else "")
    assert parse_goal_completion(text).goals == (goal,)


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=300))
def test_parser_never_raises(text):
    assert isinstance(parse_goal_completion(text), GoalParse)


# --------------------------------------------------------------------------- published completions


def _completions(shared_data, run):
    root = shared_data / "ada-reference/generated" / run
    for it in sorted(p for p in root.iterdir() if p.is_dir()):
        for f in sorted(it.glob("*_codex_goals_.json")):
            for key, entry in json.loads(f.read_text()).items():
                for text in entry["codex_output"]:
                    yield it.name, key, text


def test_every_published_minecraft_goal_parses(shared_data):
    expected = {"_cw_v20230204_mining_only_final_generated": 388, "_cw_v20230829_crafting_only_final_generated": 117}
    for run, n_expected in expected.items():
        n = 0
        for it, key, text in _completions(shared_data, run):
            p = parse_goal_completion(text)
            assert len(p.goals) == 1 and not p.issues, (run, it, key, p.issues)
            n += 1
        assert n == n_expected


def test_published_goals_repair_over_the_task_objects(shared_data):
    from ada.envs.minecraft.datasets import load_reference_records

    records = load_reference_records("mining", shared_data)
    problems = {r["problem_id"]: parse_problem(r["problem_pddl"]) for split in records.values() for r in split}
    n = ok = 0
    for _, key, text in _completions(shared_data, "_cw_v20230204_mining_only_final_generated"):
        for g in parse_goal_completion(text).goals:
            r = repair_goal(g, MC, problems[key])
            n += 1
            ok += r.ok and not r.changed
    assert n == 388 and ok == 388


def test_published_alfred_goals(shared_data):
    """ALFRED dev run: 204 completions; 186 hold a readable goal, 17 none (only a task label), 1 is cut off."""
    n = with_goal = missing = truncated = 0
    for _, _, text in _completions(shared_data, "alfred_cot_250_ground_truth_080123"):
        p = parse_goal_completion(text)
        n += 1
        with_goal += bool(p.goals)
        missing += any(i.kind == "no-block" for i in p.issues)
        truncated += any(i.kind == "truncated" for i in p.issues)
        assert len({formula_key(g) for g in p.goals}) == len(p.goals)
    assert (n, with_goal, missing, truncated) == (204, 186, 17, 1)
