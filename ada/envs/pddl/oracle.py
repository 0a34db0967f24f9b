"""The simulated model's ground truth for a PDDL world (``ada.envs.base.TaskOracle``).

The simulated model is a TEST DOUBLE: it answers from this oracle, corrupted at seeded error
rates (``ada.llm.simulated``), and its numbers are never an LLM's. Per task: the hidden goal, a plan
sketch — a plan for the hidden goal over the **ground-truth** library, found by the world's own
high-level planner (the run's, default lifted; the world's parameter semantics; the default work budget)
from the task's initial state — and per action name its ground-truth definition. A task the planner does not solve within
its budget gets an empty sketch (the model "answers" with no steps) rather than an error, so one
hard problem cannot stop a learning run; a warning names those tasks.

Planning every task with the ground truth can take minutes (a few seconds per task on the larger IPC
problems), so it reports progress (``on_progress(done, total)``) and, given a ``store`` (a run
directory's ``oracle-plans.json``), keeps each plan there as soon as it is found: a resumed or
interrupted run reads them back instead of planning again. Plans are keyed by a digest of what decides
them (the ground-truth domain, the task's problem, the parameter semantics, the budget and the planner),
so a stored plan is only ever reused for the same question. A user's world decides its parameter
semantics from these same plans (``ada.envs.pddl.learning.parameter_semantics``), through the same
store, so a run plans each of them once.
"""

from __future__ import annotations

import logging
import time
from functools import lru_cache
from pathlib import Path
from typing import Callable, Sequence

from ada.core.domain import Domain
from ada.core.env import Task
from ada.core.problem import PlanStep, Problem
from ada.envs.base import TaskOracle
from ada.io.files import read_json, write_json
from ada.llm.types import sha256_hex
from ada.pddl.parser import parse_plan
from ada.planning.budget import PlanningBudget

STORE_FORMAT = 1
_WRITE_EVERY = 2.0
"""Seconds between rewrites of the store while planning (I/O pacing only: no result depends on it)."""


def ground_truth_plans(world, tasks: Sequence[Task], *, budget: PlanningBudget | None = None,
                       distinct_parameters: bool = True, planner: str | None = None,
                       store: str | Path | None = None, on_progress: Callable[[int, int], None] | None = None,
                       ) -> dict[str, tuple[PlanStep, ...] | None]:
    """Task id -> a plan over the world's ground-truth library for the hidden goal (None: the
    planner found none within ``budget``). ``planner``: the world planner's name (None: lifted);
    ``store``: a JSON file of plans already found (read when it exists, rewritten as plans are found;
    module docstring); ``on_progress(done, total)`` after each task."""
    return stored_plans(world.domain, [(t.id, t.problem) for t in tasks], distinct=distinct_parameters,
                        budget=budget, planner=planner, store=store, on_progress=on_progress)


def stored_plans(domain: Domain, problems: Sequence[tuple[str, Problem]], *, distinct: bool,
                 budget: PlanningBudget | None = None, planner: str | None = None,
                 store: str | Path | None = None, on_progress: Callable[[int, int], None] | None = None,
                 ) -> dict[str, tuple[PlanStep, ...] | None]:
    """Id -> one plan for each ``(id, problem)`` over ``domain``'s own actions (None: none within
    ``budget``), each looked up in ``store`` first (module docstring) and kept there once found."""
    b = budget if budget is not None else PlanningBudget()
    name = planner or "lifted"
    stored = read_plan_store(store) if store is not None else {}
    header = sha256_hex("\0".join((domain.to_pddl(), repr(distinct), repr(b), name)))
    plans: dict[str, tuple[PlanStep, ...] | None] = {}
    unreproducible: list[str] = []
    dirty, last_write = False, time.monotonic()
    try:
        for n, (pid, problem) in enumerate(problems, 1):
            key = sha256_hex(header + "\0" + problem.to_pddl())
            if key in stored:
                plans[pid] = stored[key]
            else:
                try:
                    plans[pid] = stored[key] = _plan(domain, problem, distinct, b, name)
                    dirty = True
                except NotReproducible as e:  # never stored: a resume tries again
                    plans[pid] = None
                    unreproducible.append(f"{pid} ({e})")
            if store is not None and dirty and time.monotonic() - last_write >= _WRITE_EVERY:
                write_plan_store(store, stored)
                dirty, last_write = False, time.monotonic()
            if on_progress is not None:
                on_progress(n, len(problems))
    finally:  # an interrupted preparation keeps every plan it found
        if store is not None and dirty:
            write_plan_store(store, stored)
    if unreproducible:
        shown = "; ".join(unreproducible[:5]) + (f" and {len(unreproducible) - 5} more" if len(unreproducible) > 5 else "")
        logging.getLogger("ada").warning(
            "warning: no ground-truth plan for %d problem(s) because the planner (%s) stopped on its wall-clock "
            "safety net or an error, an outcome not decided by counted work (not stored; a resume tries again): %s",
            len(unreproducible), name, shown)
    return plans


class NotReproducible(Exception):
    """A ground-truth planner call that ended on the wall-clock safety net or an error
    (``PlanStatus.TIMEOUT`` / ``ERROR``): "no plan" for now, but never cached or stored."""


def read_plan_store(path: str | Path) -> dict[str, tuple[PlanStep, ...] | None]:
    """The plans of a store file (module docstring): digest -> plan, None for "no plan within the
    budget"; a missing file is empty. A damaged or foreign file is a ``FileFormatError`` naming it
    (the run's other files are untouched; delete it and the plans are found again)."""
    from ada.errors import FileFormatError, ParseError

    p = Path(path)
    if not p.exists():
        return {}
    data = read_json(p, "oracle plan store")
    try:
        if data.get("format") != STORE_FORMAT:
            raise ValueError(f"format {data.get('format')!r}, this ada reads format {STORE_FORMAT}")
        return {k: (None if v is None else tuple(_step(x) for x in v)) for k, v in data["plans"].items()}
    except (AttributeError, KeyError, TypeError, ValueError, ParseError) as e:
        raise FileFormatError(p, f"is not an oracle plan store ({e}); delete it and the simulated model's "
                                 f"plans are found again") from None


def _step(text: str) -> PlanStep:
    """One stored step (``PlanStep.to_pddl``), read by the plan parser: exactly one step per entry."""
    steps = parse_plan(text).steps if isinstance(text, str) else ()
    if len(steps) != 1:
        raise ValueError(f"plan step {text!r} is not of the form (action arg ...)")
    return steps[0]


def write_plan_store(path: str | Path, plans: dict[str, tuple[PlanStep, ...] | None]) -> None:
    """Write ``plans`` (digest -> plan or None) atomically, in a byte-stable form (sorted keys)."""
    write_json(path, {"format": STORE_FORMAT, "note": "ground-truth plans of the simulated model (a TEST DOUBLE); "
                                                      "ada.envs.pddl.oracle",
                      "plans": {k: None if v is None else [s.to_pddl() for s in v] for k, v in sorted(plans.items())}})


@lru_cache(maxsize=4096)
def _plan(domain: Domain, problem: Problem, distinct: bool, budget: PlanningBudget,
          planner: str) -> tuple[PlanStep, ...] | None:
    """One ground-truth plan (cached: the simulated model's oracle and the baselines' oracle plan the
    same tasks; the planner is deterministic, so a cached plan is the plan). A call that ended on the
    safety net or an error raises ``NotReproducible`` (an exception, so ``lru_cache`` keeps nothing)."""
    from ada.envs.pddl.world import make_world_planner
    from ada.planning.base import PlanStatus

    r = make_world_planner(planner, distinct, budget).plan(domain, problem, None)
    if r.status in (PlanStatus.TIMEOUT, PlanStatus.ERROR):
        raise NotReproducible(f"{r.status.value}: {r.message}" if r.message else r.status.value)
    return tuple(r.plan.steps) if r.solved and r.plan is not None else None


def pddl_oracle(world, tasks: Sequence[Task], *, planner: str | None = None, store: str | Path | None = None,
                on_progress: Callable[[int, int], None] | None = None) -> TaskOracle:
    """The ``TaskOracle`` of ``tasks`` in ``world`` (module docstring); ``planner``: the run's world
    planner (None: lifted), so the sketches are the plans the run's own planner finds."""
    plans = ground_truth_plans(world, tasks, distinct_parameters=world.distinct_parameters, planner=planner,
                               store=store, on_progress=on_progress)
    unsolved = [t for t, plan in plans.items() if plan is None]
    if unsolved:
        shown = ", ".join(unsolved[:10]) + (f" and {len(unsolved) - 10} more" if len(unsolved) > 10 else "")
        logging.getLogger("ada").warning(
            "warning: the simulated model (a test double) has no plan sketch for %d of %d task(s) of %s: the "
            "ground-truth actions found no plan with the run's planner (%s) within its limits (%s); it answers "
            "them with empty sketches", len(unsolved), len(plans), world.name, planner or "lifted", shown)
    return TaskOracle(
        goals={t.id: t.problem.goal.to_pddl() for t in tasks},
        plans={k: tuple((s.action, s.args) for s in v) if v is not None else () for k, v in plans.items()},
        operators={o.name: o.to_pddl(indent="") for o in world.ground_truth},
        vocabulary=world.vocabulary,
    )


__all__ = ["NotReproducible", "ground_truth_plans", "pddl_oracle", "read_plan_store", "stored_plans",
           "write_plan_store"]
