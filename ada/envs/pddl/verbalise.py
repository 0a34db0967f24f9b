"""The goal verbaliser: a PDDL goal formula -> the task's natural-language description.

Deterministic and total: every goal over the vocabulary gets a sentence, the same one in every
process, and every atom of the goal is mentioned with all its arguments (a template that leaves
out an argument is refused when the language file is read). The hidden goal stays the problem's
goal; the sentence is only what the learner is shown.

A domain may declare short templates in a TOML file beside its PDDL (``<domain>.language.toml``)::

    goal = "Stack the blocks so that {goal}."   # the sentence frame (optional)

    [predicates]                                 # one template per predicate (optional)
    on = "{x} is on {y}"                         # {NAME}: the parameter ?NAME of the declaration
    handempty = "the hand is empty"              # {1}, {2}, ...: arguments by position also work

    [negated]                                    # templates for (not (P ...)) (optional)
    on = "{x} is not on {y}"

Predicates without a template get a readable fallback from the predicate's and the arguments'
names: ``(on a b)`` -> "a is on b", ``(clear a)`` -> "a is clear", ``(handempty)`` -> "handempty
is true", ``(is-red a)`` -> "a is red", ``(has-key r k)`` -> "r has key k", the competitions'
styles (``have_image``, ``communicated_soil_data``, ``at_rock_sample``, ``fuel-level``: ``fallback``),
three or more arguments -> "in-city holds for a, b and c". Negation: "a is not on b" (the first " is " / " has "
negated), else "it is not true that ...". Conjunctions join with commas and "and"; disjunctions
read "at least one of: ...; ..."; quantifiers "for some ball b: ..." / "for every ball b: ...".
"""

from __future__ import annotations

import os
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

from ada.core.domain import Predicate, Vocabulary
from ada.core.formula import And, Atom, Exists, Forall, Formula, Not, Or, is_variable
from ada.errors import ConfigError, DataNotFound
from ada.io.files import read_text

DEFAULT_FRAME = "Reach a state where {goal}."
LANGUAGE_SUFFIX = ".language.toml"

_FIELD = re.compile(r"\{([^{}]*)\}")


@dataclass(frozen=True)
class Language:
    """Templates per predicate (over its parameter names or 1-based positions), templates of
    negated atoms, and the sentence frame (``{goal}`` is replaced by the verbalised goal)."""

    templates: Mapping[str, str] = field(default_factory=dict)
    negated: Mapping[str, str] = field(default_factory=dict)
    frame: str = DEFAULT_FRAME
    source: str = ""

    def __hash__(self) -> int:
        return hash((tuple(sorted(self.templates.items())), tuple(sorted(self.negated.items())), self.frame))


def language_path(domain_path: str | os.PathLike) -> Path:
    """Where a domain's language file lives: ``blocksworld.pddl`` -> ``blocksworld.language.toml``."""
    p = Path(domain_path)
    return p.with_name(p.stem + LANGUAGE_SUFFIX)


def _placeholders(template: str) -> list[str]:
    return _FIELD.findall(template)


def _check_template(pred: Predicate, template: str, where: str) -> None:
    names = [p.name.lstrip("?") for p in pred.params]
    used = _placeholders(template)
    for u in used:
        if u not in names and not (u.isdigit() and 1 <= int(u) <= len(names)):
            raise ConfigError(f"{where}: template {template!r} of ({pred.name} ...) names {{{u}}}, which is neither "
                              f"a parameter ({', '.join(names) or 'none'}) nor a position 1..{len(names)}")
    for i, n in enumerate(names, start=1):
        if n not in used and str(i) not in used:
            raise ConfigError(f"{where}: template {template!r} of ({pred.name} ...) leaves out argument {{{n}}}: "
                              f"every argument must be mentioned")


def load_language(path: str | os.PathLike, vocabulary: Vocabulary) -> Language:
    """Read a language TOML file (module docstring) and check it against ``vocabulary``: unknown
    predicates, unknown placeholders and templates that leave out an argument are ``ConfigError``."""
    p = Path(path)
    try:
        data = tomllib.loads(read_text(p, "language file"))
    except DataNotFound:
        raise ConfigError(f"language file not found: {p}") from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{p}: not valid TOML: {e}") from None
    unknown = sorted(set(data) - {"goal", "predicates", "negated"})
    if unknown:
        raise ConfigError(f"{p}: unknown key(s) {', '.join(unknown)} (allowed: goal, predicates, negated)")
    frame = data.get("goal", DEFAULT_FRAME)
    if not isinstance(frame, str) or "{goal}" not in frame:
        raise ConfigError(f"{p}: 'goal' must be a string containing {{goal}}, got {frame!r}")
    tables: dict[str, dict[str, str]] = {}
    for key in ("predicates", "negated"):
        table = data.get(key, {})
        if not isinstance(table, dict):
            raise ConfigError(f"{p}: [{key}] must be a table of predicate = \"template\"")
        for name, template in table.items():
            pred = vocabulary.predicate(name)
            if pred is None:
                raise ConfigError(f"{p}: [{key}] {name}: the domain declares no predicate {name!r}")
            if not isinstance(template, str):
                raise ConfigError(f"{p}: [{key}] {name}: the template must be a string, got {template!r}")
            _check_template(pred, template, str(p))
        tables[key] = {vocabulary.predicate(n).name: t for n, t in table.items()}  # type: ignore[union-attr]
    return Language(tables["predicates"], tables["negated"], frame, str(p))


# ----------------------------------------------------------------------------- words


def words(name: str) -> str:
    """``in-city`` -> ``in city``; ``atRobby`` -> ``at robby``."""
    spaced = re.sub(r"(?<=[a-z0-9])(?=[A-Z])", " ", name).replace("-", " ").replace("_", " ")
    return " ".join(spaced.lower().split())


def _list(items: Sequence[str]) -> str:
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + " and " + items[-1]


def _term(t: str) -> str:
    return t[1:] if is_variable(t) else t


PREPOSITIONS = frozenset(
    "at on in into inside onto above below under over near next by with without to from of off behind "
    "beside between across along around through via for as adjacent connected linked".split())
"""First words that read as a relation after "is" (``at``, ``on_board``, ``in-city``, ``next``)."""


def _participle(word: str) -> bool:
    return len(word) > 3 and word.endswith("ed")


def fallback(predicate: str, args: Sequence[str]) -> str:
    """The readable default for ``(predicate args...)`` (module docstring): the common naming styles
    of the competitions' domains read as English — ``(have_image d m)`` "d has image m",
    ``(communicated_soil_data w)`` "the soil data of w is communicated", ``(at_rock_sample w)``
    "rock sample is at w", ``(fuel-level a l)`` "the fuel level of a is l"; ``at``, ``on``,
    ``served``, ``visited`` as "x is at y", "x is served"."""
    w = words(predicate)
    first, _, rest = w.partition(" ")
    a = [_term(x) for x in args]
    if not a:
        return f"{w} is true"
    if len(a) <= 2 and first in ("have", "has") and rest:
        return f"{a[0]} has {rest}" + (f" {a[1]}" if len(a) == 2 else "")
    if len(a) == 1:
        if w.startswith(("is ", "has ")):
            return f"{a[0]} {w}"
        if rest and _participle(first) and rest.split()[0] not in PREPOSITIONS:
            return f"the {rest} of {a[0]} is {first}"
        if rest and first in PREPOSITIONS:
            return f"{rest} is {first} {a[0]}"
        return f"{a[0]} is {w}"
    if len(a) == 2:
        if w.startswith(("is ", "has ")):
            return f"{a[0]} {w} {a[1]}"
        if not rest and len(w) > 3 and w.endswith("s") and not w.endswith("ss"):  # a verb: (supports i m)
            return f"{a[0]} {w} {a[1]}"
        ws = w.split()
        if rest and not any(x in PREPOSITIONS or _participle(x) for x in ws):
            return f"the {w} of {a[0]} is {a[1]}"
        return f"{a[0]} is {w} {a[1]}"
    return f"{w} holds for {_list(a)}"


def _fill(template: str, pred: Predicate | None, args: Sequence[str]) -> str:
    names = [p.name.lstrip("?") for p in pred.params] if pred is not None else []
    values = {n: _term(a) for n, a in zip(names, args)}
    values.update({str(i): _term(a) for i, a in enumerate(args, start=1)})
    return _FIELD.sub(lambda m: values.get(m.group(1), m.group(0)), template)


def _negate(text: str) -> str:
    for word, neg in ((" is ", " is not "), (" has ", " does not have ")):
        if word in f" {text} ":
            i = f" {text} ".index(word)
            s = f" {text} "
            return (s[:i] + neg + s[i + len(word):]).strip()
    return f"it is not true that {text}"


class Verbaliser:
    """``verbalise(goal)`` -> the sentence; ``atom(a)`` / ``literal(a, positive)`` -> a clause."""

    def __init__(self, vocabulary: Vocabulary, language: Language | None = None):
        self.vocabulary = vocabulary
        self.language = language if language is not None else Language()

    def literal(self, atom: Atom, positive: bool = True) -> str:
        if atom.predicate == "=" and len(atom.args) == 2:
            a, b = (_term(x) for x in atom.args)
            return f"{a} is {b}" if positive else f"{a} is not {b}"
        pred = self.vocabulary.predicate(atom.predicate)
        lang = self.language
        if not positive and atom.predicate in lang.negated:
            return _fill(lang.negated[atom.predicate], pred, atom.args)
        if atom.predicate in lang.templates and (pred is None or len(pred.params) == len(atom.args)):
            text = _fill(lang.templates[atom.predicate], pred, atom.args)
        else:
            text = fallback(atom.predicate, atom.args)
        return text if positive else _negate(text)

    def atom(self, atom: Atom) -> str:
        return self.literal(atom, True)

    def clause(self, f: Formula) -> str:
        """``f`` as a clause (no frame, no capital, no full stop)."""
        if isinstance(f, Atom):
            return self.literal(f, True)
        if isinstance(f, Not):
            if isinstance(f.arg, Atom):
                return self.literal(f.arg, False)
            return f"it is not true that ({self.clause(f.arg)})"
        if isinstance(f, And):
            if not f.args:
                return "nothing in particular holds"
            return _list([self.clause(a) for a in f.args])
        if isinstance(f, Or):
            if len(f.args) == 1:
                return self.clause(f.args[0])
            return "at least one of: " + "; ".join(self.clause(a) for a in f.args)
        if isinstance(f, (Exists, Forall)):
            q = "some" if isinstance(f, Exists) else "every"
            vs = _list([f"{words(v.type)} {_term(v.name)}" for v in f.variables])
            return f"for {q} {vs}: {self.clause(f.body)}"
        raise TypeError(f"not a formula: {f!r}")

    def verbalise(self, goal: Formula) -> str:
        text = self.language.frame.replace("{goal}", self.clause(goal))
        return text[:1].upper() + text[1:]

    __call__ = verbalise


def verbalise(goal: Formula, vocabulary: Vocabulary, language: Language | None = None) -> str:
    """The sentence for ``goal`` (see :class:`Verbaliser`)."""
    return Verbaliser(vocabulary, language).verbalise(goal)


__all__ = ["DEFAULT_FRAME", "LANGUAGE_SUFFIX", "Language", "Verbaliser", "fallback", "language_path",
           "load_language", "verbalise", "words"]
