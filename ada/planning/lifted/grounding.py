"""Relaxed grounding by precondition components, then ground relevance.

An operator's positive preconditions split into *components*: maximal groups of literals connected
by shared variables. Components share no variable, so the operator is applicable exactly when every
component has a satisfying binding (plus the negative literals and inequalities, which may span
components). Grounding a 9-parameter crafting operator thus costs the sum, not the product, of its
components' bindings — a few hundred instead of millions.

Steps:

1. relaxed reachability from the initial state (delete relaxation, negative literals ignored),
   component by component, to a fixpoint: the reachable atoms and every component's bindings;
2. *static* atoms: those no effect of a relevant operator can unify with (e.g. tile adjacency,
   ``(object-of-type ?x WorkStation)`` when nothing ever creates or destroys work stations): true
   forever if in the initial state, false forever otherwise. They are folded into the bindings;
3. ground relevance, backward from the goal atom with polarity: an effect instance is relevant if
   it adds a needed-true atom or deletes a needed-false one; the bindings it can use become
   relevant, and their atoms needed-true; a relevant operator's negative literals make the matching
   reachable atoms needed-false. Bindings no relevant effect can use are dropped, and the search
   state keeps only relevant fluent atoms (a projection that keeps every precondition, so it loses
   no plan).
"""

from __future__ import annotations

import itertools
import operator
from dataclasses import dataclass

from ada.core.formula import is_variable
from ada.planning.budget import WorkMeter
from ada.planning.lifted.normalize import GOAL_ATOM, NormalOperator, NormalTask, Tup
from ada.planning.lifted.relevance import constant_checker

# Literal templates: (predicate, args) where an int arg is a variable index and a str a constant.
Template = tuple[str, tuple["int | str", ...]]


class GroundingTooLarge(Exception):
    """A component or effect has more instances than the planner is willing to enumerate."""


MAX_INSTANCES = 2_000_000


@dataclass(slots=True)
class Component:
    vars: tuple[int, ...]  # op variable indices, in order of first appearance
    literals: tuple[Template, ...]


@dataclass(slots=True)
class Schema:
    """An operator prepared for grounding: variables by index, components, templates."""

    op: NormalOperator
    domains: tuple[tuple[str, ...], ...]  # per variable: the objects of its types
    components: tuple[Component, ...]
    free: tuple[int, ...]  # variables in no positive literal
    var_comp: tuple[int, ...]  # per variable: its component index or -1
    var_pos: tuple[int, ...]  # per variable: position inside its component's binding tuple
    neg: tuple[Template, ...]
    neq: tuple[tuple["int | str", "int | str"], ...]
    add: tuple[Template, ...]
    delete: tuple[Template, ...]
    plan_args: tuple["int | str", ...]


@dataclass(slots=True)
class GroundComponent:
    vars: tuple[int, ...]
    values: list[tuple[str, ...]]  # relevant bindings
    masks: list[int]  # per binding: bitmask of its fluent atoms
    atom_ids: list[tuple[int, ...]]  # per binding: ids of its fluent atoms


@dataclass(slots=True)
class GroundOperator:
    schema: Schema
    components: list[GroundComponent]


@dataclass(slots=True)
class GroundTask:
    atoms: list[Tup]  # id -> fluent relevant atom
    atom_id: dict[Tup, int]
    static_true: set[Tup]
    init_mask: int
    goal_id: int
    operators: list[GroundOperator]
    relevant_add_mask: int  # atoms needed true
    relevant_del_mask: int  # atoms needed false
    stats: dict[str, int]


def _template(t: Tup, index: dict[str, int]) -> Template:
    return (t[0], tuple(index[a] if is_variable(a) else a for a in t[1:]))


def make_schema(op: NormalOperator, task: NormalTask) -> Schema:
    index = {v: i for i, v in enumerate(op.variables)}
    domains = tuple(task.objects_of_types(ts) for ts in op.var_types)
    pos = [_template(t, index) for t in op.pos]
    # union-find over variables of positive literals
    parent = list(range(len(op.variables)))

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for _, args in pos:
        vs = [a for a in args if isinstance(a, int)]
        for a, b in zip(vs, vs[1:]):
            ra, rb = find(a), find(b)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
    groups: dict[object, list[Template]] = {}
    for lit in pos:
        vs = [a for a in lit[1] if isinstance(a, int)]
        key: object = find(vs[0]) if vs else ("ground", lit)
        groups.setdefault(key, []).append(lit)
    comps: list[Component] = []
    var_comp = [-1] * len(op.variables)
    var_pos = [-1] * len(op.variables)
    for lits in groups.values():
        vars_: list[int] = []
        for _, args in lits:
            for a in args:
                if isinstance(a, int) and a not in vars_:
                    vars_.append(a)
        for j, v in enumerate(vars_):
            var_comp[v] = len(comps)
            var_pos[v] = j
        comps.append(Component(tuple(vars_), tuple(lits)))
    free = tuple(i for i in range(len(op.variables)) if var_comp[i] == -1)
    term = lambda a: index[a] if is_variable(a) else a  # noqa: E731
    return Schema(
        op=op,
        domains=domains,
        components=tuple(comps),
        free=free,
        var_comp=tuple(var_comp),
        var_pos=tuple(var_pos),
        neg=tuple(_template(t, index) for t in op.neg),
        neq=tuple((term(a), term(b)) for a, b in op.neq),
        add=tuple(_template(t, index) for t in op.add),
        delete=tuple(_template(t, index) for t in op.delete),
        plan_args=tuple(term(a) for a in op.plan_args),
    )


class FactIndex:
    """Ground atoms by predicate and by (predicate, position, value), insertion-ordered."""

    def __init__(self) -> None:
        self.by_pred: dict[str, list[tuple[str, ...]]] = {}
        self.by_arg: dict[tuple[str, int, str], list[tuple[str, ...]]] = {}
        self.seen: dict[Tup, None] = {}
        self.arity: dict[str, int] = {}  # per predicate: the arity of all its facts, -1 if they differ

    def add(self, atom: Tup) -> bool:
        if atom in self.seen:
            return False
        self.seen[atom] = None
        args = atom[1:]
        n = self.arity.get(atom[0])
        if n is None:
            self.arity[atom[0]] = len(args)
        elif n != len(args):
            self.arity[atom[0]] = -1
        self.by_pred.setdefault(atom[0], []).append(args)
        for i, v in enumerate(args):
            self.by_arg.setdefault((atom[0], i, v), []).append(args)
        return True


def join(lits: tuple[Template, ...], out_vars: tuple[int, ...], domains, facts: FactIndex,
         meter: WorkMeter, delta: FactIndex | None = None, delta_at: int = -1) -> list[tuple[str, ...]]:
    """All bindings of ``out_vars`` satisfying the literals over ``facts`` (backtracking join);
    with ``delta``, literal ``delta_at`` is matched against ``delta``'s facts only (one term of a
    semi-naive join: ``relaxed_reachability``). Every search node of the join is one unit of
    ``meter`` (the grounding budget).

    At each node the literal with the fewest candidate facts is joined next (the first such, in
    ``remaining``'s order), its candidates being the smallest of the index lists its constant and
    bound positions select (the first smallest, by position), else all facts of its predicate. The
    facts do not change during a join, so the lists a constant selects and each literal's matching
    plan (for the variables bound when it is chosen) are computed once per join."""
    results: list[tuple[str, ...]] = []
    assign: dict[int, str] = {}
    dom_sets = {v: set(domains[v]) for lit in lits for v in lit[1] if isinstance(v, int)}
    index = [(facts.by_pred, facts.by_arg)] * len(lits)
    if delta is not None:
        index[delta_at] = (delta.by_pred, delta.by_arg)
    charge = meter.charge
    # per literal: whether every fact of its predicate has its arity (then no fact is skipped for
    # its length, and the test is left out)
    uniform = [(delta if li == delta_at and delta is not None else facts).arity.get(pred) == len(args)
               for li, (pred, args) in enumerate(lits)]
    # per literal: (predicate, its by_arg index, per position (position, the list a constant
    # selects or None, the variable or None), all facts of the predicate)
    info = []
    for li, (pred, args) in enumerate(lits):
        by_pred, by_arg = index[li]
        entries = tuple((i, by_arg.get((pred, i, a), ()), None) if isinstance(a, str) else (i, None, a)
                        for i, a in enumerate(args))
        info.append((pred, by_arg, entries, by_pred.get(pred, ())))
    plans: dict[tuple[int, tuple[int, ...]], tuple] = {}

    def plan_for(li: int, rest: tuple[int, ...]) -> tuple:
        """How a fact matches literal ``li`` when the variables of the literals not in ``rest``
        (and not ``li``) are bound — those already joined, each binding all its variables:
        (arity, or -1 when no length test is needed; positions to compare; per compared position
        its constant, or None and its variable; the new variables as (position, variable,
        domain); (position, position) pairs a repeated new variable must make equal)."""
        args = lits[li][1]
        bound = {a for lj in range(len(lits)) if lj != li and lj not in rest
                 for a in lits[lj][1] if isinstance(a, int)}
        cmp_pos, cmp_src, new, repeats = [], [], [], []
        first: dict[int, int] = {}
        for i, a in enumerate(args):
            if isinstance(a, str):
                cmp_pos.append(i)
                cmp_src.append((a, None))
            elif a in bound:
                cmp_pos.append(i)
                cmp_src.append((None, a))
            elif a in first:
                repeats.append((i, first[a]))
            else:
                first[a] = i
                new.append((i, a, dom_sets[a]))
        return (-1 if uniform[li] else len(args)), tuple(cmp_pos), tuple(cmp_src), tuple(new), tuple(repeats)

    def rec(remaining: tuple[int, ...]) -> None:
        if not remaining:
            results.append(tuple([assign[v] for v in out_vars]))
            if len(results) > MAX_INSTANCES:
                raise GroundingTooLarge("component has too many bindings")
            return
        charge()
        best_i, best_c = 0, None
        for i, li in enumerate(remaining):
            pred, by_arg, entries, pred_facts = info[li]
            c = None
            for pos, selected, var in entries:
                if selected is None:
                    val = assign.get(var)
                    if val is None:
                        continue
                    selected = by_arg.get((pred, pos, val), ())
                if c is None or len(selected) < len(c):
                    c = selected
                    if not c:
                        break
            if c is None:
                c = pred_facts
            if best_c is None or len(c) < len(best_c):
                best_i, best_c = i, c
                if not c:
                    return
        li = remaining[best_i]
        rest = remaining[:best_i] + remaining[best_i + 1:]
        key = (li, rest)
        plan = plans.get(key)
        if plan is None:
            plan = plans[key] = plan_for(li, rest)
        arity, cmp_pos, cmp_src, new, repeats = plan
        expect = [a if a is not None else assign[v] for a, v in cmp_src]
        leaf = not rest  # rec(()) appends the binding: done here, without the call
        for fact in best_c:
            if arity >= 0 and len(fact) != arity:
                continue
            ok = True
            for p, x in zip(cmp_pos, expect):
                if fact[p] != x:
                    ok = False
                    break
            if not ok:
                continue
            for p, _, dom in new:
                if fact[p] not in dom:
                    ok = False
                    break
            if not ok:
                continue
            for p, q in repeats:
                if fact[p] != fact[q]:
                    ok = False
                    break
            if not ok:
                continue
            for p, a, _ in new:
                assign[a] = fact[p]
            if leaf:
                results.append(tuple([assign[v] for v in out_vars]))
                if len(results) > MAX_INSTANCES:
                    raise GroundingTooLarge("component has too many bindings")
            else:
                rec(rest)
            for _, a, _ in new:
                del assign[a]

    try:
        rec(tuple(range(len(lits))))
    finally:
        # ``rec`` refers to itself through its closure: a reference cycle that would keep every
        # join's closures alive until the cyclic collector runs (after the planner call: a pass
        # over some 60,000 objects per call). Unbinding it lets reference counting free them now.
        rec = None  # noqa: F841
    return results


def key_getter(positions):
    """The function of a value tuple giving ``tuple(b[p] for p in positions)``, in C
    (``operator.itemgetter``; one position is wrapped into a 1-tuple)."""
    positions = tuple(positions)
    if len(positions) == 1:
        p = positions[0]
        return lambda b: (b[p],)
    if not positions:
        return lambda b: ()
    return operator.itemgetter(*positions)


_BUILDERS: dict[tuple, object] = {}


def atom_builder(pred: str, spec) -> "object":
    """A compiled function building a ground atom ``(pred, *args)`` from one value tuple, for a spec
    whose items are a constant (str), a position ``i`` (int: ``values[i]``), or — as
    ``instance_spec`` gives them — ``(j, i)`` (``values[j][i]``) and ``(j, -1)`` (``values[j]``).
    The same atom as the generator expressions it replaces, built without a generator per atom
    (cached by value: the spec is all there is to it)."""
    key = (pred, tuple((type(x), x) for x in spec))  # by value and type (a str subclass is kept apart)
    f = _BUILDERS.get(key)
    if f is None:
        consts: list[str] = [pred]
        parts = ["k0"]
        for x in spec:
            if isinstance(x, str):  # the constant object itself is passed in: the same atom
                consts.append(x)
                parts.append(f"k{len(consts) - 1}")
            elif isinstance(x, int):
                parts.append(f"v[{x}]")
            elif x[1] < 0:
                parts.append(f"v[{x[0]}]")
            else:
                parts.append(f"v[{x[0]}][{x[1]}]")
        names = ", ".join(f"k{i}" for i in range(len(consts)))
        src = f"def make({names}):\n    return lambda v: ({', '.join(parts)},)\n"
        ns: dict = {}
        exec(src, ns)  # noqa: S102 - code built from integers and parameter names only
        f = _BUILDERS[key] = ns["make"](*consts)
    return f


def touched_variables(schema: Schema, args) -> tuple[dict[int, list[int]], list[int]]:
    """An effect's variables: per component the ones it uses (in order), and the free ones."""
    touched: dict[int, list[int]] = {}
    free_vars: list[int] = []
    for a in args:
        if isinstance(a, int):
            c = schema.var_comp[a]
            if c == -1:
                if a not in free_vars:
                    free_vars.append(a)
            elif a not in touched.setdefault(c, []):
                touched[c].append(a)
    return touched, free_vars


def instance_spec(args, comp_ids: list[int], touched: dict[int, list[int]], free_vars: list[int]) -> list:
    """Where each argument of an effect instance's atom comes from, for instances enumerated as
    ``combo`` in ``itertools.product(*keys per touched component, *free variables' domains)``: a
    constant (str), ``(j, i)`` — the i-th value of ``combo[j]`` (a touched component's key) — or
    ``(j, -1)`` — ``combo[j]`` itself (a free variable's value). The atom is then
    ``(pred, *(x if type(x) is str else combo[x[0]] if x[1] < 0 else combo[x[0]][x[1]] for x in spec))``."""
    where: dict[int, tuple[int, int]] = {}
    for j, c in enumerate(comp_ids):
        for i, v in enumerate(touched[c]):
            where[v] = (j, i)
    for j, v in enumerate(free_vars, len(comp_ids)):
        where[v] = (j, -1)
    return [a if isinstance(a, str) else where[a] for a in args]


def _new_atoms(schema: Schema, template: Template, bindings: list[list[tuple[str, ...]]],
               done: list[set[tuple[str, ...]]] | None, meter: WorkMeter):
    """``(atoms, done)``: the atoms of an effect template's instances that use a component key not
    in ``done`` (per touched component, the keys its instances were enumerated with before; None:
    never enumerated), and ``done`` updated — the semi-naive step of ``relaxed_reachability``. With
    ``c`` the first touched component whose key is new, an instance is enumerated once: old keys
    before ``c``, a new key at ``c``, any key after it. Each instance is one unit of ``meter``."""
    pred, args = template
    touched, free_vars = touched_variables(schema, args)
    comp_ids = list(touched)
    keysets = []
    for c in comp_ids:
        keysets.append(list(dict.fromkeys(map(key_getter([schema.var_pos[v] for v in touched[c]]), bindings[c]))))
    if done is None:
        pieces = [keysets]
        done = [set(ks) for ks in keysets]
    else:
        pieces = []
        for j in range(len(comp_ids)):
            new = [k for k in keysets[j] if k not in done[j]]
            if new:
                old = [[k for k in keysets[i] if k in done[i]] for i in range(j)]
                pieces.append([*old, new, *keysets[j + 1:]])
        for j, ks in enumerate(keysets):
            done[j].update(ks)
    free_doms = [schema.domains[v] for v in free_vars]
    build = atom_builder(pred, instance_spec(args, comp_ids, touched, free_vars))
    out: list[Tup] = []
    for piece in pieces:
        size = 1
        for ks in (*piece, *free_doms):
            size *= len(ks)
        if size > MAX_INSTANCES:
            raise GroundingTooLarge(f"effect {pred} of {schema.op.source or schema.op.name} has {size} instances")
        meter.charge(size)
        out.extend(map(build, itertools.product(*piece, *free_doms)))
    return out, done


def fluent_classifier(ops: tuple[NormalOperator, ...], const_ok):
    """A cached test of whether a ground atom is *fluent*: it may unify (``relevance.may_unify``)
    with an add or delete effect of one of ``ops`` (``const_ok``: ``relevance.constant_checker``).
    Each effect is compiled once per distinct shape to its arity, its constants and its variables'
    types by position."""
    shapes: dict[str, dict[tuple, None]] = {}
    for op in ops:
        types = dict(zip(op.variables, op.var_types))
        for e in (*op.add, *op.delete):
            consts = tuple((i, a) for i, a in enumerate(e[1:], 1) if not is_variable(a))
            typed = tuple((i, types.get(a, ())) for i, a in enumerate(e[1:], 1) if is_variable(a))
            shapes.setdefault(e[0], {})[(len(e), consts, typed)] = None
    cache: dict[Tup, bool] = {}

    def fluent(atom: Tup) -> bool:
        r = cache.get(atom)
        if r is None:
            n = len(atom)
            r = any(n == arity and all(atom[i] == c for i, c in consts)
                    and all(const_ok(atom[i], t) for i, t in typed)
                    for arity, consts, typed in shapes.get(atom[0], ()))
            cache[atom] = r
        return r

    fluent.predicates = frozenset(shapes)  # type: ignore[attr-defined]  # an atom of another is never fluent
    return fluent


def relaxed_reachability(task: NormalTask, schemas: list[Schema], meter: WorkMeter):
    """Delete-relaxed reachability from the initial state, component by component, to a fixpoint:
    ``(facts, bindings, rounds)`` with ``bindings[schema][component]`` the reachable bindings.

    Semi-naive: after the first round, a component is joined only against the facts the previous
    round added (``delta``) — once per literal whose predicate got new facts, that literal matched
    against the new facts and the others against all — since a binding not found before must use a
    new fact. An operator's effect instances are enumerated again only when one of its components
    got new bindings, and then only for the instances that use a new binding (``_new_atoms``).
    Each component's bindings end sorted, so their order (which breaks the
    heuristic's ties) depends on the reachable set only, not on how the joins enumerated it."""
    facts = FactIndex()
    for a in sorted(task.init):
        facts.add(a)
    bindings: list[list[list[tuple[str, ...]]]] = [[[] for _ in s.components] for s in schemas]
    known: list[list[set[tuple[str, ...]]]] = [[set() for _ in s.components] for s in schemas]
    # per operator and add effect: the component keys its instances were enumerated with (None: not yet)
    enumerated: list[list[list[set[tuple[str, ...]]] | None]] = [[None] * len(s.add) for s in schemas]
    delta: FactIndex | None = None  # None: first round
    rounds = 0
    while True:
        rounds += 1
        meter.check_clock()
        grown = [delta is None] * len(schemas)
        for si, s in enumerate(schemas):
            for ci, comp in enumerate(s.components):
                if delta is None:
                    b = join(comp.literals, comp.vars, s.domains, facts, meter)
                    bindings[si][ci] = b
                    known[si][ci] = set(b)
                    continue
                seen_b, out = known[si][ci], bindings[si][ci]
                for li, lit in enumerate(comp.literals):
                    if lit[0] not in delta.by_pred:
                        continue
                    for b in join(comp.literals, comp.vars, s.domains, facts, meter, delta, li):
                        if b not in seen_b:
                            seen_b.add(b)
                            out.append(b)
                            grown[si] = True
        new = FactIndex()
        for si, s in enumerate(schemas):
            if not grown[si] or not all(bindings[si]) or any(not s.domains[v] for v in s.free):
                continue
            for ti, t in enumerate(s.add):
                atoms, enumerated[si][ti] = _new_atoms(s, t, bindings[si], enumerated[si][ti], meter)
                for atom in atoms:
                    if atom not in facts.seen:
                        new.add(atom)
        if not new.seen:
            break
        for atom in new.seen:
            facts.add(atom)
        delta = new
    for comps in bindings:
        for b in comps:
            b.sort()
    return facts, bindings, rounds


def reachable_action_count(task: NormalTask, ops: tuple[NormalOperator, ...], meter: WorkMeter) -> int:
    """How many ground actions a grounding planner would instantiate: for every operator, the
    product of its components' delete-relaxed reachable bindings and its free variables' domains
    (negative preconditions and inequalities ignored, so an upper bound of the reachable actions)."""
    schemas = [make_schema(op, task) for op in ops]
    _, bindings, _ = relaxed_reachability(task, schemas, meter)
    total = 0
    for s, bs in zip(schemas, bindings):
        n = 1
        for b in bs:
            n *= len(b)
        for v in s.free:
            n *= len(s.domains[v])
        total += n
    return total


def ground(task: NormalTask, ops: tuple[NormalOperator, ...], meter: WorkMeter) -> GroundTask:
    """The relaxed, relevance-pruned ground task; ``meter`` counts the grounding budget (join nodes,
    effect instances, relevance steps) and watches the safety net."""
    schemas = [make_schema(op, task) for op in ops]
    const_ok = constant_checker(task)

    # 1. relaxed reachability, component by component
    facts, bindings, rounds = relaxed_reachability(task, schemas, meter)

    # 2. fluent vs static atoms
    fluent = fluent_classifier(ops, const_ok)

    static_true = {a for a in task.init if not fluent(a)}

    # 3. ground relevance (worklist over (atom, polarity)); an atom's achievers (the effect
    # instances adding it, or deleting it) are found by matching it against the effect templates
    # of its predicate, not by enumerating every instance
    # per (predicate, polarity, arity): (operator, constants as (position, value), positions a
    # repeated variable holds, free variables' (position, domain), per touched component
    # (component, its variables, their positions)) — positions in the atom tuple
    templates: dict[tuple[str, bool, int], list[tuple]] = {}
    for si, s in enumerate(schemas):
        if not all(bindings[si]) or any(not s.domains[v] for v in s.free):
            continue
        for polarity, temps in ((True, s.add), (False, s.delete)):
            for pred, targs in temps:
                touched, free_vars = touched_variables(s, targs)
                first: dict[int, int] = {}
                consts, repeats = [], []
                for i, a in enumerate(targs, 1):
                    if isinstance(a, str):
                        consts.append((i, a))
                    elif a in first:
                        repeats.append((first[a], i))
                    else:
                        first[a] = i
                free = tuple((first[v], frozenset(s.domains[v])) for v in free_vars)
                comps = tuple((ci, tuple(tv), tuple(first[v] for v in tv)) for ci, tv in touched.items())
                templates.setdefault((pred, polarity, len(targs)), []).append(
                    (si, tuple(consts), tuple(repeats), free, comps))
    proj_index: dict[tuple[int, int, tuple[int, ...]], dict[tuple[str, ...], list[int]]] = {}

    def projection(si: int, ci: int, tvars: tuple[int, ...]) -> dict[tuple[str, ...], list[int]]:
        """Component ``ci``'s bindings by their values of ``tvars``."""
        pidx = proj_index.get((si, ci, tvars))
        if pidx is None:
            get = key_getter([schemas[si].var_pos[v] for v in tvars])
            pidx = {}
            for bi, b in enumerate(bindings[si][ci]):
                pidx.setdefault(get(b), []).append(bi)
            proj_index[(si, ci, tvars)] = pidx
        return pidx

    def achievers(k: tuple[Tup, bool]) -> list[tuple[int, tuple]]:
        """The effect instances that add (or delete) the atom: (operator, ((component, its touched
        variables, their values), ...)) for every template the atom matches, on reachable bindings."""
        atom, polarity = k
        cands = templates.get((atom[0], polarity, len(atom) - 1), ())
        meter.charge(len(cands))
        out = []
        for si, consts, repeats, free, comps in cands:
            # the tests of ``any(...)`` over each, as plain loops (they hold 0-2 items)
            ok = True
            for i, c in consts:
                if atom[i] != c:
                    ok = False
                    break
            if not ok:
                continue
            for i, j in repeats:
                if atom[i] != atom[j]:
                    ok = False
                    break
            if not ok:
                continue
            for i, d in free:
                if atom[i] not in d:
                    ok = False
                    break
            if not ok:
                continue
            keys = []
            for ci, tvars, pos in comps:
                key = tuple([atom[i] for i in pos])
                pidx = proj_index.get((si, ci, tvars))
                if pidx is None:
                    pidx = projection(si, ci, tvars)
                if key not in pidx:
                    break
                keys.append((ci, tvars, key))
            else:
                out.append((si, tuple(keys)))
        return out

    needed: dict[tuple[Tup, bool], None] = {}
    work: list[tuple[Tup, bool]] = []

    def need(atom: Tup, polarity: bool) -> None:
        k = (atom, polarity)
        if k not in needed:
            needed[k] = None
            work.append(k)

    marked: list[list[bytearray]] = [[bytearray(len(b)) for b in bs] for bs in bindings]
    all_marked: list[list[bool]] = [[False] * len(bs) for bs in bindings]
    op_relevant = [False] * len(schemas)

    # per schema and component: its literals with each variable replaced by its position in a
    # binding (``var_pos``), constants kept — as atom builders, and only the literals whose
    # predicate some effect has (the others' atoms are never fluent: ``mark`` would not need them
    # and the table below does not hold them)
    comp_lits = [[[atom_builder(pred, tuple(s.var_pos[a] if isinstance(a, int) else a for a in args))
                   for pred, args in comp.literals if pred in fluent.predicates]
                  for comp in s.components] for s in schemas]

    def mark(si: int, ci: int, bi: int) -> None:
        """Mark binding ``bi`` of component ``ci`` relevant (the caller checked it was not) and
        need its fluent atoms true."""
        marked[si][ci][bi] = 1
        b = bindings[si][ci][bi]
        for build in comp_lits[si][ci]:
            atom = build(b)
            if fluent(atom):
                need(atom, True)

    def make_relevant(si: int) -> None:
        if op_relevant[si]:
            return
        op_relevant[si] = True
        s = schemas[si]
        for pred, args in s.neg:
            for fact in facts.by_pred.get(pred, ()):
                if len(fact) == len(args) and all(
                    (a == v) if isinstance(a, str) else (v in s.domains[a]) for a, v in zip(args, fact)
                ):
                    atom = (pred, *fact)
                    if fluent(atom):
                        need(atom, False)

    need(GOAL_ATOM, True)
    while work:
        meter.charge()
        k = work.pop()
        for si, keys in achievers(k):
            make_relevant(si)
            s = schemas[si]
            touched = set()
            for ci, tvars, key in keys:
                touched.add(ci)
                seen_ci = marked[si][ci]
                for bi in projection(si, ci, tvars).get(key, ()):
                    if not seen_ci[bi]:
                        mark(si, ci, bi)
            for ci in range(len(s.components)):
                if ci not in touched and not all_marked[si][ci]:
                    all_marked[si][ci] = True
                    seen_ci = marked[si][ci]
                    for bi in range(len(bindings[si][ci])):
                        if not seen_ci[bi]:
                            mark(si, ci, bi)

    # 4. the ground task: fluent relevant atoms get ids
    table = sorted({a for a, _ in needed if fluent(a)})
    atom_id = {a: i for i, a in enumerate(table)}
    gops: list[GroundOperator] = []
    n_bindings = 0
    for si, s in enumerate(schemas):
        if not op_relevant[si] and not s.op.is_goal:
            continue
        comps: list[GroundComponent] = []
        for ci, comp in enumerate(s.components):
            vals, masks, ids_ = [], [], []
            lits = comp_lits[si][ci]
            for bi, b in enumerate(bindings[si][ci]):
                if not marked[si][ci][bi]:
                    continue
                ids = []
                for build in lits:
                    i = atom_id.get(build(b))
                    if i is not None:
                        ids.append(i)
                ids_t = tuple(sorted(set(ids)))
                m = 0
                for i in ids_t:
                    m |= 1 << i
                vals.append(b)
                masks.append(m)
                ids_.append(ids_t)
            comps.append(GroundComponent(comp.vars, vals, masks, ids_))
        if not all(c.values for c in comps) and s.components:
            continue
        if any(not s.domains[v] for v in s.free):
            continue
        n_bindings += sum(len(c.values) for c in comps)
        gops.append(GroundOperator(s, comps))
    init_mask = 0
    for a in task.init:
        i = atom_id.get(a)
        if i is not None:
            init_mask |= 1 << i
    add_mask = del_mask = 0
    for (a, pol) in needed:
        i = atom_id.get(a)
        if i is not None:
            if pol:
                add_mask |= 1 << i
            else:
                del_mask |= 1 << i
    goal_id = atom_id.get(GOAL_ATOM, -1)
    stats = {
        "rounds": rounds,
        "reachable_atoms": len(facts.seen),
        "atoms": len(table),
        "operators": len(gops),
        "bindings": n_bindings,
        "grounding_steps": meter.used,
    }
    return GroundTask(table, atom_id, static_true, init_mask, goal_id, gops, add_mask, del_mask, stats)
