"""The Code Policy sandbox, parent side: run generated code in a separate, limited process.

Three layers, each enough to stop the usual failures on its own:

1. **static check** (``ada.baselines.code_check``): forbidden imports (``os``, ``signal``,
   ``subprocess``, ...), calls (``open``, ``eval``, ``__import__``, ...), dunder / private / frame
   attributes, attribute chains inside ``.format`` strings, module names outside an allow-list,
   classes — the program is rejected before any process starts;
2. **restricted execution** in the child (``ada.baselines.sandbox_child``): allow-listed builtins,
   an import hook returning proxy modules of ``math``, ``itertools``, ``functools``,
   ``collections``, ``heapq`` with allow-listed names only;
3. **operating-system limits** in the child: its own session and process group, address space
   (``RLIMIT_AS``), no new file descriptors (``RLIMIT_NOFILE=0``: no file, socket or pipe can be
   opened), no file writes (``RLIMIT_FSIZE=0``), no core dumps, no new processes; as root the child
   becomes ``nobody``; on Linux x86_64 a seccomp filter refuses signals to / tracing of other
   processes.

**Results are decided by counted work, never by the clock.** The limits that can end a program —
the step budget (``max_steps``: lines the program executes and calls it makes, counted by a trace
function), ``max_call_depth``, ``max_actions``, the address space, the report size — depend only
on the program and its inputs. CPU seconds (``RLIMIT_CPU``) and wall seconds (enforced by the
runner) remain as generous **safety nets**: a program that reaches one gets status ``cpu-timeout``
/ ``wall-timeout``, and :attr:`SandboxResult.reproducible` is False — its outcome depends on the
machine, so callers record it as ``ada.core.work.NON_REPRODUCIBLE``, not as a failure.

Design choice: **the child owns a copy of the simulator** (rebuilt from a picklable
``WorldSpec``) and returns the trace of primitive actions it executed; the caller replays that trace
in the real simulator (``ada.baselines.code_policy``), so a child that lied would gain nothing. The
report comes back as JSON bytes (bounded size), never as a pickle.

:func:`run_program` never raises for anything the program does: every outcome is a
:class:`SandboxResult` whose ``status`` is ``ok`` or a failure kind:

==========================  ====================================================================
``forbidden-import``        static check, or an import outside the allow-list at run time
``forbidden-call``          static check (``open``, ``eval``, ...), or such a name at run time
``forbidden-name``          static check: ``__builtins__``, ``__class__``, ...
``forbidden-attribute``     static check: ``x._private``, ``gen.gi_frame``, ``'{0.x}'.format``, ...
``forbidden-construct``     static check: ``class``, ``async``, decorators
``shadows-api``             static check: a skill or variable rebinds an API function
``syntax-error``            the program does not compile
``step-limit``              the step budget (``max_steps``) was exhausted
``memory``                  ``MemoryError`` under the address-space limit (or killed by it)
``action-limit``            more primitive actions than ``max_actions``
``action-failed``           an API action the simulator rejected (``ActionError``) was not caught
``recursion``               more than ``max_call_depth`` nested program calls (or ``RecursionError``)
``exception``               any other exception (type, message and traceback excerpt recorded)
``crashed``                 the child (or the runner) died without a report (signal or exit code)
``bad-report``              the report was too large or not JSON
``cpu-timeout``             safety net: the CPU-time limit was reached (not reproducible)
``wall-timeout``            safety net: the wall-clock limit was reached (not reproducible)
==========================  ====================================================================
"""

from __future__ import annotations

import atexit
import json
import os
import pickle
import select
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

from pydantic import Field

from ada.baselines.code_api import WorldSpec
from ada.baselines.code_check import Violation, check_program
from ada.baselines.sandbox_child import MAX_DEPTH
from ada.core.problem import PlanStep
from ada.core.work import NON_REPRODUCIBLE
from ada.core.settings import Settings
from ada.prompts.baseline_code import SkillSource

STATIC_KINDS = ("forbidden-import", "forbidden-call", "forbidden-name", "forbidden-attribute",
                "forbidden-construct", "shadows-api", "syntax-error")
SAFETY_NET_STATUSES = ("cpu-timeout", "wall-timeout")
"""Statuses of a program stopped by a clock: their outcome depends on the machine (non-reproducible)."""


class SandboxLimits(Settings):
    """Per-program limits (all part of ``BaselineConfig``, hence of a run's identity).

    Deterministic limits (same program and inputs -> same outcome on any machine, idle or loaded):
    ``max_steps``, ``max_call_depth``, ``memory_mb``, ``max_actions``, ``max_output_chars``,
    ``max_report_bytes``. Safety nets (never reached by a program that respects the others on an
    idle machine; a hit is reported as non-reproducible): ``cpu_seconds`` (rounded up to whole
    seconds, ``RLIMIT_CPU``), ``wall_seconds``."""

    cpu_seconds: float = Field(60.0, gt=0)
    """Safety net: CPU seconds of the child (a program stopped by the step budget at the default uses
    0.15-10 s; the net is there for work the budget does not see, e.g. one huge C-level loop)."""
    memory_mb: int = Field(256, ge=1)
    """Address space the program may add to the child's size when it starts (``RLIMIT_AS``); a
    limit on the allocation pattern, so deterministic for a fixed program."""
    wall_seconds: float = Field(180.0, gt=0)
    """Safety net: wall-clock seconds from fork to report (the runner kills the child's group)."""
    max_actions: int = Field(1000, ge=1)
    max_output_chars: int = Field(2000, ge=0)
    max_report_bytes: int = Field(2_000_000, ge=1)
    max_open_files: int = Field(0, ge=0)
    """``RLIMIT_NOFILE`` in the child. 0: no new descriptor at all (the result pipe is already open)."""
    drop_privileges: bool = True
    """When the runner runs as root, the child switches to user/group ``nobody`` before the program."""
    max_steps: int = Field(200_000, ge=1)
    """The step budget: lines executed in the program's own code plus calls it makes (into its own
    functions, the skill wrappers, the API, ``print``); the program is stopped (``step-limit``) when
    it is exhausted. Default: the simulated model's successful programs need at most 265 steps on
    Mining, Crafting-exists, Compositional and ALFRED (docs/baselines.md), so 200 000 leaves a margin
    of 750x for real programs' loops, while a runaway program costs at most ~10 CPU seconds even
    when every step is an expensive API query (measured: 0.7-50 µs per step)."""
    max_call_depth: int = Field(200, ge=1, le=MAX_DEPTH)
    """More nested calls of the program's own functions stop it (``recursion``), before the
    interpreter's own recursion limit (which the skill wrappers halve) can be reached; at most
    ``MAX_DEPTH`` (256: the counter must stay a cached small int, see ``sandbox_child.step_tracer``)."""
    block_signals: bool = True
    """Install the child's seccomp filter (Linux x86_64): no signal, trace or re-limit of another process."""

    def as_dict(self) -> dict[str, Any]:
        return self.model_dump()


@dataclass(frozen=True, slots=True)
class SkillRun:
    """How often a skill was called in one program run, returned normally, raised."""

    name: str
    calls: int
    returns: int
    raises: int

    @property
    def ran(self) -> bool:
        return self.calls > 0 and self.raises == 0


@dataclass(frozen=True, slots=True)
class SandboxResult:
    status: str
    message: str = ""
    traceback: str = ""
    line: int = 0
    actions: tuple[PlanStep, ...] = ()
    skill_runs: tuple[SkillRun, ...] = ()
    output: str = ""
    rejected_actions: tuple[str, ...] = ()
    violations: tuple[Violation, ...] = ()
    exit_code: int | None = None
    steps: int = 0
    """Steps the program used (deterministic; 0 when no process ran or none reported)."""
    wall_s: float = field(default=0.0, compare=False)
    cpu_s: float = field(default=0.0, compare=False)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def reproducible(self) -> bool:
        """False when a safety net (CPU or wall clock) ended the program: the outcome depends on the machine."""
        return self.status not in SAFETY_NET_STATUSES

    def skill(self, name: str) -> SkillRun | None:
        for s in self.skill_runs:
            if s.name == name:
                return s
        return None

    def describe(self) -> str:
        if self.ok:
            return f"ok: {len(self.actions)} actions, {self.steps} steps"
        text = f"{self.status}: {self.message}".strip()
        if not self.reproducible:
            text = f"{NON_REPRODUCIBLE}: {text}"
        if self.traceback:
            text += "\n" + self.traceback.strip()
        return text


# ----------------------------------------------------------------------------- the runner process


def child_environment() -> dict[str, str]:
    """The runner's environment, built from nothing: where Python finds ada, a fixed hash seed, no
    bytecode files, a C UTF-8 locale. No variable of this process reaches it (an API key, a token,
    a home directory), so a program that got past every check still could not read them."""
    return {
        "PYTHONPATH": os.pathsep.join(p for p in sys.path if p and os.path.isdir(p)),
        "PYTHONHASHSEED": "0",
        "PYTHONDONTWRITEBYTECODE": "1",
        "PYTHONNOUSERSITE": "1",
        "LC_ALL": "C.UTF-8",
        "PATH": os.defpath,
    }


class _Runner:
    """The long-lived runner subprocess (``python -m ada.baselines.sandbox_child``): it forks one
    limited child per program. Started lazily, restarted if it dies, stopped at exit."""

    def __init__(self) -> None:
        self._proc: subprocess.Popen | None = None
        self._pid = os.getpid()
        self._lock = threading.Lock()

    def _start(self) -> subprocess.Popen:
        env = child_environment()
        proc = subprocess.Popen(
            [sys.executable, "-m", "ada.baselines.sandbox_child"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, bufsize=0,
            env=env, cwd=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
            close_fds=True, start_new_session=True,  # no signal to our process group reaches it, and back
        )
        self._proc = proc
        self._pid = os.getpid()
        return proc

    def stop(self) -> None:
        with self._lock:
            proc, self._proc = self._proc, None
        if proc is not None:
            try:
                proc.stdin.close()  # type: ignore[union-attr]
                proc.wait(timeout=5)
            except (OSError, subprocess.TimeoutExpired):  # a broken pipe, or a child that does not exit
                proc.kill()
                proc.wait(timeout=5)
            finally:
                if proc.stdout is not None:
                    proc.stdout.close()

    def _kill(self) -> None:
        proc, self._proc = self._proc, None
        if proc is not None:
            proc.kill()
            proc.wait(timeout=5)
            for f in (proc.stdin, proc.stdout):
                try:
                    if f is not None:
                        f.close()
                except OSError:
                    pass

    def ask(self, request: dict[str, Any], wait_s: float) -> dict[str, Any]:
        """Send ``request``, return the runner's answer. A runner found dead before the request was
        sent is restarted (once); one that dies while serving it (e.g. a program killed it) is
        reported (``note``) and restarted at the next request — the request is not sent again."""
        payload = pickle.dumps(request, protocol=pickle.HIGHEST_PROTOCOL)
        with self._lock:
            if self._pid != os.getpid():  # a forked copy of the parent: never share the runner's pipes
                self._proc = None
            for attempt in range(2):
                proc = self._proc if self._proc is not None and self._proc.poll() is None else self._start()
                try:
                    _write_all(proc.stdin.fileno(), len(payload).to_bytes(4, "big") + payload)  # type: ignore[union-attr]
                except OSError:
                    self._kill()
                    if attempt:
                        raise
                    continue
                try:
                    fd = proc.stdout.fileno()  # type: ignore[union-attr]
                    deadline = time.monotonic() + wait_s
                    head = _read_exact(fd, 4, deadline)
                    if head is None:
                        self._kill()
                        return {"report": None, "exit": None, "note": "runner did not answer", "wall": wait_s}
                    body = _read_exact(fd, int.from_bytes(head, "big"), deadline + 5.0)
                    if body is None:
                        raise BrokenPipeError("runner answer cut short")
                    return json.loads(body.decode("utf-8"))
                except (OSError, ValueError) as e:
                    self._kill()
                    return {"report": None, "exit": None, "note": f"runner died: {type(e).__name__}", "wall": 0.0}
        raise RuntimeError("unreachable")  # pragma: no cover


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _read_exact(fd: int, n: int, deadline: float) -> bytes | None:
    """``n`` bytes from ``fd``; None on timeout; ``BrokenPipeError`` if the runner closed it."""
    buf = bytearray()
    while len(buf) < n:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return None
        ready, _, _ = select.select([fd], [], [], remaining)
        if not ready:
            return None
        chunk = os.read(fd, n - len(buf))
        if not chunk:
            raise BrokenPipeError("the sandbox runner closed its output")
        buf += chunk
    return bytes(buf)


_RUNNER = _Runner()
atexit.register(_RUNNER.stop)


def _run_request(request: dict[str, Any], limits: SandboxLimits) -> tuple[bytes | None, int | None, str, float, float]:
    answer = _RUNNER.ask(request, limits.wall_seconds + 30.0)
    report = answer.get("report")
    data = report.encode("utf-8") if isinstance(report, str) else None
    return (data, answer.get("exit"), str(answer.get("note") or ""), float(answer.get("wall") or 0.0),
            float(answer.get("cpu") or 0.0))


def _crash_status(code: int | None, note: str, cpu: float, limits: SandboxLimits) -> tuple[str, str]:
    """Status of a child that left no report."""
    if note == "wall-timeout":
        return "wall-timeout", f"the wall-clock safety net ({limits.wall_seconds} s) was reached; the child was killed"
    if note == "runner did not answer":
        return "wall-timeout", f"the sandbox runner did not answer within {limits.wall_seconds + 30.0} s"
    if note.startswith("runner died"):
        return "crashed", f"the sandbox runner died while running the program ({note}); it is restarted"
    if note:
        return "bad-report", note
    if code is not None and code < 0:
        sig = -code
        name = signal.Signals(sig).name if sig in signal.Signals._value2member_map_ else str(sig)
        if sig in (signal.SIGXCPU, signal.SIGKILL) and cpu >= limits.cpu_seconds:
            return "cpu-timeout", f"killed by {name} after {cpu:.1f} CPU seconds (the CPU safety net)"
        if sig == signal.SIGSEGV:
            return "memory", f"killed by {name} (likely the address-space limit)"
        return "crashed", f"killed by {name}"
    return "crashed", f"the process exited with code {code} without a report"


def run_program(
    world: WorldSpec,
    program: str,
    main: str = "",
    library: Sequence[SkillSource] = (),
    limits: SandboxLimits = SandboxLimits(),
    *,
    check: bool = True,
    api_names: Sequence[str] = (),
) -> SandboxResult:
    """Run ``program`` (skill definitions; ``main`` holds the call statements, or pass the whole
    module as ``program`` and leave ``main`` empty) with the verified ``library`` skills defined
    first. ``check=False`` skips the static check (tests of the other layers only)."""
    if check:
        from ada.baselines.code_api import WORLDS

        names = tuple(api_names) or WORLDS[world.api].api_names()
        violations = check_program(program + "\n" + main, names)
        if violations:
            first = violations[0]
            return SandboxResult(first.kind, "; ".join(str(v) for v in violations)[:1000], line=first.line,
                                 violations=violations)
    for text, filename in ((program, "<program>"), (main, "<main>")):
        try:
            compile(text, filename, "exec")
        except (SyntaxError, ValueError) as e:
            return SandboxResult("syntax-error", f"{filename}: {e}"[:500], line=getattr(e, "lineno", 0) or 0)
    request = {
        "api": world.api,
        "payload": list(world.payload),
        "library": [(s.name, s.source) for s in library],
        "definitions": program,
        "main": main,
        "limits": limits.as_dict(),
    }
    data, code, note, wall, cpu = _run_request(request, limits)
    if data is None:
        status, message = _crash_status(code, note, cpu, limits)
        return SandboxResult(status, message, exit_code=code, wall_s=wall, cpu_s=cpu)
    try:
        report = json.loads(data.decode("utf-8"))
        actions = tuple(PlanStep(str(a), tuple(str(x) for x in args)) for a, args in report.get("trace", []))
        skills = tuple(SkillRun(str(n), int(c[0]), int(c[1]), int(c[2])) for n, c in sorted(report.get("skills", {}).items()))
        rejected = tuple(f"{PlanStep(str(a), tuple(map(str, args))).to_pddl()}: {r}" for a, args, r in report.get("rejected", []))
        return SandboxResult(
            status=str(report.get("status", "bad-report")),
            message=str(report.get("message", ""))[:1000],
            traceback=str(report.get("traceback", ""))[:2000],
            line=int(report.get("line", 0) or 0),
            actions=actions,
            skill_runs=skills,
            output=str(report.get("output", ""))[: limits.max_output_chars],
            rejected_actions=rejected,
            exit_code=code,
            steps=int(report.get("steps", 0) or 0),
            wall_s=wall,
            cpu_s=cpu,
        )
    except (ValueError, TypeError, KeyError, IndexError) as e:
        return SandboxResult("bad-report", f"unreadable report: {type(e).__name__}: {e}"[:300], exit_code=code,
                             wall_s=wall, cpu_s=cpu)


def probe_os_limits(limits: SandboxLimits = SandboxLimits()) -> dict[str, str]:
    """Apply the OS limits in a child and report whether trusted code could still open a file, a
    socket, allocate twice the memory limit or signal the runner, whether the child has its own
    session, and the seccomp outcome (for tests and ``ada``'s self-check)."""
    data, code, note, _, cpu = _run_request({"probe": True, "api": "minecraft", "limits": limits.as_dict()}, limits)
    if data is None:
        return {"error": _crash_status(code, note, cpu, limits)[1]}
    return json.loads(data.decode("utf-8"))


__all__ = ["SAFETY_NET_STATUSES", "STATIC_KINDS", "SandboxLimits", "child_environment", "SandboxResult", "SkillRun", "probe_os_limits",
           "run_program"]
