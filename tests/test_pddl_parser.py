"""Parser: reference quirks, typed errors with positions, and hypothesis properties."""

from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from ada.core import And, Atom, Exists, Literal, Not, Operator, Param
from ada.errors import ParseError, UnsupportedPDDL
from ada.pddl import parse_domain, parse_formula, parse_operator, parse_operators, parse_plan, parse_problem
from ada.pddl import parse_vocabulary

QUIRKY_DOMAIN = """
(define
 (domain quirky)
 (:requirements :strips)
 (:types tile object)
 (:predicates (at ?x - object ?t - tile) (agent-at ?t - tile))
 (:constants Wood - object-type)   ; constants after predicates
 (:action Move :parameters (?a - tile ?b - tile)
   :precondition (AND (agent-at ?a)) :effect (and (agent-at ?b) (NOT (agent-at ?a))))
)
"""


def test_reference_quirks_accepted():
    d = parse_domain(QUIRKY_DOMAIN)
    assert d.vocabulary.type_names() == ("tile", "object")
    assert d.vocabulary.constants == (Param("Wood", "object-type"),)
    op = d.library.get("move")
    assert op is not None and op.name == "Move"
    assert op.effects == (Literal(Atom("agent-at", ("?b",))), Literal(Atom("agent-at", ("?a",)), False))
    assert parse_domain(d.to_pddl()) == d


def test_operator_in_chatter_and_fences():
    text = """Sure! Here is the operator:
```pddl
;; Parameter Reasoning: we need the tree.
(:action mine-wood
  :parameters (?t - tile ?x)
  :precondition (and (agent-at ?t) (object-at ?x ?t))
  :effect (and (not (inventory-empty ?i)) (holding ?x)))
```
<END>"""
    op = parse_operator(text)
    assert op.name == "mine-wood"
    assert op.parameters == (Param("?t", "tile"), Param("?x", "object"))
    assert len(op.effects) == 2


def test_truncated_operator_reports_position():
    text = "(:action a\n  :parameters (?x)\n  :precondition (and (p ?x)"
    with pytest.raises(ParseError) as e:
        parse_operator(text)
    assert e.value.line == 1 and e.value.column == 1
    assert "unbalanced" in str(e.value)


def test_bad_section_reports_line_and_text():
    text = "(:action a\n  :parameters (?x)\n  :frobnicate (p))"
    with pytest.raises(ParseError) as e:
        parse_operator(text)
    assert e.value.line == 3 and ":frobnicate" in e.value.text


def test_forall_effect_is_unsupported_not_crash():
    with pytest.raises(UnsupportedPDDL):
        parse_operator("(:action a :parameters () :effect (forall (?x) (p ?x)))")


def test_goal_formula_wrappers():
    g = parse_formula(";; PDDL Goal:\n(:goal (and (inventory-holding i3 o17) (object-of-type o17 Wood)))")
    assert g == And((Atom("inventory-holding", ("i3", "o17")), Atom("object-of-type", ("o17", "Wood"))))
    e = parse_formula("(exists (?o - object) (and (h ?o) (not (k ?o))))")
    assert isinstance(e, Exists) and e.variables == (Param("?o", "object"),)
    assert parse_formula(e.to_pddl()) == e


def test_plan_parsing_skips_chatter():
    p = parse_plan("Plan:\n(move-to t1 t4)\n(pick-up i1 o13 t4)\n<END>\n(ignored x)")
    assert [s.action for s in p] == ["move-to", "pick-up"]


def test_parse_operators_finds_all_blocks():
    text = "(:action a :effect (p)) blah (:action b :effect (q)) ; (:action c :effect (r))"
    assert [o.name for o in parse_operators(text)] == ["a", "b"]


def test_problem_roundtrip_and_missing_goal():
    text = "(define (problem p1) (:domain d) (:objects a b - t c) (:init (on a b) (clear a)) (:goal (on b a)))"
    p = parse_problem(text)
    assert p.objects == (Param("a", "t"), Param("b", "t"), Param("c", "object"))
    assert parse_problem(p.to_pddl()) == p
    with pytest.raises(ParseError):
        parse_problem("(define (problem p1) (:domain d) (:init (on a b)))")


def test_vocabulary_only_ignores_bad_actions():
    text = QUIRKY_DOMAIN.replace(
        ":precondition (AND (agent-at ?a))",
        ":precondition (and (forall (?z - tile) when (agent-at ?z) (not (agent-at ?z))))",
    )
    with pytest.raises(ParseError):
        parse_domain(text)
    assert parse_vocabulary(text).predicate("at") is not None


# ----------------------------------------------------------------------------- properties

NAME = st.from_regex(r"[a-z][a-z0-9\-]{0,6}", fullmatch=True).filter(
    lambda s: s not in {"and", "or", "not", "exists", "forall", "either", "when", "imply"}
)
CONST = st.from_regex(r"[A-Z][A-Za-z0-9]{0,5}", fullmatch=True)
VAR = NAME.map(lambda s: "?" + s)
TERM = st.one_of(VAR, CONST, NAME)
ATOM = st.builds(lambda p, a: Atom(p, tuple(a)), NAME, st.lists(TERM, max_size=3))


def formulas(depth: int = 2):
    if depth == 0:
        return st.one_of(ATOM, ATOM.map(Not))
    sub = formulas(depth - 1)
    return st.one_of(
        ATOM,
        ATOM.map(Not),
        st.lists(sub, min_size=1, max_size=3).map(lambda xs: And(tuple(xs))),
        st.builds(lambda vs, b: Exists(tuple(Param(v, t) for v, t in vs), b),
                  st.lists(st.tuples(VAR, NAME), min_size=1, max_size=2), sub),
    )


OPERATORS = st.builds(
    lambda name, params, pre, effs: Operator(name, tuple(Param(v, t) for v, t in params), pre,
                                             tuple(Literal(a, pos) for a, pos in effs)),
    NAME,
    st.lists(st.tuples(VAR, NAME), max_size=4),
    formulas(),
    st.lists(st.tuples(ATOM, st.booleans()), max_size=4),
)


@given(OPERATORS)
@settings(max_examples=200, deadline=None)
def test_emit_parse_identity_operators(op):
    assert parse_operator(op.to_pddl()) == op


@given(formulas(3))
@settings(max_examples=200, deadline=None)
def test_emit_parse_identity_goals(f):
    assert parse_formula(f.to_pddl()) == f
    assert parse_formula(f"(:goal {f.to_pddl()})") == f


@given(OPERATORS, st.integers(min_value=0, max_value=400))
@settings(max_examples=200, deadline=None)
def test_truncated_operator_text_only_raises_parse_error(op, cut):
    text = op.to_pddl()[:cut]
    try:
        parse_operator(text)
    except ParseError:
        pass


@given(st.text(alphabet=st.sampled_from(list("()?-:; \nabcXYZ`")) | st.characters(), max_size=300))
@settings(max_examples=300, deadline=None)
def test_garbage_never_raises_anything_but_parse_error(text):
    for fn in (parse_operator, parse_formula, parse_domain, parse_problem, parse_plan):
        try:
            fn(text)
        except ParseError:
            pass


# ----------------------------------------------------------------------------- issue #32, items 9 and 10


def _find_open_reference(low: str, key: str, pos: int) -> int:
    """The straightforward (quadratic on one long line) statement of ``sexpr._find_open``."""
    word = key[1:]
    i = pos
    while True:
        i = low.find("(", i)
        if i < 0:
            return -1
        line_start = low.rfind("\n", 0, i) + 1
        if ";" in low[line_start:i]:
            i += 1
            continue
        j = i + 1
        while j < len(low) and low[j] in " \t\r\n":
            j += 1
        if low.startswith(word, j):
            end = j + len(word)
            if end >= len(low) or low[end].isspace() or low[end] in "()":
                return i
        i += 1


@settings(max_examples=400, deadline=None)
@given(st.text(alphabet="(); \n:ab", max_size=60), st.integers(0, 60))
def test_find_open_agrees_with_its_plain_statement(text, pos):
    from ada.pddl.sexpr import _find_open

    pos = min(pos, len(text))
    for key in ("(a", "(:ab", "(b"):
        assert _find_open(text, key, pos) == _find_open_reference(text, key, pos), (text, key, pos)


def test_deep_nesting_is_a_parse_error_with_its_position():
    from ada.errors import ParseError
    from ada.pddl.sexpr import MAX_DEPTH, parse_sexprs

    ok = "(" * MAX_DEPTH + ")" * MAX_DEPTH
    assert len(parse_sexprs(ok)) == 1
    with pytest.raises(ParseError, match=f"nested deeper than {MAX_DEPTH}") as e:
        parse_sexprs("(a " + "(" * 600 + ")" * 600 + ")")
    assert e.value.column == MAX_DEPTH + 3
