"""Subgoal Prediction baseline (SayCan-like): language goal + initial state -> a sequence of subgoals.

The model sees the predicate vocabulary P, the task's goal in language and its initial state as
PDDL facts (static map facts such as tile adjacency are left out), and answers with a sequence of
subgoals, one per line, each a conjunction of ground atoms over P — ``(and (agent-at t8)
(inventory-holding i1 o12))`` — then ``<END>``. The low-level search then reaches the subgoals in
order (``ada.baselines.subgoals``).

Few-shot examples are data passed in (:class:`SubgoalExample`): the runner builds them from the
same constructed decomposition examples Ada gets (plans over the *initial* library only, see
``ada.prompts.examples``) by :func:`subgoals_from_plan` — each step's positive effects, grounded —
and, from iteration 1, from solved tasks' subgoal sequences.

Parser (:func:`parse_subgoal_completion`) — tolerant, never raises:

- code fences are blanked, the text after the first ``<END>`` is ignored;
- a subgoal is one balanced s-expression unit: a line such as ``(and (a) (b))`` or ``(a)``, or a
  multi-line ``(and ...)`` block; several formulas on one line are read as their conjunction
  (issue ``lenient``); ``1.``, ``-``, ``Step 3:`` numbering and text before the first ``(`` on a line
  (``Subgoal 2: (...)``) are skipped; a bare atom is a one-atom subgoal; ``(:goal ...)`` is unwrapped;
- lines without ``(`` are chatter (issue ``chatter``); ``;`` comments are ignored; a ``;; Goal:``
  line after the first subgoal means the model went on with a new example: reading stops there;
- an unterminated last unit (truncation) is dropped (issue ``truncated``); an unreadable unit is
  skipped (``parse-error``); a subgoal equal to the one before it is dropped (``duplicate``);
  beyond ``max_subgoals`` the rest is dropped (``over-limit``).

Repair (done by the runner, ``ada.learner.repair.repair_goal`` per subgoal over the task's objects) drops
invented predicates, ill-typed atoms and unknown constants; a subgoal with nothing left is rejected
and the sequence goes on without it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

from ada.core import And, Atom, Formula, Library, Not, PlanStep, Problem, Vocabulary, conjuncts
from ada.errors import ParseError
from ada.llm.types import ChatMessage
from ada.pddl.sexpr import SList, Token, parse_sexprs
from ada.prompts.lenient import lenient_formula
from ada.prompts.render import render_vocabulary
from ada.prompts.text import (
    CHATTER,
    DUPLICATE,
    END_MARKER,
    LENIENT,
    NO_BLOCK,
    OVER_LIMIT,
    PARSE_ERROR,
    TRUNCATED,
    ParseIssue,
    cut_at_end,
    paren_balance,
    strip_fences,
    strip_numbering,
)

HEADER = ";;;; Given natural language goals, predict a sequence of subgoals that reaches the goal."

INSTRUCTIONS = (
    ";; Each goal comes with the initial state of its task as PDDL facts.\n"
    ";; Answer with the subgoals in the order the agent should reach them: one per line, each a\n"
    ";; conjunction (and (predicate arg1 ...) ...) of the predicates above with object names from the\n"
    ";; task as arguments. The last subgoal must make the goal true. Then a line " + END_MARKER + "."
)

DEFAULT_MAX_SUBGOALS = 40


@dataclass(frozen=True, slots=True)
class SubgoalExample:
    """A few-shot example: the goal in language, the state text shown, and its subgoal sequence."""

    goal: str
    subgoals: tuple[Formula, ...]
    state: str = ""


# --------------------------------------------------------------------------- examples


def step_subgoal(step: PlanStep, library: Library) -> Formula | None:
    """The positive effects of ``step`` (an operator of ``library`` applied to its arguments) as a
    conjunction of ground atoms; None for an unknown operator, a wrong arity or no positive effect."""
    op = library.get(step.action)
    if op is None or len(op.parameters) != len(step.args):
        return None
    binding = {p.name: a for p, a in zip(op.parameters, step.args)}
    atoms = tuple(dict.fromkeys(e.atom.substitute(binding) for e in op.effects if e.positive))
    return And(atoms) if atoms else None


def subgoals_from_plan(plan: Sequence[PlanStep], library: Library) -> tuple[Formula, ...]:
    """One subgoal per plan step (its positive grounded effects); steps without one are skipped."""
    out = []
    for s in plan:
        g = step_subgoal(s, library)
        if g is not None:
            out.append(g)
    return tuple(out)


def render_facts(problem: Problem, exclude: Iterable[str] = (), prefix: str = ";; ") -> str:
    """The problem's initial facts, one per line, sorted, without the ``exclude`` predicates."""
    skip = set(exclude)
    return "\n".join(f"{prefix}{a.to_pddl()}" for a in sorted(problem.init) if a.predicate not in skip)


def render_subgoals(subgoals: Sequence[Formula]) -> str:
    """The answer text: one subgoal per line (always written as ``(and ...)``), then ``<END>``."""
    lines = []
    for g in subgoals:
        parts = conjuncts(g)
        lines.append("(and " + " ".join(p.to_pddl() for p in parts) + ")")
    return "\n".join(lines + [END_MARKER])


# --------------------------------------------------------------------------- prompt


def _task_text(goal: str, state: str) -> str:
    lines = [f";; Goal: {goal.strip()}"]
    if state:
        lines.append(";; Initial state:")
        lines.append(state)
    lines.append(";; Subgoals:")
    return "\n".join(lines)


def build_subgoal_messages(
    language: str,
    state: str,
    vocabulary: Vocabulary,
    examples: Sequence[SubgoalExample],
    *,
    header: str = HEADER,
) -> tuple[ChatMessage, ...]:
    """The subgoal prompt for one task. ``state`` is the rendered initial state (e.g.
    :func:`render_facts`); the hidden goal is never shown."""
    system = "\n".join([
        header,
        ";;;; The PDDL domain: types, constants and predicates.",
        render_vocabulary(vocabulary),
        INSTRUCTIONS,
    ])
    messages = [ChatMessage("system", system)]
    for ex in examples:
        messages.append(ChatMessage("user", _task_text(ex.goal, ex.state)))
        messages.append(ChatMessage("assistant", render_subgoals(ex.subgoals)))
    messages.append(ChatMessage("user", _task_text(language, state)))
    return tuple(messages)


# --------------------------------------------------------------------------- parsing


@dataclass(frozen=True, slots=True)
class SubgoalParse:
    """The subgoals read from one completion, in order, and what was skipped."""

    subgoals: tuple[Formula, ...]
    issues: tuple[ParseIssue, ...] = ()


def _flatten(f: Formula) -> Formula:
    parts = conjuncts(f)
    return parts[0] if len(parts) == 1 and isinstance(parts[0], (Atom, Not)) else And(parts)


def _read_unit(text: str, line: int, issues: list[ParseIssue]) -> Formula | None:
    try:
        nodes = parse_sexprs(text)
    except ParseError as e:
        issues.append(ParseIssue(PARSE_ERROR, f"unreadable subgoal: {e.message}", line))
        return None
    lists = [n for n in nodes if isinstance(n, SList)]
    if any(isinstance(n, Token) for n in nodes):
        issues.append(ParseIssue(CHATTER, "words outside parentheses skipped", line))
    parts: list[Formula] = []
    for n in lists:
        local: list[ParseIssue] = []
        try:
            parts.append(lenient_formula(n, local))
        except ParseError as e:
            issues.append(ParseIssue(PARSE_ERROR, f"unreadable subgoal: {e.message}", line))
            continue
        issues.extend(ParseIssue(i.kind, i.detail, i.line or line) for i in local)
    if not parts:
        return None
    if len(parts) > 1:
        issues.append(ParseIssue(LENIENT, f"{len(parts)} formulas on one line read as one subgoal", line))
    return _flatten(parts[0] if len(parts) == 1 else And(tuple(parts)))


def parse_subgoal_completion(text: str, *, max_subgoals: int | None = DEFAULT_MAX_SUBGOALS) -> SubgoalParse:
    """The subgoal sequence of a completion (see the module docstring). Never raises."""
    issues: list[ParseIssue] = []
    head, _ = cut_at_end(strip_fences(text))
    units: list[tuple[str, int]] = []
    buffer: list[str] = []
    start = 0
    for lineno, raw in enumerate(head.split("\n"), start=1):
        stripped = raw.strip()
        if not buffer:
            if stripped.startswith(";"):
                if units and stripped.lstrip(";").strip().lower().startswith("goal:"):
                    break  # the model went on with a new example
                continue
            code = strip_numbering(stripped).split(";", 1)[0].strip()
            if not code:
                continue
            if "(" not in code:
                issues.append(ParseIssue(CHATTER, f"skipped {code[:40]!r}", lineno))
                continue
            code = code[code.index("("):]
            start = lineno
        else:
            code = stripped.split(";", 1)[0]
        buffer.append(code)
        if paren_balance("\n".join(buffer)) <= 0:
            units.append(("\n".join(buffer), start))
            buffer = []
    if buffer:
        issues.append(ParseIssue(TRUNCATED, "an unterminated last subgoal was dropped", start))
    subgoals: list[Formula] = []
    for unit, line in units:
        g = _read_unit(unit, line, issues)
        if g is None:
            continue
        if subgoals and subgoals[-1] == g:
            issues.append(ParseIssue(DUPLICATE, f"repeated subgoal dropped: {g.to_pddl()[:60]}", line))
            continue
        if max_subgoals is not None and len(subgoals) >= max_subgoals:
            issues.append(ParseIssue(OVER_LIMIT, f"more than {max_subgoals} subgoals; the rest dropped", line))
            break
        subgoals.append(g)
    if not subgoals and not any(i.kind in (TRUNCATED, PARSE_ERROR) for i in issues):
        issues.append(ParseIssue(NO_BLOCK, "no subgoal found"))
    return SubgoalParse(tuple(subgoals), tuple(issues))


__all__ = [
    "DEFAULT_MAX_SUBGOALS", "HEADER", "INSTRUCTIONS", "SubgoalExample", "SubgoalParse",
    "build_subgoal_messages", "parse_subgoal_completion", "render_facts", "render_subgoals",
    "step_subgoal", "subgoals_from_plan",
]
