"""``LiftedPlanner``: normalise, prune, ground by components, greedy search with h_FF."""

from __future__ import annotations

import time
from dataclasses import dataclass

from ada.core.domain import Domain
from ada.core.problem import Plan, PlanStep, Problem
from ada.errors import AdaError
from ada.planning.base import PlanResult, PlanStatus
from ada.planning.lifted.grounding import Deadline, GroundingTooLarge, GroundTask, ground
from ada.planning.lifted.heuristic import INF, FFHeuristic
from ada.planning.lifted.normalize import normalize
from ada.planning.lifted.pigeonhole import prune_never_applicable
from ada.planning.lifted.relevance import relevant_operators
from ada.planning.lifted.search import greedy_search
from ada.planning.lifted.symmetry import Canonicalizer, interchangeable_classes
from ada.planning.lifted.successors import Action, SuccessorGenerator


@dataclass(frozen=True, slots=True)
class LiftedPlanner:
    """A sound and complete planner for STRIPS with negative preconditions and quantified goals.

    Pure Python; no grounding of full operators (see docs/planner.md).
    """

    symmetry: bool = True  # prune states symmetric to seen ones (interchangeable objects)
    dual_heuristic: bool = True  # alternate two consumption-aware h_FF variants (else one)

    @property
    def name(self) -> str:
        """``lifted-gbfs``, with a suffix per non-default setting (for caches and reports)."""
        return "lifted-gbfs" + ("" if self.symmetry else "-nosym") + ("" if self.dual_heuristic else "-single")

    def plan(self, domain: Domain, problem: Problem, timeout: float = 60.0) -> PlanResult:
        start = time.perf_counter()
        deadline = start + timeout
        timings: list[tuple[str, float]] = []
        t = start

        def lap(phase: str) -> None:
            nonlocal t
            now = time.perf_counter()
            timings.append((phase, now - t))
            t = now

        def result(status: PlanStatus, plan: Plan | None = None, message: str = "",
                   expanded: int | None = None) -> PlanResult:
            return PlanResult(status, self.name, plan, message, tuple(timings), expanded)

        try:
            task = prune_never_applicable(normalize(domain, problem))
            ops = relevant_operators(task)
            lap("prune")
            if not any(o.is_goal for o in ops):
                return result(PlanStatus.UNSOLVABLE, message="goal is unsatisfiable")
            gtask = ground(task, ops, deadline)
            lap("ground")
            if gtask.goal_id < 0 or not any(g.schema.op.is_goal for g in gtask.operators):
                return result(PlanStatus.UNSOLVABLE, message="goal is relaxed-unreachable", expanded=0)
            heuristic = FFHeuristic(gtask, self.dual_heuristic)
            successors = SuccessorGenerator(gtask)
            lap("heuristic")
            h0, _ = heuristic.evaluate(gtask.init_mask)
            if h0 == INF:
                lap("search")
                return result(PlanStatus.UNSOLVABLE, message="goal is relaxed-unreachable", expanded=0)
            canonical = None
            if self.symmetry:
                classes = interchangeable_classes(task, ops)
                if classes:
                    canonical = Canonicalizer(gtask, classes)
            outcome = greedy_search(gtask.init_mask, gtask.goal_id, successors, heuristic, deadline,
                                    canonical)
            lap("search")
        except Deadline:
            lap("search")
            return result(PlanStatus.TIMEOUT, message=f"no plan within {timeout:g} s")
        except GroundingTooLarge as e:
            lap("ground")
            return result(PlanStatus.ERROR, message=f"grounding too large: {e}")
        except AdaError as e:
            lap("prune")
            return result(PlanStatus.ERROR, message=f"{type(e).__name__}: {e}")
        if outcome.actions is None:
            return result(PlanStatus.UNSOLVABLE, message="search space exhausted", expanded=outcome.expanded)
        plan = to_plan(gtask, outcome.actions)
        return result(PlanStatus.SOLVED, plan,
                      message=f"evaluated {outcome.evaluated}, generated {outcome.generated}",
                      expanded=outcome.expanded)


def to_plan(task: GroundTask, actions: tuple[Action, ...]) -> Plan:
    steps = []
    for oi, value, _, _ in actions:
        s = task.operators[oi].schema
        if s.op.is_goal:
            continue
        args = tuple(value[a] if isinstance(a, int) else a for a in s.plan_args)
        steps.append(PlanStep(s.op.source, args))
    return Plan(tuple(steps))
