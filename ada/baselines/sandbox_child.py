"""The child side of the Code Policy sandbox: runs ONE generated program, then exits.

Run by ``ada.baselines.sandbox.run_program`` through the runner process at the end of this module
(``python -m ada.baselines.sandbox_child``), which forks one fresh child per program with this
module and the simulators already imported. In the child, in order:

1. leave the runner's session and process group (``os.setsid``); build the world
   (``ada.baselines.code_api``) from the picklable spec, compile the library skills, the program's
   definitions and its main statements (trusted work, before any limit);
2. lower the resource limits: ``RLIMIT_CORE=0``, ``RLIMIT_FSIZE=0`` (no file writes),
   ``RLIMIT_NOFILE=0`` (no new file descriptor: no ``open``, no socket, no pipe — the result pipe
   is already open), ``RLIMIT_NPROC=0``, ``RLIMIT_AS`` (the child's address space now plus
   ``memory_mb``), ``RLIMIT_CPU`` (the CPU **safety net**: SIGXCPU -> the report is written with
   status ``cpu-timeout``; the hard limit one second later kills); when running as root the child
   then becomes user and group ``nobody`` (65534); then (Linux x86_64) a seccomp filter refuses
   every system call that signals, traces or re-limits another process (:func:`block_signals`);
3. run the code with restricted builtins (an allow-list of pure functions and exceptions,
   ``print`` captured, ``__import__`` limited to proxy modules holding
   ``ada.baselines.code_check.MODULE_ATTRIBUTES``) under the **step budget**
   (:func:`step_tracer`): every line the program's own code executes and every call it makes is
   one step; at ``max_steps`` the program is stopped (``step-limit``), at ``max_call_depth`` nested
   calls of its own functions too (``recursion``) — both from the trace function, which writes the
   report and exits, so no ``except`` in the program can swallow them. Every ``try`` of the program
   is compiled with a guard (:class:`_GuardTry`) that ends the program the same way when the
   exception is a limit (``MemoryError``, ``RecursionError``, ``ActionLimitExceeded``). Every skill
   is wrapped to count its calls, returns and raises;
4. write a JSON report (never a pickle: nothing the program could have touched is unpickled) to
   the report pipe: status, steps, exception and traceback excerpt (program frames only), the trace
   of primitive actions, skill counts, captured output.
"""

from __future__ import annotations

import ast
import gc
import json
import linecache
import math  # noqa: F401  (pre-imported for the restricted importer)
import os
import platform
import resource
import select
import signal
import sys
import time
import traceback
import types
from typing import Any, Callable, NoReturn

import collections  # noqa: F401  (pre-imported for the restricted importer)
import functools  # noqa: F401
import heapq  # noqa: F401
import itertools  # noqa: F401

from ada.baselines.code_api import ActionError, ActionLimitExceeded, WorldSpec, make_world
from ada.baselines.code_check import ALLOWED_MODULES, MODULE_ATTRIBUTES

PROGRAM_FILES = ("<library:", "<program>", "<main>")
NOBODY = 65534


class SandboxImportError(ImportError):
    """An import outside the allow-list, at run time."""


def _proxy(name: str) -> types.ModuleType:
    """A module object holding only the allowed names of module ``name`` (no private attributes,
    no submodules, no ``functools.update_wrapper`` / ``singledispatch``)."""
    real = sys.modules[name]
    proxy = types.ModuleType(name, real.__doc__)
    for attr in sorted(MODULE_ATTRIBUTES[name]):
        setattr(proxy, attr, getattr(real, attr))
    return proxy


_MODULES = {name: _proxy(name) for name in ALLOWED_MODULES}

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


GUARD = "__sandbox_caught__"
"""Trusted function the program's ``try`` statements call first when anything is raised in them
(a name the static check forbids the program to use)."""
UNTRACE = "__sandbox_untrace__"
"""``sys.settrace``, called (with None) right before :data:`GUARD`: a traced Python call needs a frame
object, an allocation that fails when memory is exhausted; the guard turns tracing back on."""


class _GuardTry(ast.NodeTransformer):
    """Wrap the body of every ``try`` of the program: ``try: <body>`` becomes
    ``try: (try: <body> except: __sandbox_caught__(); raise) <the original handlers>``.

    A limit that surfaces as an exception — ``MemoryError`` (also one raised inside the step counter,
    which switches the counter off), ``RecursionError``, ``ActionLimitExceeded`` — then ends the
    program at the first ``try`` it reaches, whatever the program's handlers would do: it cannot be
    caught and the program cannot go on uncounted. It also ends it *before* the exception passes a
    non-matching ``except`` or a ``finally``: CPython 3.11 re-raises from there through a handler that
    allocates an ``int`` (the instruction offset, beyond the small-int cache in long functions) and
    retries forever when that allocation fails, so under an exhausted address space such a program
    would spin in C until the CPU safety net. (The guard runs untraced and allocates nothing before
    it frees the reserve; the step counter allocates nothing either.)"""

    def visit_Try(self, node: ast.Try) -> ast.AST:
        self.generic_visit(node)
        untrace = ast.Expr(ast.Call(ast.Name(UNTRACE, ast.Load()), [ast.Constant(None)], []))
        check = ast.Expr(ast.Call(ast.Name(GUARD, ast.Load()), [], []))
        guard = ast.Try(body=node.body, orelse=[], finalbody=[],
                        handlers=[ast.ExceptHandler(type=None, name=None, body=[untrace, check, ast.Raise()])])
        node.body = [ast.copy_location(guard, node)]
        return node

    visit_TryStar = visit_Try


def compile_guarded(source: str, filename: str) -> Any:
    """Compile program code with the ``try`` guard (line numbers unchanged)."""
    tree = _GuardTry().visit(ast.parse(source, filename))
    return compile(ast.fix_missing_locations(tree), filename, "exec")


def _exec_all(codes: list[Any], namespace: dict[str, Any], tracer: Any) -> BaseException | None:
    """Run ``codes`` under ``tracer``; the exception that ended them, or None. Kept tiny on purpose:
    an exception leaving the program is caught here without re-raising from a ``finally`` of a long
    function (see :class:`_GuardTry`: with memory exhausted that re-raise can spin forever)."""
    sys.settrace(tracer)
    try:
        for code in codes:
            exec(code, namespace)
    except BaseException as e:
        sys.settrace(None)
        return e
    sys.settrace(None)
    return None


def _format_frames(frames: list[traceback.FrameSummary], tail: list[str], limit: int) -> tuple[str, int]:
    frames = [f for f in frames if f.filename.startswith(PROGRAM_FILES)]
    text = "".join(traceback.format_list(frames[-6:]) + tail)
    return text[-limit:], int(frames[-1].lineno or 0) if frames else 0


def _excerpt(exc: BaseException, limit: int = 1500) -> tuple[str, int]:
    """Traceback excerpt (the program's frames) and line of an exception."""
    return _format_frames(traceback.extract_tb(exc.__traceback__), traceback.format_exception_only(type(exc), exc),
                          limit)


def _stack_excerpt(frame: Any, limit: int = 1500) -> tuple[str, int]:
    """Excerpt (the program's frames) and line of the stack ending at ``frame``."""
    return _format_frames(traceback.extract_stack(frame), [], limit)


# ----------------------------------------------------------------------------- the step budget


MAX_DEPTH = 256
"""Largest ``max_call_depth``: the depth counter stays within CPython's cached small ints."""


def step_tracer(max_steps: int, max_depth: int, stop: Callable[[str, Any], None],
                skip: tuple[Any, ...] = ()) -> tuple[Callable[..., Any], Callable[[], int]]:
    """A ``sys.settrace`` function counting the program's **steps**, and a function reading the count.

    One step = one ``line`` event in a frame of the program's own code (``PROGRAM_FILES``: library
    skills, definitions, main), or one call of a Python function from such a frame (the call into a
    program function, a skill wrapper, an API method, ``print``; a C builtin such as ``map`` in
    between does not matter: the caller frame is still the program's). Work *inside* the API is
    not counted: it is trusted, bounded per call, and its internals (caches, lazy imports) may
    depend on what the runner did before, while the program's own control flow depends only on the
    program and the API's answers — so the count is a pure function of the inputs. ``stop(kind,
    frame)`` is called (and must not return) before the step after ``max_steps``
    (``"step-limit"``) and before a call that would nest more than ``max_depth`` of the program's
    frames (``"recursion"``). ``skip``: code objects whose calls are never counted (the sandbox's
    own: the CPU safety net's signal handler, the ``try`` guard).

    The counters never allocate: the remaining budget is kept as base-256 digits and the depth is
    at most :data:`MAX_DEPTH`, so every value is one of CPython's cached small ints. An allocation
    failing in a trace function would switch tracing off (CPython drops a trace function that
    raises) and let the program run on uncounted once memory is exhausted.

    Cost on CPython 3.11: the global function runs for every Python call in the process, the local
    one for every event of a program frame (0.35-0.7 µs per counted line here).
    """
    if not 1 <= max_depth <= MAX_DEPTH:
        raise ValueError(f"max_depth must be in 1..{MAX_DEPTH}, got {max_depth}")
    digits = []  # remaining budget after the lowest digit, base 256, least significant first
    rest = max(0, int(max_steps)) // 256
    while rest:
        digits.append(rest % 256)
        rest //= 256
    low = int(max_steps) % 256 if max_steps > 0 else 0
    depth = 0

    def borrow() -> bool:  # the lowest digit is 0: take one from the next non-zero digit
        for i, d in enumerate(digits):
            if d:
                digits[i] = d - 1
                for j in range(i):
                    digits[j] = 255
                return True
        return False

    def local(frame: Any, event: str, arg: Any) -> Any:
        nonlocal low, depth
        if event == "line":
            if low:
                low -= 1
            elif borrow():
                low = 255
            else:
                stop("step-limit", frame)
        elif event == "return":
            depth -= 1
        return local

    def on_call(frame: Any, event: str, arg: Any) -> Any:
        nonlocal low, depth
        code = frame.f_code
        if code.co_filename.startswith(PROGRAM_FILES):
            if depth >= max_depth:
                stop("recursion", frame)
            if low:
                low -= 1
            elif borrow():
                low = 255
            else:
                stop("step-limit", frame)
            depth += 1
            return local
        if code not in skip:
            back = frame.f_back
            if back is not None and back.f_code.co_filename.startswith(PROGRAM_FILES):
                if low:
                    low -= 1
                elif borrow():
                    low = 255
                else:
                    stop("step-limit", frame)
        return None

    def used() -> int:
        remaining = low + sum(d * 256 ** (i + 1) for i, d in enumerate(digits))
        return int(max_steps) - remaining

    return on_call, used


# ----------------------------------------------------------------------------- operating-system limits

_SECCOMP_X86_64 = 0xC000003E  # AUDIT_ARCH_X86_64
_SECCOMP_DENIED = (
    62, 200, 234,    # kill, tkill, tgkill
    129, 297, 424,   # rt_sigqueueinfo, rt_tgsigqueueinfo, pidfd_send_signal
    101, 310, 311,   # ptrace, process_vm_readv, process_vm_writev
    438,             # pidfd_getfd
    141, 251,        # setpriority, ioprio_set
    142, 144, 203,   # sched_setparam, sched_setscheduler, sched_setaffinity
    314, 256, 279,   # sched_setattr, migrate_pages, move_pages
)
_SECCOMP_PRLIMIT64 = 302          # allowed only on the calling process (pid 0)


def _seccomp_filter() -> list[tuple[int, int, int, int]]:
    """Classic BPF over ``struct seccomp_data``: refuse (EPERM) the calls above, ``prlimit64`` on
    another process, the x32 ABI and any other architecture's calls; allow everything else."""
    ld, jeq, jge, ret = 0x20, 0x15, 0x35, 0x06   # BPF_LD|W|ABS, BPF_JMP|JEQ|K, BPF_JMP|JGE|K, BPF_RET|K
    allow, deny = 0x7FFF0000, 0x00050000 | 1     # SECCOMP_RET_ALLOW, SECCOMP_RET_ERRNO | EPERM
    head = [(ld, 0, 0, 4), (jeq, 1, 0, _SECCOMP_X86_64), (ret, 0, 0, deny), (ld, 0, 0, 0)]
    n = len(_SECCOMP_DENIED)
    base = len(head)             # jumps: x32 check, one per denied call, prlimit64
    allow_at = base + n + 2      # then: allow, load pid, pid == 0 ?, allow, deny
    deny_at = allow_at + 4
    body = [(jge, deny_at - (base + 1), 0, 0x40000000)]
    body += [(jeq, deny_at - (base + 2 + i), 0, nr) for i, nr in enumerate(_SECCOMP_DENIED)]
    body.append((jeq, allow_at + 1 - (base + n + 2), 0, _SECCOMP_PRLIMIT64))
    tail = [(ret, 0, 0, allow), (ld, 0, 0, 16), (jeq, 0, 1, 0), (ret, 0, 0, allow), (ret, 0, 0, deny)]
    return head + body + tail


def block_signals() -> str:
    """Install the seccomp filter (irrevocable; also sets ``no_new_privs``). Returns ``"blocked"``
    or why not (not Linux x86_64, no ``prctl``, refused by the kernel)."""
    if sys.platform != "linux" or platform.machine() != "x86_64":
        return f"unavailable on {sys.platform}/{platform.machine()}"
    try:
        import ctypes

        class SockFilter(ctypes.Structure):
            _fields_ = [("code", ctypes.c_ushort), ("jt", ctypes.c_ubyte), ("jf", ctypes.c_ubyte),
                        ("k", ctypes.c_uint)]

        class SockFprog(ctypes.Structure):
            _fields_ = [("len", ctypes.c_ushort), ("filter", ctypes.POINTER(SockFilter))]

        insns = _seccomp_filter()
        array = (SockFilter * len(insns))(*(SockFilter(*i) for i in insns))
        prog = SockFprog(len(insns), array)
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(38, 1, 0, 0, 0) != 0:  # PR_SET_NO_NEW_PRIVS
            return f"unavailable: PR_SET_NO_NEW_PRIVS failed (errno {ctypes.get_errno()})"
        if libc.prctl(22, 2, ctypes.byref(prog), 0, 0) != 0:  # PR_SET_SECCOMP, SECCOMP_MODE_FILTER
            return f"unavailable: PR_SET_SECCOMP failed (errno {ctypes.get_errno()})"
    except (OSError, AttributeError, ImportError) as e:  # pragma: no cover - no ctypes / libc
        return f"unavailable: {type(e).__name__}: {e}"
    return "blocked"


def _address_space() -> int:
    """The process's current address-space size in bytes (0 if ``/proc`` cannot be read)."""
    try:
        with open("/proc/self/statm", "rb") as f:
            return int(f.read().split()[0]) * resource.getpagesize()
    except (OSError, ValueError, IndexError):  # pragma: no cover - no /proc
        return 0


def _apply_limits(limits: dict[str, Any]) -> str:
    """Lower this process's limits for good (see the module docstring). Returns the seccomp outcome."""
    used = resource.getrusage(resource.RUSAGE_SELF)
    soft = max(1, math.ceil(used.ru_utime + used.ru_stime + float(limits["cpu_seconds"])))
    mem = _address_space() + int(limits["memory_mb"]) * 1024 * 1024
    for lim, value in ((resource.RLIMIT_CORE, 0), (resource.RLIMIT_FSIZE, 0), (resource.RLIMIT_NPROC, 0),
                       (resource.RLIMIT_NOFILE, int(limits["max_open_files"]))):
        try:
            resource.setrlimit(lim, (value, value))
        except (ValueError, OSError):  # pragma: no cover - platform without that limit
            pass
    resource.setrlimit(resource.RLIMIT_AS, (mem, mem))
    resource.setrlimit(resource.RLIMIT_CPU, (soft, soft + 1))
    if limits["drop_privileges"] and os.geteuid() == 0:
        # started as root: become "nobody", so even an escaped program cannot touch root's files,
        # signal root's processes or raise its hard limits again
        os.setgroups([])
        os.setgid(NOBODY)
        os.setuid(NOBODY)
    return block_signals() if limits["block_signals"] else "not requested"


def _classify(exc: BaseException) -> str:
    if isinstance(exc, MemoryError):
        return "memory"
    if isinstance(exc, ActionLimitExceeded):
        return "action-limit"
    if isinstance(exc, ImportError):  # the restricted importer, or a name a proxy module lacks
        return "forbidden-import"
    if isinstance(exc, ActionError):
        return "action-failed"
    if isinstance(exc, RecursionError):
        return "recursion"
    if isinstance(exc, NameError) and exc.args and any(
            f"'{n}'" in str(exc.args[0]) for n in ("open", "eval", "exec", "compile", "getattr", "globals", "__import__")):
        return "forbidden-call"
    return "exception"


# ----------------------------------------------------------------------------- one program run

_TERMINAL: dict[type, str] = {MemoryError: "memory", RecursionError: "recursion", ActionLimitExceeded: "action-limit"}
"""Exceptions that end the program even when it catches them (each is a limit)."""
_TERMINAL_TYPES = tuple(_TERMINAL)


class _Run:
    """The state of the one program this child runs, and the ways it ends (each writes the report)."""

    def __init__(self, request: dict[str, Any], out_fd: int):
        self.limits = request["limits"]
        self.out_fd = out_fd
        self.world: Any = None
        self.counts: dict[str, list[int]] = {}
        self.output = _Output(int(self.limits["max_output_chars"]))
        self.steps: Callable[[], int] = lambda: 0
        self.tracer: Any = None
        self.stopping = False
        self.ballast: bytearray | None = None

    def stop(self, kind: str, frame: Any) -> NoReturn:
        """End the program now (from the trace function or the CPU signal handler): report, exit."""
        self.ballast = None  # first: memory may be exhausted
        if self.stopping:  # already reporting (a signal during the report): let it finish
            return None  # type: ignore[return-value]
        self.stopping = True
        sys.settrace(None)
        signal.signal(signal.SIGXCPU, signal.SIG_IGN)
        messages = {
            "step-limit": f"the step budget was exhausted: {self.limits['max_steps']} steps (lines the program "
                          f"executed and calls it made)",
            "recursion": f"more than {self.limits['max_call_depth']} nested calls of the program's functions "
                         f"(or the interpreter's recursion limit)",
            "cpu-timeout": f"the CPU-time safety net ({self.limits['cpu_seconds']} s) was reached",
            "memory": f"MemoryError: the address-space limit ({self.limits['memory_mb']} MB for the program) "
                      f"was reached (stopped at the first try statement it reached)",
            "action-limit": f"ActionLimitExceeded: more than {self.limits['max_actions']} primitive actions "
                            f"(stopped at the first try statement it reached)",
        }
        tb, line = _stack_excerpt(frame) if frame is not None else ("", 0)
        for c in self.counts.values():  # skills the program was inside: they did not return
            c[2] += c[0] - c[1] - c[2]
        self.finish({"status": kind, "message": messages.get(kind, kind), "traceback": tb, "line": line})
        os._exit(0)

    def caught(self) -> None:
        """The ``try`` guard (called untraced): the exception raised in a ``try`` of the program ends
        the program if it is a limit; otherwise tracing resumes and the program's handlers see it."""
        exc = sys.exception()
        if isinstance(exc, _TERMINAL_TYPES):
            self.ballast = None  # before anything allocates
            self.stop(next(k for t, k in _TERMINAL.items() if isinstance(exc, t)), sys._getframe(1))
        sys.settrace(self.tracer)

    def finish(self, report: dict[str, Any]) -> None:
        report["steps"] = self.steps()
        try:
            gc.collect()
            w = self.world
            report["trace"] = [[s.action, list(s.args)] for s in w.trace] if w is not None else []
            report["rejected"] = [[s.action, list(s.args), r] for s, r in w.rejected][-5:] if w is not None else []
            report["skills"] = {k: list(v) for k, v in sorted(self.counts.items())}
            report["output"] = self.output.text()
            data = json.dumps(report, sort_keys=True).encode("utf-8")
        except BaseException as e:  # pragma: no cover - e.g. memory still exhausted
            data = json.dumps({"status": "report-error", "message": f"{type(e).__name__}"}).encode("utf-8")
        _write_all(self.out_fd, data)


def run_request(request: dict[str, Any], out_fd: int) -> None:
    """Run the program described by ``request`` in THIS process, which it limits for good, and write
    the JSON report to ``out_fd``. Only ever called in a freshly forked child; when a limit stops the
    program, the report is written and the process exits (``os._exit``) from inside the program."""
    run = _Run(request, out_fd)
    limits = run.limits
    try:
        spec = WorldSpec(request["api"], tuple(request["payload"]))
        run.world = make_world(spec, int(limits["max_actions"]))
        compiled_lib = []
        for name, src in request["library"]:
            filename = f"<library:{name}>"
            _register(filename, src)
            compiled_lib.append(compile_guarded(src, filename))
        _register("<program>", request["definitions"])
        _register("<main>", request["main"])
        defs = compile_guarded(request["definitions"], "<program>")
        main = compile_guarded(request["main"], "<main>")
        namespace: dict[str, Any] = {"__builtins__": safe_builtins(run.output), "__name__": "skills",
                                     GUARD: run.caught, UNTRACE: sys.settrace}
        namespace.update(run.world.functions())
        api = set(run.world.api_names())

        def on_xcpu(signum: int, frame: Any) -> None:
            run.stop("cpu-timeout", frame)

        run.tracer, run.steps = step_tracer(int(limits["max_steps"]), int(limits["max_call_depth"]), run.stop,
                                        skip=(on_xcpu.__code__, _Run.caught.__code__))
        signal.signal(signal.SIGXCPU, on_xcpu)
        run.ballast = bytearray(4 * 1024 * 1024)  # freed before reporting, so a MemoryError can still be reported
    except BaseException as e:  # setup failed: not the program's fault
        run.finish({"status": "setup-error", "message": f"{type(e).__name__}: {e}"[:500]})
        return
    report: dict[str, Any] = {"status": "ok", "message": "", "traceback": "", "line": 0}
    try:
        _apply_limits(limits)
    except BaseException as e:  # pragma: no cover - e.g. a limit the platform refuses
        run.finish({"status": "setup-error", "message": f"limits: {type(e).__name__}: {e}"[:500]})
        return
    # the collector ignores what the runner left (no traversal, no copy-on-write of its heap) and
    # starts every program with the same counts (the runner's history differs)
    gc.freeze()
    gc.collect()
    error = _exec_all(compiled_lib + [defs], namespace, run.tracer)
    if error is None:
        for name, value in list(namespace.items()):
            code = getattr(value, "__code__", None) if callable(value) else None
            if name not in api and code is not None and code.co_filename.startswith(("<library:", "<program>")):
                namespace[name] = _tracked(name, value, run.counts)
        error = _exec_all([main], namespace, run.tracer)
    if error is not None:  # the program's failure, whatever it is
        run.ballast = None
        namespace.clear()
        traceback.clear_frames(error.__traceback__)  # the program's locals, e.g. what filled the memory
        gc.collect()
        tb, line = _excerpt(error)
        report.update(status=_classify(error), message=f"{type(error).__name__}: {error}"[:500], traceback=tb,
                      line=line)
        error = None
    run.stopping = True  # a late SIGXCPU no longer interrupts anything
    signal.signal(signal.SIGXCPU, signal.SIG_IGN)
    run.ballast = None
    namespace.clear()
    run.finish(report)


def probe_limits(limits: dict[str, Any]) -> bytes:
    """Test request: apply the limits, then try (as trusted code) to open a file, a socket, to
    allocate twice the memory limit and to signal the runner; report what happened, with the
    child's session and the seccomp outcome. Shows the OS layer works on its own."""
    import socket

    results: dict[str, str] = {"seccomp": _apply_limits(limits)}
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
    try:
        os.kill(os.getppid(), 0)
        results["signal_parent"] = "allowed"
    except OSError as e:
        results["signal_parent"] = f"blocked: errno {e.errno}"
    results["own_session"] = str(os.getsid(0) == os.getpid() == os.getpgrp())
    return json.dumps(results, sort_keys=True).encode("utf-8")


# ----------------------------------------------------------------------------- the runner process
#
# ``python -m ada.baselines.sandbox_child`` is the runner ("zygote"): a single-threaded process, in
# its own session (started with ``start_new_session``), that preloads the simulators, then for each
# request read from stdin (4-byte length + pickle, written by the trusted parent) forks ONE child
# that moves to a new session, limits itself, runs the program and writes its JSON report to a
# fresh pipe; the runner enforces the wall-clock safety net (SIGKILL to the child's process group),
# collects the exit status and CPU time and answers on stdout (4-byte length + JSON). It never
# executes generated code itself and never unpickles anything a child wrote.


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
    _preload(request["api"])
    r, w = os.pipe()
    t0 = time.monotonic()
    pid = os.fork()
    if pid == 0:  # the child
        try:
            os.setsid()  # own session and process group: a group-wide signal reaches only the child
            os.close(r)
            devnull = os.open(os.devnull, os.O_RDWR)
            for fd in (0, 1, 2):
                os.dup2(devnull, fd)
            os.close(devnull)
            if request.get("probe"):
                _write_all(w, probe_limits(limits))
            else:
                run_request(request, w)
        finally:
            os._exit(0)
    os.close(w)
    chunks: list[bytes] = []
    size = 0
    note = ""
    deadline = t0 + float(limits["wall_seconds"])
    cap = int(limits["max_report_bytes"])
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
        for kill in (os.killpg, os.kill):  # the child's group (it is its leader), then the child itself
            try:
                kill(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
    _, status, usage = os.wait4(pid, 0)
    code = os.waitstatus_to_exitcode(status)
    report = b"".join(chunks).decode("utf-8", errors="replace") if not note and chunks else None
    return {"report": report, "exit": code, "note": note, "wall": time.monotonic() - t0,
            "cpu": usage.ru_utime + usage.ru_stime}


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


__all__ = ["SandboxImportError", "block_signals", "probe_limits", "run_request", "safe_builtins", "serve",
           "step_tracer"]


if __name__ == "__main__":
    import ctypes  # noqa: F401  (preload: the children install their seccomp filter with it)

    # both simulators at start: an import at the first ALFRED request would change the heap every
    # later child inherits, hence where a memory-hungry program meets the address-space limit
    for _api in ("minecraft", "alfred"):
        try:
            _preload(_api)
        except ImportError:  # pragma: no cover - ALFRED's optional parts missing
            pass
    serve()
