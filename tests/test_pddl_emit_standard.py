"""The PDDL ada writes is standard: tarski and unified-planning read ``Domain.to_pddl()`` /
``Problem.to_pddl()`` of random well-typed core values (``ada/core/standard.py``), and the text
round-trips through ada's parser."""

from __future__ import annotations

from dataclasses import replace

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ada.core.domain import Domain, Library, Operator, Predicate, TypeDecl, Vocabulary
from ada.core.evaluate import holds
from ada.core.formula import TRUE, And, Atom, Exists, Forall, Literal, Not, Or, Param
from ada.core.problem import Problem
from ada.core.standard import parents_first, standard_formula, standard_types
from ada.pddl import parse_domain, parse_problem
from ada.pddl.requirements import used_requirements
from ada.pddl.strict import ADA, check_strict, check_up

TYPES = ("ta", "tb", "tc", "td")
CONSTS = ("Ca", "Cb", "Cc")
PREDS = ("pa", "pb", "pc", "pd")
OPS = ("op-a", "op-b", "op-c")
OBJS = ("o1", "o2", "o3")
VARS = ("?a", "?b", "?c", "?A")  # ?A: PDDL names are case-insensitive, ada's are not
SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# --------------------------------------------------------------------------- strategies


@st.composite
def vocabularies(draw) -> Vocabulary:
    names = draw(st.lists(st.sampled_from(TYPES), unique=True, max_size=4))
    decls = []
    for i, n in enumerate(names):  # parents among the earlier names: acyclic
        parent = draw(st.sampled_from((None, "object", *names[:i])))
        decls.append(TypeDecl(n, parent))
    if draw(st.booleans()):
        decls.append(TypeDecl("object"))  # declared like the reference Mini Minecraft domain does
    decls = draw(st.permutations(decls))  # any declared order: the emitter orders them
    all_types = (*names, "object")
    consts = tuple(Param(c, draw(st.sampled_from(all_types))) for c in draw(st.lists(st.sampled_from(CONSTS), unique=True, max_size=3)))
    preds = [Predicate("flag")]
    for p in draw(st.lists(st.sampled_from(PREDS), unique=True, max_size=4)):
        arity = draw(st.integers(0, 3))
        preds.append(Predicate(p, tuple(Param(f"?x{i}", draw(st.sampled_from(all_types))) for i in range(arity))))
    return Vocabulary("dom", tuple(decls), consts, tuple(preds), ())


def _terms_of(vocab: Vocabulary, scope: dict[str, str], wanted: str) -> list[str]:
    out = [v for v, t in scope.items() if vocab.is_subtype(t, wanted)]
    return out + [c.name for c in vocab.constants if vocab.is_subtype(c.type, wanted)]


def _atom(draw, vocab: Vocabulary, scope: dict[str, str]) -> Atom:
    p = draw(st.sampled_from(vocab.predicates))
    args = []
    for q in p.params:
        cands = _terms_of(vocab, scope, q.type)
        if not cands:
            return Atom("flag")
        args.append(draw(st.sampled_from(cands)))
    return Atom(p.name, tuple(args))


def _equality(draw, vocab: Vocabulary, scope: dict[str, str], same_type: bool) -> Atom:
    typed = {**{c.name: c.type for c in vocab.constants}, **scope}
    if not typed:
        return Atom("flag")
    a = draw(st.sampled_from(sorted(typed)))
    pool = sorted(n for n, t in typed.items() if t == typed[a]) if same_type else sorted(typed)
    return Atom("=", (a, draw(st.sampled_from(pool))))


def _formula(draw, vocab: Vocabulary, scope: dict[str, str], depth: int, same_type_eq: bool):
    kinds = ["atom", "eq"] + (["not", "and", "or", "exists", "forall"] if depth > 0 else [])
    kind = draw(st.sampled_from(kinds))
    sub = lambda sc=scope: _formula(draw, vocab, sc, depth - 1, same_type_eq)  # noqa: E731
    if kind == "atom":
        return _atom(draw, vocab, scope)
    if kind == "eq":
        return _equality(draw, vocab, scope, same_type_eq)
    if kind == "not":
        return Not(sub())
    if kind in ("and", "or"):  # 0 and 1 arguments too: the emitter must cope
        args = tuple(sub() for _ in range(draw(st.integers(0, 3))))
        return And(args) if kind == "and" else Or(args)
    types = sorted({t.name for t in vocab.types} | {"object"})
    variables = tuple(Param(v, draw(st.sampled_from(types))) for v in draw(st.lists(st.sampled_from(VARS), max_size=2)))
    inner = {**scope, **{v.name: v.type for v in variables}}
    body = sub(inner)
    return Exists(variables, body) if kind == "exists" else Forall(variables, body)


@st.composite
def domains_and_problems(draw, for_up: bool = False) -> tuple[Domain, Problem]:
    """``for_up``: avoid what unified-planning alone rejects (docs/pddl.md): ``=`` over unrelated
    types, and the type ``object`` used only where UP does not look for it (problem objects,
    quantified variables) -- a predicate over ``object`` makes UP declare it."""
    same_type_eq = for_up
    vocab = draw(vocabularies())
    if for_up:
        vocab = replace(vocab, predicates=vocab.predicates + (Predicate("any", (Param("?x", "object"),)),))
    types = sorted({t.name for t in vocab.types} | {"object"})
    ops = []
    for name in draw(st.lists(st.sampled_from(OPS), unique=True, max_size=3)):
        params = tuple(Param(v, draw(st.sampled_from(types))) for v in draw(st.lists(st.sampled_from(VARS[:3]), unique=True, max_size=3)))
        scope = {p.name: p.type for p in params}
        pre = _formula(draw, vocab, scope, 2, same_type_eq)
        effs = tuple(Literal(_atom(draw, vocab, scope), draw(st.booleans())) for _ in range(draw(st.integers(0, 3))))
        ops.append(Operator(name, params, pre, effs))
    objects = tuple(Param(o, draw(st.sampled_from(types))) for o in draw(st.lists(st.sampled_from(OBJS), unique=True, max_size=3)))
    ground = replace(vocab, constants=vocab.constants + objects)  # terms of the problem
    scope: dict[str, str] = {}
    init = frozenset(a for a in (_atom(draw, ground, scope) for _ in range(draw(st.integers(0, 4)))))
    goal = _formula(draw, ground, scope, 2, same_type_eq)
    domain = Domain(vocab, Library(tuple(ops)))
    problem = Problem("prob", "dom", objects, init, goal)
    reqs = used_requirements(domain, (problem,))
    return Domain(replace(vocab, requirements=reqs), domain.library), problem


def standardized(domain: Domain, problem: Problem) -> tuple[Domain, Problem]:
    """What the emitter is meant to print, as core values."""
    v = replace(domain.vocabulary, types=standard_types(domain.vocabulary.types))
    ops = tuple(replace(o, precondition=standard_formula(o.precondition, [p.name for p in o.parameters]))
                for o in domain.library)
    return Domain(v, Library(ops)), problem.with_goal(standard_formula(problem.goal))


# --------------------------------------------------------------------------- properties


def _tarski_reads(dp) -> None:
    domain, problem = dp
    report = check_strict(domain.to_pddl(), problem.to_pddl())
    assert report.ok, "\n".join(report.lines()) + "\n" + domain.to_pddl() + problem.to_pddl()
    # ada's own warnings: requirements are declared as used, so only a declared 'object' is left
    assert all("'object'" in w.message for w in report.warnings if w.reader == ADA), report.lines()


def _up_reads(dp) -> None:
    domain, problem = dp
    report = check_up(domain.to_pddl(), problem.to_pddl())
    assert report.ok, "\n".join(report.lines()) + "\n" + domain.to_pddl() + problem.to_pddl()


@given(domains_and_problems())
@settings(max_examples=30, **SETTINGS)
def test_random_domains_and_problems_are_read_by_tarski(dp):
    _tarski_reads(dp)


@given(domains_and_problems(for_up=True))
@settings(max_examples=8, **SETTINGS)
def test_random_domains_and_problems_are_read_by_unified_planning(dp):
    _up_reads(dp)


@pytest.mark.slow
@given(domains_and_problems())
@settings(max_examples=1000, **SETTINGS)
def test_many_random_domains_and_problems_are_read_by_tarski(dp):
    _tarski_reads(dp)


@pytest.mark.slow
@given(domains_and_problems(for_up=True))
@settings(max_examples=150, **SETTINGS)
def test_many_random_domains_and_problems_are_read_by_unified_planning(dp):
    _up_reads(dp)


@given(domains_and_problems())
@settings(max_examples=40, **SETTINGS)
def test_parse_emit_is_identity_on_standard_values(dp):
    domain, problem = standardized(*dp)
    assert parse_domain(domain.to_pddl()) == domain
    assert parse_problem(problem.to_pddl()) == problem


@given(domains_and_problems())
@settings(max_examples=40, **SETTINGS)
def test_emitting_is_idempotent_and_standardizing_does_not_change_the_text(dp):
    domain, problem = dp
    assert standardized(domain, problem)[0].to_pddl() == domain.to_pddl()
    assert parse_domain(domain.to_pddl()).to_pddl() == domain.to_pddl()
    assert parse_problem(problem.to_pddl()).to_pddl() == problem.to_pddl()


@given(domains_and_problems(), st.data())
@settings(max_examples=60, **SETTINGS)
def test_standardizing_preserves_meaning(dp, data):
    """The rewrite changes text, not truth: ``holds`` agrees on random states, for the goal and for
    each precondition under a random binding of its parameters."""
    domain, problem = dp
    vocab = domain.vocabulary
    objects = {c.name: c.type for c in (*vocab.constants, *problem.objects)}
    state = frozenset(data.draw(st.sets(st.sampled_from(sorted(problem.init) or [Atom("flag")]))) | {Atom("flag")}
                      if data.draw(st.booleans()) else problem.init)
    same = lambda f, g: holds(f, state, objects, vocab.is_subtype) == holds(g, state, objects, vocab.is_subtype)  # noqa: E731
    assert same(problem.goal, standard_formula(problem.goal))
    for op in domain.library:
        names = sorted(objects) or ["o"]
        binding = {p.name: data.draw(st.sampled_from(names)) for p in op.parameters}
        pre = op.precondition.substitute(binding)
        assert same(pre, standard_formula(op.precondition, [p.name for p in op.parameters]).substitute(binding))


# --------------------------------------------------------------------------- each rewrite

T = Param


def test_single_and_empty_disjunctions():
    q = Atom("q")
    assert standard_formula(Or((q,))) == q
    assert standard_formula(Or(())) == Not(And(()))
    assert standard_formula(Or((q, Or((Atom("r"),))))) == Or((q, Atom("r")))


def test_quantifier_without_variables_is_its_body():
    assert standard_formula(Exists((), Atom("q"))) == Atom("q")
    assert standard_formula(Forall((), Exists((), Atom("q")))) == Atom("q")


def test_shadowing_variables_are_renamed_apart():
    f = Exists((T("?a", "t"),), And((Atom("p", ("?a",)), Exists((T("?a", "t"),), Atom("p", ("?a",))))))
    assert standard_formula(f, ["?a"]) == Exists(
        (T("?a_1", "t"),), And((Atom("p", ("?a_1",)), Exists((T("?a_2", "t"),), Atom("p", ("?a_2",))))))
    # case-insensitively (PDDL), and without capturing a name already used in the body
    g = Exists((T("?A", "t"),), Atom("p2", ("?A", "?A_1")))
    assert standard_formula(g, ["?a"]) == Exists((T("?A_2", "t"),), Atom("p2", ("?A_2", "?A_1")))
    # of a name listed twice the body means the later one (ada.core.evaluate.holds): the earlier one
    # becomes a fresh unused variable; a case variant is renamed
    h = Exists((T("?z", "u"), T("?z", "t"), T("?Z", "t")), Atom("p2", ("?z", "?Z")))
    assert standard_formula(h) == Exists((T("?z_1", "u"), T("?z", "t"), T("?Z_2", "t")), Atom("p2", ("?z", "?Z_2")))


def test_formulas_that_need_no_rewrite_are_returned_as_they_are():
    f = And((Atom("p", ("?a",)), Not(Atom("q")), Exists((T("?b", "t"),), Or((Atom("p", ("?b",)), TRUE)))))
    assert standard_formula(f, ["?a"]) is f


def test_types_subtypes_parents_first_then_roots():
    logistics = (TypeDecl("truck", "vehicle"), TypeDecl("vehicle", "physobj"), TypeDecl("physobj", "object"),
                 TypeDecl("city"))
    assert standard_types(logistics) == (TypeDecl("physobj", "object"), TypeDecl("vehicle", "physobj"),
                                         TypeDecl("truck", "vehicle"), TypeDecl("city"))
    # a root before its subtype: "thing ball - thing" would read as thing - thing
    assert standard_types((TypeDecl("thing"), TypeDecl("ball", "thing"))) == (TypeDecl("ball", "thing"), TypeDecl("thing"))
    flat = tuple(TypeDecl(n) for n in ("tile", "object", "inventory", "object-type"))
    assert standard_types(flat) == flat
    assert parents_first((TypeDecl("a", "b"), TypeDecl("b", "a"))) == (TypeDecl("b", "a"), TypeDecl("a", "b"))


def test_empty_sections_are_left_out():
    text = Domain(Vocabulary("d", (), (), (), ())).to_pddl()
    assert text == "(define (domain d)\n)\n"
    assert check_strict(text).ok and check_up(text).ok


def test_emitted_operator_text_is_unchanged_by_the_domain_rewrite():
    op = Operator("o", (T("?a", "t"),), Or((Atom("p", ("?a",)),)), ())
    assert "(or (p ?a))" in op.to_pddl()  # prompts and records print the operator as it is
    assert "(or" not in Domain(Vocabulary("d", (TypeDecl("t"),), (), (Predicate("p", (T("?x", "t"),)),)),
                               Library((op,))).to_pddl()
