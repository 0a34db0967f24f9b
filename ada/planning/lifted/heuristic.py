"""The FF heuristic on the component AND/OR graph of the grounded relevant task, and its
consumption-counting variant.

Nodes: atoms (OR: cheapest achiever), bindings of a component (AND over their fluent atoms),
projections of a component's bindings onto the variables an effect uses (OR), and effect
instances (AND over one projection per component, cost 1 for a real operator, 0 for a goal
operator). ``h_add`` is computed by a generalised Dijkstra (Knuth), the relaxed plan is extracted
from the best supporters, and the relaxed-plan actions applicable now give *helpful atoms*, whose
achievers are preferred successors.

The graph is exact for delete-relaxed reachability (components share no variables), so
``h = inf`` proves a dead end: the search may drop that state without losing completeness.

Relaxed plans are extracted from the same best supporters, differing only in what a consumer of an
already consumed binding may take (``_extract``'s ``level``):

- ``h_FF`` (level 0): consumption-aware with *free* alternatives only — a binding whose atoms one
  relaxed-plan action deletes (consumes) is not used again by another consumer when an uneaten
  binding of the same projection is true now or already achieved;
- ``h_1`` (level 1): may also pay for one not-yet-achieved alternative per consumer, outside
  sub-plans that are themselves such repairs (the second heuristic of earlier versions) — among
  the alternatives whose cost the propagation had reached when the goal's cost became final
  (about the goal's cost at most): a bounded repair;
- ``h_cc`` (level 2, consumption counting): every consumer of a consumed binding gets its own
  supply — a free alternative if there is one, else the cheapest uneaten binding by its ``h_add``
  cost, whose relaxed sub-plan is extracted under the same rule. A recipe chain whose product two
  consumers eat (a stick for the sword and another for the arrow) is then counted twice, down to
  its raw materials; the delete relaxation counts it once. The propagation stops when the goal's
  cost is final, so the second supply — often dearer than the whole rest of the plan — has no
  cost yet: h_cc then resumes the propagation bucket by bucket (``propagation.py``) until the cheapest
  alternative is known. (Before 2026-12-24 it took such alternatives for unreachable and kept the
  eaten binding, counting the stick once; ``docs/planner.md``, "Pipeline", step 5.)

The search alternates ``PORTFOLIO`` = (h_FF, h_1, h_cc) (``search.py``), a portfolio in the way
LAMA alternates h_FF with landmarks: h_FF and h_1 under-count chains of consumed resources, h_cc
over-counts where the cheapest alternative of a full slot is a detour, and greedy search progresses
on whichever list improves. Why these three: ``docs/planner.md``, "Pipeline", step 6.

Inequalities between variables of *different* components (injective parameters:
``?ingredient1 != ?ingredient2``) are not in the graph. The relaxed-plan extraction respects them
where it can: when a component's best binding collides with a binding chosen for another component
of the same effect, it takes the cheapest binding of the projection that does not, so one plank is
not counted as both ingredients of a two-plank bed; and effect instances of one operator count as
one action only if that action is legal — the values they fix respect the inequalities (a bed
crafted onto an object and a bed that eats the same object are two actions, not one whose
ingredient is its target; found on a generated Compositional task, where merging them made the
relaxed plan one action long on states many steps from the goal). ``h_add`` (and so ``h = inf``)
still ignores them, which keeps the dead-end test sound.
"""

from __future__ import annotations

import heapq
import itertools
import operator

from ada.planning.lifted.grounding import (GroundTask, Schema, atom_builder, instance_spec, key_getter,
                                          touched_variables)
from ada.planning.lifted.propagation import INF, make_graph


PORTFOLIO: tuple[int, ...] = (0, 1, 2)
"""The relaxed plans the search alternates by default: h_FF, h_1 and consumption counting h_cc
(why three: ``docs/planner.md``, "Pipeline", step 6)."""


class FFHeuristic:
    """Build once per grounded task; ``evaluate(state_mask)`` per state."""

    def __init__(self, task: GroundTask, dual: bool = True, levels: tuple[int, ...] | None = None,
                 compiled: bool | None = None) -> None:
        self.task = task
        self.levels = levels if levels is not None else (PORTFOLIO if dual else (0,))
        """Which relaxed plans ``evaluate`` returns (``_extract`` levels; the first gives the helpful
        atoms). Default: the portfolio (h_FF, h_1, h_cc); ``dual=False``: h_FF alone. ``compiled``
        picks the cost propagation (``propagation.py``; default: an adaptive graph, the reference
        propagation for short calls and the compiled one once it pays): the values are the same
        either way."""
        self.dual = len(self.levels) > 1
        self._order = sorted(range(len(self.levels)), key=lambda j: self.levels[j] >= 2)
        n_atoms = len(task.atoms)
        parents: list[list[int]] = [[] for _ in range(n_atoms)]
        n_children: list[int] = [0] * n_atoms
        weight: list[int] = [0] * n_atoms
        is_and: list[bool] = [False] * n_atoms
        # per effect node: (op index, per-component child node, per-component constrained?)
        eff_info: dict[int, tuple[int, tuple[int, ...], tuple[bool, ...]]] = {}
        sources: list[int] = []
        # (op, component, binding node) -> the binding's atoms the operator deletes (consumes)
        consumed: dict[tuple[int, int, int], tuple[int, ...]] = {}
        # (op, component, binding node) -> the value tuples of the bindings that node stands for
        bind_vals: dict[tuple[int, int, int], list[tuple[str, ...]]] = {}
        # per op: inequalities between variables of different components, as
        # ((component, position), (component, position)) pairs
        cross_neq: dict[int, tuple[tuple[tuple[int, int], tuple[int, int]], ...]] = {}

        atom_id = task.atom_id
        mask_bits = bin(task.relevant_add_mask)[:1:-1]
        relevant_add = [c == "1" for c in mask_bits] + [False] * (n_atoms - len(mask_bits))

        kids: dict[int, list[int]] = {}
        # A new node is appended to ``parents``, ``n_children``, ``weight`` and ``is_and`` at once
        # (its index: ``len(parents)`` before); an edge child -> parent appends the parent to
        # ``parents[child]`` and counts one child of the parent (inlined below: a call per node or
        # edge was a fifth of the construction).

        for oi, gop in enumerate(task.operators):
            s = gop.schema
            pairs = []
            for a, b2 in s.neq:
                if isinstance(a, int) and isinstance(b2, int):
                    ca, cb = s.var_comp[a], s.var_comp[b2]
                    if ca >= 0 and cb >= 0 and ca != cb:
                        pairs.append(((ca, s.var_pos[a]), (cb, s.var_pos[b2])))
            if pairs:
                cross_neq[oi] = tuple(pairs)
            # binding nodes: a binding with one fluent atom is that atom's node
            bind_nodes: list[list[int]] = []
            for ci, comp in enumerate(gop.components):
                nodes = []
                deletes, adds = _templates(s, comp.vars)
                eats = _consumer(deletes, adds, s, task.atom_id) if deletes else None
                for vals, ids in zip(comp.values, comp.atom_ids):
                    if len(ids) == 1:
                        b = ids[0]
                    else:  # an AND node over the binding's atoms
                        b = len(parents)
                        parents.append([])
                        n_children.append(len(ids))
                        weight.append(0)
                        is_and.append(True)
                        for i in ids:
                            parents[i].append(b)
                        kids[b] = sorted(ids)
                        if not ids:
                            sources.append(b)
                    nodes.append(b)
                    if pairs:  # only read for effects with cross-component inequalities
                        bind_vals.setdefault((oi, ci, b), []).append(tuple(vals))
                    eaten = eats(vals, ids) if eats else ()
                    if eaten:
                        key = (oi, ci, b)
                        consumed[key] = tuple(sorted(set(consumed.get(key, ())) | set(eaten)))
                bind_nodes.append(nodes)
            proj_nodes: dict[tuple[int, tuple[int, ...], tuple[str, ...]], int] = {}
            # (component, projected variables) -> projected key -> its bindings' nodes, in binding
            # order: built in one pass per component and variable tuple (not one pass per key)
            proj_index: dict[tuple[int, tuple[int, ...]], dict[tuple[str, ...], list[int]]] = {}

            def proj(ci: int, tvars: tuple[int, ...], key: tuple[str, ...]) -> int:
                k = (ci, tvars, key)
                node = proj_nodes.get(k)
                if node is None:
                    index = proj_index.get((ci, tvars))
                    if index is None:
                        get = key_getter([s.var_pos[v] for v in tvars])
                        index = proj_index[(ci, tvars)] = {}
                        nodes_ci = bind_nodes[ci]
                        for bi, vals in enumerate(gop.components[ci].values):
                            index.setdefault(get(vals), []).append(nodes_ci[bi])
                    members = index.get(key, [])
                    if len(members) == 1:
                        node = members[0]
                    else:  # an OR node over the members
                        node = len(parents)
                        parents.append([])
                        n_children.append(len(members))
                        weight.append(0)
                        is_and.append(False)
                        for m in members:
                            parents[m].append(node)
                        kids[node] = sorted(members)
                    proj_nodes[k] = node
                return node

            n_comp = len(gop.components)
            w_eff = 0 if s.op.is_goal else 1
            for pred, args in s.add:
                touched, free_vars = touched_variables(s, args)
                comp_ids = list(touched)
                keysets = []
                for c in comp_ids:
                    comp = gop.components[c]
                    keysets.append(list(dict.fromkeys(map(key_getter([s.var_pos[v] for v in touched[c]]),
                                                          comp.values))))
                build = atom_builder(pred, instance_spec(args, comp_ids, touched, free_vars))
                # per component: the index of its key in combo and its touched variables, or None
                slots = [(comp_ids.index(ci), tuple(touched[ci])) if ci in touched else None for ci in range(n_comp)]
                constrained = tuple(ci in touched for ci in range(n_comp))
                # per component: (the projection key of an untouched one, or None; the index of its
                # key in combo; its touched variables)
                slot_keys = [((ci, (), ()), 0, ()) if slot is None else (None, slot[0], slot[1])
                             for ci, slot in enumerate(slots)]
                factors = (*keysets, *(s.domains[v] for v in free_vars))
                # the atom ids of the instances, looked up without a Python-level step per instance
                aids = map(atom_id.get, map(build, itertools.product(*factors)))
                for combo, aid in zip(itertools.product(*factors), aids):
                    if aid is None or not relevant_add[aid]:
                        continue
                    # the effect's AND node, its children counted at once (the loop below
                    # adds it to its children's parents only)
                    e = len(parents)
                    parents.append([])
                    n_children.append(n_comp)
                    weight.append(w_eff)
                    is_and.append(True)
                    children = []
                    for ci, (k, j, tvars) in enumerate(slot_keys):
                        if k is None:
                            k = (ci, tvars, combo[j])
                        ch = proj_nodes.get(k)
                        if ch is None:
                            ch = proj(*k)
                        children.append(ch)
                        parents[ch].append(e)
                    if not children:
                        sources.append(e)
                    parents[e].append(aid)
                    n_children[aid] += 1
                    eff_info[e] = (oi, tuple(children), constrained)
        self.parents = parents
        self.graph = make_graph(parents, is_and, n_children, weight, sources, compiled)
        """The cost propagation's graph (``propagation.py``: adaptive by default)."""
        self.n_children = n_children
        self.weight = weight
        self.is_and = is_and
        self.eff_info = eff_info
        self.consumed = consumed
        # (op, component, projection node) -> ((binding node, its consumed atoms), ...), filled lazily
        self._alternatives: dict[tuple[int, int, int], tuple[tuple[int, tuple[int, ...]], ...]] = {}
        self.bind_vals = bind_vals
        self.cross_neq = cross_neq
        self.children = kids
        """The children of the binding AND nodes and the projection OR nodes, in node order (the
        only nodes whose children ``_extract`` reads: an atom takes its best supporter, an effect
        node its ``eff_info`` children); recorded as the nodes are made, instead of transposing
        the whole graph (a sixth of the construction)."""
        self.sources = sources
        self.n_nodes = len(parents)
        self.goal = task.goal_id
        self.n_atoms = n_atoms
        # per effect node: the components its instance constrains (``constrained``'s true positions);
        # per op: those tuples of all its effect nodes, distinct in node order (``_MergedActions``)
        self._effect_comps: dict[int, tuple[int, ...]] = {}
        patterns: dict[int, dict[tuple[int, ...], None]] = {}
        comps_of: dict[tuple[bool, ...], tuple[int, ...]] = {}  # one ``constrained`` per effect template
        for e, (oi, _, constrained) in eff_info.items():
            comps = comps_of.get(constrained)
            if comps is None:
                comps = comps_of[constrained] = tuple(ci for ci, con in enumerate(constrained) if con)
            self._effect_comps[e] = comps
            patterns.setdefault(oi, {})[comps] = None
        self._patterns = {oi: tuple(ps) for oi, ps in patterns.items()}
        # per op whose effect nodes all constrain the same components: the key of an instance's
        # action (its bindings on them; ``_extract``)
        self._action_key = {oi: _key_of(ps[0]) for oi, ps in self._patterns.items() if len(ps) == 1}

    def evaluate(self, state: int):
        """(h, helpful-atom mask) of a state given as a bitmask over the task's atoms.

        ``h`` is h_FF (free alternatives for consumed bindings), or with ``dual`` the tuple of the
        ``levels`` (default (h_FF, h_1, h_cc), the module docstring); ``INF`` for a dead end (the goal is
        delete-relaxed unreachable: every variant would be infinite). The helpful atoms are h_FF's.
        """
        if self.goal < 0:
            return INF, 0
        goal = self.goal
        rest = self.graph.start(state)
        rest.run(goal)
        if rest.cost[goal] == INF:
            return INF, 0
        levels = self.levels
        if not self.dual:
            return self._extract(rest, levels[0])
        # h_cc's extractions last: they may compute costs above the goal's, which the others must
        # not see (each relaxed plan depends on the state alone, not on the portfolio's order)
        out: list = [None] * len(levels)
        # the levels differ only where a consumer finds no free alternative: when h_FF's extraction
        # never met such a choice (``_extract``'s ``forks``), h_1's and h_cc's would repeat its
        # every step, and its result is theirs
        forks = [False, False, False] if levels[self._order[0]] == 0 else None
        for j in self._order:
            level = levels[j]
            if forks is not None and out[self._order[0]] is not None and not forks[level]:
                out[j] = out[self._order[0]]
            else:
                out[j] = self._extract(rest, level, forks if level == 0 else None)
        return tuple(r[0] for r in out), out[0][1]

    def _extract(self, rest, level: int, forks: list[bool] | None = None) -> tuple[int, int]:
        """(relaxed plan length, helpful-atom mask) from the best supporters.

        Consumption-aware: a binding whose atoms a relaxed-plan action deletes (a stick eaten by a
        recipe, an empty slot filled, the agent leaving a tile) serves one consumer only. A later
        consumer of an eaten binding takes another binding of the same projection that is still
        uneaten, preferably a free one (true now, or already achieved by the relaxed plan). Where
        none is free, ``level`` decides: 0 keeps the eaten binding (h_FF); 1 pays for the cheapest
        other binding (its relaxed sub-plan is extracted) outside sub-plans that are themselves
        such repairs, inside them only free alternatives (h_1); 2 pays everywhere, recursively
        (h_cc, consumption counting: a consumed resource is produced once per consumer, down to
        its raw materials), for the cheapest alternative by its ``h_add`` cost — computing costs
        above the goal's through ``rest`` (the evaluation's propagation) when it needs them. The
        inequality repair below takes the cheapest compatible binding under the same rule.

        ``forks`` (level 0 only): set ``forks[1]`` / ``forks[2]`` when a choice was met that level 1 /
        level 2 could make differently — a consumer of an eaten binding without a free alternative
        (with a payable one, for level 1), or an inequality repair whose binding is not free and
        not known to be the cheapest (for level 2, which may compute more costs). Until such a
        choice the three extractions take the same steps, so a level whose flag stays False would
        return level 0's result."""
        cost, best = rest.cost, rest.best

        def settled(alt: int, alt_key) -> bool:
            # h_FF and h_1 take the cheapest alternative whose cost is known; h_cc the cheapest
            # one: a free one, or one whose cost is known to be minimal (costs up to its own all
            # computed); else one more bucket, and the caller looks again
            return (level < 2 or (alt >= 0 and (alt_key[0] == 0 or alt_key[1] <= rest.known))
                    or not rest.advance())

        weight, is_and = self.weight, self.is_and
        goal = self.goal
        eff_info = self.eff_info
        children_of = self.children
        cons = self.consumed
        cross = self.cross_neq
        bvals = self.bind_vals
        parents = self.parents
        alts = self._alternatives
        eaten: set[int] = set()
        seen = set()
        stack = [(goal, False)]
        # op with cross-component inequalities -> merged actions: per component (constrained, bind)
        chosen: dict[int, list[list]] = {}
        # op without them -> its merged actions (the same merge rule, indexed): the set of their keys
        # when all its instances constrain the same components (an instance then joins the action
        # with its bindings there, the only one it agrees with: every Visitall move), else
        # ``_MergedActions``
        merged_actions: dict[int, _MergedActions | set] = {}
        effect_comps, patterns, action_key = self._effect_comps, self._patterns, self._action_key
        # op with cross-component inequalities -> per merged action: the values of the components
        # its effect instances constrain
        chosen_vals: dict[int, list[dict[int, tuple[str, ...]]]] = {}
        helpful = 0
        n_atoms = self.n_atoms
        while stack:
            node, repaired = stack.pop()
            if node in seen or cost[node] == 0:
                continue
            seen.add(node)
            if not is_and[node]:
                stack.append((best[node], repaired))
                continue
            info = eff_info.get(node)
            if info is None:
                stack.extend((c, repaired) for c in children_of[node])
                continue
            oi, children, constrained = info
            binds = []
            pairs = cross.get(oi)
            picked: dict[int, tuple[str, ...]] = {}  # component -> the chosen binding's values
            for ci, ch in enumerate(children):
                r = repaired
                if ch < n_atoms or is_and[ch]:
                    b = ch
                else:
                    b = best[ch]
                    cb = cons.get((oi, ci, b))
                    if cb and not eaten.isdisjoint(cb):
                        options = alts.get((oi, ci, ch))
                        if options is None:
                            options = alts[(oi, ci, ch)] = tuple((m, cons.get((oi, ci, m), ())) for m in children_of[ch])
                        limit = 1 if level >= 2 else (0 if repaired else level)  # 1: may pay
                        while True:
                            # the first option with the least (not free, cost) key: the cheap tests
                            # first, the eaten-atoms test only for an option that would be taken
                            alt, af, ac = -1, 2, INF
                            for m, em in options:
                                cm = cost[m]
                                if cm == INF:
                                    continue
                                f = 0 if cm == 0 or m in seen else 1
                                if f > limit or f > af or (f == af and cm >= ac):
                                    continue
                                if em and not eaten.isdisjoint(em):
                                    continue
                                alt, af, ac = m, f, cm
                            alt_key = (af, ac)
                            if forks is not None and alt < 0:
                                forks[2] = True  # h_cc may compute another alternative's cost
                                if not repaired and any(
                                        cost[m] != INF and (not em or eaten.isdisjoint(em)) for m, em in options):
                                    forks[1] = True  # h_1 would pay for one
                            if settled(alt, alt_key):
                                break
                            cost, best = rest.cost, rest.best
                        if alt >= 0:
                            b = alt
                            r = r or alt_key[0] > 0
                if pairs:
                    # inequalities with components chosen before: keep b if one of its bindings
                    # satisfies them, else take the cheapest binding of the projection that does
                    vals = _compatible(bvals.get((oi, ci, b), ()), ci, pairs, picked)
                    if vals is None and not (ch < n_atoms or is_and[ch]):
                        while True:
                            # the first compatible binding with the least (not free, cost) key;
                            # compatibility tested only for one that would be taken
                            alt, af, ac, alt_vals = -1, 2, INF, None
                            for m in children_of[ch]:
                                cm = cost[m]
                                if cm == INF:
                                    continue
                                f = 0 if cm == 0 or m in seen else 1
                                if f > af or (f == af and cm >= ac):
                                    continue
                                mv = _compatible(bvals.get((oi, ci, m), ()), ci, pairs, picked)
                                if mv is None:
                                    continue
                                alt, af, ac, alt_vals = m, f, cm, mv
                            alt_key = (af, ac)
                            if forks is not None and (alt < 0 or (af > 0 and ac > rest.known)):
                                forks[2] = True  # h_cc would compute more costs first
                            if settled(alt, alt_key):
                                break
                            cost, best = rest.cost, rest.best
                        if alt >= 0:
                            b, vals = alt, alt_vals
                            r = r or alt_key[0] > 0
                    if vals is not None:
                        picked[ci] = vals
                cb = cons.get((oi, ci, b))
                if cb:
                    eaten.update(cb)
                binds.append(b)
                stack.append((b, r))
            if not weight[node]:
                continue
            if not pairs:
                # an instance joins the first action it agrees with (``_MergedActions``)
                actions = merged_actions.get(oi)
                key = action_key.get(oi)
                if key is not None:
                    if actions is None:
                        actions = merged_actions[oi] = set()
                    actions.add(key(binds))
                else:
                    if actions is None:
                        actions = merged_actions[oi] = _MergedActions(patterns[oi])
                    actions.add(effect_comps[node], binds)
            else:
                # effect instances merge into one action only if that action is legal: the values
                # the two constrain respect the cross-component inequalities (a bed crafted onto
                # o24 and a bed eating o24 are two actions, not one whose ingredient is its target)
                groups = chosen.setdefault(oi, [])
                own: dict[int, tuple[str, ...]] = {}
                for ci, (con, b) in enumerate(zip(constrained, binds)):
                    if con:
                        v = picked.get(ci)
                        if v is None:
                            bv = bvals.get((oi, ci, b))
                            v = bv[0] if bv else None
                        if v is not None:
                            own[ci] = v
                group_vals = chosen_vals.setdefault(oi, [])
                for gi, g in enumerate(groups):
                    if all(not (gc and con and gb != b) for (gc, gb), con, b in zip(g, constrained, binds)):
                        merged = {**group_vals[gi], **own}
                        if any(ca in merged and cb in merged and merged[ca][pa] == merged[cb][pb]
                               for (ca, pa), (cb, pb) in pairs):
                            continue
                        group_vals[gi] = merged
                        for j, (con, b) in enumerate(zip(constrained, binds)):
                            if con:
                                g[j] = (True, b)
                        break
                else:
                    groups.append(list(zip(constrained, binds)))
                    group_vals.append(own)
            if cost[node] == weight[node]:
                for p in parents[node]:
                    helpful |= 1 << p
        return sum(len(g) for g in chosen.values()) + sum(len(a) for a in merged_actions.values()), helpful


def _key_of(comps: tuple[int, ...]):
    """The function of an effect instance's binding nodes (one per component) giving its bindings
    on the components ``comps``."""
    if not comps:
        return lambda binds: ()
    return operator.itemgetter(*comps)


class _MergedActions:
    """The relaxed plan's actions of one operator without cross-component inequalities, as
    ``_extract`` merges its effect instances: an instance joins the *first* earlier action that
    agrees with it on every component both constrain (same binding), which then constrains the
    instance's components too; else it starts a new action. ``len``: the number of actions.

    The same result as scanning the actions in order (what this does while there are ``scan`` or
    fewer), in time independent of their number once there are more (the scan made an extraction
    quadratic in the relaxed plan's length: 50 ms per evaluation on IPC-2011 Visitall, whose
    relaxed plans have over a hundred moves). Actions are bucketed by the components they
    constrain (``masks``: only grow), and each bucket indexes them, for every constrained-components
    tuple ``comps`` an instance of the operator can have (``patterns``), by their bindings on the
    components in both, as a heap of action indices; the first compatible action is the smallest
    index over the buckets. Entries of an action that left a bucket are dropped when met."""

    __slots__ = ("patterns", "scan", "binds", "masks", "buckets", "_shared")

    SCAN = 8
    """Actions up to which ``add`` scans them in order by default; the index is built when one more
    comes (``scan``)."""

    def __init__(self, patterns: tuple[tuple[int, ...], ...], scan: int = SCAN) -> None:
        self.patterns = patterns
        self.scan = scan
        self.binds: list[dict[int, int]] = []  # per action: constrained component -> binding node
        self.masks: list[tuple[int, ...]] = []  # per action: its constrained components, sorted
        # constrained components -> (comps, bindings on the shared components) -> heap of action indices
        self.buckets: dict[tuple[int, ...], dict[tuple, list[int]]] | None = None
        self._shared: dict[tuple[tuple[int, ...], tuple[int, ...]], tuple[int, ...]] = {}

    def __len__(self) -> int:
        return len(self.binds)

    def add(self, comps: tuple[int, ...], binds: list[int]) -> None:
        """Merge an effect instance constraining components ``comps`` with binding nodes ``binds``
        (one per component of the operator)."""
        if self.buckets is None:
            for ai, bind in enumerate(self.binds):
                if all(bind.get(c, binds[c]) == binds[c] for c in comps):
                    self._merge(ai, comps, binds)
                    return
            self._new(comps, binds)
            if len(self.binds) > self.scan:
                self.buckets = {}
                for ai in range(len(self.binds)):
                    self._index(ai)
            return
        first = -1
        for mask, table in self.buckets.items():
            heap = table.get((comps, tuple(binds[c] for c in self._shared_of(mask, comps))))
            if heap:
                masks = self.masks
                while heap and masks[heap[0]] != mask:
                    heapq.heappop(heap)
                if heap and (first < 0 or heap[0] < first):
                    first = heap[0]
        if first < 0:
            self._new(comps, binds)
            self._index(len(self.binds) - 1)
            return
        if self._merge(first, comps, binds):
            self._index(first)

    def _new(self, comps: tuple[int, ...], binds: list[int]) -> None:
        self.binds.append({c: binds[c] for c in comps})
        self.masks.append(comps)

    def _merge(self, ai: int, comps: tuple[int, ...], binds: list[int]) -> bool:
        """Action ``ai`` constrains ``comps`` too (it agrees with ``binds`` where it already did);
        True if that grew its mask."""
        bind = self.binds[ai]
        for c in comps:
            bind[c] = binds[c]
        if len(bind) == len(self.masks[ai]):
            return False
        self.masks[ai] = tuple(sorted(bind))
        return True

    def _shared_of(self, mask: tuple[int, ...], comps: tuple[int, ...]) -> tuple[int, ...]:
        k = (mask, comps)
        shared = self._shared.get(k)
        if shared is None:
            inside = set(mask)
            shared = self._shared[k] = tuple(c for c in comps if c in inside)
        return shared

    def _index(self, ai: int) -> None:
        """Enter action ``ai`` into the bucket of its current mask, under every pattern."""
        mask, bind = self.masks[ai], self.binds[ai]
        table = self.buckets.setdefault(mask, {})  # type: ignore[union-attr]
        for comps in self.patterns:
            key = (comps, tuple(bind[c] for c in self._shared_of(mask, comps)))
            heap = table.get(key)
            if heap is None:
                table[key] = [ai]
            else:
                heapq.heappush(heap, ai)


def _compatible(options, ci, pairs, picked):
    """The first value tuple of ``options`` (bindings of component ``ci``) that differs from the
    already ``picked`` components' values wherever an inequality pair asks; None if none does."""
    for vals in options:
        ok = True
        for (ca, pa), (cb, pb) in pairs:
            if ca == ci and cb in picked:
                if vals[pa] == picked[cb][pb]:
                    ok = False
                    break
            elif cb == ci and ca in picked:
                if vals[pb] == picked[ca][pa]:
                    ok = False
                    break
        if ok:
            return vals
    return None


def _templates(schema, comp_vars) -> tuple[tuple, tuple]:
    """The operator's delete and add effects whose variables all belong to one component
    (``comp_vars``): the only ones a binding of that component instantiates on its own."""
    inside = set(comp_vars)

    def fits(args) -> bool:
        return all(not isinstance(a, int) or a in inside for a in args)

    return (
        tuple(e for e in schema.delete if fits(e[1])),
        tuple(e for e in schema.add if fits(e[1])),
    )


def _consumer(deletes, adds, schema: Schema, atom_id):
    """A function of one binding of a component (its values and fluent atom ids): the atoms of
    it that the operator deletes and does not re-add (``deletes``/``adds``: the component's effect
    templates, ``_templates``, whose variables are all the component's: ``schema.var_pos`` gives
    their positions in its bindings)."""
    pos = schema.var_pos

    def compile_(templates):  # an int: a position in the binding; a str: a constant
        return [atom_builder(pred, tuple(pos[a] if isinstance(a, int) else a for a in args))
                for pred, args in templates]

    dels = compile_(deletes)
    deleted_preds = {pred for pred, _ in deletes}
    adds_ = compile_(t for t in adds if t[0] in deleted_preds)  # only these can re-add a deleted atom

    def eaten(values, ids) -> tuple[int, ...]:
        added = {build(values) for build in adds_} if adds_ else ()
        out = []
        for build in dels:
            atom = build(values)
            i = atom_id.get(atom)
            if i is not None and i in ids and atom not in added:
                out.append(i)
        return tuple(out)

    return eaten
