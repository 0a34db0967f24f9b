"""run_bounded: N calls in flight, bookkeeping on the calling thread, fail-stop without losing results."""

from __future__ import annotations

import threading

import pytest

from ada.errors import ConfigError
from ada.llm.concurrency import run_bounded


def test_n_calls_really_are_in_flight_together():
    barrier = threading.Barrier(8, timeout=20)  # passes only if 8 calls wait at the same time

    def call(i):
        barrier.wait()
        return i * i

    out = run_bounded(16, call, concurrency=8)
    assert out.ok and out.results == {i: i * i for i in range(16)} and out.max_in_flight == 8


def test_bookkeeping_runs_on_the_calling_thread_and_admission_is_in_order():
    me = threading.get_ident()
    admitted, received = [], []

    def admit(i):
        assert threading.get_ident() == me
        admitted.append(i)

    def got(i, r):
        assert threading.get_ident() == me
        received.append(i)

    out = run_bounded(20, lambda i: threading.get_ident(), concurrency=4, admit=admit, received=got)
    assert admitted == list(range(20))
    assert sorted(received) == list(range(20))
    assert me not in set(out.results.values())  # calls ran in worker threads


def test_failure_stops_admission_but_keeps_every_result_in_flight():
    release = threading.Event()
    started = threading.Barrier(4, timeout=20)

    def call(i):
        started.wait() if i < 4 else None
        if i == 1:
            raise ValueError("boom")
        release.wait(timeout=20)
        return i

    def failed(i, err):
        release.set()  # the others finish only after the failure was seen

    out = run_bounded(10, call, concurrency=4, failed=failed)
    assert isinstance(out.errors[1], ValueError)
    assert out.results == {0: 0, 2: 2, 3: 3}  # in flight when unit 1 failed: finished and kept
    assert out.not_sent == (4, 5, 6, 7, 8, 9)
    assert not out.ok


def test_refused_admission_is_an_error_and_nothing_after_it_is_sent():
    sent = []

    def admit(i):
        if i == 3:
            raise RuntimeError("over budget")

    out = run_bounded(6, lambda i: sent.append(i) or i, concurrency=2, admit=admit)
    assert isinstance(out.errors[3], RuntimeError)
    assert 3 not in sent and all(i < 3 for i in sent)
    assert out.not_sent == (4, 5)


def test_inline_mode_is_sequential_and_stops_at_the_first_failure():
    seen = []

    def call(i):
        seen.append((i, threading.get_ident()))
        if i == 2:
            raise KeyError(i)
        return i

    out = run_bounded(5, call, concurrency=1)
    assert [i for i, _ in seen] == [0, 1, 2]
    assert {t for _, t in seen} == {threading.get_ident()}
    assert out.results == {0: 0, 1: 1} and out.not_sent == (3, 4) and out.max_in_flight == 1


def test_empty_and_bad_concurrency():
    assert run_bounded(0, lambda i: i, concurrency=3).ok
    with pytest.raises(ConfigError):
        run_bounded(3, lambda i: i, concurrency=0)
