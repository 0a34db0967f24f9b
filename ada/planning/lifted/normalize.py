"""Compile a domain + problem into the lifted planner's normal form.

Every operator becomes one or more *normal operators*: typed variables, a conjunction of positive
and negative atoms, variable inequalities, add and delete effects. Preconditions and goals may use
``and``/``or``/``not``/``exists``/``forall`` and ``=``: they are put in negation normal form,
``forall`` is expanded over the (finite) typed objects, ``exists`` variables become extra operator
variables, and the disjunctive normal form gives one normal operator per disjunct. Positive
equalities are solved by substitution.

The goal becomes *goal operators* (one per disjunct) whose only effect is the fresh atom
``GOAL_ATOM``: reaching the goal means applying a goal operator, which handles existential goals
(``(exists (?o - object) (and (inventory-holding ?i ?o) (object-of-type ?o X)))``) uniformly.

Names are matched exactly (case-sensitively), like ``ada.core.evaluate.holds`` and the validator.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

from ada.core.domain import Domain, Operator
from ada.core.formula import And, Atom, Exists, Forall, Formula, Not, Or, Param, is_variable
from ada.core.problem import Problem
from ada.errors import UnsupportedPDDL

GOAL_PREDICATE = "__goal-reached__"
GOAL_ATOM: tuple[str, ...] = (GOAL_PREDICATE,)
MAX_DISJUNCTS = 256

# A ground or lifted atom in normal form: (predicate, arg1, arg2, ...); args are object names or
# variables ("?x").
Tup = tuple[str, ...]


@dataclass(frozen=True, slots=True)
class NormalOperator:
    """One disjunct of one operator (or of the goal), ready for grounding."""

    name: str  # unique internal name
    source: str  # the original operator's name ("" for goal operators)
    variables: tuple[str, ...]  # every variable the operator binds (sorted by first use)
    var_types: tuple[tuple[str, ...], ...]  # per variable: all types it must have
    plan_args: tuple[str, ...]  # per original parameter: the variable or constant it became
    pos: tuple[Tup, ...]
    neg: tuple[Tup, ...]
    neq: tuple[tuple[str, str], ...]  # terms that must differ
    add: tuple[Tup, ...]
    delete: tuple[Tup, ...]
    is_goal: bool = False


@dataclass(frozen=True, slots=True)
class NormalTask:
    operators: tuple[NormalOperator, ...]
    objects: tuple[tuple[str, str], ...]  # (name, declared type), problem objects then constants
    init: frozenset[Tup]
    is_subtype: object  # callable (sub, sup) -> bool
    _typed: dict = field(default_factory=dict, compare=False, repr=False)
    """Memo of ``objects_of_types`` (the objects and the type relation never change)."""

    def objects_of_types(self, types: tuple[str, ...]) -> tuple[str, ...]:
        hit = self._typed.get(types)
        if hit is None:
            sub = self.is_subtype
            hit = self._typed[types] = tuple(
                o for o, t in self.objects if all(t == ty or sub(t, ty) for ty in types)  # type: ignore[operator]
            )
        return hit


def _memoized_subtype(is_subtype):
    """``is_subtype`` with its answers remembered (a vocabulary's type tree is fixed)."""
    memo: dict[tuple[str, str], bool] = {}

    def sub(a: str, b: str) -> bool:
        r = memo.get((a, b))
        if r is None:
            r = memo[(a, b)] = is_subtype(a, b)
        return r

    return sub


# ----------------------------------------------------------------------------- formulas -> DNF

# A conjunct under construction: (literals, new variables) with literals (positive, Atom).
_Conj = tuple[tuple[tuple[bool, Atom], ...], tuple[Param, ...]]


class _Fresh:
    def __init__(self) -> None:
        self.n = 0

    def __call__(self, name: str) -> str:
        self.n += 1
        return f"{name}__{self.n}"


def _dnf(f: Formula, positive: bool, objects_of_type, fresh: _Fresh) -> list[_Conj]:
    if isinstance(f, Atom):
        return [(((positive, f),), ())]
    if isinstance(f, Not):
        return _dnf(f.arg, not positive, objects_of_type, fresh)
    if isinstance(f, (And, Or)):
        conjunctive = isinstance(f, And) == positive
        parts = [_dnf(a, positive, objects_of_type, fresh) for a in f.args]
        if conjunctive:
            out: list[_Conj] = [((), ())]
            for p in parts:
                out = [(a[0] + b[0], a[1] + b[1]) for a in out for b in p]
                if len(out) > MAX_DISJUNCTS:
                    raise UnsupportedPDDL(f"formula has more than {MAX_DISJUNCTS} disjuncts in DNF")
            return out
        out = [c for p in parts for c in p]
        if len(out) > MAX_DISJUNCTS:
            raise UnsupportedPDDL(f"formula has more than {MAX_DISJUNCTS} disjuncts in DNF")
        return out
    if isinstance(f, (Exists, Forall)):
        existential = isinstance(f, Exists) == positive
        if existential:
            renamed = {v.name: fresh(v.name) for v in f.variables}
            body = f.body.substitute(renamed)
            new = tuple(Param(renamed[v.name], v.type) for v in f.variables)
            return [(lits, new + vs) for lits, vs in _dnf(body, positive, objects_of_type, fresh)]
        # universal: a conjunction over every typed object
        domains = [objects_of_type(v.type) for v in f.variables]
        instances = [
            f.body.substitute({v.name: o for v, o in zip(f.variables, combo)})
            for combo in itertools.product(*domains)
        ]
        return _dnf(And(tuple(instances)), positive, objects_of_type, fresh)
    raise UnsupportedPDDL(f"unsupported formula {f!r}")


def _tup(a: Atom) -> Tup:
    return (a.predicate, *a.args)


def _solve_equalities(
    lits: tuple[tuple[bool, Atom], ...], object_type
) -> tuple[dict[str, str], list[tuple[bool, Atom]]] | None:
    """Substitution solving the positive ``=`` literals, the other literals; None if contradictory."""
    parent: dict[str, str] = {}

    def find(x: str) -> str:
        while parent.get(x, x) != x:
            x = parent[x]
        return x

    rest: list[tuple[bool, Atom]] = []
    for positive, a in lits:
        if a.predicate == "=" and len(a.args) == 2 and positive:
            x, y = find(a.args[0]), find(a.args[1])
            if x == y:
                continue
            if not is_variable(x) and not is_variable(y):
                return None  # two different constants
            if is_variable(x):
                parent[x] = y
            else:
                parent[y] = x
        else:
            rest.append((positive, a))
    subst = {v: find(v) for v in parent}
    return subst, rest


def _compile(
    name: str,
    source: str,
    params: tuple[Param, ...],
    formula: Formula,
    effects: tuple[tuple[bool, Atom], ...],
    is_goal: bool,
    objects_of_type,
    object_type,
    is_subtype,
) -> list[NormalOperator]:
    fresh = _Fresh()
    out: list[NormalOperator] = []
    for k, (lits, new_vars) in enumerate(_dnf(formula, True, objects_of_type, fresh)):
        solved = _solve_equalities(lits, object_type)
        if solved is None:
            continue
        subst, rest = solved
        types: dict[str, list[str]] = {}
        for p in (*params, *new_vars):
            types.setdefault(p.name, []).append(p.type)
        ok = True
        # merged variables collect the types of everything merged into them
        for v, target in subst.items():
            vt = types.get(v, ["object"]) if v in types else []
            if is_variable(target):
                types.setdefault(target, []).extend(vt)
            else:
                ct = object_type(target)
                if ct is None or any(not (ct == t or is_subtype(ct, t)) for t in vt):
                    ok = False
        if not ok:
            continue

        def s(term: str) -> str:
            return subst.get(term, term)

        pos: list[Tup] = []
        neg: list[Tup] = []
        neq: list[tuple[str, str]] = []
        for positive, a in rest:
            args = tuple(s(t) for t in a.args)
            if a.predicate == "=" and len(args) == 2:  # negative equality
                if args[0] == args[1]:
                    ok = False
                elif is_variable(args[0]) or is_variable(args[1]):
                    neq.append((args[0], args[1]))
                continue
            (pos if positive else neg).append((a.predicate, *args))
        if not ok:
            continue
        add = [(a.predicate, *(s(t) for t in a.args)) for positive, a in effects if positive]
        delete = [(a.predicate, *(s(t) for t in a.args)) for positive, a in effects if not positive]
        variables: list[str] = []
        for tup in (*pos, *neg, *add, *delete):
            for t in tup[1:]:
                if is_variable(t) and t not in variables:
                    variables.append(t)
        for a, b in neq:
            for t in (a, b):
                if is_variable(t) and t not in variables:
                    variables.append(t)
        plan_args = tuple(s(p.name) for p in params)
        for t in plan_args:
            if is_variable(t) and t not in variables:
                variables.append(t)
        declared = {p.name for p in (*params, *new_vars)} | set(subst.values())
        unknown = [v for v in variables if v not in declared and v not in types]
        if unknown:
            raise UnsupportedPDDL(f"operator {source or name}: undeclared variables {sorted(unknown)}")
        # drop duplicate literals, keep first-use order (deterministic)
        out.append(
            NormalOperator(
                name=f"{name}#{k}",
                source=source,
                variables=tuple(variables),
                var_types=tuple(tuple(dict.fromkeys(types.get(v, ["object"]))) for v in variables),
                plan_args=plan_args,
                pos=tuple(dict.fromkeys(pos)),
                neg=tuple(dict.fromkeys(neg)),
                neq=tuple(dict.fromkeys(neq)),
                add=tuple(dict.fromkeys(add)),
                delete=tuple(dict.fromkeys(delete)),
                is_goal=is_goal,
            )
        )
    return out


def normalize(domain: Domain, problem: Problem) -> NormalTask:
    """The normal form of ``(domain, problem)``; raises ``UnsupportedPDDL`` for constructs outside it."""
    vocab = domain.vocabulary
    objects: dict[str, str] = {}
    for o in problem.objects:
        objects.setdefault(o.name, o.type)
    for c in vocab.constants:
        objects.setdefault(c.name, c.type)
    sub = _memoized_subtype(vocab.is_subtype)
    obj_list = tuple(objects.items())

    def objects_of_type(t: str) -> tuple[str, ...]:
        return tuple(o for o, ot in obj_list if ot == t or sub(ot, t))

    def object_type(name: str) -> str | None:
        return objects.get(name)

    ops: list[NormalOperator] = []
    for op in domain.library:
        ops.extend(_compile_operator(op, objects_of_type, object_type, sub))
    ops.extend(
        _compile("__goal__", "", (), problem.goal, ((True, Atom(GOAL_PREDICATE)),), True,
                 objects_of_type, object_type, sub)
    )
    init = frozenset(_tup(a) for a in problem.init)
    return NormalTask(tuple(ops), obj_list, init, sub)


def _compile_operator(op: Operator, objects_of_type, object_type, sub) -> list[NormalOperator]:
    effects = tuple((e.positive, e.atom) for e in op.effects)
    return _compile(op.name, op.name, op.parameters, op.precondition, effects, False,
                    objects_of_type, object_type, sub)
