"""An operator as the audit reads it: typed parameters and three sets of items.

The audit compares operators as the action-model-learning literature does (FAMA, SAM): as sets of
precondition literals, add effects and delete effects over the operator's parameters. An
:class:`Item` is one such literal — a predicate key, its arguments (variables ``?x`` or constants)
and a polarity — or, for a precondition conjunct that is not a literal (``forall``, ``exists``,
``or``), the whole conjunct, keyed by its skeleton (bound variables renamed canonically, free
variables as placeholders) and with its free variables as arguments, so that it is compared under a
parameter mapping exactly like a literal.

Effects are compared by what they do to a state (``state_effects``): a delete of an atom the
operator also adds is no effect, and so is an add of an atom the precondition requires.


Two things are set aside rather than compared as literals:

- **static type facts**: a unary precondition literal whose predicate is named like a declared type
  (an LLM's ``(tile ?t)`` or ``(inventory ?i)``, or a type predicate of an untyped domain), or
  whose predicate the caller names in ``type_predicates``. PDDL typing already states them; the
  audit compares parameter types separately (``wrong-argument-type``), so precision and recall are
  taken *modulo* these facts on both sides;
- **equality constraints**: ``(= ?a ?b)`` and ``(not (= ?a ?b))`` are parameter constraints, kept
  in ``inequalities`` for the ``inequality-absent`` check, not scored as preconditions.

A variable used by a literal but not declared as a parameter (published completions often leave
``:parameters ()`` empty) becomes a parameter of unknown type (``""``): it is aligned like any other
but never reported as ill-typed.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import count
from typing import Iterable, Iterator, Mapping

from ada.core import And, Atom, Exists, Forall, Formula, Not, Operator, Or, Param, Vocabulary, conjuncts, is_variable
from ada.prompts.canonical import normalize_formula

SECTIONS: tuple[str, ...] = ("pre", "add", "del")
"""The three scored sets: preconditions, add effects, delete effects."""

UNKNOWN_TYPE = ""
"""The type of a variable an operator uses without declaring it."""

_PLACEHOLDER = "?#"


@dataclass(frozen=True, slots=True, order=True)
class Item:
    """One scored element of an operator: a literal, or a non-literal precondition conjunct.

    ``key`` is the predicate name (literals) or the conjunct's skeleton with placeholders ``?#0``,
    ``?#1``, ... for its free variables (``complex``); ``args`` are the terms, in order."""

    key: str
    args: tuple[str, ...] = ()
    positive: bool = True
    complex: bool = False

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(a for a in self.args if is_variable(a)))

    @property
    def constants(self) -> tuple[str, ...]:
        return tuple(a for a in self.args if not is_variable(a))

    def substitute(self, binding: Mapping[str, str]) -> "Item":
        return Item(self.key, tuple(binding.get(a, a) for a in self.args), self.positive, self.complex)

    def mentions(self, variable: str) -> bool:
        return variable in self.args

    def to_pddl(self) -> str:
        if self.complex:
            text = self.key
            for i in reversed(range(len(self.args))):  # ?#10 before ?#1
                text = text.replace(f"{_PLACEHOLDER}{i}", self.args[i])
            return text
        atom = f"({' '.join((self.key, *self.args))})"
        return atom if self.positive else f"(not {atom})"

    def __str__(self) -> str:
        return self.to_pddl()


@dataclass(frozen=True, slots=True)
class NormalOperator:
    """An operator as three item sets over typed parameters (see the module docstring)."""

    name: str
    parameters: tuple[Param, ...]
    pre: frozenset[Item]
    add: frozenset[Item]
    delete: frozenset[Item]
    inequalities: frozenset[tuple[str, str]] = frozenset()
    type_facts: tuple[Item, ...] = ()

    def section(self, name: str) -> frozenset[Item]:
        if name == "pre":
            return self.pre
        if name == "add":
            return self.add
        if name == "del":
            return self.delete
        raise KeyError(name)

    def items(self) -> Iterator[tuple[str, Item]]:
        """Every (section, item), sections in :data:`SECTIONS` order, items sorted."""
        for s in SECTIONS:
            for it in sorted(self.section(s)):
                yield s, it

    def parameter(self, name: str) -> Param | None:
        for p in self.parameters:
            if p.name == name:
                return p
        return None

    @property
    def effect_variables(self) -> frozenset[str]:
        """Variables some effect mentions: the objects the operator changes."""
        return frozenset(v for it in self.add | self.delete for v in it.variables)

    def size(self) -> int:
        return len(self.pre) + len(self.add) + len(self.delete)


# --------------------------------------------------------------------------- complex conjuncts


def _walk_vars(f: Formula, bound: frozenset[str], out: list[str]) -> None:
    if isinstance(f, Atom):
        out.extend(a for a in f.args if is_variable(a) and a not in bound and a not in out)
    elif isinstance(f, Not):
        _walk_vars(f.arg, bound, out)
    elif isinstance(f, (And, Or)):
        for a in f.args:
            _walk_vars(a, bound, out)
    elif isinstance(f, (Exists, Forall)):
        _walk_vars(f.body, bound | {v.name for v in f.variables}, out)


def _rename_bound(f: Formula, binding: dict[str, str], counter: Iterator[int]) -> Formula:
    if isinstance(f, Atom):
        return f.substitute(binding)
    if isinstance(f, Not):
        return Not(_rename_bound(f.arg, binding, counter))
    if isinstance(f, (And, Or)):
        return type(f)(tuple(_rename_bound(a, binding, counter) for a in f.args))
    if isinstance(f, (Exists, Forall)):
        inner = dict(binding)
        new_vars = []
        for v in f.variables:
            name = f"?_{next(counter)}"
            inner[v.name] = name
            new_vars.append(Param(name, v.type))
        return type(f)(tuple(new_vars), _rename_bound(f.body, inner, counter))
    raise TypeError(f"not a formula: {f!r}")


def complex_item(f: Formula) -> Item:
    """A non-literal conjunct as an :class:`Item`: its canonical skeleton and free variables."""
    g = normalize_formula(f)
    free: list[str] = []
    _walk_vars(g, frozenset(), free)
    placeholders = {v: f"{_PLACEHOLDER}{i}" for i, v in enumerate(free)}
    skeleton = _rename_bound(g, placeholders, count())
    return Item(skeleton.to_pddl(), tuple(free), True, True)


# --------------------------------------------------------------------------- normalisation


def type_predicate_names(vocabulary: Vocabulary, extra: Iterable[str] = ()) -> frozenset[str]:
    """Lower-cased names read as static type facts: the declared types, plus ``extra``."""
    return frozenset(t.lower() for t in vocabulary.type_names()) | frozenset(e.lower() for e in extra)


def normalize(op: Operator, vocabulary: Vocabulary, *, type_predicates: Iterable[str] = ()) -> NormalOperator:
    """The :class:`NormalOperator` of ``op`` (see the module docstring)."""
    types = type_predicate_names(vocabulary, type_predicates)
    pre: set[Item] = set()
    type_facts: list[Item] = []
    inequalities: set[tuple[str, str]] = set()
    for c in conjuncts(op.precondition):
        if isinstance(c, Atom):
            item = Item(c.predicate, c.args, True)
        elif isinstance(c, Not) and isinstance(c.arg, Atom):
            item = Item(c.arg.predicate, c.arg.args, False)
        else:
            pre.add(complex_item(c))
            continue
        if item.key == "=" and len(item.args) == 2:
            if not item.positive and item.args[0] != item.args[1]:
                inequalities.add(tuple(sorted(item.args)))  # type: ignore[arg-type]
            continue
        if item.positive and len(item.args) == 1 and item.key.lower() in types:
            type_facts.append(item)
            continue
        pre.add(item)
    add, delete = state_effects(op, pre)
    params = list(op.parameters)
    declared = {p.name for p in params}
    for it in sorted(pre | add | delete) + sorted(type_facts):
        for v in it.variables:
            if v not in declared:
                declared.add(v)
                params.append(Param(v, UNKNOWN_TYPE))
    for a, b in sorted(inequalities):
        for v in (a, b):
            if is_variable(v) and v not in declared:
                declared.add(v)
                params.append(Param(v, UNKNOWN_TYPE))
    return NormalOperator(op.name, tuple(params), frozenset(pre), add, delete, frozenset(inequalities),
                          tuple(sorted(type_facts)))


def state_effects(op: Operator, pre: Iterable[Item] = ()) -> tuple[frozenset[Item], frozenset[Item]]:
    """The add and delete items of ``op`` by what they do to a state (PDDL: delete, then add): an
    atom both deleted and added stays true, so its delete is no effect; an atom the precondition
    requires true is true already, so adding it is no effect, deleted or not (IPC rovers'
    ``communicate_*`` delete and re-add ``(available ?r)``, which they require: the same operator as
    one that leaves it alone, or that only re-adds it)."""
    added = {(e.atom.predicate, e.atom.args) for e in op.effects if e.positive}
    deleted = {(e.atom.predicate, e.atom.args) for e in op.effects if not e.positive}
    required = {(i.key, i.args) for i in pre if i.positive and not i.complex}
    add = frozenset(Item(p, a, True) for p, a in added - required)
    delete = frozenset(Item(p, a, False) for p, a in deleted - added)
    return add, delete


def is_invented(item: Item, vocabulary: Vocabulary) -> bool:
    """A literal over a predicate the vocabulary does not declare (complex conjuncts: never)."""
    return not item.complex and vocabulary.predicate(item.key) is None


def invented_constants(item: Item, vocabulary: Vocabulary) -> tuple[str, ...]:
    """The constants of a literal that the vocabulary does not declare."""
    if item.complex:
        return ()
    return tuple(c for c in item.constants if vocabulary.constant(c) is None)
