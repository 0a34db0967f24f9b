"""Step 4 — goal proposal: a task's language goal -> up to K distinct candidate PDDL goals over P.

Prompt (chat messages): a system message with the header, the predicate vocabulary P with its
types and constants, and the rules; one user/assistant turn pair per example (a supervised 10%
sample of training goals — the only goal supervision, chosen by :func:`supervised_goal_examples` —
and, from iteration 1, solved tasks' goals); then the task: its objects (as the authors' prompt
lists the problem's objects; objects with a category carry it as a comment) and its goal text,
asking for up to K distinct goals, most likely first.

Parser: :func:`parse_goal_completion` reads every ``(:goal ...)`` block, or bare formulas when
there is none, with or without a ``;; PDDL Goal:`` prefix; it is lenient (see ``lenient.py``),
drops repeated goals (equal up to bound-variable renaming and conjunct order) and never raises.
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Sequence

from ada.core import And, Formula, Problem, Vocabulary
from ada.core.env import Task
from ada.errors import ParseError
from ada.llm.types import ChatMessage
from ada.pddl.sexpr import SList, Token, find_blocks, parse_sexprs
from ada.prompts.canonical import formula_key
from ada.prompts.lenient import lenient_formula
from ada.prompts.render import StateSpec, render_objects, render_vocabulary
from ada.prompts.text import (
    DUPLICATE,
    END_MARKER,
    LENIENT,
    NO_BLOCK,
    OVER_LIMIT,
    PARSE_ERROR,
    TRUNCATED,
    ParseIssue,
    cut_at_end,
    strip_fences,
)

DEFAULT_GOALS = 4

HEADER = ";;;; Translate natural language goals into PDDL goals."

RULES = (
    ";;;; Rules.\n"
    ";; Use only the predicates, types and constants listed above, and the objects of the task.\n"
    ";; If the goal mentions something the domain does not name, use the most similar constant.\n"
    ";; Use (exists (?v - type) ...) for an object the goal does not pin down.\n"
    ";; Answer with (:goal ...) blocks only, then " + END_MARKER + "."
)


@dataclass(frozen=True, slots=True)
class GoalExample:
    """A (language, goal formula) pair shown to the model."""

    language: str
    goal: Formula


def supervised_goal_examples(
    tasks: Sequence[Task], fraction: float = 0.1, rng: random.Random | None = None
) -> tuple[GoalExample, ...]:
    """The goal supervision: ``round(fraction * len(tasks))`` tasks (at least one when
    ``fraction > 0``) drawn with ``rng`` from ``tasks`` sorted by id, with their true goals."""
    if not tasks or fraction <= 0:
        return ()
    rng = rng if rng is not None else random.Random(0)
    pool = sorted(tasks, key=lambda t: t.id)
    k = min(len(pool), max(1, round(fraction * len(pool))))
    return tuple(GoalExample(t.language, t.problem.goal) for t in rng.sample(pool, k))


def goal_examples(
    supervised: Sequence[GoalExample],
    solved: Sequence[GoalExample],
    *,
    n_solved: int,
    rng: random.Random,
) -> tuple[GoalExample, ...]:
    """The examples of one prompt: the supervised sample, then ``n_solved`` drawn from ``solved``
    (solved tasks' goals, from iteration 1 on) without replacement."""
    extra = tuple(rng.sample(list(solved), min(n_solved, len(solved)))) if n_solved > 0 and solved else ()
    return tuple(supervised) + extra


def _goal_text(goal: Formula) -> str:
    return f"(:goal {goal.to_pddl()})"


def _request(language: str, objects: str, n: int) -> str:
    lines = []
    if objects:
        lines.append(";; Objects of this task:")
        lines.append(objects)
    lines.append(f";; Goal: {language.strip()}")
    if n > 1:
        lines.append(
            f";; Propose up to {n} different PDDL goals this sentence could mean, most likely first,"
            " each a separate (:goal ...) block."
        )
    lines.append(";; PDDL Goal:")
    return "\n".join(lines)


def build_goal_messages(
    language: str,
    problem: Problem | None,
    vocabulary: Vocabulary,
    examples: Sequence[GoalExample],
    *,
    n_goals: int = DEFAULT_GOALS,
    spec: StateSpec | None = None,
    header: str = HEADER,
) -> tuple[ChatMessage, ...]:
    """The goal prompt for one task (``problem.goal`` — the hidden goal — is never shown)."""
    system = "\n".join([
        header,
        ";;;; The PDDL domain: types, constants and predicates.",
        render_vocabulary(vocabulary),
        RULES,
    ])
    messages = [ChatMessage("system", system)]
    for ex in examples:
        messages.append(ChatMessage("user", _request(ex.language, "", 1)))
        messages.append(ChatMessage("assistant", f"{_goal_text(ex.goal)}\n{END_MARKER}"))
    objects = render_objects(problem, spec) if problem is not None else ""
    messages.append(ChatMessage("user", _request(language, objects, n_goals)))
    return tuple(messages)


# --------------------------------------------------------------------------- parsing


@dataclass(frozen=True, slots=True)
class GoalParse:
    """The distinct goals read from one completion, in order, and what was skipped."""

    goals: tuple[Formula, ...]
    issues: tuple[ParseIssue, ...] = ()


_FORMULA_HEADS = ("and", "or", "not", "exists", "forall")


def _looks_like_formula(node: SList) -> bool:
    if not node.items or not isinstance(node.items[0], Token):
        return False
    head = node.items[0].text
    return head.lower() in _FORMULA_HEADS or not head.startswith(":")


def _goal_candidates(text: str, issues: list[ParseIssue]) -> list[Formula]:
    out: list[Formula] = []
    blocks = find_blocks(text, ":goal")
    if blocks:
        for i, block in enumerate(blocks):
            try:
                nodes = [n for n in parse_sexprs(block) if isinstance(n, SList)]
            except ParseError as e:
                kind = TRUNCATED if "unbalanced" in e.message else PARSE_ERROR
                issues.append(ParseIssue(kind, f"goal block {i}: {e}", e.line))
                continue
            if not nodes:
                continue
            body = nodes[0].items[1:]
            if not body:
                issues.append(ParseIssue(PARSE_ERROR, f"goal block {i}: empty (:goal)", nodes[0].line))
                continue
            if len(body) > 1:
                issues.append(ParseIssue(LENIENT, f"goal block {i}: {len(body)} formulas read as their conjunction", nodes[0].line))
            parts: list[Formula] = []
            local: list[ParseIssue] = []
            for b in body:
                try:
                    parts.append(lenient_formula(b, local))
                except ParseError as e:
                    issues.append(ParseIssue(PARSE_ERROR, f"goal block {i}: {e}", e.line))
            issues.extend(local)
            if parts:
                out.append(parts[0] if len(parts) == 1 else And(tuple(parts)))
        return out
    try:
        nodes = parse_sexprs(text)
    except ParseError as e:
        kind = TRUNCATED if "unbalanced" in e.message else PARSE_ERROR
        issues.append(ParseIssue(kind, str(e), e.line))
        return out
    for n in nodes:
        if isinstance(n, SList) and _looks_like_formula(n):
            local = []
            try:
                out.append(lenient_formula(n, local))
                issues.extend(local)
            except ParseError as e:
                issues.append(ParseIssue(PARSE_ERROR, str(e), e.line))
    return out


def parse_goal_completion(text: str, *, max_goals: int | None = DEFAULT_GOALS) -> GoalParse:
    """Candidate goals from a completion (never raises; see the module docstring).

    Goals before the first ``<END>`` are read; if there are none there, the whole text is read.
    """
    issues: list[ParseIssue] = []
    clean = strip_fences(text)
    head, _ = cut_at_end(clean)
    found = _goal_candidates(head, issues)
    if not found and head != clean:
        issues = []
        found = _goal_candidates(clean, issues)
    goals: list[Formula] = []
    keys: set[str] = set()
    for g in found:
        k = formula_key(g)
        if k in keys:
            issues.append(ParseIssue(DUPLICATE, f"repeated goal dropped: {g.to_pddl()[:60]}"))
            continue
        if max_goals is not None and len(goals) >= max_goals:
            issues.append(ParseIssue(OVER_LIMIT, f"more than {max_goals} goals; {g.to_pddl()[:60]} dropped"))
            continue
        keys.add(k)
        goals.append(g)
    if not goals and not any(i.kind in (TRUNCATED, PARSE_ERROR) for i in issues):
        issues.append(ParseIssue(NO_BLOCK, "no goal found"))
    return GoalParse(tuple(goals), tuple(issues))
