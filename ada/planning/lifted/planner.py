"""``LiftedPlanner``: normalise, prune, ground by components, greedy search with h_FF."""

from __future__ import annotations

import gc
import time
from dataclasses import dataclass

from ada.core.domain import Domain
from ada.core.problem import Plan, PlanStep, Problem
from ada.errors import AdaError
from ada.planning.base import PlanResult, PlanStatus
from ada.planning.budget import PlanningBudget, SafetyNetReached, WorkLimitReached, WorkMeter
from ada.planning.lifted.complement import compile_negative_preconditions
from ada.planning.lifted.grounding import GroundingTooLarge, GroundTask, ground
from ada.planning.lifted.heuristic import INF, FFHeuristic
from ada.planning.lifted.normalize import normalize
from ada.planning.lifted.pigeonhole import prune_never_applicable
from ada.planning.lifted.projection import refute
from ada.planning.lifted.relevance import relevant_operators
from ada.planning.lifted.static_goal import statically_false
from ada.planning.lifted.search import FIRST_SLICE, SearchOutcome, greedy_search
from ada.planning.lifted.symmetry import Canonicalizer, interchangeable_classes
from ada.planning.lifted.successors import Action, SuccessorGenerator


@dataclass(frozen=True, slots=True)
class LiftedPlanner:
    """A sound and complete planner for STRIPS with negative preconditions and quantified goals.

    Python, with the heuristic's cost propagation compiled (``propagation.py``); no grounding of
    full operators (see docs/planner.md). Its outcome is decided by
    work: ``budget`` limits the states the search evaluates and the grounding steps; the
    ``timeout`` of :meth:`plan` is only the wall-clock safety net (``ada.planning.budget``).
    """

    symmetry: bool = True  # prune states symmetric to seen ones (interchangeable objects)
    dual_heuristic: bool = True  # alternate h_FF, h_1 and consumption counting h_cc (else h_FF alone)
    budget: PlanningBudget = PlanningBudget()
    portfolio: tuple[int, ...] | None = None
    """Relaxed-plan levels to alternate instead (``heuristic.FFHeuristic``: 0 h_FF, 1 h_1, 2 h_cc),
    for experiments (``benchmarks/heuristic_portfolios.py``); None: ``heuristic.PORTFOLIO``."""
    first_slice: int = FIRST_SLICE
    """Evaluations the FIFO search runs alone before the LIFO search joins it (``search.py``); 0: the
    FIFO search alone."""
    prove: bool = True
    """After the first slice without an answer, try to prove the goal unreachable by projections onto
    single objects (``projection.py``: sound, work-bounded); a proof ends the call as unsolvable."""

    @property
    def name(self) -> str:
        """``lifted-gbfs-h012-fl128[e..,g..]``: the relaxed plans the search alternates (``-h012``: h_FF,
        h_1 and consumption counting h_cc; ``-single``: h_FF alone), the tie-breaking (``-fl128``: FIFO
        alone for 128 evaluations, then interleaved with LIFO; ``-fifo``: FIFO alone), ``-nosym``
        without symmetry reduction, and the work budget — so plan caches key on everything that
        decides a result."""
        from ada.planning.lifted.heuristic import PORTFOLIO

        if not self.dual_heuristic and self.portfolio is None:
            kind = "-single"
        else:
            kind = "-h" + "".join(str(level) for level in (self.portfolio or PORTFOLIO))
        ties = f"-fl{self.first_slice}" if self.first_slice > 0 else "-fifo"
        proof = "" if self.prove else "-noproof"
        return ("lifted-gbfs" + ("" if self.symmetry else "-nosym") + kind + ties + proof
                + f"[{self.budget.key}]")

    def plan(self, domain: Domain, problem: Problem, timeout: float | None = None) -> PlanResult:
        # The search allocates millions of short-lived tuples and no reference cycles: the cyclic
        # garbage collector's passes cost 10-15 % of a call and free nothing, so it pauses for the call.
        paused = gc.isenabled()
        gc.disable()
        try:
            return self._plan(domain, problem, timeout)
        finally:
            if paused:
                gc.enable()

    def _plan(self, domain: Domain, problem: Problem, timeout: float | None) -> PlanResult:
        start = time.perf_counter()
        net = self.budget.safety_seconds if timeout is None else timeout
        deadline = start + net
        meter = WorkMeter("grounding", self.budget.max_grounding, deadline)
        timings: list[tuple[str, float]] = []
        t = start

        def lap(phase: str) -> None:
            nonlocal t
            now = time.perf_counter()
            timings.append((phase, now - t))
            t = now

        searched: list = []
        proof: list = []  # the unsolvability proof's (refutation, work), when one was tried

        def result(status: PlanStatus, plan: Plan | None = None, message: str = "") -> PlanResult:
            o = searched[0] if searched else None
            return PlanResult(status, self.name, plan, message, tuple(timings),
                              expanded=o.expanded if o else 0, evaluated=o.evaluated if o else 0,
                              generated=o.generated if o else 0,
                              grounding=meter.used + (proof[0][1] if proof else 0))

        try:
            if statically_false(domain, problem):
                lap("prune")
                return result(PlanStatus.UNSOLVABLE,
                              message="goal is unsatisfiable: its static part is false initially")
            task = compile_negative_preconditions(prune_never_applicable(normalize(domain, problem)))
            ops = relevant_operators(task)
            lap("prune")
            if not any(o.is_goal for o in ops):
                return result(PlanStatus.UNSOLVABLE, message="goal is unsatisfiable")
            gtask = ground(task, ops, meter)
            lap("ground")
            if gtask.goal_id < 0 or not any(g.schema.op.is_goal for g in gtask.operators):
                return result(PlanStatus.UNSOLVABLE, message="goal is relaxed-unreachable")
            heuristic = FFHeuristic(gtask, self.dual_heuristic, self.portfolio)
            successors = SuccessorGenerator(gtask)
            lap("heuristic")
            h0, _ = heuristic.evaluate(gtask.init_mask)
            if h0 == INF:
                lap("search")
                return result(PlanStatus.UNSOLVABLE, message="goal is relaxed-unreachable")
            canonical = None
            if self.symmetry:
                classes = interchangeable_classes(task, ops)
                if classes:
                    canonical = Canonicalizer(gtask, classes)
            def prove() -> bool:
                proof.append(refute(task, ops, reachable=frozenset(gtask.atoms) | frozenset(gtask.static_true)))
                return proof[0][0] is not None

            outcome = greedy_search(gtask.init_mask, gtask.goal_id, successors, heuristic, deadline,
                                    canonical, max_evaluations=self.budget.max_evaluations,
                                    first_slice=self.first_slice, proof=prove if self.prove else None)
            searched.append(outcome)
            lap("search")
        except SafetyNetReached as e:
            if isinstance(e.progress, SearchOutcome):  # the search's counts when the net stopped it
                searched.append(e.progress)
            lap("search")
            return result(PlanStatus.TIMEOUT, message=f"safety net: no answer within {net:g} s (non-reproducible)")
        except WorkLimitReached as e:
            lap("ground")
            return result(PlanStatus.LIMIT, message=str(e))
        except GroundingTooLarge as e:
            lap("ground")
            return result(PlanStatus.ERROR, message=f"grounding too large: {e}")
        except AdaError as e:
            lap("prune")
            return result(PlanStatus.ERROR, message=f"{type(e).__name__}: {e}")
        if outcome.limited:
            return result(PlanStatus.LIMIT,
                          message=f"search budget of {self.budget.max_evaluations:,} evaluations exhausted")
        if outcome.proved:
            return result(PlanStatus.UNSOLVABLE, message=proof[0][0].message())
        if outcome.actions is None:
            return result(PlanStatus.UNSOLVABLE, message="search space exhausted")
        plan = to_plan(gtask, outcome.actions)
        return result(PlanStatus.SOLVED, plan,
                      message=f"evaluated {outcome.evaluated}, generated {outcome.generated}")


def to_plan(task: GroundTask, actions: tuple[Action, ...]) -> Plan:
    steps = []
    for oi, value, _, _ in actions:
        s = task.operators[oi].schema
        if s.op.is_goal:
            continue
        args = tuple(value[a] if isinstance(a, int) else a for a in s.plan_args)
        steps.append(PlanStep(s.op.source, args))
    return Plan(tuple(steps))
