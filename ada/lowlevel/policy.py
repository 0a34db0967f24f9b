"""The learned low-level policy, in one place: what it is, how a search uses it, how it learns.

**What it is:** lifted subgoals -> lifted action trajectories with success counts.

A ``Policy`` is an immutable value. Every update returns a new policy; the old value is unchanged.

What is recorded (see ``docs/lowlevel.md`` for the reasoning):

* **keys** are canonical lifted subgoals (``LiftedSubgoal``): conjunctions of literals over
  variables ``?v0..`` and vocabulary constants, with a type per variable;
* **trajectories** under a key are lifted primitive-action sequences; their extra variables
  (objects the actions touch that the subgoal does not mention) have types, and a lifted *context* —
  the atoms of the start state that speak only about the key's and the trajectory's objects — which
  is how those extra variables are bound again in a new state (a conjunctive query);
  contexts of repeated successes are intersected (atoms that only happened to hold are dropped);
* ``successes`` counts the searches in which the trajectory was seen achieving the key (hindsight) or
  was verified achieving it (reuse); ``failures`` counts reuse attempts that failed in simulation.

Under each key at most ``max_per_key`` trajectories are kept, best first: more successes, then
fewer failures, then shorter, then by text.

**How a search uses it, and learns from it** (``search_subgoal``): reuse a learned trajectory if one
works, else BFS; learn from both.

``search_subgoal(sim, state, subgoal, budget, policy) -> (result, new_policy)``:

1. a subgoal that already holds is solved with no actions;
2. otherwise the *pending* literals (those that do not hold yet) are looked up in the policy: keys
   whose literals contain them up to a renaming, fewest side-effect literals first, then by
   trajectory rank (successes, failures, length). Each candidate is grounded — unification with the
   pending literals binds the key's variables, the trajectory's context is joined against the
   current abstract state to bind the rest — and simulated. A first pass uses the exact context
   join; a second pass, for candidates without an exact grounding, its tree relaxation (atoms that
   only close cycles, like "these two tiles are adjacent", are not checked); the first grounding after which the
   whole subgoal holds wins (its success count goes up), candidates whose groundings all fail get a
   failure;
3. otherwise breadth-first search within ``budget`` expansions; every state change it saw is
   recorded in hindsight, and on success the trajectory is recorded under the lifted pending
   literals themselves.

The input policy is never modified; the returned policy holds the updates.

Beneath it: :mod:`ada.lowlevel.lifting` (canonical lifting of ground subgoals and trajectories,
and grounding them again by unification) and :mod:`ada.lowlevel.search` (the breadth-first search).
"""

from __future__ import annotations

import json
from collections import Counter, defaultdict
from dataclasses import dataclass, field, replace
from itertools import islice
from types import MappingProxyType
from typing import Any, Hashable, Iterable, Iterator, Mapping, Sequence, TypeVar

from pydantic import Field

from ada.core.env import Simulator
from ada.core.formula import Atom, Formula, Literal
from ada.core.problem import PlanStep
from ada.core.settings import Settings
from ada.errors import ParseError
from ada.lowlevel.lifting import Lifter, LiftedSubgoal, bind_context, ground_actions, index_atoms, match_subgoal, var_name
from ada.lowlevel.search import DEFAULT_BUDGET, Observation, SearchMethod, SearchResult, bfs
from ada.lowlevel.subgoal import as_subgoal, pending_literals, subgoal_holds

FORMAT = "ada.lowlevel.policy"
VERSION = 1


@dataclass(frozen=True, slots=True, order=True)
class LiftedTrajectory:
    """A lifted action sequence under a key. Variables beyond the key's have ``types`` in order."""

    actions: tuple[PlanStep, ...]
    types: tuple[str, ...] = ()
    context: tuple[Atom, ...] = ()
    successes: int = 0
    failures: int = 0

    @property
    def identity(self) -> tuple[tuple[PlanStep, ...], tuple[str, ...]]:
        return (self.actions, self.types)

    def rank(self) -> tuple:
        return (-self.successes, self.failures, len(self.actions), self.actions, self.types)

    def variables(self, key_arity: int) -> tuple[str, ...]:
        return tuple(var_name(i) for i in range(key_arity + len(self.types)))


@dataclass(frozen=True, slots=True)
class PolicyRecord:
    """One update: add ``successes`` / ``failures`` to (key, trajectory), creating it if new."""

    key: LiftedSubgoal
    trajectory: LiftedTrajectory  # its counts are the increments


def _freeze(table: Mapping[LiftedSubgoal, tuple[LiftedTrajectory, ...]]) -> Mapping:
    return MappingProxyType(dict(table))


@dataclass(frozen=True)
class Policy:
    """An immutable dictionary from lifted subgoals to ranked lifted trajectories."""

    table: Mapping[LiftedSubgoal, tuple[LiftedTrajectory, ...]] = field(default_factory=dict)
    constants: frozenset[str] = frozenset()
    _cache: dict = field(default_factory=dict, init=False, compare=False, repr=False, hash=False)

    def __post_init__(self) -> None:
        if not isinstance(self.table, MappingProxyType):
            object.__setattr__(self, "table", _freeze(self.table))
        object.__setattr__(self, "constants", frozenset(self.constants))

    def __hash__(self) -> int:  # a value: equal policies hash alike (computed once, the table is frozen)
        h = self._cache.get("__hash__")
        if h is None:
            h = self._cache["__hash__"] = hash((frozenset(self.table.items()), self.constants))
        return h

    @staticmethod
    def empty(constants: Iterable[str] = ()) -> "Policy":
        return Policy({}, frozenset(constants))

    # -- reading --------------------------------------------------------------------------------------

    def __len__(self) -> int:
        return len(self.table)

    def __contains__(self, key: object) -> bool:
        return key in self.table

    def keys(self) -> tuple[LiftedSubgoal, ...]:
        return tuple(sorted(self.table))

    def trajectories(self, key: LiftedSubgoal) -> tuple[LiftedTrajectory, ...]:
        return self.table.get(key, ())

    @property
    def n_trajectories(self) -> int:
        return sum(len(v) for v in self.table.values())

    def lifter(self, objects: Mapping[str, str]) -> Lifter:
        return Lifter(objects, self.constants)

    # -- updating -------------------------------------------------------------------------------------

    def updated(self, records: Iterable[PolicyRecord], max_per_key: int = 4) -> "Policy":
        """A new policy with ``records`` merged in (counts added, contexts of known entries kept)."""
        grouped: dict[LiftedSubgoal, list[LiftedTrajectory]] = defaultdict(list)
        for r in records:
            grouped[r.key].append(r.trajectory)
        if not grouped:
            return self
        table = dict(self.table)
        for key, new in grouped.items():
            by_id: dict[Any, LiftedTrajectory] = {t.identity: t for t in table.get(key, ())}
            for t in new:
                old = by_id.get(t.identity)
                if old is None:
                    by_id[t.identity] = t
                else:
                    by_id[t.identity] = replace(
                        old,
                        successes=old.successes + t.successes,
                        failures=old.failures + t.failures,
                        context=merge_contexts(old.context, t.context) if t.successes else old.context,
                    )
            ranked = sorted(by_id.values(), key=LiftedTrajectory.rank)
            table[key] = tuple(ranked[:max_per_key])
        return Policy(table, self.constants)

    # -- lookup ---------------------------------------------------------------------------------------

    def _index(self) -> tuple[dict[tuple[str, bool], list[LiftedSubgoal]], dict[LiftedSubgoal, Counter]]:
        cached = self._cache.get("index")
        if cached is None:
            by_sig: dict[tuple[str, bool], list[LiftedSubgoal]] = defaultdict(list)
            counts: dict[LiftedSubgoal, Counter] = {}
            for key in sorted(self.table):
                c = Counter((lit.atom.predicate, lit.positive) for lit in key.literals)
                counts[key] = c
                for sig in c:
                    by_sig[sig].append(key)
            cached = self._cache["index"] = (dict(by_sig), counts)
        return cached

    def candidate_keys(self, pending: Sequence[Literal], max_extra: int | None = None) -> list[LiftedSubgoal]:
        """Keys whose (predicate, polarity) multiset contains that of ``pending``, fewest extras first."""
        if not pending:
            return []
        by_sig, counts = self._index()
        need = Counter((lit.atom.predicate, lit.positive) for lit in pending)
        rarest = min(need, key=lambda s: (len(by_sig.get(s, ())), s))
        out = []
        for key in by_sig.get(rarest, ()):
            c = counts[key]
            extra = len(key.literals) - len(pending)
            if extra < 0 or (max_extra is not None and extra > max_extra):
                continue
            if all(c[s] >= n for s, n in need.items()):
                out.append(key)
        out.sort(key=lambda k: (len(k.literals), k))
        return out

    def ranked_candidates(self, pending: Sequence[Literal], max_extra: int | None = None) -> Iterator[tuple[LiftedSubgoal, LiftedTrajectory]]:
        """(key, trajectory) pairs to try for ``pending``: fewest extra literals, then trajectory rank."""
        pairs = []
        for key in self.candidate_keys(pending, max_extra):
            extra = len(key.literals) - len(pending)
            for t in self.table[key]:
                pairs.append(((extra, *t.rank(), key), key, t))
        pairs.sort(key=lambda p: p[0])
        for _, key, t in pairs:
            yield key, t

    # -- JSON -----------------------------------------------------------------------------------------

    def to_dict(self) -> dict:
        entries = []
        for key in sorted(self.table):
            entries.append({
                "subgoal": [_literal_to_json(l) for l in key.literals],
                "types": list(key.types),
                "trajectories": [
                    {
                        "actions": [[s.action, *s.args] for s in t.actions],
                        "types": list(t.types),
                        "context": [[a.predicate, *a.args] for a in t.context],
                        "successes": t.successes,
                        "failures": t.failures,
                    }
                    for t in self.table[key]
                ],
            })
        return {"format": FORMAT, "version": VERSION, "constants": sorted(self.constants), "entries": entries}

    def to_json(self, indent: int | None = 1) -> str:
        return json.dumps(self.to_dict(), indent=indent, sort_keys=True) + "\n"

    @staticmethod
    def from_dict(data: Mapping) -> "Policy":
        if not isinstance(data, Mapping) or data.get("format") != FORMAT:
            raise ParseError(f"not an {FORMAT} document")
        if data.get("version") != VERSION:
            raise ParseError(f"unsupported {FORMAT} version {data.get('version')!r}")
        try:
            table: dict[LiftedSubgoal, tuple[LiftedTrajectory, ...]] = {}
            for e in data["entries"]:
                key = LiftedSubgoal(tuple(sorted(_literal_from_json(l) for l in e["subgoal"])), tuple(e["types"]))
                trajs = []
                for t in e["trajectories"]:
                    trajs.append(LiftedTrajectory(
                        tuple(PlanStep(str(a[0]), tuple(str(x) for x in a[1:])) for a in t["actions"]),
                        tuple(t["types"]),
                        tuple(Atom(str(a[0]), tuple(str(x) for x in a[1:])) for a in t["context"]),
                        int(t["successes"]),
                        int(t["failures"]),
                    ))
                table[key] = tuple(trajs)
            return Policy(table, frozenset(data.get("constants", ())))
        except (KeyError, IndexError, TypeError, ValueError) as e:
            raise ParseError(f"malformed {FORMAT} document: {e}") from e

    @staticmethod
    def from_json(text: str) -> "Policy":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as e:
            raise ParseError(f"policy JSON: {e.msg}", line=e.lineno, column=e.colno) from e
        return Policy.from_dict(data)


def merge_contexts(a: Sequence[Atom], b: Sequence[Atom]) -> tuple[Atom, ...]:
    """The context of a trajectory seen succeeding in two instances: the atoms common to both."""
    common = set(b)
    return tuple(x for x in a if x in common)


def _literal_to_json(lit: Literal) -> list:
    atom = [lit.atom.predicate, *lit.atom.args]
    return atom if lit.positive else ["not", atom]


def _literal_from_json(x: list) -> Literal:
    if x and x[0] == "not" and len(x) == 2 and isinstance(x[1], list):
        a = x[1]
        return Literal(Atom(str(a[0]), tuple(str(t) for t in a[1:])), False)
    return Literal(Atom(str(x[0]), tuple(str(t) for t in x[1:])), True)


# -- recording ------------------------------------------------------------------------------------------


def lift_record(
    lifter: Lifter,
    literals: Sequence[Literal],
    actions: Sequence[PlanStep],
    context_atoms: Iterable[Atom],
    max_context: int,
    successes: int = 1,
    failures: int = 0,
) -> PolicyRecord:
    """The record for "``actions`` achieved ``literals`` starting from a state with ``context_atoms``"."""
    key, mapping = lifter.lift_subgoal(literals)
    full, extra_types = lifter.extend_mapping(mapping, actions)
    lifted_actions = ground_actions(actions, full)
    context = lifter.lift_context(full, context_atoms, max_context)
    return PolicyRecord(key, LiftedTrajectory(lifted_actions, extra_types, context, successes, failures))


def hindsight_records(
    observations: Iterable[Observation],
    root_atoms: frozenset[Atom],
    lifter: Lifter,
    *,
    max_key_literals: int = 8,
    max_trajectory_length: int = 12,
    max_context: int = 32,
    max_instances: int = 16,
) -> list[PolicyRecord]:
    """One record (successes=1) per distinct lifted (change, trajectory) among ``observations``.

    Observations whose change has more than ``max_key_literals`` literals or whose path is longer
    than ``max_trajectory_length`` are skipped. Isomorphic observations (equal up to renaming
    objects, e.g. "moved from t1 to t2" and "moved from t1 to t7") are recognised by a cheap
    name-independent signature and make one record; its context is the *intersection* of the
    contexts of up to ``max_instances`` of them, so atoms that merely happened to hold in the first
    instance (the two tiles being adjacent) are dropped. The context is cut to ``max_context`` atoms.
    """
    by_sig: dict[tuple, int] = {}
    by_ident: dict[tuple, int] = {}
    tok2var: list[dict[str, str]] = []
    contexts: list[set[Atom]] = []
    instances: list[int] = []
    records: list[PolicyRecord] = []
    for obs in observations:
        if len(obs.actions) > max_trajectory_length:
            continue
        n_lits = len(obs.added) + len(obs.deleted)
        if n_lits == 0 or n_lits > max_key_literals:
            continue
        lits = sorted([Literal(a, True) for a in obs.added] + [Literal(a, False) for a in obs.deleted])
        sig, tokens = _cheap_signature(lifter, lits, obs.actions)
        idx = by_sig.get(sig)
        if idx is not None:
            if instances[idx] < max_instances:
                mapping = {o: tok2var[idx][tok] for o, tok in tokens.items()}
                contexts[idx] &= set(lifter.lift_context(mapping, root_atoms, None))
                instances[idx] += 1
            continue
        key, mapping = lifter.lift_subgoal(lits)
        full, extra_types = lifter.extend_mapping(mapping, obs.actions)
        lifted_actions = ground_actions(obs.actions, full)
        context = set(lifter.lift_context(full, root_atoms, None))
        ident = (key, lifted_actions, extra_types)
        idx = by_ident.get(ident)
        if idx is None:
            idx = len(records)
            by_ident[ident] = idx
            records.append(PolicyRecord(key, LiftedTrajectory(lifted_actions, extra_types, (), 1, 0)))
            tok2var.append({tok: full[o] for o, tok in tokens.items()})
            contexts.append(context)
            instances.append(1)
        elif instances[idx] < max_instances:
            contexts[idx] &= context
            instances[idx] += 1
        by_sig[sig] = idx
    return [
        PolicyRecord(r.key, replace(r.trajectory, context=tuple(sorted(c)[:max_context])))
        for r, c in zip(records, contexts)
    ]


def _cheap_signature(lifter: Lifter, lits: list[Literal], actions: Sequence[PlanStep]) -> tuple[tuple, dict[str, str]]:
    """Objects numbered by first appearance (actions, then literals): equal signatures => isomorphic.

    Returns the signature and the object -> token numbering (the isomorphism between instances)."""
    m: dict[str, str] = {}
    for step in actions:
        for t in step.args:
            if t not in m and lifter.is_object(t):
                m[t] = f"?{len(m)}:{lifter.type_of(t)}"
    for lit in lits:
        for t in lit.atom.args:
            if t not in m and lifter.is_object(t):
                m[t] = f"?{len(m)}:{lifter.type_of(t)}"
    sig = (
        tuple((s.action, tuple(m.get(a, a) for a in s.args)) for s in actions),
        tuple(sorted((l.positive, l.atom.predicate, tuple(m.get(a, a) for a in l.atom.args)) for l in lits)),
    )
    return sig, m


# ----------------------------------------------------------------------------- using it in a search

S = TypeVar("S", bound=Hashable)


class PolicyConfig(Settings):
    """How the policy is used and what is recorded. Defaults keep each search's cost bounded (every
    limit counts work: literals, steps, nodes, candidates — never time)."""

    use_policy: bool = True  # try learned trajectories before BFS
    record: bool = True  # return an updated policy (False: the input policy comes back unchanged)
    max_trajectories_per_key: int = Field(4, ge=1)
    max_key_literals: int = Field(8, ge=1)  # hindsight: skip changes with more literals
    max_trajectory_length: int = Field(12, ge=1)  # hindsight: skip longer paths
    max_context_atoms: int = Field(32, ge=0)
    max_observations: int = Field(2000, ge=0)  # hindsight: shallowest generated nodes considered per search
    max_policy_attempts: int = Field(8, ge=0)  # simulated groundings per search
    max_bindings: int = Field(2, ge=1)  # groundings tried per trajectory
    max_candidates: int = Field(64, ge=0)  # (key, trajectory) pairs considered per search
    max_extra_literals: int | None = Field(None, ge=0)  # side-effect literals allowed in a reused key
    max_join_steps: int | None = Field(20_000, ge=1)  # candidate facts tried per context join (bind_context)


DEFAULT_CONFIG = PolicyConfig()


def simulate(sim: Simulator[S], state: S, actions: Iterable[PlanStep]) -> tuple[bool, S, int]:
    """Apply ``actions`` in order; (all ok, final state, steps taken). Stops at the first invalid one."""
    n = 0
    for a in actions:
        out = sim.step(state, a)
        n += 1
        if not out.ok:
            return False, state, n
        state = out.state
    return True, state, n


def search_subgoal(
    sim: Simulator[S],
    state: S,
    subgoal: Formula | Iterable[Literal],
    budget: int = DEFAULT_BUDGET,
    policy: Policy | None = None,
    *,
    config: PolicyConfig = DEFAULT_CONFIG,
) -> tuple[SearchResult[S], Policy]:
    """Reach ``subgoal`` from ``state``: learned policy first, then BFS. Returns (result, new policy)."""
    goal = as_subgoal(subgoal)
    policy = policy if policy is not None else Policy.empty()
    atoms0 = sim.abstract(state)
    if subgoal_holds(goal, atoms0):
        return SearchResult(True, (), 0, state, method=SearchMethod.SATISFIED), policy
    pending = pending_literals(goal, atoms0)
    objects = sim.objects(state)
    lifter = policy.lifter(objects)
    records: list[PolicyRecord] = []
    steps = attempts = 0

    if config.use_policy and len(policy):
        state_index = index_atoms(atoms0)
        candidates = list(islice(policy.ranked_candidates(pending, config.max_extra_literals), config.max_candidates))
        seen_actions: set[tuple[PlanStep, ...]] = set()
        exact: set[int] = set()
        failed: list[int] = []
        # pass 1: exact context joins; pass 2: tree relaxation for candidates that had no exact grounding
        for relaxed in (False, True):
            for ci, (key, traj) in enumerate(candidates):
                if attempts >= config.max_policy_attempts:
                    break
                if relaxed and ci in exact:
                    continue
                variables = traj.variables(key.arity)
                types = key.types + traj.types
                tried = 0
                for b0 in match_subgoal(key, pending, objects, config.max_bindings):
                    for b in bind_context(traj.context, b0, variables, types, state_index, objects,
                                          config.max_bindings, checks=not relaxed,
                                          max_steps=config.max_join_steps):
                        if not relaxed:
                            exact.add(ci)
                        actions = ground_actions(traj.actions, b)
                        if actions in seen_actions:
                            continue
                        seen_actions.add(actions)
                        attempts += 1
                        tried += 1
                        ok, final, n = simulate(sim, state, actions)
                        steps += n
                        if ok and subgoal_holds(goal, sim.abstract(final)):
                            records.extend(PolicyRecord(k, replace(t, successes=0, failures=1))
                                           for k, t in (candidates[i] for i in failed))
                            records.append(PolicyRecord(key, replace(traj, successes=1, failures=0)))
                            records.append(lift_record(lifter, pending, actions, atoms0, config.max_context_atoms))
                            result = SearchResult(
                                True, actions, steps, final, None, SearchMethod.POLICY, 0, 0, steps, attempts
                            )
                            return result, _update(policy, records, config)
                        if tried >= config.max_bindings or attempts >= config.max_policy_attempts:
                            break
                    if tried >= config.max_bindings or attempts >= config.max_policy_attempts:
                        break
                if tried and ci not in failed:
                    failed.append(ci)
        records.extend(PolicyRecord(k, replace(t, successes=0, failures=1)) for k, t in (candidates[i] for i in failed))

    run = bfs(sim, state, goal, budget, observe=config.record, max_observations=config.max_observations)
    r = run.result
    result = replace(r, nodes_expanded=r.bfs_expanded + steps, policy_steps=steps, policy_attempts=attempts)
    if config.record:
        records.extend(hindsight_records(
            run.observations,
            atoms0,
            lifter,
            max_key_literals=config.max_key_literals,
            max_trajectory_length=config.max_trajectory_length,
            max_context=config.max_context_atoms,
        ))
        if r.success:
            records.append(lift_record(lifter, pending, r.actions, atoms0, config.max_context_atoms))
    return result, _update(policy, records, config)


def _update(policy: Policy, records: list[PolicyRecord], config: PolicyConfig) -> Policy:
    """Merge this search's records (each (key, trajectory) counted at most once) into ``policy``."""
    if not config.record:
        return policy
    merged: dict = {}
    for rec in records:
        ident = (rec.key, rec.trajectory.identity)
        old = merged.get(ident)
        if old is None:
            merged[ident] = rec
        else:
            t = old.trajectory
            merged[ident] = PolicyRecord(rec.key, replace(
                t,
                successes=max(t.successes, rec.trajectory.successes),
                failures=max(t.failures, rec.trajectory.failures),
                context=merge_contexts(t.context, rec.trajectory.context) if rec.trajectory.successes else t.context,
            ))
    return policy.updated(merged.values(), config.max_trajectories_per_key)
