"""The child side of the Code Policy sandbox: runs ONE generated program, then exits.

Run by ``ada.baselines.sandbox.run_program`` through the runner process at the end of this module
(``python -m ada.baselines.sandbox_child``), which forks one fresh child per program with this
module and the simulators already imported. In the child, in order:

1. build the world (``ada.baselines.code_api``) from the picklable spec, compile the library skills,
   the program's definitions and its main statements (trusted work, before any limit);
2. lower the resource limits: ``RLIMIT_CORE=0``, ``RLIMIT_FSIZE=0`` (no file writes),
   ``RLIMIT_NOFILE=0`` (no new file descriptor: no ``open``, no socket, no pipe — the result pipe
   is already open), ``RLIMIT_NPROC=0``, ``RLIMIT_AS`` (address space), ``RLIMIT_CPU`` (soft limit:
   SIGXCPU -> :class:`CpuTimeExceeded` raised in the program; hard limit one second later: killed);
   when running as root, the child then becomes user and group ``nobody`` (65534);
3. run the code with restricted builtins: an allow-list of pure functions and exceptions, ``print``
   captured, ``__import__`` limited to ``ada.baselines.code_check.ALLOWED_MODULES`` (pre-imported),
   no ``open``, ``eval``, ``exec``, ``compile``, ``getattr``, ``globals``, ``type``, ``__build_class__``...;
   every skill is wrapped to count its calls, returns and raises;
4. write a JSON report (never a pickle: nothing the program could have touched is unpickled) to
   the report pipe: status, exception and traceback excerpt (program frames only),
   the trace of primitive actions, skill counts, captured output.
"""

from __future__ import annotations

import gc
import json
import linecache
import math  # noqa: F401  (pre-imported for the restricted importer)
import os
import resource
import select
import signal
import sys
import time
import traceback
from typing import Any

import collections  # noqa: F401  (pre-imported for the restricted importer)
import functools  # noqa: F401
import heapq  # noqa: F401
import itertools  # noqa: F401

from ada.baselines.code_api import ActionError, ActionLimitExceeded, WorldSpec, make_world
from ada.baselines.code_check import ALLOWED_MODULES

PROGRAM_FILES = ("<library:", "<program>", "<main>")
NOBODY = 65534


class CpuTimeExceeded(BaseException):
    """Raised in the program when the CPU soft limit is reached."""


class SandboxImportError(ImportError):
    """An import outside the allow-list, at run time."""


_MODULES = {name: sys.modules[name] for name in ALLOWED_MODULES}

_SAFE_BUILTIN_NAMES = (
    "abs", "all", "any", "bool", "callable", "chr", "dict", "divmod", "enumerate", "filter", "float",
    "format", "frozenset", "hash", "int", "isinstance", "iter", "len", "list", "map", "max", "min", "next",
    "ord", "pow", "range", "repr", "reversed", "round", "set", "slice", "sorted", "str", "sum", "tuple", "zip",
    "Exception", "ArithmeticError", "AssertionError", "AttributeError", "IndexError", "KeyError",
    "LookupError", "NameError", "NotImplementedError", "RuntimeError", "StopIteration", "TypeError",
    "ValueError", "ZeroDivisionError", "True", "False", "None",
)


def _safe_import(name: str, globals: Any = None, locals: Any = None, fromlist: Any = (), level: int = 0) -> Any:
    if level or name not in _MODULES:
        raise SandboxImportError(f"import of {name!r} is not allowed in the sandbox")
    return _MODULES[name]


class _Output:
    def __init__(self, limit: int):
        self.parts: list[str] = []
        self.size = 0
        self.limit = limit

    def print(self, *args: Any, sep: str = " ", end: str = "\n", **_: Any) -> None:
        if self.size >= self.limit:
            return
        text = str(sep).join(str(a) for a in args) + str(end)
        text = text[: self.limit - self.size]
        self.parts.append(text)
        self.size += len(text)

    def text(self) -> str:
        return "".join(self.parts)


def safe_builtins(output: _Output) -> dict[str, Any]:
    import builtins

    out = {n: getattr(builtins, n) for n in _SAFE_BUILTIN_NAMES}
    out["print"] = output.print
    out["__import__"] = _safe_import
    out["ActionError"] = ActionError
    return out


def _tracked(name: str, fn: Any, counts: dict[str, list[int]]) -> Any:
    def skill(*args: Any, **kwargs: Any) -> Any:
        c = counts.setdefault(name, [0, 0, 0])
        c[0] += 1
        try:
            result = fn(*args, **kwargs)
        except BaseException:
            c[2] += 1
            raise
        c[1] += 1
        return result

    return skill


def _register(filename: str, source: str) -> None:
    lines = [line + "\n" for line in source.split("\n")]
    linecache.cache[filename] = (len(source), None, lines, filename)


def _excerpt(exc: BaseException, limit: int = 1500) -> tuple[str, int]:
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if f.filename.startswith(PROGRAM_FILES)]
    lines = traceback.format_list(frames[-6:]) + traceback.format_exception_only(type(exc), exc)
    text = "".join(lines)
    line = frames[-1].lineno if frames else 0
    return text[-limit:], int(line or 0)


def _apply_limits(limits: dict[str, Any]) -> None:
    used = resource.getrusage(resource.RUSAGE_SELF)
    cpu_now = used.ru_utime + used.ru_stime
    soft = max(1, int(round(cpu_now + float(limits["cpu_seconds"]))))
    mem = int(limits["memory_mb"]) * 1024 * 1024
    for lim, value in ((resource.RLIMIT_CORE, 0), (resource.RLIMIT_FSIZE, 0), (resource.RLIMIT_NPROC, 0),
                       (resource.RLIMIT_NOFILE, int(limits.get("max_open_files", 0)))):
        try:
            resource.setrlimit(lim, (value, value))
        except (ValueError, OSError):  # pragma: no cover - platform without that limit
            pass
    resource.setrlimit(resource.RLIMIT_AS, (mem, mem))
    resource.setrlimit(resource.RLIMIT_CPU, (soft, soft + 1))
    if limits.get("drop_privileges", True) and os.geteuid() == 0:
        # started as root: become "nobody", so even an escaped program cannot touch root's files
        # or raise its hard limits again
        os.setgroups([])
        os.setgid(NOBODY)
        os.setuid(NOBODY)


def _on_xcpu(signum: int, frame: Any) -> None:
    raise CpuTimeExceeded("CPU time limit exceeded")


def _classify(exc: BaseException) -> str:
    if isinstance(exc, CpuTimeExceeded):
        return "cpu-timeout"
    if isinstance(exc, MemoryError):
        return "memory"
    if isinstance(exc, ActionLimitExceeded):
        return "action-limit"
    if isinstance(exc, SandboxImportError):
        return "forbidden-import"
    if isinstance(exc, ActionError):
        return "action-failed"
    if isinstance(exc, RecursionError):
        return "recursion"
    if isinstance(exc, NameError) and exc.args and any(
            f"'{n}'" in str(exc.args[0]) for n in ("open", "eval", "exec", "compile", "getattr", "globals", "__import__")):
        return "forbidden-call"
    return "exception"


def run_request(request: dict[str, Any]) -> bytes:
    """Run the program described by ``request`` (in THIS process, which it limits for good) and
    return the JSON report. Only ever called in a freshly forked child."""
    report: dict[str, Any] = {"status": "ok", "message": "", "traceback": "", "line": 0}
    world = None
    counts: dict[str, list[int]] = {}
    output = _Output(int(request["limits"].get("max_output_chars", 2000)))
    ballast = None
    try:
        spec = WorldSpec(request["api"], tuple(request["payload"]))
        world = make_world(spec, int(request["limits"].get("max_actions", 1000)))
        compiled_lib = []
        for name, src in request["library"]:
            filename = f"<library:{name}>"
            _register(filename, src)
            compiled_lib.append(compile(src, filename, "exec"))
        _register("<program>", request["definitions"])
        _register("<main>", request["main"])
        defs = compile(request["definitions"], "<program>", "exec")
        main = compile(request["main"], "<main>", "exec")
        namespace: dict[str, Any] = {"__builtins__": safe_builtins(output), "__name__": "skills"}
        namespace.update(world.functions())
        api = set(world.api_names())
        signal.signal(signal.SIGXCPU, _on_xcpu)
        ballast = bytearray(4 * 1024 * 1024)  # freed before reporting, so a MemoryError can still be reported
    except BaseException as e:  # setup failed: not the program's fault
        report.update(status="setup-error", message=f"{type(e).__name__}: {e}"[:500])
        return _report(report, world, counts, output)
    try:
        _apply_limits(request["limits"])
        for code in compiled_lib:
            exec(code, namespace)
        exec(defs, namespace)
        for name, value in list(namespace.items()):
            if name not in api and callable(value) and getattr(value, "__code__", None) is not None \
                    and value.__code__.co_filename.startswith(("<library:", "<program>")):
                namespace[name] = _tracked(name, value, counts)
        exec(main, namespace)
    except BaseException as e:  # the program's failure, whatever it is
        ballast = None
        namespace.clear()
        gc.collect()
        kind = _classify(e)
        tb, line = _excerpt(e)
        report.update(status=kind, message=f"{type(e).__name__}: {e}"[:500], traceback=tb, line=line)
    ballast = None
    namespace.clear()
    return _report(report, world, counts, output)


def _report(report: dict[str, Any], world: Any, counts: dict[str, list[int]], output: _Output) -> bytes:
    try:
        signal.signal(signal.SIGXCPU, signal.SIG_DFL)
        gc.collect()
        report["trace"] = [[s.action, list(s.args)] for s in world.trace] if world is not None else []
        report["rejected"] = [[s.action, list(s.args), r] for s, r in world.rejected][-5:] if world is not None else []
        report["skills"] = {k: list(v) for k, v in sorted(counts.items())}
        report["output"] = output.text()
        return json.dumps(report, sort_keys=True).encode("utf-8")
    except BaseException as e:  # pragma: no cover - e.g. memory still exhausted
        return json.dumps({"status": "report-error", "message": f"{type(e).__name__}"}).encode("utf-8")


def probe_limits(limits: dict[str, Any]) -> bytes:
    """Test request: apply the limits, then try (as trusted code) to open a file, a socket and to
    allocate twice the memory limit; report what happened. Shows the OS layer works on its own."""
    import socket

    results: dict[str, str] = {}
    _apply_limits(limits)
    try:
        with open("/dev/null", "rb"):
            results["open"] = "allowed"
    except OSError as e:
        results["open"] = f"blocked: errno {e.errno}"
    try:
        s = socket.socket()
        s.close()
        results["socket"] = "allowed"
    except OSError as e:
        results["socket"] = f"blocked: errno {e.errno}"
    try:
        blob = bytearray(int(limits["memory_mb"]) * 2 * 1024 * 1024)
        results["alloc"] = f"allowed {len(blob)}"
        del blob
    except MemoryError:
        results["alloc"] = "blocked"
    return json.dumps(results, sort_keys=True).encode("utf-8")


# ----------------------------------------------------------------------------- the runner process
#
# ``python -m ada.baselines.sandbox_child`` is the runner ("zygote"): a single-threaded process that
# preloads the simulators, then for each request read from stdin (4-byte length + pickle, written by
# the trusted parent) forks ONE child that limits itself, runs the program and writes its JSON report
# to a fresh pipe; the runner enforces the wall-clock limit (SIGKILL), collects the exit status and
# answers on stdout (4-byte length + JSON). It never executes generated code itself and never
# unpickles anything a child wrote.


def _read_exact(fd: int, n: int) -> bytes | None:
    buf = b""
    while len(buf) < n:
        chunk = os.read(fd, n - len(buf))
        if not chunk:
            return None
        buf += chunk
    return buf


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        n = os.write(fd, view)
        view = view[n:]


def _preload(api: str) -> None:
    if api == "alfred":
        import ada.envs.alfred  # noqa: F401
    else:
        import ada.envs.minecraft  # noqa: F401


def _serve_one(request: dict[str, Any]) -> dict[str, Any]:
    limits = request["limits"]
    _preload(request.get("api", "minecraft"))
    r, w = os.pipe()
    t0 = time.monotonic()
    pid = os.fork()
    if pid == 0:  # the child
        try:
            os.close(r)
            devnull = os.open(os.devnull, os.O_RDWR)
            for fd in (0, 1, 2):
                os.dup2(devnull, fd)
            os.close(devnull)
            data = probe_limits(limits) if request.get("probe") else run_request(request)
            _write_all(w, data)
        finally:
            os._exit(0)
    os.close(w)
    chunks: list[bytes] = []
    size = 0
    note = ""
    deadline = t0 + float(limits.get("wall_seconds", 10.0))
    cap = int(limits.get("max_report_bytes", 2_000_000))
    while True:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            note = "wall-timeout"
            break
        ready, _, _ = select.select([r], [], [], remaining)
        if not ready:
            continue
        chunk = os.read(r, 65536)
        if not chunk:
            break
        size += len(chunk)
        if size > cap:
            note = f"report too large (> {cap} bytes)"
            break
        chunks.append(chunk)
    os.close(r)
    if note:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    _, status = os.waitpid(pid, 0)
    code = os.waitstatus_to_exitcode(status)
    report = b"".join(chunks).decode("utf-8", errors="replace") if not note and chunks else None
    return {"report": report, "exit": code, "note": note, "wall": time.monotonic() - t0}


def serve(stdin_fd: int = 0, stdout_fd: int = 1) -> None:
    """The runner's loop: one request in, one answer out, until stdin closes."""
    import pickle

    while True:
        head = _read_exact(stdin_fd, 4)
        if head is None:
            return
        body = _read_exact(stdin_fd, int.from_bytes(head, "big"))
        if body is None:
            return
        try:
            answer = _serve_one(pickle.loads(body))
        except Exception as e:  # a bad request: answer, keep serving
            answer = {"report": None, "exit": None, "note": f"runner error: {type(e).__name__}: {e}", "wall": 0.0}
        data = json.dumps(answer).encode("utf-8")
        _write_all(stdout_fd, len(data).to_bytes(4, "big") + data)


__all__ = ["CpuTimeExceeded", "SandboxImportError", "probe_limits", "run_request", "safe_builtins", "serve"]


if __name__ == "__main__":
    import ada.envs.minecraft  # noqa: F401  (preload)

    serve()
