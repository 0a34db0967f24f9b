"""Operator-definition prompt and parser (several definitions per completion, published completions)."""

from __future__ import annotations

import json

from hypothesis import given, settings
from hypothesis import strategies as st

from ada.core import Library, Param
from ada.envs.minecraft.ground_truth import ground_truth_library
from ada.envs.minecraft.vocabulary import vocabulary
from ada.llm.types import ChatMessage
from ada.pddl import parse_operator, parse_vocabulary
from ada.prompts.operators import (
    HEADER,
    OperatorExample,
    OperatorParse,
    build_operator_messages,
    parse_operator_completion,
    parse_operator_completions,
    read_operator_blocks,
)
from ada.prompts.render import render_vocabulary
from ada.learner.repair import repair_operator

MC = vocabulary()
GT = ground_truth_library()
INITIAL = Library(tuple(o for o in GT if o.name in ("move-to", "pick-up", "place-down")))

MINE_WOOD = GT.get("mine-wood")


def test_vocabulary_is_printed_canonically():
    text = render_vocabulary(MC)
    assert text.startswith("(:types tile object inventory object-type)")
    assert "(object-of-type ?x - object ?ot - object-type)" in text
    assert "Hypothetical" in text and "- object-type" in text
    constants = text[text.index("(:constants"): text.index("(:predicates")]
    assert all(c.name in constants for c in MC.constants)
    assert max(len(line) for line in text.split("\n")) <= 100
    assert render_vocabulary(MC) == text


def test_prompt_shape():
    usages = [("i1", "i3", "o4", "o12", "o17", "t7"), ("i2", "i3", "o4", "o11", "o16", "t2")]
    examples = [OperatorExample(INITIAL.get("pick-up"), (("i1", "o14", "t8"),)), INITIAL.get("move-to")]
    msgs = build_operator_messages("mine-wood", usages, MC, examples, n_definitions=3)
    assert all(isinstance(m, ChatMessage) for m in msgs)
    assert [m.role for m in msgs] == ["system", "user", "assistant", "user", "assistant", "user"]
    assert msgs[0].content.startswith(HEADER) and render_vocabulary(MC) in msgs[0].content
    assert msgs[1].content == ";; Operator: pick-up\n;; Example: (pick-up i1 o14 t8)"
    assert msgs[2].content.startswith("(:action pick-up") and msgs[2].content.endswith("<END>")
    assert parse_operator(msgs[2].content) == INITIAL.get("pick-up")
    last = msgs[-1].content
    assert ";; Operator: mine-wood" in last and ";; Example: (mine-wood i1 i3 o4 o12 o17 t7)" in last
    assert "up to 3 different definitions" in last
    # no definition of the operator to learn leaks into the prompt
    defined = [op.name for m in msgs for op, _ in read_operator_blocks(m.content)[0]]
    assert defined == ["pick-up", "move-to"]
    assert build_operator_messages("mine-wood", usages, MC, examples, n_definitions=3) == msgs


def test_prompt_accepts_a_library_and_limits_usages():
    usages = [("a", str(i)) for i in range(20)]
    msgs = build_operator_messages("x", usages, MC, INITIAL, max_usages=4, n_definitions=1)
    assert len(msgs) == 1 + 2 * len(INITIAL) + 1
    assert msgs[-1].content.count(";; Example:") == 4 and "different definitions" not in msgs[-1].content


def _variant(op, mapping):
    """The same definition with renamed and reordered parameters."""
    params = tuple(Param(mapping[p.name], p.type) for p in reversed(op.parameters))
    renamed = op.precondition.substitute(mapping)
    effects = tuple(reversed([e.substitute(mapping) for e in op.effects]))
    from dataclasses import replace
    return replace(op, parameters=params, precondition=renamed, effects=effects)


def test_several_definitions_renamed_and_deduplicated():
    a = MINE_WOOD
    b = _variant(a, {p.name: f"?v{i}" for i, p in enumerate(a.parameters)})  # same definition
    c = GT.get("mine-coal").renamed("mine-wood")  # a different one
    text = (
        ";; Guess 1\n" + a.to_pddl() + "\n\n;; Guess 2 (same as 1)\n" + b.to_pddl()
        + "\n<END>\n;; Guess 3\n" + c.to_pddl() + "\n<END>"
    )
    p = parse_operator_completion(text, "mine-wood")
    assert [d.name for d in p.definitions] == ["mine-wood_0", "mine-wood_1"]
    assert p.definitions[0] == a.renamed("mine-wood_0") and p.definitions[1] == c.renamed("mine-wood_1")
    assert [i.kind for i in p.issues] == ["duplicate"] and p.n_blocks == 3 and not p.errors


def test_malformed_block_does_not_lose_the_others():
    good = MINE_WOOD.to_pddl()
    bad = "(:action mine-wood :parameters (?x - object) :precondition (and (p (f ?x))) :effect (and (q ?x)))"
    truncated = "(:action mine-wood :parameters (?x - object) :precondition (and (agent-at"
    p = parse_operator_completion(f"{bad}\n{good}\n{truncated}", "mine-wood")
    assert p.definitions == (MINE_WOOD.renamed("mine-wood_0"),)
    assert [e.index for e in p.errors] == [0, 2] and p.n_blocks == 3
    assert sorted(i.kind for i in p.issues) == ["parse-error", "truncated"]


def test_lenient_parameters_and_renaming():
    text = """;; Parameter Reasoning: all objects used are parameters.
(:action Mine-Log
  :parameters (?i - inventory ?x - object Hypothetical ?t - tile)
  :precondition (and (agent-at ?t) (object-at ?x ?t))
  :effect (and (inventory-holding ?i ?x) (not (object-at ?x ?t))))
<END>"""
    p = parse_operator_completion(text, "mine-wood")
    (d,) = p.definitions
    assert d.name == "mine-wood_0"
    assert [q.name for q in d.parameters] == ["?i", "?x", "?t"]
    assert {i.kind for i in p.issues} == {"lenient", "renamed"}


def test_limit_and_normalize():
    ops = [GT.get(n).renamed("m") for n in ("mine-wood", "mine-coal", "mine-gold-ore", "mine-feather")]
    text = "\n".join(o.to_pddl() for o in ops)
    p = parse_operator_completion(text, "m", max_definitions=3)
    assert len(p.definitions) == 3 and p.issues[-1].kind == "over-limit"
    # normalize by repair: a definition rejected by repair is dropped, so later ones move up
    p2 = parse_operator_completion(text, "m", normalize=lambda o: repair_operator(o, MC, max_arity=9).operator
                                   if o.precondition != ops[0].precondition else None)
    assert [d.precondition for d in p2.definitions] == [o.precondition for o in ops[1:]]


def test_completions_merged_and_names_by_distinct_index():
    texts = [MINE_WOOD.to_pddl(), "no operator here", MINE_WOOD.to_pddl(), GT.get("mine-coal").to_pddl()]
    p = parse_operator_completions(texts, "mine-wood")
    assert [d.name for d in p.definitions] == ["mine-wood_0", "mine-wood_1"]
    assert sorted(i.kind for i in p.issues) == ["duplicate", "no-block", "renamed"]


def test_cut_when_the_model_goes_on_with_another_operator():
    text = MINE_WOOD.to_pddl() + "\n<END>\n\n;; Operator: mine-coal\n" + GT.get("mine-coal").to_pddl()
    p = parse_operator_completion(text, "mine-wood")
    assert len(p.definitions) == 1 and p.issues[0].kind == "chatter"


@settings(max_examples=150, deadline=None)
@given(st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=300))
def test_parser_never_raises_on_noise(text):
    assert isinstance(parse_operator_completion(text, "x"), OperatorParse)


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(GT.operators), st.data())
def test_parser_never_raises_on_truncation(op, data):
    text = op.to_pddl()
    cut = data.draw(st.integers(0, len(text)))
    p = parse_operator_completion(text[:cut], op.name)
    if cut == len(text):
        assert p.definitions == (op.renamed(op.name + "_0"),)
    else:
        assert len(p.definitions) + len(p.errors) <= 1


# --------------------------------------------------------------------------- published completions


def _operator_files(shared_data, run):
    root = shared_data / "ada-reference/generated" / run
    for it in sorted(p for p in root.iterdir() if p.is_dir()):
        for f in sorted(it.glob("*_codex_operators.json")):
            yield it.name, json.loads(f.read_text())


def test_every_published_operator_completion_parses(shared_data):
    """Mining 57 completions, Crafting 81, ALFRED dev 45: each gives exactly one definition."""
    counts = {}
    for run in ("_cw_v20230204_mining_only_final_generated", "_cw_v20230829_crafting_only_final_generated",
                "alfred_cot_250_ground_truth_080123"):
        n = ok = 0
        for _, data in _operator_files(shared_data, run):
            for name, entry in data.items():
                for text in entry["codex_output"]:
                    n += 1
                    p = parse_operator_completion(text, name)
                    assert len(p.definitions) == 1 and not p.errors, (run, name, p.issues)
                    assert p.definitions[0].name == f"{name}_0"
                    ok += 1
        counts[run] = (n, ok)
    assert counts == {
        "_cw_v20230204_mining_only_final_generated": (57, 57),
        "_cw_v20230829_crafting_only_final_generated": (81, 81),
        "alfred_cot_250_ground_truth_080123": (45, 45),
    }


def test_published_samples_merged_per_name(shared_data):
    """Per name, the 3 (Mining/Crafting) or 5 (ALFRED) samples merge into at most that many distinct ones."""
    for run in ("_cw_v20230204_mining_only_final_generated", "alfred_cot_250_ground_truth_080123"):
        for _, data in _operator_files(shared_data, run):
            for name, entry in data.items():
                p = parse_operator_completions(entry["codex_output"], name)
                assert 1 <= len(p.definitions) <= len(entry["codex_output"])
                assert len({d.name for d in p.definitions}) == len(p.definitions)


def test_published_alfred_definitions_repair(shared_data):
    vocab = parse_vocabulary((shared_data / "ada-reference/data/domains/alfred_linearized.pddl").read_text())
    results = []
    for _, data in _operator_files(shared_data, "alfred_cot_250_ground_truth_080123"):
        for name, entry in data.items():
            for text in entry["codex_output"]:
                for d in parse_operator_completion(text, name).definitions:
                    results.append(repair_operator(d, vocab, max_arity=9))
    assert len(results) == 45 and sum(r.ok for r in results) >= 35
