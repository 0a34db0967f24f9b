"""Step 1 — decomposition: a task's language goal -> a plan sketch of named high-level actions.

Prompt (chat messages): a system message with the header and the answer format; then one
user/assistant turn pair per few-shot example (goal and initial state -> plan, ``<END>``); then the
task: its goal and its initial state as unary facts (categories and properties only, see
:class:`~ada.prompts.render.StateSpec`). Examples are data passed in: at iteration 0 the ones
:func:`~ada.prompts.examples.constructed_examples` builds from the initial library (none of the
skills to be learned), from iteration 1 also solved tasks' plans (:func:`decompose_examples`).

Parser: :func:`parse_decomposition` reads one ``(action arg ...)`` per step and is tolerant of
chatter lines, code fences, numbering (``1. (move-to t1 t2)``), ``<END>``, a model that goes on
with a new ``;; Goal:`` example, and truncation (an unterminated last step is dropped and
reported). It never raises.
"""

from __future__ import annotations

import random
import re
from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

from ada.core import Library, PlanStep, Problem
from ada.errors import ParseError
from ada.llm.types import ChatMessage
from ada.pddl.sexpr import SList, Token, parse_sexprs
from ada.prompts.examples import DecompositionExample, sample_examples
from ada.prompts.render import StateSpec, render_state
from ada.prompts.text import (
    CHATTER,
    EMPTY,
    END_MARKER,
    NOT_A_STEP,
    TRUNCATED,
    ParseIssue,
    cut_at_end,
    paren_balance,
    strip_fences,
    strip_numbering,
)

HEADER = ";;;; Given natural language goals, predict a sequence of PDDL actions."

INSTRUCTIONS = (
    ";; Each goal comes with the objects of its task: their categories and properties.\n"
    ";; Answer with the plan only: one action per line, written (action-name arg1 arg2 ...) with\n"
    ";; object names from the task as arguments, then a line " + END_MARKER + ".\n"
    ";; You may use actions that are not in the examples: give a new action a short, descriptive\n"
    ";; hyphenated name that says what it does."
)


def _task_text(goal: str, state: str) -> str:
    lines = [f";; Goal: {goal.strip()}"]
    if state:
        lines.append(";; Initial state:")
        lines.append(state)
    lines.append(";; PDDL Plan:")
    return "\n".join(lines)


def _plan_text(plan: Sequence[PlanStep]) -> str:
    return "\n".join([s.to_pddl() for s in plan] + [END_MARKER])


def build_decompose_messages(
    language: str,
    problem: Problem | None,
    examples: Sequence[DecompositionExample],
    *,
    spec: StateSpec,
    header: str = HEADER,
) -> tuple[ChatMessage, ...]:
    """The decomposition prompt for one task (``problem.goal`` — the hidden goal — is never shown)."""
    messages = [ChatMessage("system", f"{header}\n{INSTRUCTIONS}")]
    for ex in examples:
        messages.append(ChatMessage("user", _task_text(ex.goal, ex.state)))
        messages.append(ChatMessage("assistant", _plan_text(ex.plan)))
    state = render_state(problem, spec) if problem is not None else ""
    messages.append(ChatMessage("user", _task_text(language, state)))
    return tuple(messages)


def decompose_examples(
    constructed: Sequence[DecompositionExample],
    solved: Sequence[DecompositionExample],
    *,
    n_solved: int,
    rng: random.Random,
) -> tuple[DecompositionExample, ...]:
    """The examples of one prompt: all constructed ones, then ``n_solved`` drawn from ``solved``."""
    return tuple(constructed) + sample_examples(solved, n_solved, rng)


# --------------------------------------------------------------------------- parsing


@dataclass(frozen=True, slots=True)
class PlanSketch:
    """The steps read from one completion, what was skipped, and how the completion ended."""

    steps: tuple[PlanStep, ...]
    issues: tuple[ParseIssue, ...] = ()
    truncated: bool = False
    ended: bool = False  # an ``<END>`` marker was seen

    def __len__(self) -> int:
        return len(self.steps)

    def action_names(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(s.action for s in self.steps))


_NAME = re.compile(r"^[A-Za-z_][\w\-.]*$")
_ARG = re.compile(r"^[\w\-.#|+]+$")
_NEW_EXAMPLE = re.compile(r"^\s*;*\s*(goal|pddl goal)\s*:", re.IGNORECASE)


def _step_from(node: SList, line: int, issues: list[ParseIssue]) -> PlanStep | None:
    if not node.items or not isinstance(node.items[0], Token):
        issues.append(ParseIssue(NOT_A_STEP, "empty or nested list", line))
        return None
    name = node.items[0].text
    if not _NAME.match(name):
        issues.append(ParseIssue(NOT_A_STEP, f"{name!r} is not an action name", line))
        return None
    args: list[str] = []
    for a in node.items[1:]:
        if isinstance(a, SList):
            issues.append(ParseIssue(NOT_A_STEP, f"nested list in ({name} ...)", line))
            return None
        text = a.text.strip(",")
        if not text:
            continue
        if not _ARG.match(text):
            issues.append(ParseIssue(NOT_A_STEP, f"{text!r} is not an argument in ({name} ...)", line))
            return None
        args.append(text)
    return PlanStep(name, tuple(args))


def parse_decomposition(text: str) -> PlanSketch:
    """Read a plan sketch from a completion (never raises; see the module docstring)."""
    body, ended = cut_at_end(strip_fences(text))
    lines = body.split("\n")
    issues: list[ParseIssue] = []
    steps: list[PlanStep] = []
    truncated = False
    chunk: list[str] = []
    chunk_start = 0
    for i, raw in enumerate(lines, start=1):
        if not chunk:
            if steps and _NEW_EXAMPLE.match(raw):
                issues.append(ParseIssue(CHATTER, "completion went on with a new example; rest ignored", i))
                break
            line = strip_numbering(raw)
            code = line.split(";", 1)[0]
            if not code.strip():
                continue
            chunk_start = i
        else:
            line = raw
        chunk.append(line)
        if paren_balance("\n".join(chunk)) > 0:
            continue  # a step spread over several lines, or a truncated one
        _read_chunk("\n".join(chunk), chunk_start, steps, issues)
        chunk = []
    if chunk:
        truncated = True
        issues.append(ParseIssue(TRUNCATED, f"unterminated step dropped: {' '.join(chunk).strip()[:60]!r}", chunk_start))
    if not steps:
        issues.append(ParseIssue(EMPTY, "no plan step found"))
    return PlanSketch(tuple(steps), tuple(issues), truncated, ended)


def _read_chunk(chunk: str, line: int, steps: list[PlanStep], issues: list[ParseIssue]) -> None:
    try:
        exprs = parse_sexprs(chunk)
    except ParseError as e:
        issues.append(ParseIssue(NOT_A_STEP, f"unreadable: {e.message}", line))
        return
    words = [x.text for x in exprs if isinstance(x, Token)]
    if words:
        issues.append(ParseIssue(CHATTER, " ".join(words)[:60], line))
    for x in exprs:
        if isinstance(x, SList):
            step = _step_from(x, line, issues)
            if step is not None:
                steps.append(step)


# --------------------------------------------------------------------------- new operators


def _names(library: Library | Iterable[str]) -> set[str]:
    if isinstance(library, Library):
        return {n.lower() for n in library.names()}
    return {n.lower() for n in library}


def new_operator_usages(
    sketches: Iterable[PlanSketch | Sequence[PlanStep]],
    library: Library | Iterable[str],
    *,
    max_examples: int | None = None,
) -> dict[str, list[tuple[str, ...]]]:
    """Action names not in ``library`` (case-insensitive) -> their distinct argument tuples.

    Names and argument tuples are in order of first appearance over ``sketches``; at most
    ``max_examples`` argument tuples are kept per name (all if ``None``).
    """
    known = _names(library)
    out: dict[str, list[tuple[str, ...]]] = {}
    canonical: dict[str, str] = {}
    for sk in sketches:
        steps = sk.steps if isinstance(sk, PlanSketch) else sk
        for s in steps:
            low = s.action.lower()
            if low in known:
                continue
            name = canonical.setdefault(low, s.action)
            usages = out.setdefault(name, [])
            if s.args not in usages and (max_examples is None or len(usages) < max_examples):
                usages.append(s.args)
    return out


def usage_counts(sketches: Iterable[PlanSketch | Sequence[PlanStep]], library: Library | Iterable[str]) -> Mapping[str, int]:
    """How many sketches use each new action name (the authors' minimum-usage filter reads this)."""
    known = _names(library)
    counts: dict[str, int] = {}
    canonical: dict[str, str] = {}
    for sk in sketches:
        steps = sk.steps if isinstance(sk, PlanSketch) else sk
        for low in dict.fromkeys(s.action.lower() for s in steps):
            if low in known:
                continue
            first = next(s.action for s in steps if s.action.lower() == low)
            name = canonical.setdefault(low, first)
            counts[name] = counts.get(name, 0) + 1
    return counts
