"""Fuzz campaign: random and mutated inputs through every entry point a user (or an LLM) feeds.

Entry points (library functions and ``ada`` commands, in-process through typer's ``CliRunner``):

- PDDL text: ``parse_domain``, ``parse_problem`` + ``check_problem``, ``parse_plan``;
- LLM completions through the functions the learning loop uses: operator definitions
  (``ada.steps.define.define_one``: parse, repair, de-duplicate), goal proposals
  (``ada.steps.goals.repaired_goals``), plan sketches (``parse_decomposition`` +
  ``new_operator_usages``), and the baselines' subgoal and code completions;
- experiment TOML (``parse_config_text``), ada cassettes (``read_cassette``), run directories
  (``RunDirectory.check`` / ``last_state`` / the LLM cache and its receipt journal — the files
  ``ada learn --resume`` reads);
- commands: ``ada plan DOMAIN PROBLEM``, ``ada experiment cells FILE.toml``, ``ada audit LIBRARY``,
  ``ada learn --resume RUN`` (one file of a finished run mutated: config.json, state.json,
  summary.json, tasks.json, candidates.json, library.pddl, audit.json, llm-cache.sqlite, a receipt
  journal), ``ada learn --llm cassette:TAPE``.

Inputs are seeded: random token soup, or a seed input (the bundled PDDL files, the project's
experiment files, the answers and files of a small run made at start-up with the simulated model —
a TEST DOUBLE) changed by text, JSON-value, TOML-line or sqlite-cell mutations.

What counts as a finding (must be 0): a traceback (any exception that is not an ``AdaError``, or any
exception at all from a function documented never to raise), an error message that is empty or
spans several lines, a command that exits with another code than its contract (0, or 1 for an
unsolved ``ada plan``, or 2 with exactly one ``error:`` line), prints ``Traceback``, or changes any
file it was given when it rejects it.

    .venv/bin/python benchmarks/fuzz_campaign.py            # the long run (175,216 inputs, 27 min on 2 busy cores)
    .venv/bin/python benchmarks/fuzz_campaign.py --quick    # smoke (~20 s)
    .venv/bin/python benchmarks/fuzz_campaign.py --only "ada plan" --n 200

Prints, per entry point: inputs tried, accepted, rejected (with a typed error / one-line message),
findings, slowest input. Exit status 1 if any finding.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import random
import re
import shutil
import sqlite3
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from ada.errors import AdaError  # noqa: E402

# ----------------------------------------------------------------------------- mutations

PDDL_TOKENS = ["(", ")", "(", ")", "?x", "?y", "-", ":", "and", "not", "or", "forall", "exists", "when", "=",
               "imply", "either", "increase", "(:types", "(:predicates", "(:action", ":parameters", ":precondition",
               ":effect", "(:objects", "(:init", "(:goal", "(:constants", "(:requirements", ":typing", "(define",
               "(domain", "(problem", "(:domain", "object", "tile", "t1", "o1", ";", "\n", "\t", "\x00", "\ufeff", "é",
               "1.5", "-1", "<END>", "```", "```pddl", "(:action x)", "()", "(())", "\"", "\\", "#", "%", "{", "}",
               "?", "??", "- -", ":parameters ()", ":effect ()", "(not)", "(and)", "(= ?x)", "\r\n"]
VALUES = ["0", "-1", "1", "2", "1e309", "nan", "\"\"", "\"x\"", "\"mining\"", "[]", "[1, 2]", "[[1]]", "{}",
          "{a = 1}", "true", "false", "\"simulated\"", "\"lifted\"", "99999999999999999999", "1.5", "\"\\u0000\""]
JSON_VALUES: list[Any] = [None, 0, -1, 1, 2, 2 ** 70, 1.5, float("1e308"), "", "x", "mining", "simulated", [], [1],
                          [[]], {}, {"x": 1}, True, False, "\u0000", "../../etc", "ada-run/999"]
SQL_VALUES: list[Any] = [None, 0, -1, 1, 2 ** 62, 1.5, "", "x", "abc", b"\x00\xff", "stop", "length", "\u0000", "{}"]


def random_text(rng: random.Random, tokens: list[str] = PDDL_TOKENS, size: int = 60) -> str:
    parts = []
    for _ in range(rng.randint(0, size)):
        r = rng.random()
        if r < 0.7:
            parts.append(rng.choice(tokens))
        elif r < 0.9:
            parts.append("".join(rng.choice("abcxyz-_?019") for _ in range(rng.randint(1, 6))))
        else:
            parts.append(chr(rng.randint(0, 0x2FFF)))
        parts.append(rng.choice([" ", " ", "", "\n"]))
    return "".join(parts)


def mutate_text(rng: random.Random, text: str, tokens: list[str] = PDDL_TOKENS, ops: int | None = None) -> str:
    """A few edits of ``text``: delete, insert a token, swap, truncate, duplicate a span, change case."""
    t = text
    for _ in range(ops if ops is not None else rng.choice([1, 1, 2, 3, 5, 8])):
        n = len(t)
        i = rng.randint(0, n)
        op = rng.randrange(8)
        if op == 0 and n:  # delete a span
            t = t[:i] + t[i + rng.randint(1, 30):]
        elif op == 1:  # insert a token
            t = t[:i] + rng.choice(tokens) + rng.choice([" ", ""]) + t[i:]
        elif op == 2 and n:  # truncate
            t = t[:i]
        elif op == 3 and n:  # duplicate a span elsewhere
            s = rng.randint(0, n)
            span = t[s:s + rng.randint(1, 80)]
            t = t[:i] + span + t[i:]
        elif op == 4 and n:  # swap two spans
            a, b = sorted((i, rng.randint(0, n)))
            k = rng.randint(1, 20)
            t = t[:a] + t[b:b + k] + t[a + k:b] + t[a:a + k] + t[b + k:]
        elif op == 5 and n:  # replace one word by a token
            words = list(re.finditer(r"[^\s()]+", t))
            if words:
                w = rng.choice(words)
                t = t[:w.start()] + rng.choice(tokens) + t[w.end():]
        elif op == 6 and n:  # drop or double a parenthesis
            parens = [m.start() for m in re.finditer(r"[()]", t)]
            if parens:
                p = rng.choice(parens)
                t = t[:p] + (t[p] * 2 if rng.random() < 0.5 else "") + t[p + 1:]
        elif op == 7:  # change case / a random character
            if n and rng.random() < 0.5:
                t = t.upper() if rng.random() < 0.3 else t[:i] + chr(rng.randint(1, 0x10FFFF) % 0xD7FF or 1) + t[i + 1:]
    return t


_SX = re.compile(r";[^\n]*|\(|\)|[^\s()]+")


def sexpr_tree(text: str) -> list | None:
    """The text's s-expressions as nested lists of atoms (comments dropped); None if unbalanced."""
    stack: list[list] = [[]]
    for m in _SX.finditer(text):
        t = m.group()
        if t.startswith(";"):
            continue
        if t == "(":
            stack.append([])
        elif t == ")":
            if len(stack) == 1:
                return None
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(t)
    return stack[0] if len(stack) == 1 else None


def render_tree(node: Any, depth: int = 0) -> str:
    if isinstance(node, str):
        return node
    inner = " ".join(render_tree(c, depth + 1) for c in node)
    return inner if depth == 0 else f"({inner})"


def mutate_tree(rng: random.Random, tree: list, tokens: list[str], ops: int) -> list:
    """Balanced edits: a sub-expression deleted, doubled, moved, swapped, wrapped or an atom replaced."""
    import copy

    tree = copy.deepcopy(tree)
    for _ in range(ops):
        lists: list[list] = []
        atoms: list[str] = []

        def walk(n: list) -> None:
            lists.append(n)
            for c in n:
                walk(c) if isinstance(c, list) else atoms.append(c)

        walk(tree)
        node = rng.choice(lists)
        op = rng.randrange(8)
        i = rng.randrange(len(node)) if node else 0
        if not node or op == 0:
            node.insert(i, rng.choice([[], [rng.choice(atoms or ["x"])], rng.choice(atoms or ["x"]), rng.choice(tokens)]))
        elif op == 1:
            del node[i]
        elif op == 2:
            node.insert(i, copy.deepcopy(node[i]))
        elif op == 3:
            j = rng.randrange(len(node))
            node[i], node[j] = node[j], node[i]
        elif op == 4:  # move a sub-expression into another list (not into itself)
            inside: set[int] = set()

            def mark(n: Any) -> None:
                if isinstance(n, list):
                    inside.add(id(n))
                    for c in n:
                        mark(c)

            mark(node[i])
            other = rng.choice(lists)
            if other is not node and id(other) not in inside:
                other.insert(rng.randint(0, len(other)), node.pop(i))
        elif op == 5:  # wrap
            node[i] = [rng.choice(["not", "and", "or", "exists", "forall", "when", "either", "?x"]), node[i]]
        elif op == 6:  # an atom replaced
            node[i] = rng.choice(atoms + tokens) if isinstance(node[i], str) else rng.choice(atoms or ["x"])
        else:  # a list emptied or flattened
            if isinstance(node[i], list):
                node[i:i + 1] = [] if rng.random() < 0.3 else node[i]
    return tree


def text_input(rng: random.Random, seeds: list[str], tokens: list[str] = PDDL_TOKENS) -> str:
    r = rng.random()
    if r < 0.1 or not seeds:
        return random_text(rng, tokens)
    if r < 0.15:
        return rng.choice(["", " ", "\n", "()", "(", ")", "<END>", "\x00", "(define)", "(define (domain))"])
    seed = rng.choice(seeds)
    if r < 0.6:  # balanced, structural edits: these reach past the reader into the checks
        tree = sexpr_tree(seed)
        if tree:
            prefix = seed[:seed.find("(")] if rng.random() < 0.5 and "(" in seed else ""
            out = prefix + render_tree(mutate_tree(rng, tree, tokens, rng.choice([1, 1, 2, 3, 5])))
            return out + ("\n<END>" if "<END>" in seed else "")
    return mutate_text(rng, seed, tokens)


def mutate_json_value(rng: random.Random, data: Any, depth: int = 0) -> Any:
    """``data`` with one node changed: a value replaced (by another type), a key deleted or added,
    a list shortened or doubled."""
    if isinstance(data, dict) and data and rng.random() < 0.8:
        k = rng.choice(sorted(data, key=str))
        out = dict(data)
        r = rng.random()
        if r < 0.15:
            del out[k]
        elif r < 0.25:
            out[rng.choice(["extra", "x", "", k + "_"])] = rng.choice(JSON_VALUES)
        elif r < 0.45 or depth > 6:
            out[k] = rng.choice(JSON_VALUES)
        else:
            out[k] = mutate_json_value(rng, data[k], depth + 1)
        return out
    if isinstance(data, list) and data and rng.random() < 0.8:
        out = list(data)
        i = rng.randrange(len(out))
        r = rng.random()
        if r < 0.15:
            del out[i]
        elif r < 0.25:
            out.append(rng.choice(out))
        elif r < 0.4 or depth > 6:
            out[i] = rng.choice(JSON_VALUES)
        else:
            out[i] = mutate_json_value(rng, out[i], depth + 1)
        return out
    if isinstance(data, str) and data and rng.random() < 0.5:
        return mutate_text(rng, data)
    return rng.choice(JSON_VALUES)


def mutate_json_bytes(rng: random.Random, data: bytes) -> bytes:
    """A JSON file's bytes changed at the value level (mostly) or the byte level."""
    r = rng.random()
    if r < 0.65:
        try:
            doc = json.loads(data)
        except ValueError:
            doc = None
        if doc is not None:
            for _ in range(rng.choice([1, 1, 2, 3])):
                doc = mutate_json_value(rng, doc)
            return json.dumps(doc, indent=rng.choice([None, 2])).encode("utf-8")
    return mutate_bytes(rng, data)


def mutate_bytes(rng: random.Random, data: bytes) -> bytes:
    r = rng.random()
    n = len(data)
    if r < 0.2:
        return data[: rng.randint(0, n)]  # truncated
    if r < 0.3:
        return b""
    if r < 0.4:
        return data[:n // 2] + bytes([0xFF, 0xFE]) + data[n // 2:]  # not UTF-8
    if r < 0.5:
        return bytes(rng.randrange(256) for _ in range(rng.randint(1, 64)))  # foreign bytes
    b = bytearray(data)
    for _ in range(rng.choice([1, 2, 4, 16])):
        if b:
            b[rng.randrange(len(b))] = rng.randrange(256)
    return bytes(b)


def mutate_toml(rng: random.Random, text: str) -> str:
    """TOML lines changed: a value replaced, a line deleted, doubled or added, or text-level edits."""
    lines = text.splitlines()
    for _ in range(rng.choice([1, 1, 2, 3])):
        r = rng.random()
        assignments = [i for i, ln in enumerate(lines) if re.match(r"\s*[\w.\"-]+\s*=", ln)]
        if r < 0.45 and assignments:
            i = rng.choice(assignments)
            key = lines[i].split("=", 1)[0]
            lines[i] = f"{key}= {rng.choice(VALUES)}"
        elif r < 0.55 and lines:
            del lines[rng.randrange(len(lines))]
        elif r < 0.65 and lines:
            i = rng.randrange(len(lines))
            lines.insert(i, lines[i])
        elif r < 0.75:
            lines.insert(rng.randint(0, len(lines)), rng.choice([
                "[[cell]]", "[cell]", "[experiment]", "[other]", f"unknown_key = {rng.choice(VALUES)}",
                f"benchmark = {rng.choice(VALUES)}", f"systems = {rng.choice(VALUES)}", "seeds = [-1]",
                "llm = \"nonsense:x\"", "engine = \"warp\"", "workers = 0", "iterations = 0",
                "max_evaluations = -5", "safety_seconds = \"soon\"", "limit = 0", "[[cell]]\nsystem = \"ada\""]))
        else:
            return mutate_text(rng, "\n".join(lines), ["=", "[", "]", "\"", "[[", "]]", "#", "\n", ",", "{", "}",
                                                        "'", "'''", "\"\"\"", "true", "1", "-", "."])
    return "\n".join(lines) + "\n"


def mutate_sqlite(rng: random.Random, path: Path) -> str:
    """Change the sqlite file at ``path`` in place; returns what was done."""
    r = rng.random()
    if r < 0.25:
        path.write_bytes(mutate_bytes(rng, path.read_bytes()))
        return "bytes"
    conn = sqlite3.connect(str(path), isolation_level=None)
    try:
        cols = [c[1] for c in conn.execute("PRAGMA table_info(completions)")]
        keys = [k for (k,) in conn.execute("SELECT key FROM completions")]
        if r < 0.7 and cols and keys:
            col = rng.choice(cols)
            key = rng.choice(keys)
            val = rng.choice(SQL_VALUES)
            try:
                conn.execute(f"UPDATE completions SET {col} = ? WHERE key = ?", (val, key))
            except sqlite3.IntegrityError:  # NOT NULL / PRIMARY KEY
                return f"update {col} (refused by sqlite)"
            return f"update {col} = {val!r}"
        if r < 0.8 and keys:
            conn.execute("DELETE FROM completions WHERE key = ?", (rng.choice(keys),))
            return "delete a row"
        if r < 0.85:
            conn.execute("DROP TABLE IF EXISTS completions")
            return "drop the table"
        if r < 0.9:
            conn.execute("ALTER TABLE completions ADD COLUMN extra TEXT")
            return "add a column"
        if r < 0.95:
            conn.execute("CREATE TABLE other (x)")
            return "add a table"
        conn.execute("ALTER TABLE completions RENAME TO old")
        return "rename the table"
    except sqlite3.DatabaseError as e:
        return f"sqlite refused: {e}"
    finally:
        conn.close()


# ----------------------------------------------------------------------------- the context

RUN_FILES = ("config.json", "summary.json", "library.pddl", "llm-cache.sqlite", "iterations/0/state.json",
             "iterations/0/summary.json", "iterations/0/tasks.json", "iterations/0/candidates.json",
             "iterations/0/library.pddl", "iterations/0/audit.json", "llm-cache.sqlite.pending.jsonl")


@dataclass
class Context:
    """Seeds and fixtures, built once: the environment, a small finished run and its cassette."""

    work: Path
    env: Any = None
    config: Any = None
    task: Any = None
    domains: list[str] = field(default_factory=list)
    problems: list[tuple[str, str]] = field(default_factory=list)  # (domain text, problem text)
    plans: list[str] = field(default_factory=list)
    completions: dict[str, list[str]] = field(default_factory=dict)  # kind -> texts
    tomls: list[str] = field(default_factory=list)
    run: Path | None = None
    tape: Path | None = None
    counter: int = 0

    def fresh(self, name: str) -> Path:
        self.counter += 1
        d = self.work / f"{name}-{self.counter}"
        d.mkdir(parents=True)
        return d


def invoke(*args: str):
    from typer.testing import CliRunner

    from ada.cli import app

    return CliRunner().invoke(app, list(args))


def build_context(work: Path) -> Context:
    from ada.learner.config import AdaConfig
    from ada.core.domain import Domain
    from ada.envs.registry import environment_for, load_tasks
    from ada.llm.cassettes.format import read_cassette

    ctx = Context(work)
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    ctx.env = environment_for("mining")
    ctx.config = AdaConfig()
    ctx.task = load_tasks("mining", source="generated", seed=3)[0]
    pddl = sorted((ROOT / "ada").rglob("*.pddl"))
    for p in pddl:
        text = p.read_text()
        if "(problem" in text[:400]:
            dom = next((q for q in (p.parent.parent.glob("*.pddl") if p.parent.name == "problems" else p.parent.glob("domain*.pddl"))), None)
            if dom is not None:
                ctx.problems.append((dom.read_text(), text))
        else:
            ctx.domains.append(text)
    ctx.domains.append(Domain(ctx.env.vocabulary, ctx.env.initial_library).to_pddl())
    ctx.tomls = [p.read_text() for p in sorted((ROOT / "experiments").glob("*.toml"))]
    # a small finished run (simulated model: a TEST DOUBLE), recorded to a cassette
    ctx.run, ctx.tape = work / "seed-run", work / "seed-tape.json"
    r = invoke("learn", "mining", "--llm", "simulated:3", "--limit", "2", "--iterations", "1", "--out", str(ctx.run),
               "--record", str(ctx.tape))
    if r.exit_code != 0:
        raise RuntimeError(f"the seed run failed: {r.output[-2000:]}")
    # a receipt journal as a killed run leaves one: the cache's last rows, not yet committed
    _add_journal(ctx.run)
    by_kind: dict[str, list[str]] = {}
    for a in read_cassette(ctx.tape).answers:
        by_kind.setdefault(a.tag.kind if a.tag else "other", []).append(a.text)
    ctx.completions = by_kind
    ctx.plans = [t for t in by_kind.get("decompose", [])]
    from ada.prompts.baseline_code import CodeExample  # noqa: F401  (import cost outside the timings)

    return ctx


def _add_journal(run: Path) -> None:
    """Copy two cache rows into a receipt journal (as if their batch had not been committed)."""
    conn = sqlite3.connect(str(run / "llm-cache.sqlite"))
    try:
        rows = conn.execute("SELECT * FROM completions ORDER BY key LIMIT 2").fetchall()
    finally:
        conn.close()
    (run / "seed-journal.jsonl").write_text("".join(json.dumps({"key": r[0], "row": list(r)}) + "\n" for r in rows))


# ----------------------------------------------------------------------------- outcomes


class Finding(Exception):
    """A traceback or a broken contract (what the campaign counts)."""


def one_line_error(e: BaseException) -> str:
    """The message of a typed rejection; a Finding if it is not one (not an AdaError, empty, multi-line)."""
    if not isinstance(e, AdaError):
        raise Finding("untyped exception:\n" + "".join(traceback.format_exception(e)))
    msg = str(e)
    if not msg.strip():
        raise Finding(f"{type(e).__name__} with an empty message")
    if "\n" in msg.strip():
        raise Finding(f"{type(e).__name__} message spans lines: {msg[:300]!r}")
    return msg


def typed(fn: Callable[[], Any]) -> tuple[str, str]:
    """Run ``fn``: ("accepted", "") or ("rejected", message) for an AdaError; anything else is a Finding."""
    try:
        fn()
    except Finding:
        raise
    except RecursionError as e:
        raise Finding("RecursionError:\n" + "".join(traceback.format_exception(e)[-6:])) from None
    except Exception as e:  # noqa: BLE001 - the point: every exception is judged
        return "rejected", one_line_error(e)
    return "accepted", ""


def never_raises(fn: Callable[[], Any]) -> tuple[str, str]:
    try:
        fn()
    except Exception as e:  # noqa: BLE001
        raise Finding(f"documented never to raise, raised:\n{''.join(traceback.format_exception(e))}") from None
    return "accepted", ""


def tree(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


_TB_LINE = re.compile(r"^(Traceback \(most recent call last\)|\s+File \".*\", line \d+|[A-Za-z_.]*(Error|Exception): )")
ALLOWED_EXTRA = ("warning:", "hint:", "the answers received so far are kept", "  ")


def cli(args: list[str], *, watched: Path | None, codes: tuple[int, ...] = (0, 2)) -> tuple[str, str]:
    """Run ``ada ARGS``; the contract: no traceback, exit code in ``codes``; exit 2 = one ``error:``
    line with a reason, and nothing under ``watched`` changed."""
    before = tree(watched) if watched is not None else None
    r = invoke(*args)
    out = r.output or ""
    if r.exception is not None and not isinstance(r.exception, SystemExit):
        raise Finding("traceback:\n" + "".join(traceback.format_exception(r.exception)) + "\n" + out[-1500:])
    if "Traceback" in out or any(_TB_LINE.match(ln) for ln in out.splitlines()):
        raise Finding(f"printed a traceback: {out[-2000:]}")
    if r.exit_code not in codes:
        raise Finding(f"exit {r.exit_code} (expected one of {codes}): {out[-1500:]}")
    if r.exit_code == 2:
        errors = [ln for ln in out.splitlines() if ln.startswith("error:")]
        if len(errors) != 1 or len(errors[0].strip()) <= len("error: ") + 3:
            raise Finding(f"exit 2 without exactly one 'error: REASON' line: {out[-1500:]!r}")
        if watched is not None and tree(watched) != before:
            changed = sorted(k for k in set(before) | set(tree(watched)) if before.get(k) != tree(watched).get(k))
            raise Finding(f"rejected, but changed {changed}: {errors[0]}")
        return "rejected", errors[0][len("error: "):]
    return "accepted", ""


# ----------------------------------------------------------------------------- entry points


@dataclass
class Target:
    name: str
    run: Callable[[Context, random.Random], tuple[str, str]]
    cost: int = 1  # relative cost: the campaign gives costly entry points fewer inputs


def t_domain(ctx: Context, rng: random.Random) -> tuple[str, str]:
    from ada.pddl import parse_domain

    text = text_input(rng, ctx.domains)
    return typed(lambda: parse_domain(text, source="fuzz.pddl"))


def t_problem(ctx: Context, rng: random.Random) -> tuple[str, str]:
    from ada.pddl import parse_domain, parse_problem
    from ada.pddl.check import check_problem

    dom_text, prob_text = rng.choice(ctx.problems)
    text = text_input(rng, [prob_text])

    def go():
        dom = parse_domain(dom_text)
        check_problem(dom, parse_problem(text, source="fuzz.pddl"))

    return typed(go)


def t_plan_text(ctx: Context, rng: random.Random) -> tuple[str, str]:
    from ada.pddl import parse_plan

    text = text_input(rng, ctx.plans)
    return typed(lambda: parse_plan(text, source="plan.txt"))


def t_operator(ctx: Context, rng: random.Random) -> tuple[str, str]:
    from ada.steps.define import define_one

    texts = [text_input(rng, ctx.completions.get("operator", [])) for _ in range(rng.randint(1, 3))]

    out: list = []

    def go():
        out.extend(define_one(rng.choice(["mine-iron", "craft-x", "x", ""]), texts, ctx.env, ctx.config, 0, set(),
                              "fuzz"))
        for c in out:
            if c.status == "rejected" and not c.reason.strip():
                raise Finding(f"a rejected candidate without a reason: {c}")

    never_raises(go)
    kept = [c for c in out if c.status != "rejected"]
    return ("accepted", "") if kept else ("rejected", out[0].reason if out else "nothing")


def t_goal(ctx: Context, rng: random.Random) -> tuple[str, str]:
    from ada.steps.goals import repaired_goals

    texts = [text_input(rng, ctx.completions.get("goal", [])) for _ in range(rng.randint(1, 3))]

    out: list = []

    def go():
        goals, reasons = repaired_goals(texts, ctx.task, ctx.env, 4)
        if any(not r.strip() for r in reasons):
            raise Finding("an empty rejection reason")
        if not goals and not reasons:
            raise Finding("no goal and no rejection reason")
        out.append((goals, reasons))

    never_raises(go)
    goals, reasons = out[0]
    return ("accepted", "") if goals else ("rejected", reasons[0])


def t_sketch(ctx: Context, rng: random.Random) -> tuple[str, str]:
    from ada.prompts.decompose import new_operator_usages, parse_decomposition

    text = text_input(rng, ctx.completions.get("decompose", []))

    out: list = []

    def go():
        sketch = parse_decomposition(text)
        new_operator_usages([sketch], set(ctx.env.initial_library.names()), max_examples=3)
        out.append(sketch)

    never_raises(go)
    sketch = out[0]
    if sketch.steps:
        return "accepted", ""
    return "rejected", "; ".join(str(i) for i in getattr(sketch, "issues", ())) or "no step in the completion"


def t_baseline_completions(ctx: Context, rng: random.Random) -> tuple[str, str]:
    from ada.prompts.baseline_code import parse_code_completion
    from ada.prompts.baseline_subgoals import parse_subgoal_completion

    seeds = ctx.completions.get("goal", []) + ["```python\ndef f():\n    move_to('t1')\nf()\n```\n<END>"]
    text = text_input(rng, seeds, PDDL_TOKENS + ["def", ":", "    ", "```python", "import os", "(", "lambda", "'"])
    return never_raises(lambda: (parse_subgoal_completion(text), parse_code_completion(text)))


def t_toml(ctx: Context, rng: random.Random) -> tuple[str, str]:
    from ada.experiments.config import parse_config_text

    text = mutate_toml(rng, rng.choice(ctx.tomls)) if rng.random() < 0.85 else random_text(rng)
    return typed(lambda: parse_config_text(text, source="fuzz.toml"))


def t_tape(ctx: Context, rng: random.Random) -> tuple[str, str]:
    from ada.llm.cassettes.format import read_cassette
    from ada.llm.cassettes.replay import CassetteBackend

    d = ctx.fresh("tape")
    f = d / "tape.json"
    f.write_bytes(mutate_json_bytes(rng, ctx.tape.read_bytes()))
    try:
        return typed(lambda: (read_cassette(f), CassetteBackend(f)))
    finally:
        shutil.rmtree(d, ignore_errors=True)


def _mutated_run(ctx: Context, rng: random.Random) -> tuple[Path, str]:
    """A copy of the seed run with one file mutated (or a receipt journal added)."""
    d = ctx.fresh("run") / "r"
    shutil.copytree(ctx.run, d)
    journal = d / "seed-journal.jsonl"
    name = rng.choice(RUN_FILES)
    f = d / name
    if name.endswith(".pending.jsonl"):
        data = journal.read_bytes()
        f.write_bytes(mutate_json_lines(rng, data) if rng.random() < 0.8 else data)
    elif name.endswith(".sqlite"):
        mutate_sqlite(rng, f)
    elif name.endswith(".json"):
        f.write_bytes(mutate_json_bytes(rng, f.read_bytes()))
    else:
        f.write_bytes(mutate_text(rng, f.read_text()).encode("utf-8") if rng.random() < 0.8
                      else mutate_bytes(rng, f.read_bytes()))
    journal.unlink()
    return d, name


def mutate_json_lines(rng: random.Random, data: bytes) -> bytes:
    lines = data.splitlines(keepends=True)
    if lines and rng.random() < 0.7:
        i = rng.randrange(len(lines))
        lines[i] = mutate_json_bytes(rng, lines[i].rstrip(b"\n")) + b"\n"
        return b"".join(lines)
    return mutate_bytes(rng, data)


def t_rundir(ctx: Context, rng: random.Random) -> tuple[str, str]:
    """What ``--resume`` reads, in-process: every file validated, the last state, the cache and its journal."""
    from ada.llm.cache import SqliteCache
    from ada.runs.directory import RunDirectory

    d, _ = _mutated_run(ctx, rng)
    before = tree(d)

    def go():
        run = RunDirectory(d)
        run.config()
        run.check()
        run.last_state()
        with SqliteCache.for_run_dir(d) as cache:
            for k in list(cache.keys())[:50]:
                cache.get(k)
            if cache._journal is not None:
                for k in cache._journal.keys():
                    cache.get(k)
            cache.canonicalize()  # what a resume does next

    try:
        kind, msg = typed(go)
        if kind == "rejected" and tree(d) != before:  # (a rejection comes before canonicalize)
            raise Finding(f"rejected the run ({msg}) but changed its files")
        return kind, msg
    finally:
        shutil.rmtree(d.parent, ignore_errors=True)


def t_cli_resume(ctx: Context, rng: random.Random) -> tuple[str, str]:
    d, _ = _mutated_run(ctx, rng)
    try:
        return cli(["learn", "--resume", str(d)], watched=d)
    finally:
        shutil.rmtree(d.parent, ignore_errors=True)


def t_cli_plan(ctx: Context, rng: random.Random, planner: str = "lifted") -> tuple[str, str]:
    d = ctx.fresh("plan")
    dom_text, prob_text = rng.choice(ctx.problems)
    if rng.random() < 0.5:
        prob_text = text_input(rng, [prob_text])
    else:
        dom_text = text_input(rng, [dom_text])
    (d / "domain.pddl").write_text(dom_text, encoding="utf-8", errors="surrogatepass")
    (d / "problem.pddl").write_text(prob_text, encoding="utf-8", errors="surrogatepass")
    try:
        return cli(["plan", str(d / "domain.pddl"), str(d / "problem.pddl"), "--planner", planner,
                    "--max-evaluations", "3000", "--max-grounding", "300000", "--timeout", "20"],
                   watched=d, codes=(0, 1, 2))
    finally:
        shutil.rmtree(d, ignore_errors=True)


def t_cli_cells(ctx: Context, rng: random.Random) -> tuple[str, str]:
    d = ctx.fresh("toml")
    f = d / "exp.toml"
    f.write_text(mutate_toml(rng, rng.choice(ctx.tomls)), encoding="utf-8", errors="surrogatepass")
    try:
        return cli(["experiment", "cells", str(f)], watched=d)
    finally:
        shutil.rmtree(d, ignore_errors=True)


def t_cli_audit(ctx: Context, rng: random.Random) -> tuple[str, str]:
    d = ctx.fresh("audit")
    f = d / "library.pddl"
    f.write_text(text_input(rng, [(ctx.run / "library.pddl").read_text()]), encoding="utf-8", errors="surrogatepass")
    try:
        return cli(["audit", str(f), "--benchmark", "mining", "--no-candidates"], watched=d)
    finally:
        shutil.rmtree(d, ignore_errors=True)


def t_cli_cassette(ctx: Context, rng: random.Random) -> tuple[str, str]:
    d = ctx.fresh("cassette")
    f = d / "tape.json"
    f.write_bytes(mutate_json_bytes(rng, ctx.tape.read_bytes()))
    out = d / "out"
    try:
        kind, msg = cli(["learn", "--llm", f"cassette:{f}", "--limit", "2", "--iterations", "1", "--seed", "0",
                         "--out", str(out)], watched=None)
        # a start that failed leaves nothing; one that failed later keeps what it has (resumable)
        if kind == "rejected" and out.exists() and not (out / "config.json").exists():
            raise Finding(f"a failed start left {sorted(tree(out))}")
        return kind, msg
    finally:
        shutil.rmtree(d, ignore_errors=True)


def t_deep(ctx: Context, rng: random.Random) -> tuple[str, str]:
    """Deep nesting (issue #32, item 10: a RecursionError at depth ~500) through every PDDL reader."""
    from ada.pddl import parse_domain, parse_formula, parse_operators, parse_problem

    depth = rng.choice((50, 99, 100, 101, 200, 500, 1000, 3000, 20000))
    opener = rng.choice(("(", "(and ", "(not ", "(or ", "(exists (?x - object) "))
    inner = opener * depth + "(p ?x)" + ")" * (depth if rng.random() < 0.9 else rng.randrange(depth + 1))
    seed = rng.choice(ctx.domains)
    text = rng.choice((inner, seed.replace("(and", inner, 1), f"(:action a :parameters () :precondition {inner} :effect (and))"))
    fn = rng.choice((lambda: parse_domain(text), lambda: parse_problem(text), lambda: parse_formula(text),
                     lambda: parse_operators(text)))
    return typed(fn)


def t_cli_plan_planners(ctx: Context, rng: random.Random) -> tuple[str, str]:
    """``ada plan`` with every planner (issue #32: lifted was the only one fuzzed)."""
    return t_cli_plan(ctx, rng, rng.choice(("fd", "up", "auto", "lifted")))


def t_cli_audit_run(ctx: Context, rng: random.Random) -> tuple[str, str]:
    """``ada audit RUN`` on a run with one file damaged."""
    d, _ = _mutated_run(ctx, rng)
    try:
        return cli(["audit", str(d), "--no-candidates"], watched=d)
    finally:
        shutil.rmtree(d.parent, ignore_errors=True)


def t_cli_evaluate_run(ctx: Context, rng: random.Random) -> tuple[str, str]:
    """``ada evaluate mining --run RUN`` on a run with one file damaged."""
    d, _ = _mutated_run(ctx, rng)
    try:
        return cli(["evaluate", "mining", "--run", str(d), "--limit", "2", "--source", "generated"], watched=d,
                   codes=(0, 1, 2))
    finally:
        shutil.rmtree(d.parent, ignore_errors=True)


def t_cli_paths(ctx: Context, rng: random.Random) -> tuple[str, str]:
    """``--out`` and ``--record`` at every kind of path: new, empty, a file, a folder of the user's, a
    run, a cassette, under /proc or /sys, a name with odd characters. Nothing there may change when
    the command is refused, and nothing the user had may be replaced when it is accepted."""
    d = ctx.fresh("paths")
    (d / "user").mkdir()
    (d / "user" / "library.pddl").write_text("mine")
    (d / "file.txt").write_text("mine")
    (d / "empty").mkdir()
    shutil.copytree(ctx.run, d / "run")
    (d / "run" / "seed-journal.jsonl").unlink()
    shutil.copy(ctx.tape, d / "tape.json")
    kinds = ["new", "empty", "file.txt", "user", "run", "tape.json", "/proc/ada-fuzz", "/sys/ada-fuzz", "odd"]
    def path(kind: str) -> str:
        return {"new": str(d / "new" / "deeper"), "empty": str(d / "empty"), "odd": str(d / "a b;c'é")}.get(
            kind, kind if kind.startswith("/") else str(d / kind))
    args = ["learn", "mining", "--llm", "simulated:3", "--limit", "2", "--iterations", "1", "--out", path(rng.choice(kinds))]
    if rng.random() < 0.6:
        args += ["--record", path(rng.choice(kinds))]
    before = {k: v for k, v in tree(d).items() if not k.startswith(("new", "empty", "a b"))}
    try:
        kind, msg = cli(args, watched=None)
        after = tree(d)
        replaced = sorted(k for k, v in before.items() if after.get(k) != v)
        if replaced:
            raise Finding(f"{kind}: {' '.join(args[-4:])} changed {replaced}")
        return kind, msg
    finally:
        shutil.rmtree(d, ignore_errors=True)


def t_sandbox_run(ctx: Context, rng: random.Random) -> tuple[str, str]:
    """Programs run in the sandbox, not only parsed (issue #32): mutated skill programs through
    ``run_program``, which returns a result for anything (documented never to raise)."""
    from ada.baselines.code_api import world_spec_for
    from ada.baselines.sandbox import SandboxLimits, run_program
    from ada.envs.minecraft import MinecraftSimulator

    spec = world_spec_for(MinecraftSimulator(ctx.task.problem))
    base = rng.choice([
        "def fetch(o, slot):\n    t = location_of(o)\n    if t != agent_location():\n        move_to(t)\n    pick_up(slot, o)\n",
        "def walk(ts):\n    for t in ts:\n        move_to(t)\n",
        "def loop():\n    while True:\n        agent_location()\n",
        "def deep(n):\n    return deep(n + 1)\n",
    ])
    program = mutate_text(rng, base, PDDL_TOKENS + ["def", ":", "    ", "import os", "__class__", "match", "case",
                                                   "lambda", "yield", "with", "open('x')", "'", "\n"], ops=rng.randrange(4))
    main = rng.choice(("fetch('o1', 'i1')", "walk(['t1', 't2'])", "loop()", "deep(0)", ""))
    limits = SandboxLimits(max_steps=2000, cpu_seconds=2.0, wall_seconds=10.0)
    return never_raises(lambda: run_program(spec, program, main, limits=limits))


TARGETS: list[Target] = [
    Target("parse_domain", t_domain),
    Target("parse_problem + check_problem", t_problem),
    Target("parse_plan", t_plan_text),
    Target("operator completions (define_one)", t_operator),
    Target("goal completions (repaired_goals)", t_goal),
    Target("plan sketches (parse_decomposition)", t_sketch),
    Target("baseline completions (subgoals, code)", t_baseline_completions),
    Target("experiment TOML (parse_config_text)", t_toml),
    Target("cassette (read_cassette)", t_tape, 3),
    Target("run directory (RunDirectory, cache, journal)", t_rundir, 5),
    Target("ada plan", t_cli_plan, 10),
    Target("ada experiment cells", t_cli_cells, 10),
    Target("ada audit LIBRARY", t_cli_audit, 50),
    Target("ada learn --resume RUN", t_cli_resume, 200),
    Target("ada learn --llm cassette:TAPE", t_cli_cassette, 400),
    Target("deep nesting (every PDDL reader)", t_deep, 2),
    Target("ada plan --planner fd|up|auto|lifted", t_cli_plan_planners, 40),
    Target("ada audit RUN", t_cli_audit_run, 200),
    Target("ada evaluate --run RUN", t_cli_evaluate_run, 200),
    Target("--out / --record paths", t_cli_paths, 400),
    Target("sandboxed programs, run", t_sandbox_run, 40),
]


@dataclass
class Stats:
    tried: int = 0
    accepted: int = 0
    rejected: int = 0
    findings: list[str] = field(default_factory=list)
    slowest: float = 0.0
    reasons: dict[str, int] = field(default_factory=dict)


def run_target(ctx: Context, target: Target, n: int, seed: int, log=print) -> Stats:
    st = Stats()
    for i in range(n):
        rng = random.Random(f"{seed}:{target.name}:{i}")
        t0 = time.perf_counter()
        try:
            with contextlib.redirect_stderr(io.StringIO()):
                kind, msg = target.run(ctx, rng)
        except Finding as f:
            st.findings.append(f"input #{i} (seed {seed}): {f}")
            log(f"  FINDING in {target.name}, input #{i} (seed {seed}):\n{str(f)[:3000]}")
            kind, msg = "finding", ""
        st.slowest = max(st.slowest, time.perf_counter() - t0)
        st.tried += 1
        if kind == "accepted":
            st.accepted += 1
        elif kind == "rejected":
            st.rejected += 1
            head = re.sub(r"\S*fuzz\S*|/tmp/\S+|\d+", "#", msg)[:60]
            st.reasons[head] = st.reasons.get(head, 0) + 1
    return st


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smoke: a few inputs per entry point")
    ap.add_argument("--n", type=int, default=None, help="inputs for a cost-1 entry point (default 20000; --quick 40)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", nargs="*", default=None, help="entry points whose name contains one of these")
    ap.add_argument("--work", type=Path, default=None)
    a = ap.parse_args(argv)
    n = a.n or (40 if a.quick else 20000)
    work = a.work or Path(tempfile.mkdtemp(prefix="ada-fuzz-"))
    work.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    ctx = build_context(work)
    print(f"seeds: {len(ctx.domains)} domains, {len(ctx.problems)} problems, "
          f"{sum(map(len, ctx.completions.values()))} completions of a simulated run (a TEST DOUBLE), "
          f"{len(ctx.tomls)} experiment files, 1 run directory, 1 cassette ({time.perf_counter() - t0:.0f}s)")
    targets = [t for t in TARGETS if not a.only or any(o.lower() in t.name.lower() for o in a.only)]
    total_findings = 0
    rows = []
    for t in targets:
        k = max(2 if a.quick else 10, n // t.cost)
        t1 = time.perf_counter()
        st = run_target(ctx, t, k, a.seed)
        total_findings += len(st.findings)
        rows.append((t, st, time.perf_counter() - t1))
        top = ", ".join(f"{r!r} {c}" for r, c in sorted(st.reasons.items(), key=lambda x: -x[1])[:2])
        print(f"{t.name:48s} tried {st.tried:6d}  accepted {st.accepted:6d}  rejected {st.rejected:6d}  "
              f"tracebacks/findings {len(st.findings)}  slowest {st.slowest:.2f}s  ({time.perf_counter() - t1:.0f}s)"
              + (f"\n{'':48s} most frequent rejections: {top}" if top else ""), flush=True)
    tried = sum(st.tried for _, st, _ in rows)
    print(f"{tried} inputs over {len(rows)} entry points: {total_findings} tracebacks/findings "
          f"({time.perf_counter() - t0:.0f}s)")
    if a.work is None:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if total_findings else 0


if __name__ == "__main__":
    sys.exit(main())
