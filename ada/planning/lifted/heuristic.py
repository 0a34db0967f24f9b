"""The FF heuristic on the component AND/OR graph of the grounded relevant task.

Nodes: atoms (OR: cheapest achiever), bindings of a component (AND over their fluent atoms),
projections of a component's bindings onto the variables an effect uses (OR), and effect
instances (AND over one projection per component, cost 1 for a real operator, 0 for a goal
operator). ``h_add`` is computed by a generalised Dijkstra (Knuth), the relaxed plan is extracted
from the best supporters, and the relaxed-plan actions applicable now give *helpful atoms*, whose
achievers are preferred successors.

The graph is exact for delete-relaxed reachability (components share no variables), so
``h = inf`` proves a dead end: the search may drop that state without losing completeness.
"""

from __future__ import annotations

import heapq
import itertools

from ada.planning.lifted.grounding import GroundTask

INF = float("inf")


class FFHeuristic:
    """Build once per grounded task; ``evaluate(state_mask)`` per state."""

    def __init__(self, task: GroundTask) -> None:
        self.task = task
        n_atoms = len(task.atoms)
        parents: list[list[int]] = [[] for _ in range(n_atoms)]
        n_children: list[int] = [0] * n_atoms
        weight: list[int] = [0] * n_atoms
        is_and: list[bool] = [False] * n_atoms
        # per effect node: (op index, per-component child node, per-component constrained?)
        eff_info: dict[int, tuple[int, tuple[int, ...], tuple[bool, ...]]] = {}
        sources: list[int] = []

        def new_node(and_node: bool, w: int = 0) -> int:
            parents.append([])
            n_children.append(0)
            weight.append(w)
            is_and.append(and_node)
            return len(parents) - 1

        def edge(child: int, parent: int) -> None:
            parents[child].append(parent)
            n_children[parent] += 1

        for oi, gop in enumerate(task.operators):
            s = gop.schema
            # binding nodes: a binding with one fluent atom is that atom's node
            bind_nodes: list[list[int]] = []
            for comp in gop.components:
                nodes = []
                for ids in comp.atom_ids:
                    if len(ids) == 1:
                        nodes.append(ids[0])
                    else:
                        b = new_node(True)
                        for i in ids:
                            edge(i, b)
                        if not ids:
                            sources.append(b)
                        nodes.append(b)
                bind_nodes.append(nodes)
            proj_nodes: dict[tuple[int, tuple[int, ...], tuple[str, ...]], int] = {}

            def proj(ci: int, tvars: tuple[int, ...], key: tuple[str, ...]) -> int:
                k = (ci, tvars, key)
                node = proj_nodes.get(k)
                if node is None:
                    comp = gop.components[ci]
                    positions = [comp.vars.index(v) for v in tvars]
                    members = [
                        bind_nodes[ci][bi]
                        for bi, vals in enumerate(comp.values)
                        if all(vals[p] == x for p, x in zip(positions, key))
                    ]
                    if len(members) == 1:
                        node = members[0]
                    else:
                        node = new_node(False)
                        for m in members:
                            edge(m, node)
                    proj_nodes[k] = node
                return node

            for pred, args in s.add:
                touched: dict[int, list[int]] = {}
                free_vars: list[int] = []
                for a in args:
                    if isinstance(a, int):
                        c = s.var_comp[a]
                        if c == -1:
                            if a not in free_vars:
                                free_vars.append(a)
                        elif a not in touched.setdefault(c, []):
                            touched[c].append(a)
                comp_ids = list(touched)
                keysets = []
                for c in comp_ids:
                    comp = gop.components[c]
                    positions = [comp.vars.index(v) for v in touched[c]]
                    keysets.append(list(dict.fromkeys(tuple(b[p] for p in positions) for b in comp.values)))
                for combo in itertools.product(*keysets, *(s.domains[v] for v in free_vars)):
                    value: dict[int, str] = {}
                    for c, key in zip(comp_ids, combo):
                        value.update(zip(touched[c], key))
                    value.update(zip(free_vars, combo[len(comp_ids):]))
                    atom = (pred, *(a if isinstance(a, str) else value[a] for a in args))
                    aid = task.atom_id.get(atom)
                    if aid is None or not (task.relevant_add_mask >> aid) & 1:
                        continue
                    e = new_node(True, 0 if s.op.is_goal else 1)
                    children = []
                    constrained = []
                    for ci in range(len(gop.components)):
                        if ci in touched:
                            key = tuple(value[v] for v in touched[ci])
                            ch = proj(ci, tuple(touched[ci]), key)
                            constrained.append(True)
                        else:
                            ch = proj(ci, (), ())
                            constrained.append(False)
                        children.append(ch)
                        edge(ch, e)
                    if not children:
                        sources.append(e)
                    edge(e, aid)
                    eff_info[e] = (oi, tuple(children), tuple(constrained))
        self.parents = [tuple(p) for p in parents]
        self.n_children = n_children
        self.weight = weight
        self.is_and = is_and
        self.eff_info = eff_info
        kids: list[list[int]] = [[] for _ in parents]
        for child, ps in enumerate(parents):
            for p in ps:
                kids[p].append(child)
        self.children = [tuple(k) for k in kids]
        self.sources = sources
        self.n_nodes = len(parents)
        self.goal = task.goal_id
        self.n_atoms = n_atoms

    def evaluate(self, state: int) -> tuple[float, int]:
        """(h_FF, helpful-atom mask) of the state given as a bitmask over the task's atoms."""
        if self.goal < 0:
            return INF, 0
        n = self.n_nodes
        cost: list[float] = [INF] * n
        best: list[int] = [-1] * n
        remaining = self.n_children[:]
        acc = [0] * n
        parents, weight, is_and = self.parents, self.weight, self.is_and
        heap: list[tuple[int, int]] = []
        push, pop = heapq.heappush, heapq.heappop
        bits = bin(state)[:1:-1]
        for i, ch in enumerate(bits):
            if ch == "1":
                cost[i] = 0
                heap.append((0, i))
        for s in self.sources:
            c = weight[s]
            cost[s] = c
            heap.append((c, s))
        heapq.heapify(heap)
        goal = self.goal
        while heap:
            c, node = pop(heap)
            if c > cost[node]:
                continue
            if node == goal:
                break
            for p in parents[node]:
                if is_and[p]:
                    acc[p] += c
                    r = remaining[p] - 1
                    remaining[p] = r
                    if r == 0:
                        cp = acc[p] + weight[p]
                        if cp < cost[p]:
                            cost[p] = cp
                            push(heap, (cp, p))
                elif c < cost[p]:
                    cost[p] = c
                    best[p] = node
                    push(heap, (c, p))
        if cost[goal] == INF:
            return INF, 0
        # relaxed plan extraction from the best supporters
        eff_info = self.eff_info
        children_of = self.children
        seen = set()
        stack = [goal]
        chosen: dict[int, list[list]] = {}  # op -> merged actions: per component (constrained, bind)
        helpful = 0
        n_atoms = self.n_atoms
        while stack:
            node = stack.pop()
            if node in seen or cost[node] == 0:
                continue
            seen.add(node)
            if not is_and[node]:
                stack.append(best[node])
                continue
            stack.extend(children_of[node])
            info = eff_info.get(node)
            if info is None or not weight[node]:
                continue
            oi, children, constrained = info
            binds = [ch if (ch < n_atoms or is_and[ch]) else best[ch] for ch in children]
            groups = chosen.setdefault(oi, [])
            for g in groups:
                if all(not (gc and con and gb != b) for (gc, gb), con, b in zip(g, constrained, binds)):
                    for j, (con, b) in enumerate(zip(constrained, binds)):
                        if con:
                            g[j] = (True, b)
                    break
            else:
                groups.append(list(zip(constrained, binds)))
            if cost[node] == weight[node]:
                for p in parents[node]:
                    helpful |= 1 << p
        h = sum(len(g) for g in chosen.values())
        return h, helpful
