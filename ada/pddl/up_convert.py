"""Core types <-> unified-planning ``Problem`` objects.

unified-planning is imported lazily (importing it costs ~1.7 s). Names are kept as they are;
a declared type called ``object`` becomes a user type of that name (unified-planning's own PDDL
writer would rename it ``object_`` — ada writes PDDL itself wherever text matters).
"""

from __future__ import annotations

from ada.core.domain import Domain, Library, Operator, Predicate, TypeDecl, Vocabulary
from ada.core.formula import And, Atom, Exists, Forall, Formula, Literal, Not, Or, Param
from ada.core.problem import Problem
from ada.errors import UnsupportedPDDL


def to_up(domain: Domain, problem: Problem):
    """A unified-planning Problem equivalent to (domain, problem)."""
    from unified_planning import model as m
    from unified_planning.shortcuts import BoolType, UserType

    vocab = domain.vocabulary
    types: dict[str, object] = {}

    def utype(name: str):
        if name not in types:
            parent = next((t.parent for t in vocab.types if t.name == name), None)
            types[name] = UserType(name, utype(parent) if parent else None)
        return types[name]

    for t in vocab.types:
        utype(t.name)
    fluents = {}
    for p in vocab.predicates:
        fluents[p.name] = m.Fluent(p.name, BoolType(), **{q.name.lstrip("?"): utype(q.type) for q in p.params})
    upp = m.Problem(problem.name)
    for f in fluents.values():
        upp.add_fluent(f, default_initial_value=False)
    objects: dict[str, object] = {}
    for c in vocab.constants:
        objects[c.name] = m.Object(c.name, utype(c.type))
    for o in problem.objects:
        if o.name not in objects:
            objects[o.name] = m.Object(o.name, utype(o.type))
    upp.add_objects(list(objects.values()))

    def term(t: str, env: dict):
        return env[t] if t in env else objects[t]

    def formula(f: Formula, env: dict):
        from unified_planning.shortcuts import And as UAnd, Exists as UExists, Forall as UForall
        from unified_planning.shortcuts import Not as UNot, Or as UOr, Equals, TRUE

        if isinstance(f, Atom):
            if f.predicate == "=":
                return Equals(term(f.args[0], env), term(f.args[1], env))
            return fluents[f.predicate](*(term(a, env) for a in f.args))
        if isinstance(f, Not):
            return UNot(formula(f.arg, env))
        if isinstance(f, And):
            return UAnd(*(formula(a, env) for a in f.args)) if f.args else TRUE()
        if isinstance(f, Or):
            return UOr(*(formula(a, env) for a in f.args))
        if isinstance(f, (Exists, Forall)):
            vs = [m.Variable(v.name.lstrip("?"), utype(v.type)) for v in f.variables]
            inner = {**env, **{v.name: uv for v, uv in zip(f.variables, vs)}}
            body = formula(f.body, inner)
            return UExists(body, *vs) if isinstance(f, Exists) else UForall(body, *vs)
        raise UnsupportedPDDL(f"cannot convert {f!r}")

    for op in domain.library:
        a = m.InstantaneousAction(op.name, **{p.name.lstrip("?"): utype(p.type) for p in op.parameters})
        env = {p.name: a.parameter(p.name.lstrip("?")) for p in op.parameters}
        a.add_precondition(formula(op.precondition, env))
        for e in op.effects:
            a.add_effect(formula(e.atom, env), e.positive)
        upp.add_action(a)
    for atom in sorted(problem.init):
        upp.set_initial_value(formula(atom, {}), True)
    upp.add_goal(formula(problem.goal, {}))
    return upp


def from_up(upp) -> tuple[Domain, Problem]:
    """(Domain, Problem) from a unified-planning Problem with boolean fluents and instantaneous actions."""
    from unified_planning.model import OperatorKind as K

    types = tuple(
        TypeDecl(t.name, t.father.name if t.father is not None else None) for t in upp.user_types
    )
    preds = tuple(
        Predicate(f.name, tuple(Param("?" + p.name, p.type.name) for p in f.signature)) for f in upp.fluents
    )

    def formula(node) -> Formula:
        k = node.node_type
        if k == K.FLUENT_EXP:
            return Atom(node.fluent().name, tuple(term(a) for a in node.args))
        if k == K.NOT:
            return Not(formula(node.arg(0)))
        if k == K.AND:
            return And(tuple(formula(a) for a in node.args))
        if k == K.OR:
            return Or(tuple(formula(a) for a in node.args))
        if k in (K.EXISTS, K.FORALL):
            vs = tuple(Param("?" + v.name, v.type.name) for v in node.variables())
            body = formula(node.arg(0))
            return Exists(vs, body) if k == K.EXISTS else Forall(vs, body)
        if k == K.EQUALS:
            return Atom("=", tuple(term(a) for a in node.args))
        if k == K.BOOL_CONSTANT and node.bool_constant_value():
            return And(())
        raise UnsupportedPDDL(f"unsupported unified-planning expression {node}")

    def term(node) -> str:
        if node.is_parameter_exp():
            return "?" + node.parameter().name
        if node.is_variable_exp():
            return "?" + node.variable().name
        if node.is_object_exp():
            return node.object().name
        raise UnsupportedPDDL(f"unsupported term {node}")

    ops = []
    for a in upp.actions:
        params = tuple(Param("?" + p.name, p.type.name) for p in a.parameters)
        pre = [formula(c) for c in a.preconditions]
        pre_f: Formula = And(tuple(c for f in pre for c in (f.args if isinstance(f, And) else (f,))))
        effs = []
        for e in a.effects:
            if e.is_conditional() or e.is_forall():
                raise UnsupportedPDDL(f"conditional/forall effect in {a.name}")
            effs.append(Literal(formula(e.fluent), e.value.bool_constant_value()))
        ops.append(Operator(a.name, params, pre_f, tuple(effs)))
    objects = tuple(Param(o.name, o.type.name) for o in upp.all_objects)
    vocab = Vocabulary(upp.name, types, (), preds)
    init = frozenset(
        formula(k) for k, v in upp.explicit_initial_values.items() if v.is_bool_constant() and v.bool_constant_value()
    )
    goals = [formula(g) for g in upp.goals]
    goal = goals[0] if len(goals) == 1 else And(tuple(goals))
    return Domain(vocab, Library(tuple(ops))), Problem(upp.name, vocab.name, objects, init, goal)
