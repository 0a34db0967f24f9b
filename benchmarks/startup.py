"""Start-up: the whole ``ada`` process, wall clock, for the commands that should cost little.

Runs each command as its own process (``python -m ada ...``, what the ``ada`` script runs: its
``main`` is ``ada.__main__:main``) with ``subprocess`` and times it with ``time.perf_counter`` from
before the start to after the exit — interpreter start, imports, the command and the exit. The
commands are interleaved round-robin (round k runs every command once, in the same order), so a
change in the machine's load falls on all of them alike; one untimed warm-up round comes first
(page cache, bytecode). Per command the script prints the median and the minimum over ``--runs``
rounds, then issue #35's start-up target: ``ada plan`` on Mining ``train_0`` with the lifted
planner in at most 0.5 s (median), met or not met.

``--bytecode`` says how the children use Python's bytecode cache: ``cache`` (the default) as an
installed ``ada`` does — ``PYTHONDONTWRITEBYTECODE`` and ``PYTHONPYCACHEPREFIX`` are removed from
their environment and the warm-up round writes the ``__pycache__`` files (git ignores them);
``none``, the other extreme — no ``.pyc`` is read or written (an empty temporary
``PYTHONPYCACHEPREFIX``, ``PYTHONDONTWRITEBYTECODE=1``), so every run compiles every module it
imports from source, ada's, the libraries' and the standard library's; ``env``: as this
environment has it (with ``PYTHONDONTWRITEBYTECODE=1`` and no ``__pycache__`` beside ada's
modules, every run compiles ada's modules and reads the installed libraries' ``.pyc``).

The Mining task is the reference ``train_0``, exported once (untimed) by ``ada export mining --task
train_0`` into a temporary folder — the command of ``docs/user-guide.md``; it needs the benchmark
data (``--data``, ``$ADA_DATA`` or ``../shared/data``).

    .venv/bin/python benchmarks/startup.py               # 10 rounds
    .venv/bin/python benchmarks/startup.py --runs 30
    .venv/bin/python benchmarks/startup.py --quick       # CI smoke: 1 round
    .venv/bin/python benchmarks/startup.py --bytecode none  # every module compiled at every start

Wall times depend on the machine and its load (printed with the table); a command that fails
(an exit code other than 0) stops the script with exit code 1.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _machine import load_average  # benchmarks/_machine.py, beside this script

ROOT = Path(__file__).resolve().parents[1]
ADA = [sys.executable, "-m", "ada"]
TARGET_S = 0.5
PLAN = "ada plan <Mining train_0> (lifted)"
BYTECODE = {"cache": "cached (.pyc read and written)", "none": "none (every module compiled at every start)",
            "env": "as the environment has it"}


def commands(mining: Path) -> list[tuple[str, list[str]]]:
    """(label, arguments after ``ada``) of every timed command, in the order of a round."""
    return [
        ("ada --version", ["--version"]),
        ("ada --help", ["--help"]),
        ("ada plan --help", ["plan", "--help"]),
        (PLAN, ["plan", str(mining / "domain.pddl"), str(mining / "problems" / "train_0.pddl"), "--planner", "lifted"]),
        ("ada experiment --help", ["experiment", "--help"]),
    ]


def run(args: list[str], env: dict[str, str]) -> tuple[float, subprocess.CompletedProcess]:
    t0 = time.perf_counter()
    out = subprocess.run([*ADA, *args], capture_output=True, text=True, env=env, cwd=ROOT)
    return time.perf_counter() - t0, out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=None, help="timed rounds (default 10; 1 with --quick)")
    ap.add_argument("--quick", action="store_true", help="CI smoke: 1 timed round")
    ap.add_argument("--bytecode", choices=BYTECODE, default="cache",
                    help="cache (default): .pyc read and written; none: every module compiled at every start; "
                         "env: as this environment has it")
    ap.add_argument("--data", type=Path, default=None, help="benchmark data root (default $ADA_DATA or ../shared/data)")
    a = ap.parse_args(argv)
    runs = a.runs if a.runs is not None else (1 if a.quick else 10)
    if runs < 1:
        ap.error("--runs must be at least 1")

    env = dict(os.environ)
    if a.bytecode != "env":
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env.pop("PYTHONPYCACHEPREFIX", None)
    if a.data is not None:
        env["ADA_DATA"] = str(a.data.resolve())
    with tempfile.TemporaryDirectory(prefix="ada-startup-") as tmp:
        if a.bytecode == "none":
            (Path(tmp) / "no-pyc").mkdir()
            env.update(PYTHONDONTWRITEBYTECODE="1", PYTHONPYCACHEPREFIX=str(Path(tmp) / "no-pyc"))
        mining = Path(tmp) / "mining"
        _, out = run(["export", "mining", "--task", "train_0", "--out", str(mining)], env)
        if out.returncode != 0:
            print(f"ada export mining --task train_0 failed (exit {out.returncode}): {out.stderr.strip()[-2000:]}",
                  file=sys.stderr)
            return 1
        cmds = commands(mining)
        for _, args in cmds:  # warm-up, untimed
            run(args, env)
        walls: dict[str, list[float]] = {label: [] for label, _ in cmds}
        for _ in range(runs):
            for label, args in cmds:
                dt, out = run(args, env)
                if out.returncode != 0:
                    print(f"{label}: exit {out.returncode}\n{out.stderr.strip()[-2000:]}", file=sys.stderr)
                    return 1
                walls[label].append(dt)

    print(f"whole-process wall clock of `{' '.join(Path(x).name if i == 0 else x for i, x in enumerate(ADA))} ...`, "
          f"{runs} interleaved round(s) after a warm-up; bytecode: {BYTECODE[a.bytecode]}; {load_average()}")
    print(f"{'command':<40}{'runs':>6}{'median s':>10}{'min s':>8}")
    for label, ts in walls.items():
        print(f"{label:<40}{len(ts):>6}{statistics.median(ts):>10.3f}{min(ts):>8.3f}")
    med = statistics.median(walls[PLAN])
    print(f"target: {PLAN} median {med:.3f} s <= {TARGET_S} s: {'met' if med <= TARGET_S else 'not met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
