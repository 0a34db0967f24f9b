"""Policy-guided subgoal search: reuse a learned trajectory if one works, else BFS; learn from both.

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
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from itertools import islice
from typing import Hashable, Iterable, TypeVar

from ada.core.env import Simulator
from ada.core.formula import Formula, Literal
from ada.core.problem import PlanStep
from ada.lowlevel.lifting import bind_context, ground_actions, index_atoms, match_subgoal
from ada.lowlevel.policy import Policy, PolicyRecord, hindsight_records, lift_record, merge_contexts
from ada.lowlevel.search import DEFAULT_BUDGET, SearchMethod, SearchResult, bfs
from ada.lowlevel.subgoal import as_subgoal, pending_literals, subgoal_holds

from pydantic import Field

from ada.settings import Settings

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
