"""Relevance pruning of ALFRED planning problems, so that grounding planners see a small problem.

A whole ALFRED scene has 80-250 objects, 20-60 receptacles and 15-60 locations; Fast Downward's
translator needs up to a minute on it. The goal and the library say which object and receptacle
*types* can matter:

1. predicates: those of the goal, then (to a fixpoint) those in the preconditions of every operator
   with an effect on a relevant predicate;
2. types: the type constants (``MugType``, ``MicrowaveType``, ``KnifeType``) in the goal and in the
   relevant operators;
3. things kept: objects and receptacles of a relevant type, then (closure) the receptacles and
   receptacle objects containing a kept object, the agent, and the locations of everything kept;
   atoms naming anything else are dropped.

This can lose solutions that need an object of an irrelevant type (e.g. an unrelated surface to put
a knife on at a place where nothing relevant is); ``PrunedPlanner`` then plans on the full problem.
"""

from __future__ import annotations

from dataclasses import dataclass

from ada.core.domain import Domain
from ada.core.formula import And, Atom, Exists, Forall, Formula, Not, Or
from ada.core.problem import Problem
from ada.planning.base import PlanResult, PlanStatus, Planner

TYPE_PREDICATES = ("objectType", "receptacleType")


def _constants(formula: Formula) -> set[str]:
    return {a for atom in formula.atoms() for a in atom.args if not a.startswith("?")}


def _literals(formula: Formula, positive: bool = True) -> set[tuple[str, bool]]:
    """(predicate, polarity) of every atom, negation flipping the polarity (``or`` keeps both)."""
    if isinstance(formula, Atom):
        return {(formula.predicate, positive)}
    if isinstance(formula, Not):
        return _literals(formula.arg, not positive)
    if isinstance(formula, (And, Or)):
        out: set[tuple[str, bool]] = set()
        for a in formula.args:
            out |= _literals(a, positive)
        return out
    if isinstance(formula, (Exists, Forall)):
        return _literals(formula.body, positive)
    return set()


def relevant_types(domain: Domain, goal: Formula) -> frozenset[str]:
    """Type constants in the goal and in every operator that can achieve (add a needed positive
    literal, delete a needed negative one) something the goal or a relevant operator needs."""
    needed = _literals(goal)
    consts = _constants(goal)
    relevant_ops: set[str] = set()
    changed = True
    while changed:
        changed = False
        for op in domain.library:
            if op.name in relevant_ops:
                continue
            if any((e.atom.predicate, e.positive) in needed for e in op.effects):
                relevant_ops.add(op.name)
                needed |= _literals(op.precondition)
                consts |= _constants(op.precondition)
                consts |= {a for e in op.effects for a in e.atom.args if not a.startswith("?")}
                changed = True
    return frozenset(consts)


def prune_problem(domain: Domain, problem: Problem) -> Problem:
    """The problem restricted to the things that can matter for its goal (see the module doc)."""
    types = relevant_types(domain, problem.goal)
    kind = {o.name: o.type for o in problem.objects}
    typ: dict[str, str] = {}
    inrec: dict[str, list[str]] = {}
    inobj: dict[str, list[str]] = {}
    loc_of: dict[str, list[str]] = {}
    agents = [o.name for o in problem.objects if o.type == "agent"]
    for a in problem.init:
        if a.predicate in TYPE_PREDICATES and len(a.args) == 2:
            typ[a.args[0]] = a.args[1]
        elif a.predicate == "inReceptacle" and len(a.args) == 2:
            inrec.setdefault(a.args[0], []).append(a.args[1])
        elif a.predicate == "inReceptacleObject" and len(a.args) == 2:
            inobj.setdefault(a.args[0], []).append(a.args[1])
        elif a.predicate in ("receptacleAtLocation", "objectAtLocation", "atLocation") and len(a.args) == 2:
            loc_of.setdefault(a.args[0], []).append(a.args[1])
    keep = {n for n, t in typ.items() if t in types}
    frontier = list(keep)
    while frontier:
        x = frontier.pop()
        for c in inrec.get(x, []) + inobj.get(x, []):
            if c not in keep:
                keep.add(c)
                frontier.append(c)
    keep |= set(agents)
    keep |= {l for x in list(keep) for l in loc_of.get(x, ())}
    # type constants declared as problem objects stay; other things must be kept
    keep |= {n for n, t in kind.items() if t in ("otype", "rtype")}
    objects = tuple(o for o in problem.objects if o.name in keep)
    names = {o.name for o in objects}
    init = frozenset(a for a in problem.init if all(x in names or x not in kind for x in a.args))
    return Problem(problem.name, problem.domain_name, objects, init, problem.goal)


def unreachable_goal_predicates(domain: Domain, problem: Problem) -> tuple[str, ...]:
    """Predicates the goal needs true (outside negation and ``or``) that no operator adds and no
    initial fact has: if any, the problem is unsolvable whatever is pruned."""
    added = {e.atom.predicate for op in domain.library for e in op.effects if e.positive}
    present = {a.predicate for a in problem.init}
    needed: set[str] = set()

    def walk(f: Formula) -> None:
        if isinstance(f, Atom):
            if f.predicate != "=":
                needed.add(f.predicate)
        elif isinstance(f, And):
            for a in f.args:
                walk(a)
        elif isinstance(f, Exists):
            walk(f.body)

    walk(problem.goal)
    return tuple(sorted(p for p in needed if p not in added and p not in present))


@dataclass(frozen=True)
class PrunedPlanner:
    """Plan on the pruned problem; if that is unsolvable (and ``fallback``), on the full one —
    unless the goal needs a predicate no operator adds and no fact has (then: unsolvable at once).

    Both calls are decided by the inner planner's work budget (the lifted planner's evaluations and
    grounding steps); ``timeout`` is the safety net of each call. A budget-exhausted pruned problem
    is not re-planned in full (the full problem is larger)."""

    inner: Planner
    fallback: bool = True

    @property
    def name(self) -> str:
        return f"alfred-pruned({self.inner.name})" + ("" if self.fallback else "-nofallback")

    def plan(self, domain: Domain, problem: Problem, timeout: float | None = None) -> PlanResult:
        import time

        t0 = time.perf_counter()
        missing = unreachable_goal_predicates(domain, problem)
        if missing:
            return PlanResult(PlanStatus.UNSOLVABLE, self.name, message=f"no operator achieves {', '.join(missing)}",
                              timings=(("prune", time.perf_counter() - t0),))
        small = prune_problem(domain, problem)
        t_prune = time.perf_counter() - t0
        res = self.inner.plan(domain, small, timeout)
        timings = (("prune", t_prune),) + res.timings
        if res.status is PlanStatus.UNSOLVABLE and self.fallback:
            full = self.inner.plan(domain, problem, timeout)
            return PlanResult(full.status, self.name, full.plan,
                              f"pruned problem unsolvable; planned on the full one: {full.message}".rstrip(": "),
                              timings + (("fallback", full.total_time),) + full.timings,
                              _add(res.expanded, full.expanded), full.cached,
                              _add(res.evaluated, full.evaluated), _add(res.generated, full.generated),
                              _add(res.grounding, full.grounding))
        return PlanResult(res.status, self.name, res.plan, res.message, timings, res.expanded, res.cached,
                          res.evaluated, res.generated, res.grounding)


def _add(a: int | None, b: int | None) -> int | None:
    return None if a is None and b is None else (a or 0) + (b or 0)
