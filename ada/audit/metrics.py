"""Syntactic precision and recall of an operator against its ground-truth counterpart.

After alignment (``ada.audit.align``) a learned operator's items are renamed into the ground-truth
operator's parameters; per section (preconditions, add effects, delete effects):

- ``matched`` = |σ(learned) ∩ truth|, ``learned`` = |learned|, ``truth`` = |truth|;
- precision = matched / learned (1.0 when the learned set is empty: it claims nothing wrong);
- recall = matched / truth (1.0 when the true set is empty: nothing is missed).

Library figures are **micro** averages (counts summed over operators, then divided) and **macro**
averages (the mean of the per-operator ratios), as in FAMA's and SAM's evaluations.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

from ada.audit.normal import SECTIONS, Item, NormalOperator


@dataclass(frozen=True, slots=True)
class Score:
    """Counts of one section (or of several, summed)."""

    matched: int = 0
    learned: int = 0
    truth: int = 0

    @property
    def precision(self) -> float:
        return self.matched / self.learned if self.learned else 1.0

    @property
    def recall(self) -> float:
        return self.matched / self.truth if self.truth else 1.0

    @property
    def f1(self) -> float:
        total = self.learned + self.truth
        return 2 * self.matched / total if total else 1.0

    @property
    def perfect(self) -> bool:
        return self.matched == self.learned == self.truth

    def __add__(self, other: "Score") -> "Score":
        return Score(self.matched + other.matched, self.learned + other.learned, self.truth + other.truth)

    def to_json(self) -> dict:
        return {"matched": self.matched, "learned": self.learned, "truth": self.truth,
                "precision": round(self.precision, 6), "recall": round(self.recall, 6)}

    @staticmethod
    def from_json(d: Mapping) -> "Score":
        return Score(int(d["matched"]), int(d["learned"]), int(d["truth"]))


@dataclass(frozen=True, slots=True)
class OperatorScores:
    """Per-section scores of one operator (or micro sums over several)."""

    pre: Score = Score()
    add: Score = Score()
    delete: Score = Score()

    def section(self, name: str) -> Score:
        return {"pre": self.pre, "add": self.add, "del": self.delete}[name]

    @property
    def effects(self) -> Score:
        return self.add + self.delete

    @property
    def overall(self) -> Score:
        return self.pre + self.add + self.delete

    @property
    def perfect(self) -> bool:
        return self.pre.perfect and self.add.perfect and self.delete.perfect

    def __add__(self, other: "OperatorScores") -> "OperatorScores":
        return OperatorScores(self.pre + other.pre, self.add + other.add, self.delete + other.delete)

    def to_json(self) -> dict:
        return {s: self.section(s).to_json() for s in SECTIONS}

    @staticmethod
    def from_json(d: Mapping) -> "OperatorScores":
        return OperatorScores(Score.from_json(d["pre"]), Score.from_json(d["add"]), Score.from_json(d["del"]))


FRESH_PREFIX = "?~"
"""Prefix of a learned variable that the alignment maps to no ground-truth parameter."""


def image(item: Item, mapping: Mapping[str, str]) -> Item:
    """``item`` renamed by ``mapping``; an unmapped variable ``?x`` becomes ``?~x`` (never a truth name)."""
    return Item(item.key, tuple(mapping.get(a, FRESH_PREFIX + a[1:]) if a.startswith("?") else a for a in item.args),
                item.positive, item.complex)


def mapped_section(op: NormalOperator, section: str, mapping: Mapping[str, str]) -> frozenset[Item]:
    return frozenset(image(it, mapping) for it in op.section(section))


def score(learned: NormalOperator, truth: NormalOperator, mapping: Mapping[str, str]) -> OperatorScores:
    """Per-section counts of ``learned`` renamed by ``mapping`` against ``truth``."""
    out = []
    for s in SECTIONS:
        mine = mapped_section(learned, s, mapping)
        theirs = truth.section(s)
        out.append(Score(len(mine & theirs), len(mine), len(theirs)))
    return OperatorScores(*out)


def micro(scores: Iterable[OperatorScores]) -> OperatorScores:
    """Counts summed over operators."""
    total = OperatorScores()
    for s in scores:
        total = total + s
    return total


@dataclass(frozen=True, slots=True)
class MacroScores:
    """Mean per-operator precision and recall per section (and pooled over all items)."""

    n: int
    precision: tuple[tuple[str, float], ...]
    recall: tuple[tuple[str, float], ...]

    def p(self, section: str) -> float:
        return dict(self.precision)[section]

    def r(self, section: str) -> float:
        return dict(self.recall)[section]

    def to_json(self) -> dict:
        return {"n": self.n, "precision": {k: round(v, 6) for k, v in self.precision},
                "recall": {k: round(v, 6) for k, v in self.recall}}


MACRO_SECTIONS = SECTIONS + ("all",)


def macro(scores: Sequence[OperatorScores]) -> MacroScores:
    """Means of per-operator ratios (1.0 for every section of an empty list)."""
    def pick(s: OperatorScores, name: str) -> Score:
        return s.overall if name == "all" else s.section(name)

    n = len(scores)
    prec = tuple((k, sum(pick(s, k).precision for s in scores) / n if n else 1.0) for k in MACRO_SECTIONS)
    rec = tuple((k, sum(pick(s, k).recall for s in scores) / n if n else 1.0) for k in MACRO_SECTIONS)
    return MacroScores(n, prec, rec)
