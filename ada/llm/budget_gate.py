"""The budget across concurrent calls: reserve before sending, settle on receipt, release on commit.

With several calls in flight, "spent so far" lags what will be spent. :class:`BudgetGate` keeps what
each call in flight may cost (the budget's pre-call estimate) as *held*; a new call is refused
(:class:`~ada.errors.BudgetExceeded`, nothing sent) if spent + held + its own estimate would pass a
limit. On receipt the estimate is replaced by the call's actual usage (still held: the accountant
records it only when the batch is committed in deterministic order); on commit the hold is
released. A refused call is never sent, so a run never spends more than a sequential run could,
but a concurrent run may stop a little *earlier* than a sequential one (estimates are held for calls
whose answers have not arrived yet) — where exactly it stops depends on timing.
"""

from __future__ import annotations

import itertools
import threading
from dataclasses import dataclass
from typing import Sequence

from ada.llm.accounting import Accountant, Budget
from ada.llm.types import ChatRequest, Usage


@dataclass(frozen=True, slots=True)
class Reservation:
    """What one backend call (samples ``ks`` of ``request``) holds of the budget."""

    id: int
    model: str
    tokens: int
    dollars: float


class BudgetGate:
    """Thread-safe holds against ``budget`` (``None`` = unlimited: reservations are free)."""

    def __init__(self, budget: Budget | None, accountant: Accountant):
        self.budget = budget
        self.accountant = accountant
        self._held: dict[int, Reservation] = {}
        self._ids = itertools.count()
        self._lock = threading.Lock()

    def held(self) -> tuple[int, float]:
        """(tokens, dollars) held by calls in flight or answered but not yet committed."""
        with self._lock:
            return sum(r.tokens for r in self._held.values()), sum(r.dollars for r in self._held.values())

    def reserve(self, request: ChatRequest, ks: Sequence[int]) -> Reservation:
        """Hold the estimate of samples ``ks`` of ``request``; raise ``BudgetExceeded`` (nothing held)
        if it does not fit."""
        with self._lock:
            tokens = sum(r.tokens for r in self._held.values())
            dollars = sum(r.dollars for r in self._held.values())
            if self.budget is not None:
                est = self.budget.check(request, self.accountant, k=ks[0], samples=len(ks),
                                        held_tokens=tokens, held_dollars=dollars)
                res = Reservation(next(self._ids), request.model, est.total_tokens, self.accountant.cost(request.model, est))
            else:
                res = Reservation(next(self._ids), request.model, 0, 0.0)
            self._held[res.id] = res
            return res

    def settle(self, reservation: Reservation, usages: Sequence[Usage]) -> None:
        """Replace the estimate by the call's actual usage (held until :meth:`release`)."""
        if self.budget is None:
            return
        total = sum(usages, Usage())
        with self._lock:
            if reservation.id in self._held:
                self._held[reservation.id] = Reservation(
                    reservation.id, reservation.model, total.total_tokens, self.accountant.cost(reservation.model, total)
                )

    def release(self, reservation: Reservation) -> None:
        """Drop the hold (the call failed, or its usage is now in the accountant)."""
        with self._lock:
            self._held.pop(reservation.id, None)
