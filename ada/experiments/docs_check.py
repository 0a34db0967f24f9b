"""``ada docs check``: the figures of ``docs/`` re-run where their command is cheap, listed where not.

A figure's command sits next to it in an HTML comment, which a reader of the rendered page does not
see. Three kinds:

``check`` — re-run by ``ada docs check``: the first line is a shell command (run in the project
root; ``{tmp}`` is a fresh folder; ``ada`` and ``python`` are this installation's), each
``expect:`` line a text that must occur in what it prints (stdout and stderr, runs of whitespace
read as one space)::

    <!-- check
    ada learn mining --out {tmp}/run
    expect: solved 100/100 training tasks
    -->

``figure`` — a figure whose command costs more than a minute: listed with its cost and where it was
last verified, re-run only with ``--all``::

    <!-- figure
    python benchmarks/learning_cost.py
    cost: 6 min
    verified: the commit that regenerated it
    -->

``report`` — a generated report (``ada report``): its code-version stamp is compared with this
code's (``ada experiment check-report``)::

    <!-- report docs/table1.md -->

Nothing here decides a result: it reads the docs, runs their commands and compares text.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from ada.errors import ConfigError
from ada.io.files import read_text

_BLOCK = re.compile(r"<!--\s*(check|figure|report)\b(.*?)-->", re.DOTALL)


@dataclass(frozen=True, slots=True)
class DocFigure:
    """One annotation: where it is, its kind, its command, what its output must hold."""

    path: Path
    line: int
    kind: str  # check | figure | report
    command: str
    expect: tuple[str, ...] = ()
    cost: str = ""
    verified: str = ""

    @property
    def where(self) -> str:
        return f"{self.path}:{self.line}"


@dataclass(frozen=True, slots=True)
class CheckOutcome:
    figure: DocFigure
    ok: bool
    seconds: float
    missing: tuple[str, ...] = ()
    detail: str = ""


def parse_figures(text: str, path: Path) -> tuple[DocFigure, ...]:
    """Every annotation of one markdown text (module docstring); a malformed one is a ConfigError."""
    out = []
    for m in _BLOCK.finditer(text):
        kind, body = m.group(1), m.group(2)
        line = text.count("\n", 0, m.start()) + 1
        lines = [ln.strip() for ln in body.strip().splitlines() if ln.strip()]
        if not lines:
            raise ConfigError(f"{path}:{line}: a '{kind}' annotation without a command")
        fields: dict[str, list[str]] = {"expect": [], "cost": [], "verified": []}
        for ln in lines[1:]:
            key, sep, value = ln.partition(":")
            if not sep or key.strip() not in fields:
                raise ConfigError(f"{path}:{line}: unknown line {ln!r} in a '{kind}' annotation "
                                  f"(expected expect:, cost: or verified:)")
            fields[key.strip()].append(value.strip())
        if kind == "check" and not fields["expect"]:
            raise ConfigError(f"{path}:{line}: a check without an expect: line checks nothing")
        out.append(DocFigure(path, line, kind, lines[0], tuple(fields["expect"]),
                             "; ".join(fields["cost"]), "; ".join(fields["verified"])))
    return tuple(out)


def collect(paths: list[Path]) -> tuple[DocFigure, ...]:
    files: list[Path] = []
    for p in paths:
        files += sorted(p.rglob("*.md")) if p.is_dir() else [p]
    figures: list[DocFigure] = []
    for f in files:
        figures += parse_figures(read_text(f, "markdown file"), f)
    return tuple(figures)


def _squash(text: str) -> str:
    return " ".join(text.split())


def run_check(fig: DocFigure, root: Path, timeout: float) -> CheckOutcome:
    """Run one check's command and look for its expectations in the output."""
    tmp = Path(tempfile.mkdtemp(prefix="ada-docs-"))
    env = dict(os.environ)
    bindir = str(Path(sys.executable).parent)
    env["PATH"] = bindir + os.pathsep + env.get("PATH", "")
    command = fig.command.replace("{tmp}", str(tmp))
    if fig.kind == "report":
        command = f"ada experiment check-report {fig.command}"
    t0 = time.perf_counter()
    try:
        r = subprocess.run(command, shell=True, cwd=root, env=env, capture_output=True, text=True, timeout=timeout)
        output, code = r.stdout + r.stderr, r.returncode
    except subprocess.TimeoutExpired:
        return CheckOutcome(fig, False, time.perf_counter() - t0, detail=f"no answer within {timeout:g} s")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    seconds = time.perf_counter() - t0
    if fig.kind == "report":
        return CheckOutcome(fig, code == 0, seconds, detail=_squash(output)[:200])
    flat = _squash(output)
    missing = tuple(e for e in fig.expect if _squash(e) not in flat)
    detail = "" if not missing else f"exit {code}; output: {flat[-300:]}"
    return CheckOutcome(fig, not missing, seconds, missing, detail)


@dataclass
class DocsReport:
    checked: list[CheckOutcome] = field(default_factory=list)
    listed: list[DocFigure] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checked)


def check_docs(paths: list[Path], root: Path, *, run_all: bool = False, timeout: float = 120,
               only: str | None = None, on_result=lambda outcome: None) -> DocsReport:
    """Re-run every check (and report stamp) under ``paths``; list the figures (run them too with
    ``run_all``). ``only``: the annotations whose command contains this text."""
    report = DocsReport()
    for fig in collect(paths):
        if only and only not in fig.command:
            continue
        if fig.kind == "figure" and not (run_all and fig.expect):  # one without expectations can only be listed
            report.listed.append(fig)
            continue
        outcome = run_check(fig, root, timeout if fig.kind != "figure" else max(timeout, 3600))
        report.checked.append(outcome)
        on_result(outcome)
    return report


__all__ = ["CheckOutcome", "DocFigure", "DocsReport", "check_docs", "collect", "parse_figures", "run_check"]
