"""Worker processes for independent pieces of work, results in input order: the one adapter for
processes of ada's own (the planner subprocesses of Fast Downward have theirs).

:func:`ordered_map` computes ``fn(0) .. fn(n - 1)`` and yields the results in that order, in
``workers`` forked processes. A fork inherits ``fn`` and everything it closes over, so nothing but
the index and the result crosses between processes (the result must pickle). The results are the
ones a plain loop gives — each item's computation is the same pure function, and the order they are
yielded in never depends on which worker finished first — so a run's files are byte-identical at
any worker count (``tests/test_parallel.py``, and the cassette replays in CI at the default count).

The workers ignore Ctrl-C; the parent, interrupted, cancels what is queued and stops them. An
exception raised by ``fn`` in a worker is raised again in the parent, at its item's turn.

Where ``fork`` is not available (not Linux or macOS), or ``workers <= 1``, or there is at most one
item, the map runs in this process.
"""

from __future__ import annotations

import itertools
import multiprocessing as mp
import os
import signal
from concurrent.futures import ProcessPoolExecutor
from typing import Callable, Iterator, TypeVar

from ada.errors import ConfigError

T = TypeVar("T")

WORKERS_VARIABLE = "ADA_WORKERS"

_JOBS: dict[int, Callable[[int], object]] = {}  # per map: the function its forked workers call
_TOKENS = itertools.count()


def available_cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def default_workers() -> int:
    """``ADA_WORKERS`` if set (a positive integer), else the cores available."""
    raw = os.environ.get(WORKERS_VARIABLE, "").strip()
    if not raw:
        return available_cores()
    try:
        n = int(raw)
    except ValueError:
        n = 0
    if n < 1:
        raise ConfigError(f"{WORKERS_VARIABLE}={raw!r}: expected a positive number of worker processes")
    return n


def resolve_workers(workers: int | None) -> int:
    """``workers``, or the default when None."""
    if workers is None:
        return default_workers()
    if workers < 1:
        raise ConfigError(f"workers={workers}: expected a positive number of worker processes")
    return workers


def _ignore_interrupts() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _call(token: int, i: int):
    return _JOBS[token](i)


def ordered_map(fn: Callable[[int], T], n: int, workers: int | None = None) -> Iterator[T]:
    """``fn(i)`` for ``i`` in ``0..n-1``, yielded in order (module docstring)."""
    workers = min(resolve_workers(workers), n)
    if workers <= 1 or "fork" not in mp.get_all_start_methods():
        for i in range(n):
            yield fn(i)
        return
    token = next(_TOKENS)
    _JOBS[token] = fn  # before the first fork: every worker inherits it
    pool = ProcessPoolExecutor(workers, mp_context=mp.get_context("fork"), initializer=_ignore_interrupts)
    finished = False
    try:
        futures = [pool.submit(_call, token, i) for i in range(n)]
        for f in futures:
            yield f.result()
        finished = True
    finally:
        if not finished:  # interrupted, an item failed, or the consumer stopped: stop the workers now
            pool.shutdown(wait=False, cancel_futures=True)
            for p in list((getattr(pool, "_processes", None) or {}).values()):
                if p.is_alive():
                    p.terminate()
        pool.shutdown(wait=True)
        del _JOBS[token]


__all__ = ["WORKERS_VARIABLE", "available_cores", "default_workers", "ordered_map", "resolve_workers"]
