"""Ground-truth semantics of a PDDL world: the simulator the learner acts in.

A state is the frozenset of true ground atoms (closed world), so Φ (``abstract``) is the state
itself, static facts included. The primitive actions are the ground-truth domain's actions,
grounded over the problem's objects and the domain's constants (a parameter of type T takes
objects of T and of its subtypes), in a fixed order: the domain's action order, then the
parameters' objects in declaration order (problem objects, then constants). Semantics are the
validator's (``ada.planning.validate``): an action applies when its precondition holds; its
effect deletes, then adds (an atom both deleted and added stays true).

Grounding is done once per (domain, problem) and cached (``grounding``): facts of predicates that
no action changes (static predicates) and equalities are decided while grounding — each as soon as
its parameters are bound, one parameter at a time — so instances that can never apply are never
built, and the limits (``MAX_GROUND_ACTIONS``, ``MAX_GROUNDING_NODES``) count what types and static
facts leave, not raw combinations; a precondition that is a conjunction of literals is kept as
two frozensets (needed true / needed false), checked with subset tests; any other precondition
(``or``, quantifiers) is evaluated with ``ada.core.evaluate.holds``. ``actions(state)`` returns
only the applicable instances, found through an index on one positive dynamic precondition atom
per instance, in the fixed order.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Mapping, Sequence

from ada.core.domain import Domain, Operator
from ada.core.env import StepOutcome
from ada.core.evaluate import holds
from ada.core.formula import And, Atom, Formula, Literal, Not, is_variable
from ada.core.problem import PlanStep, Problem
from ada.errors import ConfigError

State = frozenset  # frozenset[Atom]

MAX_GROUND_ACTIONS = 2_000_000
"""Instances a world may ground — those that its types and static facts leave — before construction
stops with a ``ConfigError`` (a domain whose actions take many parameters over many objects needs
another simulator)."""

MAX_GROUNDING_NODES = 20_000_000
"""Partial bindings the grounding may try (one parameter bound at a time, a static fact or equality
checked as soon as its parameters are bound): the work limit on the way to the instances. Untyped
IPC zenotravel's ``zoom`` has 13⁶ raw combinations of 13 objects and 22 instances its static type
facts allow; it tries a few hundred."""


@dataclass(frozen=True, slots=True)
class GroundAction:
    """One instance: its step, precondition (literal sets, or a formula) and effects."""

    step: PlanStep
    pos: frozenset[Atom]
    neg: frozenset[Atom]
    formula: Formula | None
    delete: frozenset[Atom]
    add: frozenset[Atom]


@dataclass(frozen=True)
class Grounding:
    actions: tuple[GroundAction, ...]
    by_step: Mapping[PlanStep, int]
    index: Mapping[Atom, tuple[int, ...]]
    always: tuple[int, ...]
    """Instances without a positive dynamic precondition atom: candidates in every state."""
    objects: Mapping[str, str]
    static: frozenset[str]


def static_predicates(domain: Domain) -> frozenset[str]:
    """Predicates that no action of ``domain`` adds or deletes."""
    changed = {e.atom.predicate for op in domain.library for e in op.effects}
    return frozenset(p.name for p in domain.vocabulary.predicates if p.name not in changed)


def typed_objects(domain: Domain, problem: Problem) -> dict[str, str]:
    """Object name -> type: the problem's objects, then the domain's constants."""
    out = {o.name: o.type for o in problem.objects}
    for c in domain.vocabulary.constants:
        out.setdefault(c.name, c.type)
    return out


def _split(formula: Formula) -> tuple[list[Literal], list[Formula]]:
    """Top-level literals and the remaining conjuncts of a precondition."""
    lits: list[Literal] = []
    rest: list[Formula] = []

    def walk(f: Formula) -> None:
        if isinstance(f, And):
            for a in f.args:
                walk(a)
        elif isinstance(f, Atom):
            lits.append(Literal(f, True))
        elif isinstance(f, Not) and isinstance(f.arg, Atom):
            lits.append(Literal(f.arg, False))
        else:
            rest.append(f)

    walk(formula)
    return lits, rest


def _ground_operator(op: Operator, objects: Mapping[str, str], domain: Domain, init: frozenset[Atom],
                     static: frozenset[str], budget: list[int]) -> list[GroundAction]:
    vocab = domain.vocabulary
    order = list(objects)
    lits, rest = _split(op.precondition)
    params = [p.name for p in op.parameters]
    domains: list[list[str]] = []
    for p in op.parameters:
        domains.append([o for o in order if objects[o] == p.type or vocab.is_subtype(objects[o], p.type)])
    # literals decided while grounding: equalities and static facts; the others are checked per state.
    # Each decided literal is checked as soon as the last of its parameters is bound.
    decided = [l for l in lits if l.atom.predicate == "=" or l.atom.predicate in static]
    dynamic = [l for l in lits if l not in decided]
    position = {name: i for i, name in enumerate(params)}
    checks: list[list[Literal]] = [[] for _ in range(len(params) + 1)]
    for l in decided:
        where = [position.get(x, len(params) - 1) for x in l.atom.args if is_variable(x)]
        checks[max(where) + 1 if where else 0].append(l)

    def true_in_init(l: Literal, b: Mapping[str, str]) -> bool:
        a = l.atom.substitute(b)
        truth = (a.args[0] == a.args[1]) if a.predicate == "=" and len(a.args) == 2 else a in init
        return truth == l.positive

    out: list[GroundAction] = []
    if not all(true_in_init(l, {}) for l in checks[0]):
        return out
    for values in _bindings(params, domains, checks, true_in_init, budget, op.name):
        b = dict(zip(params, values))
        pos, neg = [], []
        for l in dynamic:
            a = l.atom.substitute(b)
            (pos if l.positive else neg).append(a)
        formula = And(tuple(f.substitute(b) for f in rest)) if rest else None
        if formula is not None and not _may_hold(formula, static, init, objects, vocab):
            continue
        grounded = [e.substitute(b) for e in op.effects]
        budget[0] -= 1
        if budget[0] < 0:
            raise ConfigError(f"grounding the PDDL world needs more than {MAX_GROUND_ACTIONS:,} action instances "
                              f"(at {op.name}, after types and static facts); the domain is too large for the "
                              f"PDDL-world simulator")
        out.append(GroundAction(
            PlanStep(op.name, tuple(values)), frozenset(pos), frozenset(neg), formula,
            frozenset(e.atom for e in grounded if not e.positive), frozenset(e.atom for e in grounded if e.positive),
        ))
    return out


def _bindings(params: list[str], domains: list[list[str]], checks: list[list[Literal]], ok, budget: list[int],
              name: str):
    """The parameters' values in ``product`` order, a prefix dropped as soon as a check fails
    (``checks[i]``: the literals decided once ``i`` parameters are bound)."""
    n = len(params)
    binding: dict[str, str] = {}
    values: list[str] = []

    def extend(i: int):
        if i == n:
            yield tuple(values)
            return
        for v in domains[i]:
            budget[1] -= 1
            if budget[1] < 0:
                raise ConfigError(f"grounding the PDDL world tries more than {MAX_GROUNDING_NODES:,} partial "
                                  f"bindings (at {name}); the domain is too large for the PDDL-world simulator")
            binding[params[i]] = v
            if all(ok(l, binding) for l in checks[i + 1]):
                values.append(v)
                yield from extend(i + 1)
                values.pop()
        binding.pop(params[i], None)

    yield from extend(0)


def _may_hold(formula: Formula, static: frozenset[str], init: frozenset[Atom], objects, vocab) -> bool:
    """False only if ``formula`` mentions static predicates alone and is false on them."""
    preds = {a.predicate for a in formula.atoms()} - {"="}
    if preds <= static:
        return holds(formula, init, objects, vocab.is_subtype)
    return True


def _check_variables(op: Operator) -> None:
    names = {p.name for p in op.parameters}
    bad = sorted({a for e in op.effects for a in e.atom.args if is_variable(a) and a not in names})
    if bad:
        raise ConfigError(f"action {op.name}: effect variable(s) {', '.join(bad)} are not parameters")


@lru_cache(maxsize=256)
def grounding(domain: Domain, problem: Problem) -> Grounding:
    """Every instance of ``domain``'s actions in ``problem`` that static facts do not rule out."""
    objects = typed_objects(domain, problem)
    static = static_predicates(domain)
    init = frozenset(problem.init)
    budget = [MAX_GROUND_ACTIONS, MAX_GROUNDING_NODES]
    actions: list[GroundAction] = []
    for op in domain.library:
        _check_variables(op)
        actions.extend(_ground_operator(op, objects, domain, init, static, budget))
    index: dict[Atom, list[int]] = {}
    always: list[int] = []
    for i, a in enumerate(actions):
        if a.pos:
            index.setdefault(min(a.pos), []).append(i)
        else:
            always.append(i)
    return Grounding(tuple(actions), {a.step: i for i, a in enumerate(actions)},
                     {k: tuple(v) for k, v in index.items()}, tuple(always), objects, static)


class PDDLSimulator:
    """The ground-truth simulator of one problem of a PDDL world (see the module docstring)."""

    def __init__(self, domain: Domain, problem: Problem):
        self.domain = domain
        self.problem = problem
        self._g = grounding(domain, problem)
        self._names = {op.name.lower(): op.name for op in domain.library}

    # -- the Simulator protocol
    def initial_state(self) -> State:
        return frozenset(self.problem.init)

    def actions(self, state: State) -> Sequence[PlanStep]:
        """The applicable instances in ``state``, in the fixed grounding order."""
        g = self._g
        cands: set[int] = set(g.always)
        for atom in state:
            hit = g.index.get(atom)
            if hit:
                cands.update(hit)
        return [g.actions[i].step for i in sorted(cands) if self._applicable(g.actions[i], state)]

    def step(self, state: State, action: PlanStep) -> StepOutcome[State]:
        g = self._g
        i = g.by_step.get(action)
        if i is None:
            i = g.by_step.get(PlanStep(self._names.get(action.action.lower(), action.action), action.args))
        if i is None:
            return StepOutcome(False, state, self._why_unknown(action))
        a = g.actions[i]
        if not self._applicable(a, state):
            return StepOutcome(False, state, f"{action.to_pddl()}: {self._why_false(a, state)}")
        return StepOutcome(True, (state - a.delete) | a.add)

    def abstract(self, state: State) -> frozenset[Atom]:
        return state

    def objects(self, state: State) -> Mapping[str, str]:
        return self._g.objects

    # -- helpers
    def _applicable(self, a: GroundAction, state: State) -> bool:
        if not a.pos <= state or not a.neg.isdisjoint(state):
            return False
        return a.formula is None or holds(a.formula, state, self._g.objects, self.domain.vocabulary.is_subtype)

    def _why_false(self, a: GroundAction, state: State) -> str:
        for atom in sorted(a.pos):
            if atom not in state:
                return f"precondition {atom.to_pddl()} is false"
        for atom in sorted(a.neg):
            if atom in state:
                return f"precondition (not {atom.to_pddl()}) is false"
        return "precondition is false"

    def _why_unknown(self, action: PlanStep) -> str:
        op = self.domain.library.get(action.action)
        if op is None:
            return f"{action.to_pddl()}: no action {action.action!r} (known: {', '.join(self.domain.library.names())})"
        if len(op.parameters) != len(action.args):
            return f"{action.to_pddl()}: {op.name} takes {len(op.parameters)} arguments, got {len(action.args)}"
        objs = self._g.objects
        for p, a in zip(op.parameters, action.args):
            if a not in objs:
                return f"{action.to_pddl()}: no object {a!r}"
            if not (objs[a] == p.type or self.domain.vocabulary.is_subtype(objs[a], p.type)):
                return f"{action.to_pddl()}: {a} is of type {objs[a]}, {p.name} needs type {p.type}"
        return f"{action.to_pddl()}: a static precondition (a fact no action changes, or an equality) is false"


__all__ = ["GroundAction", "Grounding", "MAX_GROUND_ACTIONS", "PDDLSimulator", "grounding", "static_predicates",
           "typed_objects"]
