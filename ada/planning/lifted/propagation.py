"""The cost propagation of one heuristic evaluation: ``h_add`` over the AND/OR graph by a
generalised Dijkstra (Knuth) with a bucket queue, resumable above the goal's cost.

Two implementations of one algorithm, giving the same costs and best supporters node for node
(``tests/test_planning_lifted_propagation.py`` checks it on random tasks):

- :class:`PythonPropagation`, the reference, in plain Python;
- :class:`CompiledPropagation`, the same loop compiled by numba (about ten times faster on the
  Mini Minecraft graphs; ``docs/planner.md``, "Measured"). Used by default when numba is
  importable; ``ADA_JIT=0`` in the environment selects the reference.

Either is made per evaluation by its graph (:class:`PythonGraph` / :class:`CompiledGraph`, built
once per heuristic): ``run(goal)`` stops where the goal pops (its cost is then known, and so is
every cost below it: ``known``); ``advance()`` completes the next bucket, so costs above the goal's
are computed only when a relaxed plan asks for them. Every finite cost is final (an OR node's when
its first child pops, an AND node's when its last one does), and a node whose cost is ``<= known``
has it; the other nodes are ``INF`` or final. ``cost`` and ``best`` are sequences indexed by
node (costs as numbers, ``INF`` for unreached; the best supporter of an OR node, ``-1`` for
none), read by the relaxed-plan extraction and updated in place by ``run`` and ``advance``.

Order within a bucket is first-in first-out in both, so ties between equally cheap supporters
fall the same way: the one whose cost became known first.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Sequence

INF = float("inf")


class PythonGraph:
    """The graph as the reference propagation reads it. Built from, per node, its parents, whether
    it is an AND node, its number of children, its weight, and the AND nodes without children
    (``sources``)."""

    def __init__(self, parents: Sequence[Sequence[int]], is_and: Sequence[bool], n_children: Sequence[int],
                 weight: Sequence[int], sources: Sequence[int]) -> None:
        # OR parents encoded as ~q: one sign test instead of a lookup per edge
        signed = [q if a else ~q for q, a in enumerate(is_and)]
        self.signed = [tuple(map(signed.__getitem__, p)) for p in parents]
        self.n_children = list(n_children)
        self.weight = list(weight)
        self.sources = list(sources)
        self.n = len(self.signed)

    def start(self, state: int) -> "PythonPropagation":
        """A propagation from ``state`` (a bitmask over the atoms, nodes ``0..``): its atoms
        cost 0, the sources their weight."""
        return PythonPropagation(self, state)


class PythonPropagation:
    """The reference propagation (module docstring)."""

    __slots__ = ("g", "cost", "best", "remaining", "acc", "buckets", "cur", "k", "known")

    def __init__(self, g: PythonGraph, state: int) -> None:
        n = g.n
        self.g = g
        self.cost: list[float] = [INF] * n
        self.best: list[int] = [-1] * n
        self.remaining = g.n_children[:]
        self.acc = [0] * n
        cost, weight = self.cost, g.weight
        first: list[int] = []
        bits = bin(state)[:1:-1]
        i = bits.find("1")
        while i >= 0:
            cost[i] = 0
            first.append(i)
            i = bits.find("1", i + 1)
        buckets: list[list[int]] = [first]
        for s in g.sources:
            c = weight[s]
            cost[s] = c
            while len(buckets) <= c:
                buckets.append([])
            buckets[c].append(s)
        self.buckets = buckets
        self.cur = self.k = 0
        self.known: float = -1

    def run(self, goal: int, last: float = INF) -> None:
        """Propagate until ``goal`` pops (it stays first to resume from) or bucket ``last`` is done."""
        cost, best, remaining, acc, buckets = self.cost, self.best, self.remaining, self.acc, self.buckets
        signed, weight = self.g.signed, self.g.weight
        cur, k = self.cur, self.k
        while cur < len(buckets) and cur <= last:
            bucket = buckets[cur]
            while k < len(bucket):
                node = bucket[k]
                if cost[node] != cur:
                    k += 1
                    continue
                if node == goal:
                    self.cur, self.k, self.known = cur, k, cur - 1
                    return
                k += 1
                for p in signed[node]:
                    if p >= 0:  # AND node: all children needed
                        a = acc[p] + cur
                        acc[p] = a
                        r = remaining[p] - 1
                        remaining[p] = r
                        if r == 0:
                            cp = a + weight[p]
                            if cp < cost[p]:
                                cost[p] = cp
                                while len(buckets) <= cp:
                                    buckets.append([])
                                buckets[cp].append(p)
                    else:  # OR node: its first child popped is its cheapest
                        p = ~p
                        if cur < cost[p]:
                            cost[p] = cur
                            best[p] = node
                            bucket.append(p)
            cur += 1
            k = 0
        self.cur, self.k = cur, 0
        self.known = cur - 1 if cur < len(buckets) else INF

    def advance(self) -> bool:
        """Complete the next bucket; False when every reachable cost was already known."""
        if self.known == INF:
            return False
        self.run(-1, self.cur)
        return True


class CompiledGraph:
    """The graph in flat arrays for the compiled propagation: the parents in CSR form, an OR
    parent ``q`` encoded as ``~q`` (the same arguments as :class:`PythonGraph`)."""

    def __init__(self, parents: Sequence[Sequence[int]], is_and: Sequence[bool], n_children: Sequence[int],
                 weight: Sequence[int], sources: Sequence[int]) -> None:
        import numpy as np

        from ada.planning.lifted import propagation_kernels as k

        self.np = np
        self.start_kernel, self.run_kernel = k.start, k.run
        self.n = n = len(parents)
        self.ptr = np.zeros(n + 1, np.int64)
        np.cumsum(np.fromiter(map(len, parents), np.int64, n), out=self.ptr[1:])
        flat = np.fromiter(itertools.chain.from_iterable(parents), np.int64, int(self.ptr[-1]))
        self.idx = np.where(np.fromiter(is_and, np.bool_, n)[flat], flat, ~flat)
        self.n_children = np.asarray(n_children, np.int64)
        self.weight = np.asarray(weight, np.float64)
        self.weight_int = np.asarray(weight, np.int64)
        self.sources = np.asarray(sources, np.int64)
        self.n_bytes = (n + 7) // 8

    def start(self, state: int) -> "CompiledPropagation":
        return CompiledPropagation(self, state)


class CompiledPropagation:
    """The compiled propagation (module docstring); the same interface as the reference, with
    ``cost`` and ``best`` memoryviews of the arrays the compiled loop fills (indexing one gives a
    Python float or int, as the reference's lists do; no copy per evaluation)."""

    __slots__ = ("g", "_cost", "_best", "remaining", "acc", "head", "tail", "nxt", "st", "known", "cost", "best")

    def __init__(self, g: CompiledGraph, state: int) -> None:
        np, n = g.np, g.n
        self.g = g
        self._cost = np.full(n, np.inf)
        self._best = np.full(n, -1, np.int64)
        self.remaining = g.n_children.copy()
        self.acc = np.zeros(n, np.float64)
        self.nxt = np.full(n, -1, np.int64)
        self.st = np.zeros(3, np.int64)
        head = np.full(64, -1, np.int64)
        tail = np.full(64, -1, np.int64)
        bits = np.unpackbits(np.frombuffer(state.to_bytes(g.n_bytes, "little"), np.uint8), bitorder="little")
        atoms = np.flatnonzero(bits).astype(np.int64)
        self.head, self.tail, nb = g.start_kernel(atoms, g.sources, g.weight_int, self._cost, head, tail, self.nxt)
        self.st[1], self.st[2] = self.head[0], nb
        self.known: float = -1
        self.cost = memoryview(self._cost)
        self.best = memoryview(self._best)

    def run(self, goal: int, last: float = INF) -> None:
        g = self.g
        self.head, self.tail, self.known = g.run_kernel(
            g.ptr, g.idx, g.weight, self._cost, self._best, self.remaining, self.acc, self.head, self.tail,
            self.nxt, self.st, goal, min(last, float(1 << 62)))

    def advance(self) -> bool:
        """Complete the next bucket; False when every reachable cost was already known."""
        if self.known == INF:
            return False
        self.run(-1, float(self.st[0]))
        return True


def compiled_available() -> bool:
    """Whether the compiled propagation can be used: numba importable and ``ADA_JIT`` not ``0``."""
    if os.environ.get("ADA_JIT", "1") == "0":
        return False
    try:
        from ada.planning.lifted import propagation_kernels  # noqa: F401
    except ImportError:
        return False
    return True


def make_graph(parents, is_and, n_children, weight, sources, compiled: bool | None = None):
    """The graph for the default propagation (compiled when available; ``compiled`` forces it)."""
    use = compiled_available() if compiled is None else compiled
    return (CompiledGraph if use else PythonGraph)(parents, is_and, n_children, weight, sources)


# load the compiled loops with this module (about a second, once per process; the first time after
# an install also compiles them, a few seconds): the cost falls on whoever imports the lifted
# planner, not inside a planning call's time
compiled_available()
