"""The one error tree of ada. Every failure the library raises on purpose is an ``AdaError``."""

from __future__ import annotations


class AdaError(Exception):
    """Root of all errors raised deliberately by ada."""


class ParseError(AdaError):
    """Text could not be read as the PDDL (or completion format) that was expected.

    Carries the 1-based ``line`` and ``column`` of the offending token and a short excerpt.
    """

    def __init__(self, message: str, *, line: int = 0, column: int = 0, text: str = "", source: str = ""):
        self.message = message
        self.line = line
        self.column = column
        self.text = text
        self.source = source
        where = f"{source}:" if source else ""
        loc = f"{where}{line}:{column}: " if line else (f"{where} " if where else "")
        excerpt = f" (near {text!r})" if text else ""
        super().__init__(f"{loc}{message}{excerpt}")


class UnsupportedPDDL(ParseError):
    """Valid PDDL that uses a construct ada does not support in this position (e.g. ``forall`` in an effect)."""


class StrictPDDLError(ParseError):
    """A standard PDDL reader (tarski, unified-planning) rejected text that ada's tolerant parser may
    accept; ``line``/``column`` as the reader reported them (0 when it gave none)."""


class VocabularyError(AdaError):
    """A reference to a predicate, type or constant that the vocabulary does not declare."""


class PlannerError(AdaError):
    """A planner could not be run at all (missing binary, crashed process, bad input)."""


class ValidationError(AdaError):
    """A plan does not execute or does not reach the goal on the symbolic model."""


class SimulatorError(AdaError):
    """An environment simulator was used incorrectly (not an invalid action: those are results)."""


class LLMError(AdaError):
    """An LLM backend failed to answer."""


class LLMConnectionError(LLMError):
    """The backend could not be reached or kept failing after all retries."""


class ReplayMiss(LLMError):
    """Strict replay was asked for a request that was never recorded."""


class ReplayMismatch(ReplayMiss):
    """Strict replay found a recorded request that differs from the one asked (names both)."""


class PublishedRunMiss(ReplayMiss):
    """The authors' published run has no completion for this (iteration, key, sample)."""


class BudgetExceeded(LLMError):
    """The next call would exceed the configured token or dollar budget."""


class DataNotFound(AdaError):
    """A dataset or shared data file is missing (names the path that was looked for)."""


class ConfigError(AdaError):
    """A configuration value is invalid."""


class FileFormatError(AdaError):
    """A file ada reads cannot be decoded or does not match its schema (truncated, corrupt, foreign,
    or from another format version). Names the file and the field or line; nothing is overwritten."""

    def __init__(self, path, message: str, *, key: str = ""):
        self.path = str(path)
        self.key = key
        self.message = message
        super().__init__(f"{self.path}: {key + ': ' if key else ''}{message}")
