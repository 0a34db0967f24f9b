"""The simulated model's ground truth for a PDDL world (``ada.envs.base.TaskOracle``).

The simulated model is a TEST DOUBLE: it answers from this oracle, corrupted at seeded error
rates (``ada.llm.simulated``), and its numbers are never an LLM's. Per task: the hidden goal, a plan
sketch — a plan for the hidden goal over the **ground-truth** library, found by the world's own
high-level planner (lifted, the world's parameter semantics, the default work budget) from the task's initial
state — and per action name its ground-truth definition. A task the planner does not solve within
its budget gets an empty sketch (the model "answers" with no steps) rather than an error, so one
hard problem cannot stop a learning run; a warning names those tasks.

Planning every task with the ground truth can take minutes (a few seconds per task on the larger IPC
problems), so it reports progress (``on_progress(done, total)``) and, given a ``store`` (a run
directory's ``oracle-plans.json``), keeps each plan there as soon as it is found: a resumed or
interrupted run reads them back instead of planning again. Plans are keyed by a digest of what decides
them (the ground-truth domain, the task's problem, the parameter semantics and the budget), so a
stored plan is only ever reused for the same question.
"""

from __future__ import annotations

import hashlib
import logging
import time
from functools import lru_cache
from pathlib import Path
from typing import Callable, Sequence

from ada.core.domain import Domain
from ada.core.env import Task
from ada.core.problem import PlanStep, Problem
from ada.envs.base import TaskOracle
from ada.io import read_json, write_json
from ada.planning.budget import PlanningBudget

STORE_FORMAT = 1
STORE_NAME = "oracle-plans.json"
"""The file a run directory keeps the oracle's ground-truth plans in."""
_WRITE_EVERY = 2.0
"""Seconds between rewrites of the store while planning (I/O pacing only: no result depends on it)."""


def ground_truth_plans(world, tasks: Sequence[Task], *, budget: PlanningBudget | None = None,
                       distinct_parameters: bool = True, store: str | Path | None = None,
                       on_progress: Callable[[int, int], None] | None = None,
                       ) -> dict[str, tuple[PlanStep, ...] | None]:
    """Task id -> a plan over the world's ground-truth library for the hidden goal (None: the
    planner found none within ``budget``). ``store``: a JSON file of plans already found (read when
    it exists, rewritten as plans are found; module docstring); ``on_progress(done, total)`` after
    each task."""
    b = budget if budget is not None else PlanningBudget()
    domain = Domain(world.vocabulary, world.ground_truth)
    stored = read_plan_store(store) if store is not None else {}
    header = _digest(domain.to_pddl(), repr(distinct_parameters), repr(b))
    plans: dict[str, tuple[PlanStep, ...] | None] = {}
    dirty, last_write = False, time.monotonic()
    try:
        for n, t in enumerate(tasks, 1):
            key = _digest(header, t.problem.to_pddl())
            if key in stored:
                plans[t.id] = stored[key]
            else:
                plans[t.id] = stored[key] = _plan(domain, t.problem, distinct_parameters, b)
                dirty = True
            if store is not None and dirty and time.monotonic() - last_write >= _WRITE_EVERY:
                write_plan_store(store, stored)
                dirty, last_write = False, time.monotonic()
            if on_progress is not None:
                on_progress(n, len(tasks))
    finally:  # an interrupted preparation keeps every plan it found
        if store is not None and dirty:
            write_plan_store(store, stored)
    return plans


def _digest(*parts: str) -> str:
    h = hashlib.sha256()
    for part in parts:
        h.update(part.encode("utf-8"))
        h.update(b"\0")
    return h.hexdigest()


def read_plan_store(path: str | Path) -> dict[str, tuple[PlanStep, ...] | None]:
    """The plans of a store file (module docstring): digest -> plan, None for "no plan within the
    budget"; a missing file is empty. A damaged or foreign file is a ``FileFormatError`` naming it
    (the run's other files are untouched; delete it and the plans are found again)."""
    from ada.errors import FileFormatError

    p = Path(path)
    if not p.exists():
        return {}
    data = read_json(p, "oracle plan store")
    try:
        if data.get("format") != STORE_FORMAT:
            raise ValueError(f"format {data.get('format')!r}, this ada reads format {STORE_FORMAT}")
        return {k: (None if v is None else tuple(_step(x) for x in v)) for k, v in data["plans"].items()}
    except (AttributeError, KeyError, TypeError, ValueError) as e:
        raise FileFormatError(p, f"is not an oracle plan store ({e}); delete it and the simulated model's "
                                 f"plans are found again") from None


def write_plan_store(path: str | Path, plans: dict[str, tuple[PlanStep, ...] | None]) -> None:
    """Write ``plans`` (digest -> plan or None) atomically, in a byte-stable form (sorted keys)."""
    write_json(path, {"format": STORE_FORMAT, "note": "ground-truth plans of the simulated model (a TEST DOUBLE); "
                                                      "ada.envs.pddl.oracle",
                      "plans": {k: None if v is None else [s.to_pddl() for s in v] for k, v in sorted(plans.items())}})


def _step(text: str) -> PlanStep:
    """``(name a b)`` -> its ``PlanStep`` (the store's form of a step: ``PlanStep.to_pddl``)."""
    if not (isinstance(text, str) and text.startswith("(") and text.endswith(")")) or not text[1:-1].split():
        raise ValueError(f"plan step {text!r} is not of the form (action arg ...)")
    name, *args = text[1:-1].split()
    return PlanStep(name, tuple(args))


def plan_with_ground_truth(domain: Domain, problem: Problem, *, distinct: bool,
                           budget: PlanningBudget | None = None) -> tuple[PlanStep, ...] | None:
    """One plan for ``problem`` over ``domain``'s own actions (None: none within ``budget``, default
    ``PlanningBudget()``); the same cache as the oracle's."""
    return _plan(domain, problem, distinct, budget if budget is not None else PlanningBudget())


@lru_cache(maxsize=4096)
def _plan(domain: Domain, problem: Problem, distinct: bool, budget: PlanningBudget) -> tuple[PlanStep, ...] | None:
    """One ground-truth plan (cached: the simulated model's oracle and the baselines' oracle plan the
    same tasks; the planner is deterministic, so a cached plan is the plan)."""
    from ada.envs.pddl.world import make_world_planner

    r = make_world_planner("lifted", distinct, budget).plan(domain, problem, None)
    return tuple(r.plan.steps) if r.solved and r.plan is not None else None


def pddl_oracle(world, tasks: Sequence[Task], *, store: str | Path | None = None,
                on_progress: Callable[[int, int], None] | None = None) -> TaskOracle:
    """The ``TaskOracle`` of ``tasks`` in ``world`` (module docstring)."""
    plans = ground_truth_plans(world, tasks, distinct_parameters=world.distinct_parameters, store=store,
                               on_progress=on_progress)
    unsolved = [t for t, plan in plans.items() if plan is None]
    if unsolved:
        shown = ", ".join(unsolved[:10]) + (f" and {len(unsolved) - 10} more" if len(unsolved) > 10 else "")
        logging.getLogger("ada").warning(
            "warning: the simulated model (a test double) has no plan sketch for %d of %d task(s) of %s: the "
            "ground-truth actions found no plan within the default work budget (%s); it answers them with "
            "empty sketches", len(unsolved), len(plans), world.name, shown)
    return TaskOracle(
        goals={t.id: t.problem.goal.to_pddl() for t in tasks},
        plans={k: tuple((s.action, s.args) for s in v) if v is not None else () for k, v in plans.items()},
        operators={o.name: o.to_pddl(indent="") for o in world.ground_truth},
        vocabulary=world.vocabulary,
    )


__all__ = ["STORE_NAME", "ground_truth_plans", "pddl_oracle", "plan_with_ground_truth", "read_plan_store",
           "write_plan_store"]
