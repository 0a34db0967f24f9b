"""The ten probes of issue #32, rerun as their reporter ran them: the same ``ada`` commands, each a
process of its own, in a scratch folder.

Each probe is counted on four figures that must all be 0: tracebacks printed, files overwritten
that ada did not write, requests asked twice after damage to the cache that can be detected, and
credentials seen on disk or on the screen. The LLM is the simulated model — **a TEST DOUBLE, not an
LLM** — in process (``--llm simulated``) or behind its OpenAI-compatible HTTP endpoint
(``ada.llm.SimulatedServer``), which counts the requests it is asked.

    .venv/bin/python benchmarks/reliability_probes.py          # ~1 min on 2 cores

Prints one row per probe and exits 1 if any figure is not 0 or any probe's expectation failed.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ADA = [sys.executable, "-c", "import sys; sys.argv[0] = 'ada'; from ada.__main__ import main; main()"]
SECRET = "hunter2-s3cret-t0ken"  # planted in URLs and the environment: it must appear nowhere


@dataclass
class Probe:
    name: str
    tracebacks: int = 0
    overwritten: int = 0
    asked_twice: int = 0
    secrets: int = 0
    failed: list[str] = field(default_factory=list)
    commands: int = 0


def ada(probe: Probe, *args: str, cwd: Path, env: dict | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    probe.commands += 1
    full = {**os.environ, **(env or {})}
    r = subprocess.run([*ADA, *args], cwd=cwd, env=full, capture_output=True, text=True, timeout=timeout)
    out = r.stdout + r.stderr
    if "Traceback" in out:
        probe.tracebacks += 1
    if SECRET in out:
        probe.secrets += 1
    r.output = out  # type: ignore[attr-defined]
    return r


def expect(probe: Probe, ok: bool, what: str) -> None:
    if not ok:
        probe.failed.append(what)


def digest(root: Path) -> dict[str, str]:
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


def secrets_on_disk(root: Path) -> int:
    return sum(1 for p in root.rglob("*") if p.is_file() and SECRET.encode() in p.read_bytes())


LEARN = ("learn", "mining", "--llm", "simulated", "--limit", "3", "--iterations", "1")


def p1_record(w: Path) -> Probe:
    p = Probe("1. --record onto another run's cassette")
    r = ada(p, *LEARN, "--out", "a", "--record", "t.json.gz", cwd=w)
    expect(p, r.returncode == 0, "first run")
    before = (w / "t.json.gz").read_bytes()
    r = ada(p, "learn", "crafting", "--llm", "simulated", "--limit", "1", "--iterations", "1", "--out", "b",
            "--record", "t.json.gz", cwd=w)
    expect(p, r.returncode == 2 and "would replace it" in r.output, "refused")
    p.overwritten += (w / "t.json.gz").read_bytes() != before
    (w / "folder").mkdir()
    r = ada(p, *LEARN, "--out", "c", "--record", "folder", cwd=w)
    expect(p, r.returncode == 2 and "is a directory" in r.output, "a folder refused")
    return p


def p2_out(w: Path) -> Probe:
    p = Probe("2. --out (learn, export) into a folder that is not a run")
    mine = w / "mine"
    (mine / "iterations" / "0").mkdir(parents=True)
    for f, text in (("library.pddl", "mine"), ("summary.json", "{}"), ("iterations/0/tasks.json", "[]")):
        (mine / f).write_text(text)
    before = digest(mine)
    r = ada(p, *LEARN, "--out", "mine", cwd=w)
    expect(p, r.returncode == 2, "learn refused")
    (mine / "domain.pddl").write_text("my domain")
    before = digest(mine)
    r = ada(p, "export", "mining", "--out", "mine", "--limit", "2", cwd=w)
    expect(p, r.returncode == 2, "export refused")
    p.overwritten += sum(1 for k, v in before.items() if digest(mine).get(k) != v)
    return p


def _endpoint():
    from ada.envs.registry import oracle_for
    from ada.runs.learning import resolve_setup
    from ada.llm import SimulatedBackend, SimulatedServer

    setup = resolve_setup("mining", llm="simulated", source="generated", limit=3)
    return SimulatedServer(SimulatedBackend(oracle_for(setup.benchmark, setup.tasks, setup.check_station), seed=0))


def p3_cache(w: Path) -> Probe:
    p = Probe("3. resume with a 0-byte, deleted or emptied cache")
    with _endpoint() as srv:
        r = ada(p, "learn", "mining", "--llm", srv.spec(), "--limit", "3", "--iterations", "1", "--out", "r", cwd=w)
        expect(p, r.returncode == 0, "first run")
        for damage in ("truncate", "delete", "empty"):
            d = w / f"r-{damage}"
            shutil.copytree(w / "r", d)
            cache = d / "llm-cache.sqlite"
            if damage == "truncate":
                cache.write_bytes(b"")
            elif damage == "delete":
                cache.unlink()
            else:
                with sqlite3.connect(cache) as c:
                    c.execute("DELETE FROM completions")
            srv.reset_counters()
            r = ada(p, "learn", "--resume", str(d), "--iterations", "2", cwd=w)
            expect(p, r.returncode == 2, f"{damage}: refused")
            p.asked_twice += srv.requests_seen
    return p


def p4_port(w: Path) -> Probe:
    p = Probe("4. resume after the server moved to another port")
    with _endpoint() as a:
        r = ada(p, "learn", "mining", "--llm", a.spec(), "--limit", "3", "--iterations", "1", "--out", "r", cwd=w)
        expect(p, r.returncode == 0, "first run")
    answered = {}
    with sqlite3.connect(w / "r" / "llm-cache.sqlite") as c:
        answered = {k for (k,) in c.execute("SELECT key FROM completions WHERE kind = 'goal'")}
        c.execute("DELETE FROM completions WHERE kind = 'goal'")  # killed before its goal answers came
    shutil.rmtree(w / "r" / "iterations")
    with _endpoint() as b:
        r = ada(p, "learn", "--resume", "r", "--llm", b.spec(), cwd=w)
        expect(p, r.returncode == 0 and b.requests_seen > 0, "resumed at the new port")
        with sqlite3.connect(w / "r" / "llm-cache.sqlite") as c:
            rows = {k for (k,) in c.execute("SELECT key FROM completions WHERE kind = 'goal'")}
        expect(p, rows == answered, "asked exactly what was lost")
        r = ada(p, "learn", "--resume", "r", "--llm", b.spec(model="another-model"), cwd=w)
        expect(p, r.returncode == 2, "another model refused")
    return p


def p5_sandbox(w: Path) -> Probe:
    p = Probe("5. Code Policy sandbox escapes (static check)")
    sys.path.insert(0, str(ROOT / "tests"))
    from test_baselines_code_check import ESCAPES  # noqa: E402  (the escapes the tests hold)

    from ada.baselines.code_check import check_program
    from ada.baselines.sandbox import child_environment

    for src, kind in ESCAPES:
        expect(p, kind in {v.kind for v in check_program(src, api_names=("move_to",))}, f"blocked: {src[:30]!r}")
    os.environ["MY_SECRET_TOKEN"] = SECRET
    p.secrets += SECRET in repr(child_environment())
    p.commands += len(ESCAPES)
    return p


def p6_credentials(w: Path) -> Probe:
    p = Probe("6. credentials inside the --llm URL")
    for spec in (f"openai:gpt-4o-mini@http://me:{SECRET}@127.0.0.1:9/v1",
                 f"openai:gpt-4o-mini@http://127.0.0.1:9/v1?api_key={SECRET}",
                 f"openai:gpt-4o-mini@http://127.0.0.1:9/v1?token={SECRET}"):
        r = ada(p, "learn", "mining", "--llm", spec, "--limit", "1", "--out", "r6", cwd=w)
        expect(p, r.returncode == 2, "refused")
    r = ada(p, "learn", "mining", "--llm", "simulated:0?concurency=4", "--limit", "1", "--out", "r6", cwd=w)
    expect(p, r.returncode == 2 and "unknown option" in r.output, "a misspelt option refused")
    p.secrets += secrets_on_disk(w)
    return p


BAD_DOMAIN = """(define (domain d) (:requirements :strips :typing) (:types box)
 (:predicates (p ?x - box) (q))
 (:action a :parameters (?x - box) :precondition (p ?x) :effect (and (flying ?x) (q ?x ?x) (p lid))))"""


def p7_domain(w: Path) -> Probe:
    p = Probe("7. ada plan on a domain that does not fit itself")
    (w / "d.pddl").write_text(BAD_DOMAIN)
    (w / "p.pddl").write_text("(define (problem pp) (:domain other) (:objects b1 - box) (:init (p b1)) (:goal (q)))")
    for planner in ("lifted", "fd", "up", "auto"):
        r = ada(p, "plan", "d.pddl", "p.pddl", "--planner", planner, cwd=w)
        expect(p, r.returncode == 2 and "does not fit its own declarations" in r.output, f"{planner} refused")
    return p


def p8_finished(w: Path) -> Probe:
    p = Probe("8. resume of a finished run with a damaged file")
    r = ada(p, *LEARN, "--out", "f", cwd=w)
    expect(p, r.returncode == 0, "first run")
    for name, damage in (("library.pddl", "cut"), ("library.pddl", "delete"), ("summary.json", "delete"),
                         ("iterations/0/library.pddl", "cut"), ("iterations/0/audit.json", "shape")):
        d = w / f"f-{name.replace('/', '-')}-{damage}"
        shutil.copytree(w / "f", d)
        f = d / name
        if damage == "delete":
            f.unlink()
        elif damage == "cut":
            f.write_text(f.read_text()[: len(f.read_text()) // 2])
        else:
            f.write_text('{"library": 3}')
        r = ada(p, "learn", "--resume", str(d), cwd=w)
        expect(p, r.returncode == 2, f"{name} {damage}: refused")
    return p


def p9_hazards(w: Path) -> Probe:
    p = Probe("9. /dev/zero, 2 MB of parentheses")
    (w / "d9.pddl").write_text("(define (domain d) (:predicates (q)) (:action a :parameters () :precondition () :effect (q)))")
    r = ada(p, "plan", "d9.pddl", "/dev/zero", cwd=w, timeout=60)
    expect(p, r.returncode == 2 and "larger than ada reads" in r.output, "/dev/zero refused")
    (w / "paren.pddl").write_text("(" * 2_000_000)
    t0 = time.perf_counter()
    r = ada(p, "plan", "paren.pddl", "paren.pddl", cwd=w, timeout=60)
    took = time.perf_counter() - t0
    expect(p, r.returncode == 2, "parentheses refused")
    p.failed += [] if took < 10 else [f"2 MB of '(' took {took:.0f} s"]
    p.note = f"2 MB of '(': {took:.1f} s"  # type: ignore[attr-defined]
    return p


def p10_tracebacks(w: Path) -> Probe:
    p = Probe("10. the tracebacks: nesting, paths, damaged files, races, Ctrl-C")
    deep = "(define (domain d) (:predicates " + "(" * 600 + ")" * 600 + "))"
    (w / "deep.pddl").write_text(deep)
    r = ada(p, "plan", "deep.pddl", "deep.pddl", cwd=w)
    expect(p, r.returncode == 2 and "nested deeper" in r.output, "deep nesting in plan")
    (w / "deep-ops.pddl").write_text("(:action a :parameters () :precondition " + "(and " * 600 + ")" * 600
                                     + " :effect (and))")
    r = ada(p, "audit", "deep-ops.pddl", "--benchmark", "mining", cwd=w)
    expect(p, r.returncode == 2 and "nested deeper" in r.output, "deep nesting in audit")
    (w / "problems").mkdir()
    (w / "problems" / "p1.pddl").write_text(deep)
    r = ada(p, "learn", "--domain", "deep.pddl", "--problems", "problems", "--llm", "simulated", "--out", "rd", cwd=w)
    expect(p, r.returncode == 2, "deep nesting in learn --domain")
    (w / "afile").write_text("x")
    for out in ("afile", "/proc/ada-probe", "/sys/ada-probe"):
        r = ada(p, *LEARN, "--out", out, cwd=w)
        expect(p, r.returncode == 2, f"--out {out}")
    r = ada(p, *LEARN, "--out", "r10", "--record", "/proc/ada-probe.json", cwd=w)
    expect(p, r.returncode == 2 and not (w / "r10").exists(), "--record at an impossible path")
    r = ada(p, *LEARN, "--out", "r10", cwd=w)
    (w / "r10" / "iterations" / "0" / "state.json").write_text('{"iteration": "two"')
    r = ada(p, "audit", "r10", cwd=w)
    expect(p, r.returncode != 0, "ada audit RUN with a damaged state.json")
    r = ada(p, *LEARN, "--out", "r11", cwd=w)
    cfg = json.loads((w / "r11" / "config.json").read_text())
    cfg["setup"]["limit"] = "ten"
    (w / "r11" / "config.json").write_text(json.dumps(cfg))
    r = ada(p, "learn", "--resume", "r11", cwd=w)
    expect(p, r.returncode == 2 and "setup.limit" in r.output, "config.json with limit 'ten'")
    for k in range(8):  # two ada learn into one --out at once
        procs = [subprocess.Popen([*ADA, *LEARN, "--out", f"race{k}"], cwd=w, stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, text=True) for _ in range(2)]
        outs = [pr.communicate(timeout=300)[0] for pr in procs]
        p.commands += 2
        p.tracebacks += sum("Traceback" in o for o in outs)
        expect(p, sorted(pr.returncode for pr in procs) == [0, 2], f"race {k}: one run, one refusal")
        expect(p, not [f for f in (w / f"race{k}").rglob("*.tmp")], f"race {k}: no temporary file left")
    for delay in (0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2):  # Ctrl-C in the first second
        pr = subprocess.Popen([*ADA, *LEARN, "--out", f"int{delay}"], cwd=w, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True,
                              preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        time.sleep(delay)
        pr.send_signal(signal.SIGINT)
        out = pr.communicate(timeout=120)[0]
        p.commands += 1
        p.tracebacks += "Traceback" in out
        expect(p, pr.returncode in (0, 130), f"Ctrl-C at {delay} s: exit {pr.returncode}")
    return p


PROBES = (p1_record, p2_out, p3_cache, p4_port, p5_sandbox, p6_credentials, p7_domain, p8_finished, p9_hazards,
          p10_tracebacks)


def main() -> int:
    os.environ.pop("OPENAI_API_KEY", None)
    t0 = time.perf_counter()
    rows = []
    with tempfile.TemporaryDirectory(prefix="ada-probes-") as tmp:
        for fn in PROBES:
            w = Path(tmp) / fn.__name__
            w.mkdir()
            t = time.perf_counter()
            pr = fn(w)
            pr.secrets += secrets_on_disk(w)
            rows.append((pr, time.perf_counter() - t))
    print("| probe | commands | tracebacks | files overwritten | asked twice | credentials seen | expectations | s |")
    print("|---|---|---|---|---|---|---|---|")
    bad = 0
    for pr, s in rows:
        verdict = "all met" if not pr.failed else "FAILED: " + "; ".join(pr.failed)
        note = getattr(pr, "note", "")
        print(f"| {pr.name} | {pr.commands} | {pr.tracebacks} | {pr.overwritten} | {pr.asked_twice} | {pr.secrets} | "
              f"{verdict}{' (' + note + ')' if note else ''} | {s:.0f} |")
        bad += pr.tracebacks + pr.overwritten + pr.asked_twice + pr.secrets + len(pr.failed)
    print(f"\n{len(rows)} probes, {sum(pr.commands for pr, _ in rows)} commands, {time.perf_counter() - t0:.0f} s: "
          + ("every figure 0, every expectation met" if not bad else f"{bad} problem(s)"))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
