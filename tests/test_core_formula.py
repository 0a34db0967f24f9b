from ada.core import And, Atom, Exists, Forall, Literal, Not, Operator, Or, Param, as_literals, conjuncts
from ada.core import free_variables, from_literals, unsupported_constructs
from ada.core.evaluate import holds


def test_atoms_print_and_compare():
    a = Atom("on", ("?x", "b"))
    assert a.to_pddl() == "(on ?x b)"
    assert a == Atom("on", ("?x", "b")) and hash(a) == hash(Atom("on", ("?x", "b")))
    assert a.substitute({"?x": "c"}) == Atom("on", ("c", "b"))


def test_exists_substitution_respects_binding():
    f = Exists((Param("?x", "t"),), And((Atom("p", ("?x", "?y")),)))
    g = f.substitute({"?x": "a", "?y": "b"})
    assert g.body == And((Atom("p", ("?x", "b")),))
    assert free_variables(f) == {"?y"}


def test_literals_roundtrip_and_conjuncts():
    f = And((Atom("p"), And((Not(Atom("q")),))))
    lits = as_literals(f)
    assert lits == (Literal(Atom("p")), Literal(Atom("q"), False))
    assert conjuncts(from_literals(lits)) == (Atom("p"), Not(Atom("q")))
    assert as_literals(Or((Atom("p"),))) is None


def test_unsupported_constructs_reported():
    f = And((Or((Atom("p"), Atom("q"))), Forall((Param("?x"),), Atom("r", ("?x",)))))
    assert unsupported_constructs(f) == ("or", "forall")
    assert unsupported_constructs(And((Not(Atom("p")),))) == ()


def test_holds_closed_world_and_quantifiers():
    atoms = frozenset({Atom("kind", ("o1", "Wood")), Atom("hold", ("i1", "o1"))})
    objs = {"o1": "object", "o2": "object", "i1": "inventory"}
    g = Exists((Param("?o", "object"),), And((Atom("hold", ("i1", "?o")), Atom("kind", ("?o", "Wood")))))
    assert holds(g, atoms, objs)
    assert not holds(g.substitute({}).__class__(g.variables, And((Atom("kind", ("?o", "Stone")),))), atoms, objs)
    assert holds(Not(Atom("hold", ("i1", "o2"))), atoms, objs)
    assert not holds(Forall((Param("?o", "object"),), Atom("kind", ("?o", "Wood"))), atoms, objs)


def test_operator_effect_views():
    op = Operator("x", (Param("?a", "t"),), And(()), (Literal(Atom("p", ("?a",))), Literal(Atom("q"), False)))
    assert [e.atom.predicate for e in op.add_effects] == ["p"]
    assert [e.atom.predicate for e in op.delete_effects] == ["q"]
    assert op.arity == 1
