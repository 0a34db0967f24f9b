"""Content-addressed cache of planner results: sha256(planner, domain, problem) -> PlanResult.

Only definitive outcomes (solved, unsolvable, work budget exhausted) are cached; a safety-net
timeout or an error is asked again. The key is computed from the planner's name — which holds its
result-deciding settings, work budgets included —, the version of the planning code
(:func:`planning_code_version`) and the canonical PDDL text, so equal models and settings hit the
same entry in any process, a result found with one budget is never reused for another, and a
directory shared across code versions never returns an older planner's plan (a grounding or
search change can move ties, hence which valid plan is returned, without renaming the planner).
On disk, one JSON file per entry under a directory (safe to share between runs).
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path

from ada.core.domain import Domain
from ada.core.problem import Plan, PlanStep, Problem
from ada.errors import FileFormatError
from ada.io.files import read_text
from ada.planning.base import Planner, PlanResult, PlanStatus
from ada.io.sources import PACKAGE_ROOT, sources_digest

_CACHEABLE = (PlanStatus.SOLVED, PlanStatus.UNSOLVABLE, PlanStatus.LIMIT)


_CODE = PACKAGE_ROOT
_PLANNING_SOURCES = ("core", "planning")
"""The packages (under ``ada/``) whose code decides a planner's result: the task model and its
PDDL text, and the planners."""


@lru_cache(maxsize=1)
def planning_code_version() -> str:
    """sha256 (16 hex digits) of the sorted paths and bytes of ``ada/core/**/*.py`` and
    ``ada/planning/**/*.py``: any edit that may change which plan a planner returns changes it."""
    return sources_digest((p for sub in _PLANNING_SOURCES for p in (_CODE / sub).rglob("*.py")), _CODE)[:16]


def plan_key(planner_name: str, domain: Domain, problem: Problem) -> str:
    h = hashlib.sha256()
    for part in (planner_name, planning_code_version(), domain.to_pddl(), problem.to_pddl()):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()


def result_to_json(r: PlanResult) -> dict:
    return {
        "status": r.status.value,
        "planner": r.planner,
        "plan": None if r.plan is None else [[s.action, *s.args] for s in r.plan.steps],
        "message": r.message,
        "timings": [[p, t] for p, t in r.timings],
        "expanded": r.expanded,
        "evaluated": r.evaluated,
        "generated": r.generated,
        "grounding": r.grounding,
    }


def result_from_json(d: dict) -> PlanResult:
    plan = None if d["plan"] is None else Plan(tuple(PlanStep(s[0], tuple(s[1:])) for s in d["plan"]))
    return PlanResult(
        PlanStatus(d["status"]), d["planner"], plan, d.get("message", ""),
        tuple((p, float(t)) for p, t in d.get("timings", ())), d.get("expanded"),
        evaluated=d.get("evaluated"), generated=d.get("generated"), grounding=d.get("grounding"),
    )


@dataclass
class PlanCache:
    """In-memory cache, optionally backed by a directory of JSON files."""

    directory: Path | None = None
    _memory: dict[str, PlanResult] = field(default_factory=dict)
    hits: int = 0
    misses: int = 0

    def get(self, key: str) -> PlanResult | None:
        r = self._memory.get(key)
        if r is None and self.directory is not None:
            f = self.directory / key[:2] / f"{key}.json"
            if f.exists():
                try:
                    r = result_from_json(json.loads(read_text(f, "cached plan")))
                except (ValueError, KeyError, FileFormatError):
                    r = None  # a torn write: treat as a miss
                else:
                    self._memory[key] = r
        if r is None:
            self.misses += 1
            return None
        self.hits += 1
        return replace(r, cached=True)

    def put(self, key: str, result: PlanResult) -> None:
        if result.status not in _CACHEABLE:
            return
        result = replace(result, cached=False)
        self._memory[key] = result
        if self.directory is not None:
            f = self.directory / key[:2] / f"{key}.json"
            f.parent.mkdir(parents=True, exist_ok=True)
            tmp = f.with_suffix(f".tmp{os.getpid()}")
            tmp.write_text(json.dumps(result_to_json(result), sort_keys=True))
            tmp.replace(f)


@dataclass
class CachedPlanner:
    """A planner wrapped with a ``PlanCache``."""

    inner: Planner
    cache: PlanCache = field(default_factory=PlanCache)

    @property
    def name(self) -> str:
        return self.inner.name

    def plan(self, domain: Domain, problem: Problem, timeout: float | None = None) -> PlanResult:
        key = plan_key(self.inner.name, domain, problem)
        hit = self.cache.get(key)
        if hit is not None:
            return hit
        result = self.inner.plan(domain, problem, timeout)
        self.cache.put(key, result)
        return result
