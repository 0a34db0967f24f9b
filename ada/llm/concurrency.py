"""Run calls with at most N in flight; stop admitting on the first failure; never lose a result.

:func:`run_bounded` is the batch engine of :meth:`ada.llm.LLM.answer_all`. It knows nothing of LLMs:
unit ``i`` is ``call(i)``. Everything that is not the call itself — ``admit(i)`` before a unit is
sent (the budget reservation) and ``received(i, result)`` / ``failed(i, error)`` after — runs on the
*calling* thread, so bookkeeping needs no locks and happens in one thread. Units are admitted in
index order. After the first failure (or refused admission) no further unit is sent, but every unit
already in flight is waited for and its result handed to ``received`` before this returns — also
when the calling thread is interrupted (``KeyboardInterrupt``), so an answer that arrived is never
dropped. ``concurrency=1`` runs the calls inline, without threads.
"""

from __future__ import annotations

from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from typing import Callable, Generic, TypeVar

from ada.errors import ConfigError

R = TypeVar("R")


@dataclass(frozen=True, slots=True)
class RunOutcome(Generic[R]):
    """``results`` and ``errors`` by unit index; ``not_sent``: units never admitted (in order)."""

    results: dict[int, R]
    errors: dict[int, BaseException]
    not_sent: tuple[int, ...]
    max_in_flight: int

    @property
    def ok(self) -> bool:
        return not self.errors and not self.not_sent


def _noop(*_: object) -> None:
    return None


def run_bounded(
    n_units: int,
    call: Callable[[int], R],
    *,
    concurrency: int,
    admit: Callable[[int], None] = _noop,
    received: Callable[[int, R], None] = _noop,
    failed: Callable[[int, BaseException], None] = _noop,
) -> RunOutcome[R]:
    """Run ``call(0..n_units-1)`` with at most ``concurrency`` in flight (see the module docstring).

    ``admit(i)`` raising means unit ``i`` is not sent: its error is recorded and admission stops.
    Exceptions raised by ``received``/``failed`` themselves propagate (after in-flight units finish).
    """
    if concurrency < 1:
        raise ConfigError(f"concurrency must be >= 1, got {concurrency}")
    results: dict[int, R] = {}
    errors: dict[int, BaseException] = {}
    if n_units == 0:
        return RunOutcome(results, errors, (), 0)
    if concurrency == 1 or n_units == 1:
        return _run_inline(n_units, call, admit, received, failed, results, errors)

    next_unit = 0
    stop = False
    peak = 0
    in_flight: dict[Future[R], int] = {}

    def collect(done: set[Future[R]]) -> None:
        nonlocal stop
        for fut in sorted(done, key=lambda f: in_flight[f]):
            i = in_flight.pop(fut)
            err = fut.exception()
            if err is None:
                results[i] = fut.result()
                received(i, results[i])
            else:
                errors[i] = err
                stop = True
                failed(i, err)

    with ThreadPoolExecutor(max_workers=min(concurrency, n_units), thread_name_prefix="ada-llm") as pool:
        try:
            while True:
                while not stop and next_unit < n_units and len(in_flight) < concurrency:
                    i = next_unit
                    try:
                        admit(i)
                    except Exception as err:  # refused (e.g. BudgetExceeded): not sent
                        errors[i] = err
                        stop = True
                        failed(i, err)
                        break
                    next_unit += 1
                    in_flight[pool.submit(call, i)] = i
                    peak = max(peak, len(in_flight))
                if not in_flight:
                    break
                done, _ = wait(list(in_flight), return_when=FIRST_COMPLETED)
                collect(done)
        except BaseException:
            # interrupted (or a callback raised): finish what is in flight, keep what arrived, re-raise
            if in_flight:
                done, _ = wait(list(in_flight))
                try:
                    collect(done)
                except Exception:  # pragma: no cover - keep the original exception
                    pass
            raise
    sent = set(results) | set(errors)
    not_sent = tuple(i for i in range(n_units) if i not in sent)
    return RunOutcome(results, errors, not_sent, peak)


def _run_inline(n_units, call, admit, received, failed, results, errors) -> RunOutcome:
    for i in range(n_units):
        try:
            admit(i)
        except Exception as err:
            errors[i] = err
            failed(i, err)
            break
        try:
            r = call(i)
        except Exception as err:
            errors[i] = err
            failed(i, err)
            break
        results[i] = r
        received(i, r)
    sent = set(results) | set(errors)
    return RunOutcome(results, errors, tuple(i for i in range(n_units) if i not in sent), 1)
