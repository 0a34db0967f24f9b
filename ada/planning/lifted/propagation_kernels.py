"""The compiled loops of :class:`ada.planning.lifted.propagation.CompiledPropagation` (numba,
cached on disk after the first compilation). Imported only when numba is available; the
reference in plain Python is ``propagation.PythonPropagation``, and the two must stay the same
algorithm line for line.

The signatures are explicit, so importing this module loads (or, the first time, compiles) the
loops at once: a process pays for it when it imports the heuristic, not inside its first
evaluation, and a timed planning call never includes it."""

import numpy as np
from numba import njit
from numba.core.types import Tuple, float64, int64

_A = int64[::1]
_F = float64[::1]
_BUCKETS = Tuple((_A, _A, int64))

@njit(_BUCKETS(int64, int64, _A, _A, _A, int64), cache=True)
def push(node, c, head, tail, nxt, nb):
    """Append ``node`` to bucket ``c`` (a linked list through ``nxt``: each node enters one
    bucket at most once, when its cost is set); returns the (maybe grown) bucket arrays and their
    used length."""
    if c >= head.shape[0]:
        size = max(2 * head.shape[0], c + 1)
        h2 = np.full(size, -1, np.int64)
        t2 = np.full(size, -1, np.int64)
        h2[:head.shape[0]] = head
        t2[:tail.shape[0]] = tail
        head, tail = h2, t2
    if c >= nb:
        nb = c + 1
    if tail[c] < 0:
        head[c] = node
    else:
        nxt[tail[c]] = node
    tail[c] = node
    return head, tail, nb

@njit(_BUCKETS(_A, _A, _A, _F, _A, _A, _A), cache=True)
def start(atoms, sources, weight, cost, head, tail, nxt):
    nb = 1
    for i in atoms:
        cost[i] = 0.0
        head, tail, nb = push(i, 0, head, tail, nxt, nb)
    for s in sources:
        c = weight[s]
        cost[s] = c
        head, tail, nb = push(s, c, head, tail, nxt, nb)
    return head, tail, nb

@njit(Tuple((_A, _A, float64))(_A, _A, _F, _F, _A, _A, _F, _A, _A, _A, _A, int64, float64), cache=True)
def run(ptr, idx, weight, cost, best, remaining, acc, head, tail, nxt, st, goal, last):
    # st: [cur, node to process next in bucket cur (-1: none left), used bucket count]. The bucket
    # appends are ``push`` written out: as a call returning the arrays, each append cost reference
    # counting on three values and the loop took twice as long.
    cur, node, nb = st[0], st[1], st[2]
    while cur < nb and cur <= last:
        while node >= 0:
            if cost[node] != cur:
                node = nxt[node]
                continue
            if node == goal:
                st[0], st[1], st[2] = cur, node, nb
                return head, tail, cur - 1.0
            for e in range(ptr[node], ptr[node + 1]):
                p = idx[e]
                if p >= 0:  # AND node: all children needed
                    a = acc[p] + cur
                    acc[p] = a
                    r = remaining[p] - 1
                    remaining[p] = r
                    if r == 0:
                        cp = a + weight[p]
                        if cp < cost[p]:
                            cost[p] = cp
                            c = int(cp)
                            if c >= head.shape[0]:
                                size = max(2 * head.shape[0], c + 1)
                                h2 = np.full(size, -1, np.int64)
                                t2 = np.full(size, -1, np.int64)
                                h2[:head.shape[0]] = head
                                t2[:tail.shape[0]] = tail
                                head, tail = h2, t2
                            if c >= nb:
                                nb = c + 1
                            if tail[c] < 0:
                                head[c] = p
                            else:
                                nxt[tail[c]] = p
                            tail[c] = p
                else:  # OR node: its first child popped is its cheapest (bucket cur exists)
                    p = ~p
                    if cur < cost[p]:
                        cost[p] = cur
                        best[p] = node
                        if tail[cur] < 0:
                            head[cur] = p
                        else:
                            nxt[tail[cur]] = p
                        tail[cur] = p
            node = nxt[node]
        cur += 1
        node = head[cur] if cur < nb else -1
    st[0], st[1], st[2] = cur, node, nb
    return head, tail, (cur - 1.0) if cur < nb else np.inf
