"""``holds`` against a reference that binds every quantified variable before evaluating the body."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from ada.core import And, Atom, Exists, Forall, Not, Or, Param
from ada.core.evaluate import holds

OBJECTS = {"a": "t", "b": "t", "c": "u", "d": "u"}
VARS = ("?x", "?y", "?z")
TERMS = VARS + tuple(OBJECTS)


def reference(f, atoms, objects, binding=None):
    """The textbook evaluation: every variable of a quantifier bound, then the body."""
    binding = binding or {}
    if isinstance(f, Atom):
        g = f.substitute(binding)
        if g.predicate == "=":
            return g.args[0] == g.args[1]
        return g in atoms
    if isinstance(f, Not):
        return not reference(f.arg, atoms, objects, binding)
    if isinstance(f, And):
        return all(reference(a, atoms, objects, binding) for a in f.args)
    if isinstance(f, Or):
        return any(reference(a, atoms, objects, binding) for a in f.args)
    combos = [dict(binding)]
    for v in f.variables:
        combos = [{**b, v.name: o} for b in combos for o, t in objects.items() if t == v.type]
    results = (reference(f.body, atoms, objects, b) for b in combos)
    return any(results) if isinstance(f, Exists) else all(results)


atoms_ = st.builds(lambda p, args: Atom(p, args), st.sampled_from(["p", "q", "="]),
                   st.tuples(st.sampled_from(TERMS), st.sampled_from(TERMS)))


def formulas(depth: int = 3):
    if depth == 0:
        return atoms_
    sub = formulas(depth - 1)
    params = st.lists(st.builds(Param, st.sampled_from(VARS), st.sampled_from(["t", "u"])), min_size=0, max_size=3)
    return st.one_of(
        atoms_,
        st.builds(Not, sub),
        st.builds(lambda xs: And(tuple(xs)), st.lists(sub, max_size=4)),
        st.builds(lambda xs: Or(tuple(xs)), st.lists(sub, max_size=3)),
        st.builds(lambda ps, xs: Exists(tuple(ps), And(tuple(xs))), params, st.lists(sub, max_size=4)),
        st.builds(lambda ps, b: Exists(tuple(ps), b), params, sub),
        st.builds(lambda ps, b: Forall(tuple(ps), b), params, sub),
    )


state = st.frozensets(st.builds(lambda p, x, y: Atom(p, (x, y)), st.sampled_from(["p", "q"]),
                                st.sampled_from(tuple(OBJECTS)), st.sampled_from(tuple(OBJECTS))), max_size=10)


@settings(max_examples=400, deadline=None)
@given(formulas(), state)
def test_holds_equals_binding_every_variable_first(f, atoms):
    assert holds(f, atoms, OBJECTS) == reference(f, atoms, OBJECTS)


def test_an_existential_over_a_large_scene_is_checked_without_trying_every_combination():
    # 3 nested variables over 300 objects: 27 M combinations if bound first; the early checks make
    # it linear in the atoms that match (a test of the result, not of the time)
    objects = {f"o{i}": "t" for i in range(300)}
    atoms = frozenset({Atom("in", ("o1", "o2")), Atom("in", ("o2", "o3")), Atom("hot", ("o3", "o3"))})
    x, y, z = (Param(n, "t") for n in ("?x", "?y", "?z"))
    g = Exists((x, y, z), And((Atom("in", ("?x", "?y")), Atom("in", ("?y", "?z")), Atom("hot", ("?z", "?z")))))
    assert holds(g, atoms, objects)
    assert not holds(Exists((x, y, z), And((Atom("in", ("?x", "?y")), Atom("in", ("?y", "?z")),
                                              Atom("hot", ("?x", "?x"))))), atoms, objects)
