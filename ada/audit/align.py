"""Alignment: which ground-truth operator a learned operator stands for, and how its parameters map.

**Parameter alignment** (:func:`align_parameters`) looks for an injective mapping σ from the
learned operator's parameters to the ground-truth operator's that maximises the number of items
(precondition literals, add and delete effects) equal after renaming — a small maximum-common-
substructure search, exact by branch and bound: learned items are taken most-constrained first,
each either matched to a compatible true item (same section, predicate, polarity, arity, equal
constants, variables consistent with σ so far) or left unmatched, and a branch is cut when even
matching every remaining item in every (section, predicate) group could not beat the best mapping
found. Parameter types do not restrict σ (a wrong type is an error to report, not a reason to
misalign). A second pass maps the learned parameters left over, the same way but allowing
constants to differ, so that ``(object-of-type ?tool Axe)`` is seen as the counterpart of
``(object-of-type ?tool Pickaxe)``: the diff then says "wrong constant", not "extra and missing".
Ties go to the first mapping found; candidates are tried in the ground truth's item order, so the
result is deterministic. The search counts nodes; past ``max_nodes`` it stops with the best mapping
so far and says so (``exhaustive=False``) — never on a clock.

**Operator alignment** (:func:`match_operator`): the learned operator is aligned with the
ground-truth operator whose **effects** it reproduces best — first its add effects (what it
produces), then its delete effects —, then whose **preconditions** it reproduces best, then by
**name** (the learned name without its ``_k`` suffix equal to the true name, or equal up to
trailing digits), then by the ground truth's order. Effects are compared by an F1 in which each
effect counts ``1/df``, ``df`` being the number of ground-truth operators with an effect of that
form (predicate, polarity, constants): what an operator produces — ``(object-of-type ?x Bowl)``,
``(isHot ?o)`` — outweighs the bookkeeping every operator shares (a slot becomes empty), so a
two-ingredient bowl recipe stands for a bowl rule, not for the two-ingredient bed.
Only operators sharing at least one effect qualify; if none does, an operator whose name matches is
aligned by name; otherwise the learned operator has no counterpart. (The name comes after the
preconditions because names are the LLM's inventions: a ``mine-wool1`` that asks for a sword
stands for the sword rule, whatever the reference calls it.)
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Iterable, Mapping, Sequence

from ada.audit.metrics import OperatorScores, score
from ada.audit.normal import SECTIONS, Item, NormalOperator, normalize
from ada.core import Library, Operator, Vocabulary, is_variable

DEFAULT_MAX_NODES = 50_000
"""Search nodes per parameter alignment before the best mapping so far is returned."""


@dataclass(frozen=True, slots=True)
class ParameterAlignment:
    """An injective mapping of learned parameters to ground-truth parameters.

    ``mapping`` pairs are in the learned operator's parameter order; ``matched`` counts items equal
    under the mapping, ``near`` the items the second pass paired up to constants; ``nodes`` is the
    search effort and ``exhaustive`` whether the search finished (else the mapping is the best found
    within ``max_nodes``)."""

    mapping: tuple[tuple[str, str], ...]
    matched: int
    near: int = 0
    exhaustive: bool = True
    nodes: int = 0

    def as_dict(self) -> dict[str, str]:
        return dict(self.mapping)

    def inverse(self) -> dict[str, str]:
        return {t: l for l, t in self.mapping}


# --------------------------------------------------------------------------- parameter alignment


def _group(section: str, it: Item) -> tuple:
    return (section, it.key, it.positive, it.complex, len(it.args))


def _unify(l_args: Sequence[str], t_args: Sequence[str], fwd: Mapping[str, str], rev: Mapping[str, str],
           relaxed: bool) -> list[tuple[str, str]] | None:
    """New (learned, truth) pairs making the argument lists agree, or None."""
    new: dict[str, str] = {}
    new_rev: dict[str, str] = {}
    for a, b in zip(l_args, t_args):
        va, vb = is_variable(a), is_variable(b)
        if va and vb:
            cur = fwd.get(a, new.get(a))
            if cur is not None:
                if cur != b:
                    return None
                continue
            if b in rev or b in new_rev:
                return None
            new[a] = b
            new_rev[b] = a
        elif va or vb:
            return None
        elif a != b and not relaxed:
            return None
    return list(new.items())


class _Search:
    """Branch and bound over learned items (see the module docstring)."""

    def __init__(self, l_items: Sequence[tuple[str, Item]], t_items: Sequence[tuple[str, Item]],
                 fwd: Mapping[str, str], relaxed: bool, max_nodes: int):
        self.t_items = t_items
        self.relaxed = relaxed
        self.max_nodes = max_nodes
        self.nodes = 0
        self.exhaustive = True
        t_by_group: dict[tuple, list[int]] = {}
        for j, (s, it) in enumerate(t_items):
            t_by_group.setdefault(_group(s, it), []).append(j)
        cands: list[tuple[Item, tuple, list[int]]] = []
        for s, it in l_items:
            g = _group(s, it)
            js = [j for j in t_by_group.get(g, ())
                  if relaxed or all(is_variable(a) == is_variable(b) and (is_variable(a) or a == b)
                                    for a, b in zip(it.args, t_items[j][1].args))]
            if js:
                cands.append((it, g, js))
        # most constrained first; ties in a name-independent order (section, key), then as given
        cands.sort(key=lambda c: (len(c[2]), SECTIONS.index(c[1][0]), c[1][1]))
        self.items = cands
        self.rem: dict[tuple, int] = {}
        for _, g, _ in cands:
            self.rem[g] = self.rem.get(g, 0) + 1
        self.free = {g: len(t_by_group[g]) for g in self.rem}
        self.used: set[int] = set()
        self.fwd = dict(fwd)
        self.rev = {t: l for l, t in fwd.items()}
        self.best = -1
        self.best_map: dict[str, str] = dict(fwd)

    def bound(self) -> int:
        return sum(min(n, self.free[g]) for g, n in self.rem.items())

    def run(self) -> "_Search":
        self._dfs(0, 0)
        return self

    def _dfs(self, k: int, matched: int) -> None:
        self.nodes += 1
        if self.nodes > self.max_nodes:
            self.exhaustive = False
            return
        if k == len(self.items):
            if matched > self.best:
                self.best = matched
                self.best_map = dict(self.fwd)
            return
        if matched + self.bound() <= self.best:
            return
        item, g, js = self.items[k]
        self.rem[g] -= 1
        for j in js:
            if j in self.used:
                continue
            pairs = _unify(item.args, self.t_items[j][1].args, self.fwd, self.rev, self.relaxed)
            if pairs is None:
                continue
            self.used.add(j)
            self.free[g] -= 1
            for a, b in pairs:
                self.fwd[a] = b
                self.rev[b] = a
            self._dfs(k + 1, matched + 1)
            for a, b in pairs:
                del self.fwd[a]
                del self.rev[b]
            self.free[g] += 1
            self.used.discard(j)
            if not self.exhaustive:
                break
        if self.exhaustive and matched + self.bound() > self.best:
            self._dfs(k + 1, matched)
        self.rem[g] += 1


def _ordered(pairs: Mapping[str, str], learned: NormalOperator) -> tuple[tuple[str, str], ...]:
    return tuple((p.name, pairs[p.name]) for p in learned.parameters if p.name in pairs)


def align_parameters(learned: NormalOperator, truth: NormalOperator, *,
                     max_nodes: int = DEFAULT_MAX_NODES) -> ParameterAlignment:
    """The injective parameter mapping maximising agreement (see the module docstring)."""
    l_items = list(learned.items())
    t_items = list(truth.items())
    strict = _Search(l_items, t_items, {}, False, max_nodes).run()
    fwd = strict.best_map
    matched = max(strict.best, 0)
    # second pass: learned parameters no strict match placed, paired up to constants
    unmapped = {p.name for p in learned.parameters} - set(fwd)
    near = 0
    nodes = strict.nodes
    exhaustive = strict.exhaustive
    if unmapped:
        from ada.audit.metrics import image

        theirs = {it for _, it in t_items}
        used_truth = {image(it, fwd) for _, it in l_items} & theirs
        rest_l = [(s, it) for s, it in l_items if any(v in unmapped for v in it.variables)]
        rest_t = [(s, it) for s, it in t_items if it not in used_truth]
        relaxed = _Search(rest_l, rest_t, fwd, True, max_nodes).run()
        nodes += relaxed.nodes
        exhaustive = exhaustive and relaxed.exhaustive
        if relaxed.best > 0:
            near = relaxed.best
            fwd = relaxed.best_map
    return ParameterAlignment(_ordered(fwd, learned), matched, near, exhaustive, nodes)


# --------------------------------------------------------------------------- operator alignment


@dataclass(frozen=True, slots=True)
class OperatorMatch:
    """The ground-truth operator a learned operator stands for (``truth=None``: none).

    ``basis``: ``effects`` (it shares effects with ``truth``), ``name`` (no shared effect, but the
    names agree) or ``none``. ``scores`` are the per-section counts under ``alignment``;
    ``runner_up`` is the next candidate with its (weighted add-effect F1, precondition F1)."""

    learned: str
    truth: str | None
    basis: str
    alignment: ParameterAlignment | None
    scores: OperatorScores
    name_score: int = 0
    runner_up: tuple[str, float, float] | None = None


@dataclass(frozen=True)
class TruthIndex:
    """The ground-truth library in normal form, with per-operator group counts for cheap bounds."""

    library: Library
    vocabulary: Vocabulary
    type_predicates: tuple[str, ...]
    normal: tuple[NormalOperator, ...]
    effect_groups: tuple[dict, ...]
    weights: Mapping[tuple, float]
    """Effect form -> 1/df (forms no ground-truth operator has: 1)."""

    def weight(self, form: tuple) -> float:
        return self.weights.get(form, 1.0)

    def get(self, name: str) -> NormalOperator | None:
        for n in self.normal:
            if n.name == name:
                return n
        return None


def _form(section: str, it: Item) -> tuple:
    """An effect's form: section, predicate, polarity, arity and constants (variables abstracted)."""
    return _group(section, it) + (tuple(a if not is_variable(a) else "?" for a in it.args),)


def _effect_groups(n: NormalOperator) -> dict:
    out: dict = {}
    for s in ("add", "del"):
        for it in n.section(s):
            g = _form(s, it)
            out[g] = out.get(g, 0) + 1
    return out


@lru_cache(maxsize=16)
def truth_index(library: Library, vocabulary: Vocabulary, type_predicates: tuple[str, ...] = ()) -> TruthIndex:
    normal = tuple(normalize(o, vocabulary, type_predicates=type_predicates) for o in library)
    groups = tuple(_effect_groups(n) for n in normal)
    df: dict[tuple, int] = {}
    for g in groups:
        for form in g:
            df[form] = df.get(form, 0) + 1
    return TruthIndex(library, vocabulary, type_predicates, normal, groups, {f: 1.0 / d for f, d in df.items()})


def weighted_effect_f1(learned: NormalOperator, truth: NormalOperator, mapping: Mapping[str, str],
                       index: TruthIndex, sections: Sequence[str] = ("add", "del")) -> float:
    """F1 of the effects in ``sections`` with each effect weighted by ``index.weight`` of its form
    (1.0 when neither operator has any)."""
    from ada.audit.metrics import image

    num = den = 0.0
    for s in sections:
        theirs = truth.section(s)
        for it in learned.section(s):
            w = index.weight(_form(s, it))
            den += w
            if image(it, mapping) in theirs:
                num += w
        den += sum(index.weight(_form(s, it)) for it in theirs)
    return 2 * num / den if den else 1.0


_SUFFIX = re.compile(r"(#.*)$")


def learned_base(name: str) -> str:
    """``mine-wood_2`` -> ``mine-wood``; ``mine-wood#it0.def1`` -> ``mine-wood``."""
    head = _SUFFIX.sub("", name)
    stem, sep, tail = head.rpartition("_")
    return stem if sep and tail.isdigit() and stem else head


def name_score(learned: str, truth: str) -> int:
    """2: the learned base name is the true name; 1: equal up to trailing digits; 0: otherwise."""
    a, b = learned_base(learned).lower(), truth.lower()
    if a == b:
        return 2
    return 1 if a.rstrip("0123456789") == b.rstrip("0123456789") else 0


def _add_bound(learned_groups: Mapping, truth_groups: Mapping, index: TruthIndex) -> float:
    """An upper bound on the weighted add-effect F1 of any mapping (a match needs the same form)."""
    mine = {g: c for g, c in learned_groups.items() if g[0] == "add"}
    theirs = {g: c for g, c in truth_groups.items() if g[0] == "add"}
    den = sum(c * index.weight(g) for g, c in mine.items()) + sum(c * index.weight(g) for g, c in theirs.items())
    if den == 0:
        return 1.0
    shared = sum(min(c, theirs.get(g, 0)) * index.weight(g) for g, c in mine.items())
    return 2 * shared / den


def match_normal(learned: NormalOperator, index: TruthIndex, *, max_nodes: int = DEFAULT_MAX_NODES) -> OperatorMatch:
    """Align one normalised learned operator with ``index`` (see the module docstring)."""
    groups = _effect_groups(learned)
    bounds = [_add_bound(groups, index.effect_groups[i], index) for i in range(len(index.normal))]
    order = sorted(range(len(index.normal)), key=lambda i: (-bounds[i], i))
    scored: list[tuple[tuple, int, ParameterAlignment, OperatorScores]] = []
    best_add = -1.0
    for i in order:
        t = index.normal[i]
        ns = name_score(learned.name, t.name)
        if bounds[i] + 1e-9 < best_add and ns == 0:
            continue  # cannot reach the best add-effect agreement found (a name match is still kept)
        al = align_parameters(learned, t, max_nodes=max_nodes)
        sc = score(learned, t, al.as_dict())
        if sc.effects.matched == 0 and ns == 0:
            continue
        m = al.as_dict()
        adds = round(weighted_effect_f1(learned, t, m, index, ("add",)), 9) if sc.effects.matched else 0.0
        dels = round(weighted_effect_f1(learned, t, m, index, ("del",)), 9) if sc.effects.matched else 0.0
        key = (sc.effects.matched > 0, adds, dels, round(sc.pre.f1, 9), ns, -i)
        scored.append((key, i, al, sc))
        if sc.effects.matched:
            best_add = max(best_add, adds)
    if not scored:
        return OperatorMatch(learned.name, None, "none", None, OperatorScores())
    scored.sort(key=lambda x: x[0], reverse=True)
    key, i, al, sc = scored[0]
    runner = None
    if len(scored) > 1:
        k2, i2, _, sc2 = scored[1]
        runner = (index.normal[i2].name, k2[1], k2[3])
    basis = "effects" if key[0] else "name"
    return OperatorMatch(learned.name, index.normal[i].name, basis, al, sc, key[4], runner)


def match_operator(learned: Operator, truth: Library, vocabulary: Vocabulary, *, type_predicates: Iterable[str] = (),
                   max_nodes: int = DEFAULT_MAX_NODES) -> OperatorMatch:
    """Align ``learned`` with the ground-truth operator it stands for in ``truth``."""
    tp = tuple(sorted(type_predicates))
    index = truth_index(truth, vocabulary, tp)
    return match_normal(normalize(learned, vocabulary, type_predicates=tp), index, max_nodes=max_nodes)
