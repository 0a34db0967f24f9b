"""Low-level search toward a goal *formula*: the planner of the Low-level Planning Only and Subgoal
Prediction baselines.

:func:`achieve` is the one entry point:

- a goal that is a conjunction of ground literals goes to Ada's own low-level search,
  ``ada.lowlevel.search_subgoal`` (learned policy first, then BFS within ``budget`` expansions,
  hindsight recording) — exactly the search Ada's bi-level planner runs for one step;
- any other goal (``exists``, ``or``, ``forall``, nested ``not``) is searched by :func:`search_formula`:
  the same breadth-first search, ``ada.lowlevel.bfs_until`` (same successor order, duplicate
  detection, budget on node expansions, goal test when a node is generated), whose goal test is
  ``holds(goal, Φ(state))``.

Existential goals are handled by extending the goal test rather than by enumerating bindings of
the quantified variables: one search with one budget, which any binding can satisfy (enumerating
bindings would run one search per binding — for ``(exists (?i - inventory) (exists (?o - object)
...))`` over 3 slots and 24 objects, 72 searches — and so multiply the budget). The policy is not
consulted for such goals (its keys are ground literal sets); it is still threaded through unchanged.
"""

from __future__ import annotations

from typing import Any, Callable, Hashable, Mapping, TypeVar

from ada.core import Atom, Exists, Formula, Not, Param, Vocabulary, as_literals, conjuncts
from ada.core.env import Simulator
from ada.core.evaluate import holds
from ada.lowlevel import DEFAULT_CONFIG, Policy, PolicyConfig, SearchResult, bfs_until, search_subgoal

S = TypeVar("S", bound=Hashable)

NO_POLICY = PolicyConfig(use_policy=False, record=False)


def _existential_conjunction(goal: Formula) -> tuple[tuple[Param, ...], tuple[Atom, ...], tuple[Atom, ...]] | None:
    """``goal`` as (variables, positive atoms, negated atoms) if it is ``exists* (and literals)``
    (quantifiers only in front; anything else: None)."""
    variables: list[Param] = []
    body = goal
    while isinstance(body, Exists):
        variables.extend(body.variables)
        body = body.body
    pos: list[Atom] = []
    neg: list[Atom] = []
    for c in conjuncts(body):
        if isinstance(c, Atom):
            pos.append(c)
        elif isinstance(c, Not) and isinstance(c.arg, Atom):
            neg.append(c.arg)
        else:
            return None
    names = [v.name for v in variables]
    if len(set(names)) != len(names):
        return None
    return tuple(variables), tuple(pos), tuple(neg)


def goal_test(goal: Formula, vocabulary: Vocabulary | None = None) -> Callable[[frozenset[Atom], Mapping[str, str]], bool]:
    """A fast test equivalent to ``holds(goal, atoms, objects, is_subtype)``: existential
    conjunctions are checked by a join over the state's atoms (indexed by predicate) instead of
    enumerating every binding; any other formula falls back to ``holds``."""
    sub = vocabulary.is_subtype if vocabulary is not None else None
    shape = _existential_conjunction(goal)
    if shape is None:
        return lambda atoms, objects: holds(goal, atoms, objects, sub)
    variables, pos, neg = shape
    types = {v.name: v.type for v in variables}
    # most constrained pattern first: fewest variables, then the written order
    order = sorted(range(len(pos)), key=lambda i: sum(a in types for a in pos[i].args))
    patterns = [pos[i] for i in order]
    cache: dict[int, tuple[Mapping[str, str], dict[str, frozenset[str]]]] = {}

    def allowed(objects: Mapping[str, str]) -> dict[str, frozenset[str]]:
        hit = cache.get(id(objects))
        if hit is not None and hit[0] is objects:
            return hit[1]
        out = {}
        for name, t in types.items():
            out[name] = frozenset(o for o, ot in objects.items()
                                  if ot == t or (sub is not None and sub(ot, t)))
        cache.clear()
        cache[id(objects)] = (objects, out)
        return out

    def test(atoms: frozenset[Atom], objects: Mapping[str, str]) -> bool:
        ok = allowed(objects)
        index: dict[str, list[tuple[str, ...]]] = {}
        for a in atoms:
            index.setdefault(a.predicate, []).append(a.args)
        unbound = [v for v in types if not any(v in p.args for p in patterns)]

        def finish(binding: dict[str, str]) -> bool:
            if unbound:
                return _enumerate(binding, 0)
            return all(n.substitute(binding) not in atoms for n in neg)

        def _enumerate(binding: dict[str, str], k: int) -> bool:
            if k == len(unbound):
                return all(n.substitute(binding) not in atoms for n in neg)
            v = unbound[k]
            return any(_enumerate({**binding, v: o}, k + 1) for o in sorted(ok[v]))

        def join(k: int, binding: dict[str, str]) -> bool:
            if k == len(patterns):
                return finish(binding)
            p = patterns[k]
            for args in index.get(p.predicate, ()):
                if len(args) != len(p.args):
                    continue
                new = binding
                good = True
                for term, value in zip(p.args, args):
                    if term in types:
                        bound = new.get(term)
                        if bound is None:
                            if value not in ok[term]:
                                good = False
                                break
                            if new is binding:
                                new = dict(binding)
                            new[term] = value
                        elif bound != value:
                            good = False
                            break
                    elif term != value:
                        good = False
                        break
                if good and join(k + 1, new):
                    return True
            return False

        return join(0, {})

    return test


def search_formula(
    sim: Simulator[S], state: S, goal: Formula, budget: int, vocabulary: Vocabulary | None = None,
) -> SearchResult[S]:
    """Breadth-first search from ``state`` until ``goal`` holds on Φ (with typed quantifiers):
    ``ada.lowlevel.bfs_until`` with :func:`goal_test` as its goal test."""
    check = goal_test(goal, vocabulary)
    return bfs_until(sim, state, lambda s, atoms: check(atoms, sim.objects(s)), budget).result


def achieve(
    sim: Simulator[S],
    state: S,
    goal: Formula,
    budget: int,
    policy: Policy | None = None,
    *,
    vocabulary: Vocabulary | None = None,
    use_policy: bool = True,
) -> tuple[SearchResult[S], Policy]:
    """Reach ``goal`` from ``state`` within ``budget`` node expansions. Returns (result, policy)."""
    policy = policy if policy is not None else Policy.empty()
    literals = as_literals(goal)
    if literals is not None and literals:
        config = DEFAULT_CONFIG if use_policy else NO_POLICY
        return search_subgoal(sim, state, literals, budget, policy, config=config)
    return search_formula(sim, state, goal, budget, vocabulary), policy


def goal_holds(sim: Simulator[Any], state: Any, goal: Formula, vocabulary: Vocabulary | None) -> bool:
    """``goal`` (e.g. the hidden goal) evaluated on Φ(state)."""
    return holds(goal, sim.abstract(state), sim.objects(state), vocabulary.is_subtype if vocabulary else None)


__all__ = ["NO_POLICY", "achieve", "goal_holds", "goal_test", "search_formula"]
