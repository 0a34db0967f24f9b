"""The Code Policy sandbox, parent side: run generated code in a separate, limited process.

Three layers, each enough to stop the usual failures on its own:

1. **static check** (``ada.baselines.code_check``): forbidden imports (``os``, ``subprocess``,
   ``socket``, ...), calls (``open``, ``eval``, ``__import__``, ...), dunder / private / frame
   attributes, classes — the program is rejected before any process starts;
2. **restricted execution** in the child (``ada.baselines.sandbox_child``): allow-listed builtins,
   an import hook limited to ``math``, ``itertools``, ``functools``, ``collections``, ``heapq``;
3. **operating-system limits** in the child: CPU seconds (``RLIMIT_CPU``), address space
   (``RLIMIT_AS``), no new file descriptors (``RLIMIT_NOFILE=0``: no file, socket or pipe can be
   opened), no file writes (``RLIMIT_FSIZE=0``), no core dumps, no new processes; plus a wall-clock
   limit enforced here (the child is killed).

Design choice: **the child owns a copy of the simulator** (rebuilt from a picklable
``WorldSpec``) and returns the trace of primitive actions it executed; the caller replays that trace
in the real simulator (``ada.baselines.code_policy``), so a child that lied would gain nothing. The
report comes back as JSON bytes (bounded size), never as a pickle. The child is started from a
``multiprocessing`` *forkserver* (fork-safe, ~20 ms per program once the server runs; the server
preloads this package and the simulators).

:func:`run_program` never raises for anything the program does: every outcome is a
:class:`SandboxResult` whose ``status`` is ``ok`` or a failure kind:

==========================  ====================================================================
``forbidden-import``        static check, or an import outside the allow-list at run time
``forbidden-call``          static check (``open``, ``eval``, ...), or such a name at run time
``forbidden-name``          static check: ``__builtins__``, ``__class__``, ...
``forbidden-attribute``     static check: ``x._private``, ``gen.gi_frame``, ...
``forbidden-construct``     static check: ``class``, ``async``, decorators
``shadows-api``             static check: a skill or variable rebinds an API function
``syntax-error``            the program does not compile
``cpu-timeout``             the CPU limit was reached (soft limit reported by the child, or killed)
``wall-timeout``            the wall-clock limit was reached: the child was killed
``memory``                  ``MemoryError`` under the address-space limit (or killed by it)
``action-limit``            more primitive actions than ``max_actions``
``action-failed``           an API action the simulator rejected (``ActionError``) was not caught
``recursion``               ``RecursionError``
``exception``               any other exception (type, message and traceback excerpt recorded)
``crashed``                 the child died without a report (signal or exit code recorded)
``bad-report``              the report was missing, too large or not JSON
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

from ada.baselines.code_api import WorldSpec
from ada.baselines.code_check import Violation, check_program
from ada.core.problem import PlanStep
from ada.prompts.baseline_code import SkillSource

STATIC_KINDS = ("forbidden-import", "forbidden-call", "forbidden-name", "forbidden-attribute",
                "forbidden-construct", "shadows-api", "syntax-error")


@dataclass(frozen=True, slots=True)
class SandboxLimits:
    """Per-program limits. ``cpu_seconds`` is rounded up to whole seconds (``RLIMIT_CPU``)."""

    cpu_seconds: float = 2.0
    memory_mb: int = 256
    wall_seconds: float = 10.0
    max_actions: int = 1000
    max_output_chars: int = 2000
    max_report_bytes: int = 2_000_000
    max_open_files: int = 0
    """``RLIMIT_NOFILE`` in the child. 0: no new descriptor at all (the result pipe is already open)."""
    drop_privileges: bool = True
    """When the runner runs as root, the child switches to user/group ``nobody`` before the program."""

    def as_dict(self) -> dict[str, Any]:
        return {f: getattr(self, f) for f in self.__dataclass_fields__}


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
    wall_s: float = field(default=0.0, compare=False)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def skill(self, name: str) -> SkillRun | None:
        for s in self.skill_runs:
            if s.name == name:
                return s
        return None

    def describe(self) -> str:
        if self.ok:
            return f"ok: {len(self.actions)} actions"
        text = f"{self.status}: {self.message}".strip()
        if self.traceback:
            text += "\n" + self.traceback.strip()
        return text


# ----------------------------------------------------------------------------- the runner process


class _Runner:
    """The long-lived runner subprocess (``python -m ada.baselines.sandbox_child``): it forks one
    limited child per program. Started lazily, restarted if it dies, stopped at exit."""

    def __init__(self) -> None:
        self._proc: subprocess.Popen | None = None
        self._pid = os.getpid()
        self._lock = threading.Lock()

    def _start(self) -> subprocess.Popen:
        env = {k: v for k, v in os.environ.items() if not k.startswith(("OPENAI", "ADA_OPENAI"))}
        env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p and os.path.isdir(p))
        env["PYTHONHASHSEED"] = "0"
        env["PYTHONDONTWRITEBYTECODE"] = "1"
        proc = subprocess.Popen(
            [sys.executable, "-m", "ada.baselines.sandbox_child"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, bufsize=0,
            env=env, cwd=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
            close_fds=True,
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
            except Exception:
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
        payload = pickle.dumps(request, protocol=pickle.HIGHEST_PROTOCOL)
        with self._lock:
            if self._pid != os.getpid():  # a forked copy of the parent: never share the runner's pipes
                self._proc = None
            for attempt in range(2):
                proc = self._proc if self._proc is not None and self._proc.poll() is None else self._start()
                try:
                    _write_all(proc.stdin.fileno(), len(payload).to_bytes(4, "big") + payload)  # type: ignore[union-attr]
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
                except (BrokenPipeError, OSError, ValueError):
                    self._kill()
                    if attempt:
                        raise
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


def _run_request(request: dict[str, Any], limits: SandboxLimits) -> tuple[bytes | None, int | None, str, float]:
    answer = _RUNNER.ask(request, limits.wall_seconds + 30.0)
    report = answer.get("report")
    data = report.encode("utf-8") if isinstance(report, str) else None
    return data, answer.get("exit"), str(answer.get("note") or ""), float(answer.get("wall") or 0.0)


def _crash_status(code: int | None, note: str) -> tuple[str, str]:
    if note == "wall-timeout":
        return "wall-timeout", "the wall-clock limit was reached; the process was killed"
    if note.startswith(("report too large", "runner")):
        return "bad-report", note
    if code is not None and code < 0:
        sig = -code
        name = signal.Signals(sig).name if sig in signal.Signals._value2member_map_ else str(sig)
        if sig == signal.SIGXCPU or sig == signal.SIGKILL:
            return "cpu-timeout", f"killed by {name} (CPU limit)"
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
    data, code, note, wall = _run_request(request, limits)
    if data is None:
        status, message = _crash_status(code, note)
        return SandboxResult(status, message, exit_code=code, wall_s=wall)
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
            wall_s=wall,
        )
    except (ValueError, TypeError, KeyError, IndexError) as e:
        return SandboxResult("bad-report", f"unreadable report: {type(e).__name__}: {e}"[:300], exit_code=code, wall_s=wall)


def probe_os_limits(limits: SandboxLimits = SandboxLimits()) -> dict[str, str]:
    """Apply the OS limits in a child and report whether trusted code could still open a file, a
    socket, or allocate twice the memory limit (for tests and ``ada``'s self-check)."""
    data, code, note, _ = _run_request({"probe": True, "api": "minecraft", "limits": limits.as_dict()}, limits)
    if data is None:
        return {"error": _crash_status(code, note)[1]}
    return json.loads(data.decode("utf-8"))


__all__ = ["STATIC_KINDS", "SandboxLimits", "SandboxResult", "SkillRun", "probe_os_limits", "run_program"]
