"""ada.io.workers: results in input order at any worker count, errors raised at their item's turn,
and a learning run's directory byte-identical with one worker and with two."""

from __future__ import annotations

import os

import pytest

from ada.errors import ConfigError
from ada.io.workers import WORKERS_VARIABLE, default_workers, ordered_map, resolve_workers


def _slow_square(i: int) -> tuple[int, int]:
    # later items finish first, so an order taken from completion would be reversed
    total = sum(range((10 - i) * 20_000))
    return i * i, os.getpid() if total >= 0 else -1


def test_results_in_input_order_at_any_worker_count():
    one = [r[0] for r in ordered_map(_slow_square, 10, workers=1)]
    two = list(ordered_map(_slow_square, 10, workers=2))
    assert one == [r[0] for r in two] == [i * i for i in range(10)]
    assert len({pid for _, pid in two}) >= 1


def test_workers_are_other_processes():
    pids = {pid for _, pid in ordered_map(_slow_square, 6, workers=2)}
    assert os.getpid() not in pids


def test_a_closure_reaches_the_workers():
    table = {i: f"item-{i}" for i in range(5)}  # inherited by the fork, never pickled
    assert list(ordered_map(lambda i: table[i], 5, workers=2)) == [table[i] for i in range(5)]


def test_an_error_in_a_worker_is_raised_in_the_parent():
    def fn(i):
        if i == 3:
            raise ConfigError("item 3 is bad")
        return i

    it = ordered_map(fn, 8, workers=2)
    assert [next(it) for _ in range(3)] == [0, 1, 2]
    with pytest.raises(ConfigError, match="item 3 is bad"):
        next(it)


def test_worker_count_from_the_environment(monkeypatch):
    monkeypatch.setenv(WORKERS_VARIABLE, "3")
    assert default_workers() == resolve_workers(None) == 3
    monkeypatch.setenv(WORKERS_VARIABLE, "none")
    with pytest.raises(ConfigError, match=WORKERS_VARIABLE):
        default_workers()
    monkeypatch.delenv(WORKERS_VARIABLE)
    assert default_workers() >= 1
    with pytest.raises(ConfigError):
        resolve_workers(0)


def test_learning_run_is_identical_with_one_and_two_workers(tmp_path):
    from ada.runs.learning import learn_benchmark

    dirs = []
    for w in (1, 2):
        out = tmp_path / f"w{w}"
        learn_benchmark("mining", out, llm="simulated:0", limit=8, iterations=2, source="generated", workers=w)
        dirs.append(out)
    files = sorted(p.relative_to(dirs[0]) for p in dirs[0].rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(dirs[1]) for p in dirs[1].rglob("*") if p.is_file())
    differ = [str(f) for f in files if (dirs[0] / f).read_bytes() != (dirs[1] / f).read_bytes()]
    assert not differ, f"run files differ between 1 and 2 workers: {differ}"
