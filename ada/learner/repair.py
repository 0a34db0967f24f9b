"""Syntax correction of LLM-proposed operators and goals, with everything it does recorded.

``repair_operator`` and ``repair_goal`` never raise on model output: they return a
:class:`RepairResult` holding the repaired value (or ``None`` and a ``rejected_reason``), every
:class:`Drop` (what was removed, and why) and every :class:`Fix` (what was changed in place).

The rules (see ``docs/prompts_and_repair.md`` for the reasoning):

Atoms (in preconditions, effects and goals), checked in this order — a failing atom is dropped
(inside ``not`` the negation goes with it):

1. the predicate must be in the vocabulary (a different spelling of case is mapped to the
   canonical one: fix ``predicate-case``); ``=`` is known only if the vocabulary declares
   ``:equality``                                                  -> drop ``unknown-predicate``
2. in an effect, the predicate must not be static (the caller names the static predicates:
   what is static depends on the environment — Mini Minecraft's ``object-of-type`` is changed by
   mining and crafting, its ``tile-*`` adjacency is not)         -> drop ``static-in-effect``
3. the number of arguments must match the declaration            -> drop ``wrong-arity``
4. a term that is not a variable must be a known constant (for goals: one of the task's objects
   or a constant; case mapped: fix ``constant-case``)             -> drop ``unknown-constant``
   and its type must be a subtype of the declared argument type   -> drop ``ill-typed``
5. a variable gets its type from the predicate signatures where it is used, the first use first:
   a later use whose declared argument type is incompatible with the type established so far
   (neither a subtype nor a supertype of it) drops that atom     -> drop ``type-conflict``.
   Types only ever get more specific, so the final type fits every use that was kept.

Operators, after the atoms: duplicate effects are dropped (``duplicate-effect``), a delete of an
atom the operator also adds is dropped (``contradictory-effect``: under PDDL semantics the add
wins, so the delete did nothing). Parameters are recomputed: every variable that occurs free in the
kept precondition or effects is a parameter, typed as in 5 (a declared type more specific than the
inferred one is kept; otherwise fix ``parameter-retyped``); declared parameters keep their declared
order, variables used but not declared are appended in order of first appearance (fix
``parameter-added``); declared but unused parameters are dropped (``unused-parameter``), as are
repeated declarations (``duplicate-parameter``). Quantified variables are typed the same way inside
their scope (fix ``variable-retyped``; unused ones are dropped: ``unused-variable``; a quantifier
left without variables is replaced by its body). Quantified preconditions are kept when well typed.

Operators are rejected when: no effect is left (``no-valid-effect``); the precondition requires an
atom and its negation at top level (``contradictory-precondition``); there are more parameters than
``max_arity`` (``over-arity``; the published Mining run used 7, the published Crafting run 9); or,
with ``balance="reject"`` (the default), the operator is *unbalanced*: it deletes an atom that is
not one of the positive top-level conjuncts of its precondition (``unbalanced``). With
``balance="drop"`` such deletes are dropped instead (``unbalanced-delete``), with ``balance="off"``
they are kept. The rule is conservative: an add without a matching delete is never flagged. The
29 reference Mini Minecraft operators pass it unchanged; the reference ALFRED domain does not (its
Put operators delete ``holdsAny`` without requiring it), so ALFRED repairs with ``balance="off"``.

Goals: the same atom checks over the task's objects and the vocabulary's constants; free variables
are closed existentially (fix ``existential-closure``) unless ``close_free_variables=False``, in
which case atoms with free variables are dropped (``free-variable``). An empty goal is rejected
(``empty-goal``), as is a top-level contradiction (``contradictory-goal``).

Repair is idempotent: repairing a repaired value changes nothing and drops nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Generic, Iterable, Literal as TypingLiteral, Mapping, TypeVar

from ada.core import (
    TRUE,
    And,
    Atom,
    Exists,
    Forall,
    Formula,
    Literal,
    Not,
    Operator,
    Or,
    Param,
    Problem,
    Vocabulary,
    conjuncts,
    free_variables,
    is_variable,
)

T = TypeVar("T")

DEFAULT_MAX_ARITY = 7
"""The arity limit of the published Mining run (``--maximum_operator_arity 7``); Crafting used 9."""

# drop reasons
UNKNOWN_PREDICATE = "unknown-predicate"
STATIC_IN_EFFECT = "static-in-effect"
WRONG_ARITY = "wrong-arity"
UNKNOWN_CONSTANT = "unknown-constant"
ILL_TYPED = "ill-typed"
TYPE_CONFLICT = "type-conflict"
FREE_VARIABLE = "free-variable"
DUPLICATE_EFFECT = "duplicate-effect"
CONTRADICTORY_EFFECT = "contradictory-effect"
UNUSED_PARAMETER = "unused-parameter"
DUPLICATE_PARAMETER = "duplicate-parameter"
UNUSED_VARIABLE = "unused-variable"
UNBALANCED_DELETE = "unbalanced-delete"
DROP_REASONS = frozenset({
    UNKNOWN_PREDICATE, STATIC_IN_EFFECT, WRONG_ARITY, UNKNOWN_CONSTANT, ILL_TYPED, TYPE_CONFLICT,
    FREE_VARIABLE, DUPLICATE_EFFECT, CONTRADICTORY_EFFECT, UNUSED_PARAMETER, DUPLICATE_PARAMETER,
    UNUSED_VARIABLE, UNBALANCED_DELETE,
})

# fix reasons
PREDICATE_CASE = "predicate-case"
CONSTANT_CASE = "constant-case"
PARAMETER_RETYPED = "parameter-retyped"
PARAMETER_ADDED = "parameter-added"
VARIABLE_RETYPED = "variable-retyped"
EXISTENTIAL_CLOSURE = "existential-closure"
FIX_REASONS = frozenset({
    PREDICATE_CASE, CONSTANT_CASE, PARAMETER_RETYPED, PARAMETER_ADDED, VARIABLE_RETYPED, EXISTENTIAL_CLOSURE,
})

# rejection reasons
NO_VALID_EFFECT = "no-valid-effect"
OVER_ARITY = "over-arity"
UNBALANCED = "unbalanced"
CONTRADICTORY_PRECONDITION = "contradictory-precondition"
EMPTY_GOAL = "empty-goal"
CONTRADICTORY_GOAL = "contradictory-goal"
PLACEHOLDER_IN_GOAL = "placeholder-in-goal"
REJECT_REASONS = frozenset({
    NO_VALID_EFFECT, OVER_ARITY, UNBALANCED, CONTRADICTORY_PRECONDITION, EMPTY_GOAL, CONTRADICTORY_GOAL,
    PLACEHOLDER_IN_GOAL,
})

Balance = TypingLiteral["reject", "drop", "off"]


@dataclass(frozen=True, slots=True)
class Drop:
    """Something removed: ``reason`` (one of ``DROP_REASONS``), the ``item`` as PDDL text, where and why."""

    reason: str
    item: str
    detail: str = ""

    def __str__(self) -> str:
        return f"{self.reason}: {self.item}" + (f" ({self.detail})" if self.detail else "")


@dataclass(frozen=True, slots=True)
class Fix:
    """Something changed in place: ``reason`` (one of ``FIX_REASONS``), the ``item``, and how."""

    reason: str
    item: str
    detail: str = ""

    def __str__(self) -> str:
        return f"{self.reason}: {self.item}" + (f" ({self.detail})" if self.detail else "")


@dataclass(frozen=True, slots=True)
class RepairResult(Generic[T]):
    """The repaired ``value`` (``None`` if rejected), what was dropped and fixed, why it was rejected."""

    value: T | None
    drops: tuple[Drop, ...] = ()
    fixes: tuple[Fix, ...] = ()
    rejected_reason: str | None = None
    rejected_detail: str = ""

    @property
    def ok(self) -> bool:
        return self.value is not None

    @property
    def operator(self) -> T | None:
        """The repaired operator (alias of ``value`` for :func:`repair_operator` results)."""
        return self.value

    @property
    def goal(self) -> T | None:
        """The repaired goal (alias of ``value`` for :func:`repair_goal` results)."""
        return self.value

    @property
    def changed(self) -> bool:
        return bool(self.drops or self.fixes)


# --------------------------------------------------------------------------- the checker


@dataclass(slots=True)
class _Var:
    name: str
    declared: str | None  # declared type (None: not declared)
    type: str | None = None  # the type established by the uses so far
    used: bool = False


@dataclass(slots=True)
class _Checker:
    vocabulary: Vocabulary
    objects: Mapping[str, str]  # goal terms: task objects (name -> type); empty for operators
    static: frozenset[str]  # canonical predicate names
    free_scope: dict[str, _Var]  # parameters (operators) or free variables (goals)
    allow_free: bool = True
    drops: list[Drop] = field(default_factory=list)
    fixes: list[Fix] = field(default_factory=list)
    free_order: list[str] = field(default_factory=list)  # free variables in order of first use
    scopes: list[dict[str, _Var]] = field(default_factory=list)

    # ---- types

    def known_type(self, t: str) -> bool:
        return t in self.vocabulary.type_names() or t == "object"

    def sub(self, a: str, b: str) -> bool:
        return a == b or self.vocabulary.is_subtype(a, b)

    def compatible(self, a: str, b: str) -> bool:
        return self.sub(a, b) or self.sub(b, a)

    def most_specific(self, a: str, b: str) -> str:
        return a if self.sub(a, b) else b

    # ---- terms

    def lookup_var(self, name: str) -> _Var | None:
        for scope in reversed(self.scopes):
            if name in scope:
                return scope[name]
        if name in self.free_scope:
            return self.free_scope[name]
        if not self.allow_free:
            return None
        v = _Var(name, None)
        self.free_scope[name] = v
        return v

    def lookup_constant(self, name: str) -> tuple[str, str] | None:
        """(canonical name, type) of a task object or vocabulary constant."""
        if name in self.objects:
            return name, self.objects[name]
        c = self.vocabulary.constant(name)
        if c is not None and c.name == name:
            return c.name, c.type
        lower = name.lower()
        for o, t in self.objects.items():
            if o.lower() == lower:
                return o, t
        if c is not None:
            return c.name, c.type
        return None

    # ---- atoms

    def atom(self, atom: Atom, where: str, *, effect: bool = False) -> Atom | None:
        """The atom with canonical names, or None (and a recorded drop)."""
        text = atom.to_pddl()
        if atom.predicate == "=":
            if ":equality" not in self.vocabulary.requirements:
                self.drops.append(Drop(UNKNOWN_PREDICATE, text, f"{where}: '=' needs :equality"))
                return None
            if len(atom.args) != 2:
                self.drops.append(Drop(WRONG_ARITY, text, f"{where}: '=' takes 2 arguments"))
                return None
            return self._terms(atom, ("object", "object"), where, untyped=True)
        pred = self.vocabulary.predicate(atom.predicate)
        if pred is None:
            self.drops.append(Drop(UNKNOWN_PREDICATE, text, where))
            return None
        if effect and pred.name in self.static:
            self.drops.append(Drop(STATIC_IN_EFFECT, text, f"{where}: {pred.name} is static"))
            return None
        if len(atom.args) != pred.arity:
            self.drops.append(Drop(WRONG_ARITY, text, f"{where}: {pred.name} takes {pred.arity}, got {len(atom.args)}"))
            return None
        out = self._terms(atom, pred.types, where)
        if out is None:
            return None
        if pred.name != atom.predicate:
            self.fixes.append(Fix(PREDICATE_CASE, text, f"{atom.predicate} -> {pred.name}"))
        return Atom(pred.name, out.args)

    def _terms(self, atom: Atom, types: tuple[str, ...], where: str, untyped: bool = False) -> Atom | None:
        text = atom.to_pddl()
        pending: dict[str, str] = {}  # variable -> tentative type
        args: list[str] = []
        renamed: list[tuple[str, str]] = []
        touched: list[_Var] = []
        for pos, (term, expected) in enumerate(zip(atom.args, types)):
            if is_variable(term):
                var = self.lookup_var(term)
                if var is None:
                    self.drops.append(Drop(FREE_VARIABLE, text, f"{where}: {term} is not bound"))
                    return None
                touched.append(var)
                args.append(term)
                if untyped:
                    continue
                cur = pending.get(term, var.type)
                if cur is None:
                    pending[term] = expected
                elif self.compatible(cur, expected):
                    pending[term] = self.most_specific(cur, expected)
                else:
                    self.drops.append(Drop(
                        TYPE_CONFLICT, text,
                        f"{where}: {term} is {cur}, argument {pos + 1} of {atom.predicate} needs {expected}",
                    ))
                    return None
            else:
                found = self.lookup_constant(term)
                if found is None:
                    what = "an object of the task or a constant" if self.objects else "a constant"
                    self.drops.append(Drop(UNKNOWN_CONSTANT, text, f"{where}: {term} is not {what}"))
                    return None
                name, ctype = found
                if not untyped and not self.sub(ctype, expected):
                    self.drops.append(Drop(
                        ILL_TYPED, text, f"{where}: {name} is {ctype}, argument {pos + 1} needs {expected}",
                    ))
                    return None
                if name != term:
                    renamed.append((term, name))
                args.append(name)
        for var in touched:
            var.used = True
            if var.name in pending:
                var.type = pending[var.name]
            if var.name in self.free_scope and self.free_scope[var.name] is var and var.name not in self.free_order:
                self.free_order.append(var.name)
        for old, new in renamed:
            self.fixes.append(Fix(CONSTANT_CASE, text, f"{old} -> {new}"))
        return Atom(atom.predicate, tuple(args))

    # ---- formulas

    def formula(self, f: Formula, where: str) -> Formula | None:
        """The checked formula, or None when nothing of it is left."""
        if isinstance(f, Atom):
            return self.atom(f, where)
        if isinstance(f, Not):
            inner = self.formula(f.arg, where)
            return None if inner is None else Not(inner)
        if isinstance(f, (And, Or)):
            if not f.args:
                return f
            kept = [x for x in (self.formula(a, where) for a in f.args) if x is not None]
            return type(f)(tuple(kept)) if kept else None
        if isinstance(f, (Exists, Forall)):
            scope: dict[str, _Var] = {}
            for v in f.variables:
                if v.name not in scope:
                    scope[v.name] = _Var(v.name, v.type)
            self.scopes.append(scope)
            try:
                body = self.formula(f.body, where)
            finally:
                self.scopes.pop()
            if body is None:
                return None
            variables: list[Param] = []
            kw = "exists" if isinstance(f, Exists) else "forall"
            for v in scope.values():
                if not v.used:
                    self.drops.append(Drop(UNUSED_VARIABLE, v.name, f"{where}: {kw} variable not used"))
                    continue
                t = self.final_type(v)
                if t != v.declared:
                    self.fixes.append(Fix(VARIABLE_RETYPED, v.name, f"{v.declared} -> {t}"))
                variables.append(Param(v.name, t))
            if not variables:
                return body
            return Exists(tuple(variables), body) if isinstance(f, Exists) else Forall(tuple(variables), body)
        raise TypeError(f"not a formula: {f!r}")

    def final_type(self, v: _Var) -> str:
        inferred = v.type or v.declared or "object"
        if v.declared and v.declared != inferred and self.known_type(v.declared) and self.sub(v.declared, inferred):
            return v.declared  # a declared type more specific than the uses need is kept
        return inferred


def _static_names(vocabulary: Vocabulary, static: Iterable[str]) -> frozenset[str]:
    out = set()
    for s in static:
        p = vocabulary.predicate(s)
        out.add(p.name if p is not None else s)
    return frozenset(out)


def _top_literals(f: Formula) -> tuple[set[Atom], set[Atom]]:
    pos: set[Atom] = set()
    neg: set[Atom] = set()
    for c in conjuncts(f):
        if isinstance(c, Atom):
            pos.add(c)
        elif isinstance(c, Not) and isinstance(c.arg, Atom):
            neg.add(c.arg)
    return pos, neg


def _result(value, checker: _Checker, reason: str | None = None, detail: str = "") -> RepairResult:
    return RepairResult(
        None if reason else value,
        tuple(checker.drops),
        tuple(checker.fixes),
        reason,
        detail,
    )


# --------------------------------------------------------------------------- operators


def repair_operator(
    op: Operator,
    vocabulary: Vocabulary,
    *,
    static_predicates: Iterable[str] = (),
    max_arity: int = DEFAULT_MAX_ARITY,
    balance: Balance = "reject",
) -> RepairResult[Operator]:
    """Repair one operator against ``vocabulary`` (rules in the module docstring)."""
    if balance not in ("reject", "drop", "off"):
        raise ValueError(f"balance must be 'reject', 'drop' or 'off', got {balance!r}")
    params: dict[str, _Var] = {}
    drops: list[Drop] = []
    for p in op.parameters:
        if p.name in params:
            drops.append(Drop(DUPLICATE_PARAMETER, p.to_pddl(), "parameters: declared twice"))
            continue
        params[p.name] = _Var(p.name, p.type)
    ck = _Checker(vocabulary, {}, _static_names(vocabulary, static_predicates), params, allow_free=True)
    ck.drops.extend(drops)

    pre = ck.formula(op.precondition, "precondition")
    if pre is None:
        pre = TRUE

    effects: list[Literal] = []
    for e in op.effects:
        a = ck.atom(e.atom, "effect", effect=True)
        if a is None:
            continue
        lit = Literal(a, e.positive)
        if lit in effects:
            ck.drops.append(Drop(DUPLICATE_EFFECT, lit.to_pddl(), "effect: listed twice"))
            continue
        effects.append(lit)
    adds = {e.atom for e in effects if e.positive}
    kept: list[Literal] = []
    for e in effects:
        if not e.positive and e.atom in adds:
            ck.drops.append(Drop(CONTRADICTORY_EFFECT, e.to_pddl(), "effect: the same atom is also added"))
            continue
        kept.append(e)
    effects = kept

    pos, neg = _top_literals(pre)
    if balance != "off":
        balanced: list[Literal] = []
        unbalanced: list[Literal] = []
        for e in effects:
            (unbalanced if (not e.positive and e.atom not in pos) else balanced).append(e)
        if unbalanced and balance == "drop":
            for e in unbalanced:
                ck.drops.append(Drop(UNBALANCED_DELETE, e.to_pddl(), "effect: deletes an atom the precondition does not require"))
            effects = balanced

    # parameters: every variable free in the kept precondition and effects
    used: set[str] = set(free_variables(pre))
    for e in effects:
        used.update(a for a in e.atom.args if is_variable(a))
    declared_order = list(params)
    new_params: list[Param] = []
    for name in declared_order:
        v = params[name]
        if v.declared is None:
            continue
        if name not in used:
            ck.drops.append(Drop(UNUSED_PARAMETER, Param(name, v.declared).to_pddl(), "parameters: not used by any kept literal"))
            continue
        t = ck.final_type(v)
        if t != v.declared:
            ck.fixes.append(Fix(PARAMETER_RETYPED, name, f"{v.declared} -> {t}"))
        new_params.append(Param(name, t))
    for name in ck.free_order:
        v = params[name]
        if v.declared is not None or name not in used:
            continue
        t = ck.final_type(v)
        ck.fixes.append(Fix(PARAMETER_ADDED, Param(name, t).to_pddl(), "parameters: used but not declared"))
        new_params.append(Param(name, t))

    repaired = Operator(op.name, tuple(new_params), pre, tuple(effects))
    if not effects:
        return _result(repaired, ck, reason=NO_VALID_EFFECT, detail="no effect is left after repair")
    if pos & neg:
        clash = sorted(a.to_pddl() for a in pos & neg)
        return _result(repaired, ck, reason=CONTRADICTORY_PRECONDITION, detail=f"requires and forbids {', '.join(clash)}")
    if len(new_params) > max_arity:
        return _result(repaired, ck, reason=OVER_ARITY, detail=f"{len(new_params)} parameters > {max_arity}")
    if balance == "reject":
        bad = [e.to_pddl() for e in effects if not e.positive and e.atom not in pos]
        if bad:
            return _result(repaired, ck, reason=UNBALANCED, detail=f"deletes atoms the precondition does not require: {', '.join(bad)}")
    return _result(repaired, ck)


# --------------------------------------------------------------------------- goals


def _objects_map(objects) -> dict[str, str]:
    if isinstance(objects, Problem):
        return {o.name: o.type for o in objects.objects}
    if isinstance(objects, Mapping):
        return dict(objects)
    return {o.name: o.type for o in objects}


def repair_goal(
    formula: Formula,
    vocabulary: Vocabulary,
    objects: Mapping[str, str] | Iterable[Param] | Problem,
    *,
    close_free_variables: bool = True,
    placeholders: Mapping[str, str] | None = None,
) -> RepairResult[Formula]:
    """Repair one goal formula over the task's ``objects`` (name -> type, params, or the problem).

    ``placeholders``: constants the environment uses as markers rather than as things a goal can
    ask for, each with the reason (Mini Minecraft's ``Hypothetical``, the type of an object that
    does not exist yet); a goal that requires one positively is rejected (``placeholder-in-goal``):
    no state of the environment satisfies it."""
    ck = _Checker(vocabulary, _objects_map(objects), frozenset(), {}, allow_free=close_free_variables)
    goal = ck.formula(formula, "goal")
    if goal is None or (isinstance(goal, And) and not goal.args):
        return _result(goal if goal is not None else TRUE, ck, reason=EMPTY_GOAL, detail="nothing is left of the goal")
    if ck.free_order:
        variables = tuple(Param(n, ck.final_type(ck.free_scope[n])) for n in ck.free_order)
        ck.fixes.append(Fix(EXISTENTIAL_CLOSURE, " ".join(v.to_pddl() for v in variables), "goal: free variables closed by exists"))
        goal = Exists(variables, goal)
    pos, neg = _top_literals(goal)
    if pos & neg:
        clash = sorted(a.to_pddl() for a in pos & neg)
        return _result(goal, ck, reason=CONTRADICTORY_GOAL, detail=f"requires and forbids {', '.join(clash)}")
    if placeholders:
        named = _required_placeholder_atom(goal, frozenset(placeholders))
        if named is not None:
            const = next(t for t in named.args if t in placeholders)
            return _result(goal, ck, reason=PLACEHOLDER_IN_GOAL,
                           detail=f"requires {named.to_pddl()}: {const} {placeholders[const]}")
    return _result(goal, ck)


def _required_placeholder_atom(f: Formula, placeholders: frozenset[str], positive: bool = True) -> Atom | None:
    """An atom naming a placeholder that every way of satisfying ``f`` makes true (the first in
    reading order), or None. Under an even number of negations a conjunction requires what any
    conjunct requires and a disjunction only what every disjunct requires (a goal ``(or A (p o24))``
    may hold through ``A``); under an odd number the roles swap (De Morgan)."""
    if isinstance(f, Atom):
        return f if positive and any(t in placeholders for t in f.args) else None
    if isinstance(f, Not):
        return _required_placeholder_atom(f.arg, placeholders, not positive)
    if isinstance(f, (And, Or)):
        found = [_required_placeholder_atom(g, placeholders, positive) for g in f.args]
        if isinstance(f, And) == positive:  # every part must hold: any requirement counts
            return next((a for a in found if a is not None), None)
        return found[0] if found and all(a is not None for a in found) else None
    if isinstance(f, (Exists, Forall)):
        return _required_placeholder_atom(f.body, placeholders, positive)
    return None
