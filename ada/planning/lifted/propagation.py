"""The cost propagation of one heuristic evaluation: ``h_add`` over the AND/OR graph by a
generalised Dijkstra (Knuth) with a bucket queue, resumable above the goal's cost.

Two implementations of one algorithm, giving the same costs and best supporters node for node
(``tests/test_planning_lifted_propagation.py`` checks it on random tasks):

- :class:`PythonPropagation`, the reference, in plain Python;
- :class:`CompiledPropagation`, the same loop compiled by numba (about ten times faster on the
  Mini Minecraft graphs; ``docs/planner.md``, "Measured"). By default (:class:`AdaptiveGraph`) a
  process uses it once it has loaded numba, and loads numba once the process has spent
  ``SWITCH_WORK`` node visits in the reference propagation, so a short call never pays the half
  second numba costs to load; ``ADA_JIT=0`` in the environment keeps the reference.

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
import sys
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
    """Whether the compiled propagation can be used: numba importable and ``ADA_JIT`` not ``0``
    (this imports, and the first time after an install compiles, the kernels)."""
    if os.environ.get("ADA_JIT", "1") == "0":
        return False
    try:
        from ada.planning.lifted import propagation_kernels  # noqa: F401
    except ImportError:
        return False
    return True


def kernels_loaded() -> bool:
    """Whether this process has already loaded the compiled kernels."""
    return "ada.planning.lifted.propagation_kernels" in sys.modules and os.environ.get("ADA_JIT", "1") != "0"


SWITCH_WORK = 2_000_000
"""Node visits of the reference propagation (graph nodes × evaluations) after which an adaptive
graph loads the compiled kernels: loading numba costs about half a second once per process, about
what the reference propagation spends on a couple of million node visits, so a short call (``ada
plan`` on a Mining task: a few evaluations of a graph of a few thousand nodes) never pays it, and
a long one pays it once. The visits are counted over the process, not per call (the break-even
is the process's: a learning worker's many short calls add up to the half second as surely as one
long call does; counted per call, each of them stayed on the reference propagation). Costs and
best supporters are the same either way, node for node."""

_reference_work = [0]
"""Node visits the adaptive graphs of this process have spent in the reference propagation."""


class AdaptiveGraph:
    """The default graph: the compiled propagation if this process has loaded it, else the
    reference one until ``SWITCH_WORK`` node visits, then the compiled one (when available). The
    choice changes only the time an evaluation takes, never a value: both propagations give the
    same costs and best supporters (``tests/test_planning_lifted_propagation.py``)."""

    def __init__(self, parents: Sequence[Sequence[int]], is_and: Sequence[bool], n_children: Sequence[int],
                 weight: Sequence[int], sources: Sequence[int]) -> None:
        self.n = len(parents)
        self._args = (parents, is_and, n_children, weight, sources)
        self._graph: PythonGraph | CompiledGraph
        if kernels_loaded():
            self._graph, self._adapting = CompiledGraph(*self._args), False
        else:
            self._graph, self._adapting = PythonGraph(*self._args), True

    @property
    def compiled(self) -> bool:
        return isinstance(self._graph, CompiledGraph)

    def start(self, state: int):
        if self._adapting:
            _reference_work[0] += self.n
            if _reference_work[0] > SWITCH_WORK:
                self._adapting = False
                if compiled_available():
                    self._graph = CompiledGraph(*self._args)
        return self._graph.start(state)


def make_graph(parents, is_and, n_children, weight, sources, compiled: bool | None = None):
    """The graph for the cost propagation: ``compiled`` True or False forces one; None (default)
    gives an :class:`AdaptiveGraph`."""
    if compiled is None:
        return AdaptiveGraph(parents, is_and, n_children, weight, sources)
    use = compiled and compiled_available()
    return (CompiledGraph if use else PythonGraph)(parents, is_and, n_children, weight, sources)
