"""Strict reading of standard PDDL: tarski (the reference reader) and unified-planning's PDDLReader.

ada's own parser (``ada.pddl.parser``) is tolerant, for LLM output and the reference domains'
quirks; this module answers "does a standard PDDL reader accept this text?" for the files ada
writes (checked in ``tests/test_pddl_strict.py``) and for user files (``ada plan --strict``, through
``strict_check_files``). ``docs/pddl.md`` lists what the tolerant parser accepts and tarski rejects.

* ``check_strict``: tarski, plus ada's own warnings for what tarski does not check (undeclared
  requirement flags, a declared type ``object``); ``read_strict``: the same, raising
  ``StrictPDDLError`` at the first error.
* ``check_up``: unified-planning's reader (it lower-cases everything; pyparsing based, ~1-2 s for a
  Mini Minecraft or ALFRED problem).
* ``check_all`` / ``strict_check_files``: both readers in one ``StrictReport``.

tarski (~0.3 s, pulls in antlr4) and unified-planning (~0.8 s) are imported on first use. tarski
logs a warning on the root logger when a problem's ``:domain`` differs from the domain's name; it
is captured here as a warning of the report, and no logging is configured as a side effect.
"""

from __future__ import annotations

import logging
import os
import re
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterable

from ada.errors import DataNotFound, ParseError, StrictPDDLError
from ada.io.files import read_text

TARSKI = "tarski"
UP = "unified-planning"
ADA = "ada"
READERS = (TARSKI, UP)


@dataclass(frozen=True, slots=True)
class StrictIssue:
    """One error or warning of one reader, at a 1-based line and column of ``source`` (0: unknown)."""

    reader: str
    message: str
    source: str = ""
    line: int = 0
    column: int = 0
    text: str = ""

    def __str__(self) -> str:
        where = self.source or "?"
        if self.line:
            where += f":{self.line}:{self.column}" if self.column else f":{self.line}"
        near = f" (near {self.text!r})" if self.text else ""
        return f"{where}: {self.reader}: {self.message}{near}"


@dataclass(frozen=True, slots=True)
class StrictReport:
    """What the strict readers said about one (domain, problem) pair.

    ``ok``: no reader reported an error (warnings do not count). ``problem``: the tarski problem
    (``check_strict``/``check_all``) or the unified-planning problem (``check_up``); None on error.
    """

    readers: tuple[str, ...]
    errors: tuple[StrictIssue, ...] = ()
    warnings: tuple[StrictIssue, ...] = ()
    problem: Any = field(default=None, compare=False, repr=False)

    @property
    def ok(self) -> bool:
        return not self.errors

    def lines(self) -> tuple[str, ...]:
        """One human line per issue: errors first, then warnings."""
        return tuple(f"error: {e}" for e in self.errors) + tuple(f"warning: {w}" for w in self.warnings)

    def message(self) -> str:
        """A one-line summary (what ``ada plan --strict`` prints before ``lines()``)."""
        by = ", ".join(self.readers)
        if self.ok:
            extra = f" ({len(self.warnings)} warning{'s' * (len(self.warnings) != 1)})" if self.warnings else ""
            return f"strict PDDL: accepted by {by}{extra}"
        n = len(self.errors)
        return f"strict PDDL: {n} error{'s' * (n != 1)} ({by}): {self.errors[0]}"

    def raise_for_errors(self) -> None:
        """Raise ``StrictPDDLError`` for the first error, if any."""
        if self.errors:
            e = self.errors[0]
            raise StrictPDDLError(f"{e.reader}: {e.message}", line=e.line, column=e.column, text=e.text,
                                  source=e.source)


def combine(*reports: StrictReport) -> StrictReport:
    """One report of several readers' reports (``problem``: the first that has one)."""
    return StrictReport(
        tuple(r for rep in reports for r in rep.readers),
        tuple(e for rep in reports for e in rep.errors),
        tuple(w for rep in reports for w in rep.warnings),
        next((rep.problem for rep in reports if rep.problem is not None), None),
    )


def _excerpt(text: str, line: int) -> str:
    lines = text.splitlines()
    return lines[line - 1].strip()[:80] if 0 < line <= len(lines) else ""


def _message(e: BaseException) -> str:
    msg = str(e).strip().splitlines()
    first = msg[0] if msg else ""
    return f"{type(e).__name__}: {first}" if first else type(e).__name__


# --------------------------------------------------------------------------- tarski


class _Position:
    """Where tarski's parser is: the last parse-tree node entered (for errors raised while visiting)."""

    __slots__ = ("line", "column")

    def __init__(self) -> None:
        self.line = self.column = 0


@lru_cache(maxsize=1)
def _tarski_classes():
    """(Parser, Syntax): a tarski ``FStripsParser`` that raises ``Syntax`` (with the position) on
    syntax errors and remembers the last visited node, so that semantic errors (undefined names,
    sort mismatches) get a position too. Built on first use: importing tarski costs ~0.3 s."""
    from antlr4.error.ErrorListener import ErrorListener
    from tarski.io._fstrips.reader import FStripsParser

    class Syntax(Exception):
        def __init__(self, line: int, column: int, msg: str):
            super().__init__(msg)
            self.line, self.column = line, column

    class Listener(ErrorListener):
        def syntaxError(self, recognizer, offending, line, column, msg, e):  # noqa: N802 (antlr API)
            raise Syntax(line, column + 1, msg)

    class Parser(FStripsParser):
        def __init__(self, problem):
            super().__init__(problem, raise_on_error=True, case_insensitive=False)
            self.error_handler = Listener()
            self.position = _Position()

        def _mark(self, node) -> None:
            tok = getattr(node, "start", None) or getattr(node, "symbol", None)
            if tok is not None and getattr(tok, "line", None) is not None:
                self.position.line, self.position.column = tok.line, tok.column + 1

        def visit(self, tree):
            self._mark(tree)
            return super().visit(tree)

        def visitChildren(self, node):  # noqa: N802 (antlr API) -- antlr's default, marking each child
            result = None
            for i in range(node.getChildCount()):
                child = node.getChild(i)
                self._mark(child)
                result = child.accept(self)
            return result

    return Parser, Syntax


class _Capture(logging.Handler):
    """Collects the warnings tarski's own code logs (on the root logger) while it reads."""

    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        if f"{os.sep}tarski{os.sep}" in record.pathname:
            self.messages.append(record.getMessage())


def _tarski(domain_text: str, problem_text: str | None, source: str, problem_source: str):
    """(tarski problem or None, errors, warnings)."""
    from tarski.io import FstripsReader

    Parser, Syntax = _tarski_classes()
    reader = FstripsReader(raise_on_error=True)
    reader.parser = parser = Parser(reader.problem)
    errors: list[StrictIssue] = []
    root = logging.getLogger()
    capture = _Capture()
    root.addHandler(capture)  # also keeps logging.warning() from calling basicConfig()
    current, text = source, domain_text
    try:
        try:
            reader.parse_domain_string(domain_text)
            if problem_text is not None:
                current, text = problem_source, problem_text
                parser.position.line = parser.position.column = 0
                reader.parse_instance_string(problem_text)
        except Syntax as e:
            errors.append(StrictIssue(TARSKI, f"syntax error: {e}", current, e.line, e.column, _excerpt(text, e.line)))
        except Exception as e:  # tarski raises its own errors, but also SyntaxError, KeyError, AssertionError
            line, col = parser.position.line, parser.position.column
            errors.append(StrictIssue(TARSKI, _message(e), current, line, col, _excerpt(text, line)))
    finally:
        root.removeHandler(capture)
    warnings = [StrictIssue(TARSKI, m.replace("\" vs \" ", "\" vs \""), problem_source) for m in capture.messages]
    return (None if errors else reader.problem), errors, warnings


# --------------------------------------------------------------------------- ada's own warnings


def _ada_warnings(domain_text: str, problem_text: str | None, source: str, problem_source: str) -> list[StrictIssue]:
    """What tarski accepts silently but is not standard PDDL: undeclared requirement flags, a
    declared type ``object``. Texts ada's parser cannot read get no such warnings."""
    from ada.pddl.parser import parse_domain, parse_problem
    from ada.pddl.requirements import missing_requirements

    try:
        domain = parse_domain(domain_text, source)
        problems = (parse_problem(problem_text, problem_source),) if problem_text is not None else ()
    except ParseError:
        return []
    out = []
    missing = missing_requirements(domain, problems)
    if missing:
        out.append(StrictIssue(ADA, f"uses requirements it does not declare: {' '.join(missing)}", source))
    if any(t.name.lower() == "object" for t in domain.vocabulary.types):
        out.append(StrictIssue(
            ADA, "declares the type 'object': standard PDDL reserves it as the root type, so strict readers "
                 "make every type a subtype of it (ada reads it as one type among the others)", source))
    return out


def check_strict(domain_text: str, problem_text: str | None = None, *, source: str = "domain",
                 problem_source: str = "problem", case_insensitive: bool = False) -> StrictReport:
    """tarski's verdict on a domain (and problem) text, plus ada's standard-PDDL warnings.

    tarski's string reader is case-sensitive about keywords (``(:ACTION`` is a syntax error);
    ``case_insensitive`` lower-cases the texts first, as tarski itself does for files when asked.
    """
    low = (lambda t: t.lower()) if case_insensitive else (lambda t: t)  # noqa: E731
    problem, errors, warnings = _tarski(low(domain_text), None if problem_text is None else low(problem_text),
                                        source, problem_source)
    warnings += _ada_warnings(domain_text, problem_text, source, problem_source)
    return StrictReport((TARSKI,), tuple(errors), tuple(warnings), problem)


def read_strict(domain_text: str, problem_text: str | None = None, *, source: str = "domain",
                problem_source: str = "problem", case_insensitive: bool = False):
    """The tarski problem for the texts; ``StrictPDDLError`` (line, column, excerpt) if tarski rejects them."""
    report = check_strict(domain_text, problem_text, source=source, problem_source=problem_source,
                          case_insensitive=case_insensitive)
    report.raise_for_errors()
    return report.problem


# --------------------------------------------------------------------------- unified-planning

_UP_POSITION = re.compile(r"line:?\s*(\d+),\s*col:?\s*(\d+)")


def _up_issue(e: BaseException, domain_text: str, problem_text: str | None, source: str,
              problem_source: str, in_domain: bool) -> StrictIssue:
    src, text = (source, domain_text) if in_domain else (problem_source, problem_text or "")
    line, col = getattr(e, "lineno", 0) or 0, getattr(e, "col", 0) or 0
    if not line:
        m = _UP_POSITION.search(str(e))
        if m:
            line, col = int(m.group(1)), int(m.group(2))
    return StrictIssue(UP, _message(e), src, line, col, _excerpt(text, line))


def _up_parse(domain_text: str, problem_text: str | None):
    from unified_planning.io import PDDLReader

    return PDDLReader().parse_problem_string(domain_text, problem_text)


def check_up(domain_text: str, problem_text: str | None = None, *, source: str = "domain",
             problem_source: str = "problem") -> StrictReport:
    """unified-planning's verdict on a domain (and problem) text."""
    try:
        problem = _up_parse(domain_text, problem_text)
    except Exception as e:  # pyparsing errors, SyntaxError, UP's own errors, KeyError for some bad types
        pstr = getattr(e, "pstr", None)
        if problem_text is None:
            in_domain = True
        elif pstr is not None:  # pyparsing says which text it was reading (lower-cased by UP)
            in_domain = pstr != problem_text.replace("\t", " ").lower()
        else:  # attribute the error by reading the domain alone (only on failure)
            try:
                _up_parse(domain_text, None)
                in_domain = False
            except Exception:
                in_domain = True
        issue = _up_issue(e, domain_text, problem_text, source, problem_source, in_domain)
        return StrictReport((UP,), (issue,))
    return StrictReport((UP,), (), (), problem)


# --------------------------------------------------------------------------- both


def check_all(domain_text: str, problem_text: str | None = None, *, source: str = "domain",
              problem_source: str = "problem", readers: Iterable[str] = READERS,
              case_insensitive: bool = False) -> StrictReport:
    """tarski (with ada's warnings) and/or unified-planning, in one report (``problem``: tarski's).
    ``case_insensitive`` applies to tarski (unified-planning always lower-cases)."""
    wanted = tuple(readers)
    unknown = [r for r in wanted if r not in READERS]
    if unknown:
        raise ValueError(f"unknown strict reader(s) {unknown}; known: {', '.join(READERS)}")
    reports = []
    if TARSKI in wanted:
        reports.append(check_strict(domain_text, problem_text, source=source, problem_source=problem_source,
                                    case_insensitive=case_insensitive))
    if UP in wanted:
        reports.append(check_up(domain_text, problem_text, source=source, problem_source=problem_source))
    return combine(*reports)


def strict_check_files(domain_path: str | Path, problem_path: str | Path | None = None, *,
                       readers: Iterable[str] = READERS, case_insensitive: bool = False) -> StrictReport:
    """``check_all`` on files (what ``ada plan --strict`` calls): print ``message()`` and ``lines()``;
    exit non-zero unless ``ok``. An unreadable file is a ``DataNotFound``."""
    d = Path(domain_path)
    p = None if problem_path is None else Path(problem_path)
    texts = []
    for path in (d, p):
        if path is None:
            texts.append(None)
            continue
        try:
            texts.append(read_text(path, "PDDL file"))
        except OSError as e:
            raise DataNotFound(f"cannot read {path}: {e.strerror or e}") from None
    return check_all(texts[0], texts[1], source=str(d), problem_source="" if p is None else str(p),
                     readers=readers, case_insensitive=case_insensitive)
