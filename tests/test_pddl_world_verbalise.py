"""The goal verbaliser: deterministic, every goal atom mentioned with all its arguments."""

from __future__ import annotations

import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ada.core.domain import Predicate, Vocabulary
from ada.core.formula import And, Atom, Exists, Forall, Not, Or, Param
from ada.envs.pddl import Language, Verbaliser, builtin_world, load_language, verbalise
from ada.envs.pddl.verbalise import fallback
from ada.errors import ConfigError

OBJECTS = ("b1", "b2", "pkg-3", "city1-airport", "x")


def _vocab() -> Vocabulary:
    preds = (
        Predicate("on", (Param("?x", "block"), Param("?y", "block"))),
        Predicate("handempty"),
        Predicate("clear", (Param("?x", "block"),)),
        Predicate("in-city", (Param("?loc", "place"), Param("?city", "city"))),
        Predicate("route", (Param("?a", "place"), Param("?b", "place"), Param("?c", "place"))),
        Predicate("is-red", (Param("?x", "block"),)),
    )
    return Vocabulary("v", predicates=preds)


def _atoms(vocab):
    return st.sampled_from(vocab.predicates).flatmap(
        lambda p: st.tuples(*[st.sampled_from(OBJECTS)] * p.arity).map(lambda args: Atom(p.name, args)))


LANGUAGES = [
    Language(),
    Language({"on": "{x} is on {y}", "clear": "nothing is on {1}", "route": "{c} follows {b} after {a}"},
             {"on": "{x} is off {y}"}, "Please: {goal}."),
]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(_atoms(_vocab()), st.booleans()), min_size=1, max_size=6), st.sampled_from([0, 1]))
def test_deterministic_and_every_goal_atom_mentioned(literals, lang):
    vocab = _vocab()
    goal = And(tuple(a if pos else Not(a) for a, pos in literals))
    v = Verbaliser(vocab, LANGUAGES[lang])
    text = v.verbalise(goal)
    assert text == Verbaliser(vocab, LANGUAGES[lang]).verbalise(goal) == verbalise(goal, vocab, LANGUAGES[lang])
    for atom, pos in literals:
        clause = v.literal(atom, pos)
        assert clause in text
        for arg in atom.args:
            assert arg in clause
    assert text[:1].isupper() or not text[:1].isalpha()


@settings(max_examples=50, deadline=None)
@given(_atoms(_vocab()), _atoms(_vocab()))
def test_quantifiers_and_disjunctions_mention_every_atom(a, b):
    vocab = _vocab()
    goal = Exists((Param("?z", "block"),), Or((a, Forall((Param("?w", "place"),), Not(b)))))
    text = verbalise(goal, vocab)
    assert "for some block z" in text and "for every place w" in text and "at least one of" in text
    for atom in (a, b):
        assert all(arg in text for arg in atom.args)


def test_verbaliser_is_the_same_in_another_process():
    world = builtin_world("logistics")
    tasks = world.tasks()[:5]
    code = ("from ada.envs.pddl import builtin_world\n"
            "for t in builtin_world('logistics').tasks()[:5]: print(t.language)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env={"PYTHONHASHSEED": "123"},
                         check=True, timeout=120)
    assert out.stdout.splitlines() == [t.language for t in tasks]


def test_fallback_reads_names():
    assert fallback("on", ("a", "b")) == "a is on b"
    assert fallback("clear", ("a",)) == "a is clear"
    assert fallback("handempty", ()) == "handempty is true"
    assert fallback("is-red", ("a",)) == "a is red"
    assert fallback("has-key", ("r", "k")) == "r has key k"
    assert fallback("in-city", ("l", "c")) == "l is in city c"
    assert fallback("route", ("a", "b", "c")) == "route holds for a, b and c"
    v = Verbaliser(_vocab())
    assert v.literal(Atom("on", ("a", "b")), False) == "a is not on b"
    assert v.literal(Atom("handempty"), False) == "handempty is not true"
    assert v.literal(Atom("has-key", ("r", "k")), False) == "r does not have key k"


def test_builtin_languages_read_well():
    bw = builtin_world("blocksworld")
    goal = And((Atom("on", ("b1", "b2")), Atom("ontable", ("b2",)), Not(Atom("clear", ("b3",)))))
    assert bw.verbaliser.verbalise(goal) == ("Stack the blocks so that b1 is on b2, b2 is on the table and "
                                             "something is on b3.")
    gr = builtin_world("gripper")
    assert gr.verbaliser.verbalise(And((Atom("carry", ("ball1", "left")),))) == \
        "Carry the balls so that the left gripper holds ball1."


def test_language_file_errors(tmp_path):
    vocab = _vocab()
    bad = {
        "unknown-predicate": '[predicates]\nabove = "{x} is above {y}"\n',
        "missing-argument": '[predicates]\non = "{x} is on something"\n',
        "unknown-placeholder": '[predicates]\non = "{x} is on {z} {y}"\n',
        "no-goal-field": 'goal = "Do it."\n',
        "unknown-key": 'frame = "{goal}"\n',
        "not-toml": 'goal = \n',
    }
    for name, text in bad.items():
        f = tmp_path / f"{name}.toml"
        f.write_text(text)
        with pytest.raises(ConfigError):
            load_language(f, vocab)
    ok = tmp_path / "ok.toml"
    ok.write_text('goal = "Now {goal}!"\n[predicates]\non = "{y} carries {x}"\nclear = "{1} is free"\n')
    lang = load_language(ok, vocab)
    assert verbalise(And((Atom("on", ("a", "b")), Atom("clear", ("c",)))), vocab, lang) == "Now b carries a and c is free!"


@pytest.mark.parametrize("predicate, args, sentence", [
    ("have_image", ("Phenomenon4", "thermograph0"), "Phenomenon4 has image thermograph0"),
    ("communicated_soil_data", ("waypoint2",), "the soil data of waypoint2 is communicated"),
    ("at_rock_sample", ("waypoint0",), "rock sample is at waypoint0"),
    ("fuel-level", ("plane1", "fl3"), "the fuel level of plane1 is fl3"),
    ("equipped_for_soil_analysis", ("rover0",), "rover0 is equipped for soil analysis"),
    ("supports", ("camera0", "colour"), "camera0 supports colour"),
    ("at", ("truck0", "depot0"), "truck0 is at depot0"),
    ("served", ("p1",), "p1 is served"),
    ("visited", ("loc-x0-y1",), "loc-x0-y1 is visited"),
])
def test_the_competitions_naming_styles_read_as_english_without_a_language_file(predicate, args, sentence):
    assert fallback(predicate, args) == sentence
