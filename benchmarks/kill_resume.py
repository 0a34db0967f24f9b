"""Resume as if never stopped: kill ``ada learn`` at seeded points, resume it, compare with a run
that was never stopped.

Every run talks to the simulated model (a TEST DOUBLE, not an LLM) behind its local
OpenAI-compatible endpoint (``--llm openai:MODEL@URL`` from ``SimulatedServer.spec()``), which
counts every request it receives. A kill point is one of

- ``request:K`` — the endpoint holds its K-th request (and every later one): the kill lands in the
  middle of a batch, with the other requests of the batch in flight;
- ``progress:LINE`` — the kill follows the progress line ``LINE`` (e.g. ``iteration 0: plan 3/8``):
  it lands during planning and execution, between LLM steps;
- ``write:N`` — the process kills itself just before its N-th ``os.replace`` (the rename of an
  atomic write, the cache's canonical rewrite, the journal's rewrite): it lands while an
  iteration's files are being written, with the temporary file of the N-th write on disk.

At the kill point the endpoint stops answering, waits until every answer it gave has reached the
run directory (cache or receipt journal: an answer the process never received cannot be kept by
anything), then the process gets SIGKILL (or SIGINT: then the held requests are answered, and the
process must exit 130 with the resume hint). ``ada learn --resume RUN`` then finishes the run. Per
point the harness checks that

- the run directory is byte-identical to the uninterrupted run's (cache and token counts included);
- no (request key, sample) answered before the kill was asked again, and every answer the
  uninterrupted run got was asked exactly once over the killed run and its resume.

    .venv/bin/python benchmarks/kill_resume.py                      # 20 points on the default ada learn
    .venv/bin/python benchmarks/kill_resume.py --small --points 5   # the CI scenario (tests/test_resume_kill.py, slow)
    .venv/bin/python benchmarks/kill_resume.py --tiny --at request:9    # the quick test's one point
    .venv/bin/python benchmarks/kill_resume.py --small --at write:17 request:5:INT "progress:iteration 0: plan 3/4 (solved 3)"

Figures measured on this machine: docs/reliability.md.

The ``ada`` the children run is a copy of ``ada/`` taken at the start (``--no-freeze``: the working
tree), so that edits made while a long campaign runs cannot make the reference and the killed runs
differ. Exit status 1 if any point fails.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from ada.llm.simulated.behaviour import request_id  # noqa: E402
from ada.llm.simulated.server import DROP, SimulatedServer  # noqa: E402

# The child: ``ada`` itself, with os.replace counted (ADA_KR_COUNT=FILE) or turned into a SIGKILL
# just before its N-th call (ADA_KR_KILL_AT_REPLACE=N). Nothing else is changed.
CHILD = r"""
import atexit, os, signal, sys
_kill_at = int(os.environ.get("ADA_KR_KILL_AT_REPLACE") or 0)
_count_file = os.environ.get("ADA_KR_COUNT")
_real = os.replace
_n = [0]
def _replace(src, dst, *a, **k):
    _n[0] += 1
    if _n[0] == _kill_at:
        os.kill(os.getpid(), signal.SIGKILL)
    return _real(src, dst, *a, **k)
os.replace = _replace
if _count_file:
    atexit.register(lambda: open(_count_file, "w").write(str(_n[0])))
sys.argv = ["ada", *sys.argv[1:]]
from ada.cli import main
main()
"""

_RID = re.compile(r"^(?P<kind>[^:]+):(?P<key>.*)@(?P<it>\d+)#(?P<k>\d+)(?:x(?P<n>\d+))?$")


def samples_of(rid: str) -> list[tuple[str, str, int, int]]:
    """The (kind, key, iteration, sample) ids a request id of the endpoint asks for."""
    m = _RID.match(rid)
    if m is None:
        return [("untagged", rid, 0, 0)]
    k0, n = int(m["k"]), int(m["n"] or 1)
    return [(m["kind"], m["key"], int(m["it"]), k) for k in range(k0, k0 + n)]


def kept_samples(run: Path) -> set[tuple[str, str, int, int]]:
    """Every answer the run directory holds: rows of the sqlite cache and of the receipt journal."""
    out: set[tuple[str, str, int, int]] = set()
    db = run / "llm-cache.sqlite"
    if db.exists():
        for _ in range(50):
            try:
                conn = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5)
                try:
                    rows = conn.execute("SELECT kind, tag_key, iteration, sample FROM completions").fetchall()
                finally:
                    conn.close()
                out |= {(r[0], r[1], int(r[2]), int(r[3])) for r in rows}
                break
            except sqlite3.Error:  # being written or replaced this instant: read again
                time.sleep(0.1)
    journal = run / "llm-cache.sqlite.pending.jsonl"
    if journal.exists():
        for line in journal.read_bytes().splitlines():
            try:
                row = json.loads(line)["row"]
                out.add((row[4], row[5], int(row[6]), int(row[2])))
            except (ValueError, KeyError, TypeError, IndexError):
                continue
    return out


class KillSwitchServer(SimulatedServer):
    """The simulated endpoint with a kill switch: from the ``hold_at``-th request of a phase on (or
    once :meth:`hold` is called) requests are held unanswered until :meth:`release`."""

    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self._ks = threading.Lock()
        self.arm(None)

    def arm(self, hold_at: int | None) -> None:
        self.reset_counters()
        with self._ks:
            self.hold_at = hold_at
            self.arrived = 0
            self.answering = 0
            self.holding = False
            self.held: list[str] = []
            self.triggered = threading.Event()
            self._release = threading.Event()
            self._answer_held = False

    def hold(self) -> None:
        with self._ks:
            self.holding = True

    def release(self, answer: bool) -> None:
        """Let the held requests go: answered (``answer``) or dropped."""
        self._answer_held = answer
        self._release.set()

    def quiet(self) -> bool:
        with self._ks:
            return self.answering == 0

    def respond(self, body):
        with self._ks:
            self.arrived += 1
            if self.hold_at is not None and self.arrived >= self.hold_at:
                self.holding = True
            held = self.holding
            if held:
                self.held.append(request_id(body))
            else:
                self.answering += 1
        if held:
            self.triggered.set()
            self._release.wait(600)
            return super().respond(body) if self._answer_held else DROP
        try:
            return super().respond(body)
        finally:
            with self._ks:
                self.answering -= 1


@dataclass(frozen=True)
class Scenario:
    """Which ``ada learn`` is killed: the benchmark's generated tasks, seed, task limit, iterations."""

    benchmark: str = "mining"
    seed: int = 0
    limit: int | None = None
    iterations: int | None = None
    model_seed: int = 0

    def tasks(self):
        from ada.envs.registry import load_tasks

        return load_tasks(self.benchmark, source="generated", seed=self.seed)[:self.limit]

    def server(self) -> KillSwitchServer:
        from ada.envs.registry import oracle_for
        from ada.llm import SimulatedBackend

        return KillSwitchServer(SimulatedBackend(oracle_for(self.benchmark, self.tasks()), seed=self.model_seed))

    def args(self, spec: str, out: Path) -> list[str]:
        a = ["learn", self.benchmark, "--llm", spec, "--out", str(out)]
        if self.seed:
            a += ["--seed", str(self.seed)]
        if self.limit is not None:
            a += ["--limit", str(self.limit)]
        if self.iterations is not None:
            a += ["--iterations", str(self.iterations)]
        return a


SMALL = Scenario(seed=8, limit=4, iterations=2, model_seed=8)
"""2 iterations on 4 generated Mining tasks (iteration 0 leaves one task for iteration 1)."""
TINY = Scenario(seed=8, limit=2, iterations=1, model_seed=8)
"""1 iteration on 2 generated Mining tasks (the quick test: tests/test_resume_kill.py)."""
DEFAULT = Scenario()
"""The default ``ada learn`` (Mining, 100 generated tasks, 2 iterations, seed 0)."""


@dataclass
class Child:
    rc: int
    stdout: str
    stderr: str
    seconds: float


_CHILD_ENV: dict[str, str] = {}
"""Set by :func:`freeze_code`: the children import a frozen copy of ``ada``."""


def freeze_code(work: Path) -> Path:
    """Copy ``ada/`` into ``work/src`` and make every child import that copy, so that edits to the
    working tree during a long campaign cannot make the reference and the killed runs differ."""
    from ada.io.paths import data_root

    src = work / "src"
    if src.exists():
        shutil.rmtree(src)
    shutil.copytree(ROOT / "ada", src / "ada", ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    _CHILD_ENV.update(PYTHONPATH=str(src), ADA_DATA=str(data_root()))
    return src


def _spawn(args: list[str], cwd: Path, env: dict[str, str]) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", CHILD, *args], cwd=cwd, env={**os.environ, **_CHILD_ENV, **env,
                            "PYTHONUNBUFFERED": "1", "COLUMNS": "200"},
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def run_child(args: list[str], cwd: Path, env: dict[str, str] | None = None) -> Child:
    t0 = time.perf_counter()
    p = _spawn(args, cwd, env or {})
    out, err = p.communicate()
    return Child(p.returncode, out, err, time.perf_counter() - t0)


def tree(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


@dataclass
class Reference:
    tree: dict[str, bytes]
    answers: Counter
    requests: int
    replaces: int
    plan_lines: list[str]
    seconds: float


def reference_run(server: KillSwitchServer, sc: Scenario, work: Path) -> Reference:
    out, count = work / "reference", work / "replaces.txt"
    server.arm(None)
    c = run_child(sc.args(server.spec(), out), work, {"ADA_KR_COUNT": str(count)})
    if c.rc != 0:
        raise RuntimeError(f"the uninterrupted run failed (exit {c.rc}):\n{c.stdout[-2000:]}\n{c.stderr[-3000:]}")
    lines = [ln for ln in c.stdout.splitlines() if re.match(r"iteration \d+: plan \d+/\d+", ln)]
    return Reference(tree(out), Counter(server.answers_by_key), server.requests_seen, int(count.read_text()),
                     lines, c.seconds)


@dataclass(frozen=True)
class KillPoint:
    kind: str  # request | progress | write
    at: int | str
    sig: str = "KILL"  # KILL | INT

    def __str__(self) -> str:
        return f"SIG{self.sig} at {self.kind} {self.at}"


def kill_points(ref: Reference, n: int, seed: int, *, sigint: int = 1) -> list[KillPoint]:
    """``n`` seeded kill points spread over the three kinds (the first ``sigint`` request points use
    SIGINT: the first of them lands in the first batch, before anything is committed)."""
    rng = random.Random(seed)
    kinds = ["request", "progress", "write"]
    points: list[KillPoint] = []
    for i in range(n):
        kind = kinds[i % 3] if ref.plan_lines else ("request", "write")[i % 2]
        if kind == "request":
            at = rng.randint(1, ref.requests)
        elif kind == "progress":
            at = rng.choice(ref.plan_lines)
        else:
            at = rng.randint(1, ref.replaces)
        points.append(KillPoint(kind, at))
    if sigint:
        first_batch = max(2, min(ref.requests, 4))
        points[0] = KillPoint("request", rng.randint(2, first_batch), "INT")
    return points


@dataclass
class PointResult:
    point: KillPoint
    killed: bool
    rc_killed: int
    answered_before: int
    held: int
    answered_after: int
    repeated: list[str]
    missing: list[str]
    asked_twice: list[str]
    differing: list[str]
    resume_rc: int
    resumed_with: str
    problems: list[str] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return not (self.problems or self.repeated or self.missing or self.asked_twice or self.differing)

    def line(self) -> str:
        return (f"{str(self.point):44s} {'ok  ' if self.ok else 'FAIL'} answered before kill {self.answered_before:4d}"
                f" (held {self.held}), after resume {self.answered_after:4d}; repeated {len(self.repeated)}; "
                f"byte-identical {'yes' if not self.differing else 'NO: ' + ', '.join(self.differing[:5])}; "
                f"{self.resumed_with} ({self.seconds:.0f}s)" + ("".join(f"\n    ! {p}" for p in self.problems)))


def _wait(cond, timeout: float, step: float = 0.05) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(step)
    return cond()


def run_point(server: KillSwitchServer, sc: Scenario, ref: Reference, point: KillPoint, work: Path) -> PointResult:
    t0 = time.perf_counter()
    out = work / "run"
    if out.exists():
        shutil.rmtree(out)
    problems: list[str] = []
    server.arm(point.at if point.kind == "request" else None)
    env = {"ADA_KR_KILL_AT_REPLACE": str(point.at)} if point.kind == "write" else {}
    p = _spawn(sc.args(server.spec(), out), work, env)
    lines: list[str] = []
    seen_line = threading.Event()

    def read() -> None:
        for ln in p.stdout:  # type: ignore[union-attr]
            lines.append(ln.rstrip("\n"))
            if point.kind == "progress" and ln.rstrip("\n") == point.at:
                server.hold()
                seen_line.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    err_chunks: list[str] = []
    err_reader = threading.Thread(target=lambda: err_chunks.append(p.stderr.read()), daemon=True)  # type: ignore[union-attr]
    err_reader.start()
    trigger = server.triggered if point.kind == "request" else seen_line
    killed = False
    if point.kind in ("request", "progress"):
        while p.poll() is None and not trigger.wait(0.1):
            pass
        if trigger.is_set() and p.poll() is None:
            server.hold()
            if not _wait(server.quiet, 120):
                problems.append("the endpoint never finished the answers in flight")
            answered = {s for rid in server.answers_by_key for s in samples_of(rid)}
            if not _wait(lambda: answered <= kept_samples(out) or p.poll() is not None, 300, 0.2):
                lost = sorted(answered - kept_samples(out))
                problems.append(f"{len(lost)} answer(s) given were not kept in the run directory: {lost[:3]}")
            if p.poll() is None:
                os.kill(p.pid, signal.SIGINT if point.sig == "INT" else signal.SIGKILL)
                killed = True
            server.release(answer=point.sig == "INT")
    try:
        rc = p.wait(timeout=900)
    except subprocess.TimeoutExpired:
        p.kill()
        rc = p.wait()
        problems.append("the killed process did not end")
    server.release(answer=False)
    reader.join(10)
    err_reader.join(10)
    stderr = "".join(err_chunks)
    if point.kind == "write":
        killed = rc == -signal.SIGKILL
    if not killed:
        problems.append(f"the kill point was not reached (exit {rc})")
    if point.sig == "INT" and killed:
        text = "\n".join(lines)
        if rc != 130:
            problems.append(f"SIGINT: exit {rc}, expected 130")
        if "Traceback" in stderr or "Traceback" in text:
            problems.append("SIGINT printed a traceback:\n" + stderr[-2000:])
        if f"ada learn --resume {out}" not in text:
            problems.append(f"SIGINT: no resume hint; printed: {text[-300:]!r}")
    before = Counter(server.answers_by_key)
    held = len(server.held)
    answered_before = {s for rid in before for s in samples_of(rid)}
    if rc not in (-signal.SIGKILL, 130) and killed:
        problems.append(f"killed run: exit {rc}: {stderr[-1500:]}")

    # resume (a run killed before its config.json was complete is started again, as a user would)
    server.arm(None)
    if (out / "config.json").exists():
        resumed_with = "resumed"
        c = run_child(["learn", "--resume", str(out)], work)
    else:
        resumed_with = "started again (no config.json yet)"
        c = run_child(sc.args(server.spec(), out), work)
    if c.rc != 0:
        problems.append(f"resume: exit {c.rc}: {c.stdout[-800:]} {c.stderr[-2000:]}")
    if "Traceback" in c.stderr:
        problems.append("resume printed a traceback")
    after = Counter(server.answers_by_key)
    asked_after = Counter(server.requests_by_key)
    repeated = sorted(rid for rid in asked_after if set(samples_of(rid)) & answered_before)
    total: Counter = Counter()
    for counts in (before, after):
        for rid, n in counts.items():
            for s in samples_of(rid):
                total[s] += n
    wanted = {s for rid in ref.answers for s in samples_of(rid)}
    missing = sorted(map(str, wanted - set(total)))
    twice = sorted(str(s) for s, n in total.items() if n > 1)
    got = tree(out) if out.exists() else {}
    differing = sorted(k for k in set(got) | set(ref.tree) if got.get(k) != ref.tree.get(k))
    return PointResult(point, killed, rc, len(answered_before), held, sum(len(samples_of(r)) * n for r, n in after.items()),
                       repeated, missing, twice, differing, c.rc, resumed_with, problems, time.perf_counter() - t0)


def campaign(sc: Scenario, n_points: int, seed: int, work: Path, log=print, explicit=None) -> tuple[Reference, list[PointResult]]:
    with sc.server() as server:
        ref = reference_run(server, sc, work)
        log(f"uninterrupted run: {ref.requests} requests to the endpoint ({sum(ref.answers.values())} answered), "
            f"{ref.replaces} atomic renames, {len(ref.tree)} files, {ref.seconds:.0f}s")
        points = explicit if explicit is not None else kill_points(ref, n_points, seed)
        results = []
        for pt in points:
            r = run_point(server, sc, ref, pt, work)
            log(r.line())
            results.append(r)
    return ref, results


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--points", type=int, default=20, help="kill points (default 20: 19 SIGKILL, 1 SIGINT)")
    ap.add_argument("--seed", type=int, default=17, help="seed of the kill points")
    ap.add_argument("--small", action="store_true", help="the CI scenario: 4 tasks, seed 8, 2 iterations")
    ap.add_argument("--tiny", action="store_true", help="the quick test's scenario: 2 tasks, seed 8, 1 iteration")
    ap.add_argument("--at", nargs="*", default=None, help="explicit points instead: KIND:AT[:INT], e.g. write:17 request:5:INT")
    ap.add_argument("--work", type=Path, default=None, help="work folder (default: a temporary one)")
    ap.add_argument("--no-freeze", action="store_true", help="children import the working tree's ada, not a "
                                                              "copy taken at the start")
    a = ap.parse_args(argv)
    sc = TINY if a.tiny else SMALL if a.small else DEFAULT
    explicit = None
    if a.at is not None:
        explicit = []
        for spec in a.at:
            kind, at, *sig = spec.split(":", 2) if not spec.startswith("progress:") else ("progress", spec[9:])
            if kind not in ("request", "progress", "write") or (kind != "progress" and not at.isdigit()) or \
                    (sig and sig[0] not in ("KILL", "INT")):
                ap.error(f"--at {spec!r}: expected request:K[:INT], write:N[:INT] or progress:LINE")
            explicit.append(KillPoint(kind, int(at) if kind != "progress" else at, sig[0] if sig else "KILL"))
    work = a.work or Path(tempfile.mkdtemp(prefix="ada-kill-resume-"))
    work.mkdir(parents=True, exist_ok=True)
    if not a.no_freeze:
        freeze_code(work)
    print(f"scenario: ada {' '.join(sc.args('SIMULATED-ENDPOINT', Path('RUN')))}  (simulated model: a test double)")
    t0 = time.perf_counter()
    ref, results = campaign(sc, a.points, a.seed, work, explicit=explicit)
    bad = [r for r in results if not r.ok]
    kinds = Counter(r.point.kind + ("/INT" if r.point.sig == "INT" else "") for r in results)
    again = sum(len(r.repeated) for r in results)
    print(f"{len(results)} kill points ({', '.join(f'{k} {v}' for k, v in sorted(kinds.items()))}): "
          f"{len(results) - len(bad)} resumed byte-identical with no repeated request, {len(bad)} failed; "
          f"answers received before the kills {sum(r.answered_before for r in results)}, asked again {again} "
          f"({(time.perf_counter() - t0) / 60:.0f} min)")
    if a.work is None:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
