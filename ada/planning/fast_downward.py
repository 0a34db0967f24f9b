"""Fast Downward as a high-level planner: the one adapter around the planner process.

Runs the Fast Downward driver shipped by ``up-fast-downward`` on canonical PDDL written by ada
(see ``fd_pddl``), so the planner's input — and hence its plan — does not depend on Python's hash
seed. Time and memory are limited; the outcome is a typed ``PlanResult``, never an exception for
unsolvable, timed-out or out-of-memory problems.
"""

from __future__ import annotations

import importlib.resources
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from ada.core.domain import Domain
from ada.core.problem import Plan, PlanStep, Problem
from ada.errors import PlannerError
from ada.planning.base import PlanResult, PlanStatus
from ada.planning.budget import DEFAULT_SAFETY_SECONDS
from ada.planning.fd_pddl import fd_domain_and_problem

# https://www.fast-downward.org/ExitCodes
_UNSOLVABLE = {10, 11, 12}
_TIMEOUT = {21, 23}
_MEMOUT = {20, 22, 24}


def fast_downward_driver() -> Path:
    try:
        res = importlib.resources.files("up_fast_downward").joinpath("downward/fast-downward.py")
    except ModuleNotFoundError as e:  # pragma: no cover - dependency is required
        raise PlannerError("up-fast-downward is not installed") from e
    path = Path(str(res))
    if not path.exists():
        raise PlannerError(f"Fast Downward driver not found at {path}")
    return path


@dataclass(frozen=True, slots=True)
class FastDownwardPlanner:
    """Fast Downward with a search alias (default ``lama-first``) and a memory limit.

    Fast Downward offers no deterministic search limit (its search engines take a cost ``bound`` and
    ``max_time`` only), so the ``timeout`` of :meth:`plan` is its only limit: a wall-clock *safety
    net* whose hit is reported as non-reproducible (``PlanStatus.TIMEOUT``), never as unsolved.
    """

    alias: str = "lama-first"
    memory_limit_mb: int = 4096

    @property
    def name(self) -> str:
        return f"fast-downward:{self.alias}"

    def plan(self, domain: Domain, problem: Problem, timeout: float | None = None) -> PlanResult:
        timeout = DEFAULT_SAFETY_SECONDS if timeout is None else timeout
        t0 = time.perf_counter()
        domain_text, problem_text = fd_domain_and_problem(domain, problem)
        t_write = time.perf_counter() - t0
        with tempfile.TemporaryDirectory(prefix="ada-fd-") as tmp:
            d, p, plan_file = Path(tmp, "domain.pddl"), Path(tmp, "problem.pddl"), Path(tmp, "plan")
            d.write_text(domain_text)
            p.write_text(problem_text)
            cmd = [
                sys.executable, str(fast_downward_driver()),
                "--plan-file", str(plan_file),
                "--overall-time-limit", f"{max(1, int(timeout + 0.999))}s",
                "--overall-memory-limit", f"{self.memory_limit_mb}M",
                "--alias", self.alias, str(d), str(p),
            ]
            t1 = time.perf_counter()
            try:
                proc = subprocess.Popen(
                    cmd, cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                    text=True, start_new_session=True,
                )
                out, _ = proc.communicate(timeout=timeout + 5.0)
                code = proc.returncode
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.communicate()
                return PlanResult(PlanStatus.TIMEOUT, self.name,
                                  message=f"safety net: killed after {timeout:.1f} s (non-reproducible)",
                                  timings=(("write", t_write), ("fd", time.perf_counter() - t1)))
            except OSError as e:
                raise PlannerError(f"could not start Fast Downward: {e}") from e
            t_fd = time.perf_counter() - t1
            timings = (("write", t_write), ("translate", _phase_time(out, "translate")),
                       ("search", _phase_time(out, "search")), ("fd", t_fd))
            if code in (0, 1, 2, 3) and plan_file.exists():
                from ada.io.files import read_text

                plan = _read_plan(read_text(plan_file, "Fast Downward plan"), domain, problem)
                return PlanResult(PlanStatus.SOLVED, self.name, plan, timings=timings,
                                  expanded=_expanded(out))
            if code in _UNSOLVABLE:
                return PlanResult(PlanStatus.UNSOLVABLE, self.name, message="search space exhausted", timings=timings)
            if code in _TIMEOUT:
                return PlanResult(PlanStatus.TIMEOUT, self.name, timings=timings,
                                  message=f"safety net: time limit of {timeout:g} s reached (non-reproducible)")
            if code in _MEMOUT:
                return PlanResult(PlanStatus.ERROR, self.name, message=f"out of memory (limit {self.memory_limit_mb} MB)", timings=timings)
            tail = "\n".join(out.strip().splitlines()[-8:])
            return PlanResult(PlanStatus.ERROR, self.name, message=f"exit code {code}: {tail}", timings=timings)


_TRANSLATE_RE = re.compile(r"^Done! \[([0-9.]+)s CPU, ([0-9.]+)s wall-clock\]", re.M)
_SEARCH_RE = re.compile(r"\] Search time: ([0-9.]+)s", re.M)
_EXPANDED_RE = re.compile(r"\] Expanded (\d+) state\(s\)", re.M)


def _phase_time(out: str, phase: str) -> float:
    """The translator's wall-clock or the search time that Fast Downward reports (0.0 if absent)."""
    m = (_TRANSLATE_RE if phase == "translate" else _SEARCH_RE).search(out)
    if not m:
        return 0.0
    return float(m.group(2) if phase == "translate" else m.group(1))


def _expanded(out: str) -> int | None:
    m = _EXPANDED_RE.search(out)
    return int(m.group(1)) if m else None


def _read_plan(text: str, domain: Domain, problem: Problem) -> Plan:
    """Map Fast Downward's lower-cased plan back to the model's names."""
    names = {c.name.lower(): c.name for c in domain.vocabulary.constants}
    names.update({o.name.lower(): o.name for o in problem.objects})
    actions = {o.name.lower(): o.name for o in domain.library}
    steps = []
    for line in text.splitlines():
        line = line.strip()
        if not line.startswith("(") or line.startswith(";"):
            continue
        parts = line.strip("()").split()
        if not parts:
            continue
        steps.append(PlanStep(actions.get(parts[0], parts[0]), tuple(names.get(a, a) for a in parts[1:])))
    return Plan(tuple(steps))
