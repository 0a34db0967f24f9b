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
from dataclasses import dataclass

from ada.core.formula import is_variable
from ada.planning.budget import WorkMeter
from ada.planning.lifted.normalize import GOAL_ATOM, NormalOperator, NormalTask, Tup
from ada.planning.lifted.relevance import constant_checker, may_unify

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

    def add(self, atom: Tup) -> bool:
        if atom in self.seen:
            return False
        self.seen[atom] = None
        args = atom[1:]
        self.by_pred.setdefault(atom[0], []).append(args)
        for i, v in enumerate(args):
            self.by_arg.setdefault((atom[0], i, v), []).append(args)
        return True


def join(lits: tuple[Template, ...], out_vars: tuple[int, ...], domains, facts: FactIndex,
         meter: WorkMeter) -> list[tuple[str, ...]]:
    """All bindings of ``out_vars`` satisfying the literals over ``facts`` (backtracking join).
    Every search node of the join is one unit of ``meter`` (the grounding budget)."""
    results: list[tuple[str, ...]] = []
    assign: dict[int, str] = {}
    dom_sets = {v: set(domains[v]) for lit in lits for v in lit[1] if isinstance(v, int)}
    by_pred, by_arg = facts.by_pred, facts.by_arg
    charge = meter.charge

    def candidates(lit: Template):
        pred, args = lit
        best = None
        for i, a in enumerate(args):
            val = a if isinstance(a, str) else assign.get(a)
            if val is not None:
                c = by_arg.get((pred, i, val), ())
                if best is None or len(c) < len(best):
                    best = c
                    if not c:
                        break
        return by_pred.get(pred, ()) if best is None else best

    def rec(remaining: tuple[Template, ...]) -> None:
        if not remaining:
            results.append(tuple(assign[v] for v in out_vars))
            if len(results) > MAX_INSTANCES:
                raise GroundingTooLarge("component has too many bindings")
            return
        charge()
        best_i, best_c = 0, None
        for i, lit in enumerate(remaining):
            c = candidates(lit)
            if best_c is None or len(c) < len(best_c):
                best_i, best_c = i, c
                if not c:
                    return
        pred, args = remaining[best_i]
        rest = remaining[:best_i] + remaining[best_i + 1:]
        for fact in best_c or ():
            if len(fact) != len(args):
                continue
            newly: list[int] = []
            ok = True
            for a, v in zip(args, fact):
                if isinstance(a, str):
                    if a != v:
                        ok = False
                        break
                else:
                    cur = assign.get(a)
                    if cur is None:
                        if v not in dom_sets[a]:
                            ok = False
                            break
                        assign[a] = v
                        newly.append(a)
                    elif cur != v:
                        ok = False
                        break
            if ok:
                rec(rest)
            for a in newly:
                del assign[a]

    rec(lits)
    return results


def _instances(schema: Schema, template: Template, bindings: list[list[tuple[str, ...]]], meter: WorkMeter):
    """Ground instances of an effect template: (atom, ((component, key), ...)); each instance is one
    unit of ``meter``."""
    pred, args = template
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
    comp_ids = list(touched)
    keysets = []
    size = 1
    for c in comp_ids:
        positions = [schema.var_pos[v] for v in touched[c]]
        keys = list(dict.fromkeys(tuple(b[p] for p in positions) for b in bindings[c]))
        keysets.append(keys)
        size *= len(keys)
    for v in free_vars:
        size *= len(schema.domains[v])
    if size > MAX_INSTANCES:
        raise GroundingTooLarge(f"effect {pred} of {schema.op.source or schema.op.name} has {size} instances")
    meter.charge(size)
    for combo in itertools.product(*keysets, *(schema.domains[v] for v in free_vars)):
        value: dict[int, str] = {}
        for c, key in zip(comp_ids, combo):
            for v, x in zip(touched[c], key):
                value[v] = x
        for v, x in zip(free_vars, combo[len(comp_ids):]):
            value[v] = x
        atom = (pred, *(a if isinstance(a, str) else value[a] for a in args))
        yield atom, tuple((c, tuple(touched[c]), key) for c, key in zip(comp_ids, combo))


def relaxed_reachability(task: NormalTask, schemas: list[Schema], meter: WorkMeter):
    """Delete-relaxed reachability from the initial state, component by component, to a fixpoint:
    ``(facts, bindings, rounds)`` with ``bindings[schema][component]`` the reachable bindings.

    A component is joined again only when one of its predicates got new facts, and an operator's
    effect instances are enumerated again only when one of its components got new bindings (the
    bindings only grow, so an unchanged count means unchanged bindings)."""
    facts = FactIndex()
    for a in sorted(task.init):
        facts.add(a)
    bindings: list[list[list[tuple[str, ...]]]] = [[[] for _ in s.components] for s in schemas]
    changed: set[str] | None = None  # None: first round
    rounds = 0
    while True:
        rounds += 1
        meter.check_clock()
        grown = [changed is None] * len(schemas)
        for si, s in enumerate(schemas):
            for ci, comp in enumerate(s.components):
                if changed is None or any(l[0] in changed for l in comp.literals):
                    b = join(comp.literals, comp.vars, s.domains, facts, meter)
                    if len(b) != len(bindings[si][ci]):
                        grown[si] = True
                    bindings[si][ci] = b
        new: list[Tup] = []
        for si, s in enumerate(schemas):
            if not grown[si] or not all(bindings[si]) or any(not s.domains[v] for v in s.free):
                continue
            for t in s.add:
                for atom, _ in _instances(s, t, bindings[si], meter):
                    if atom not in facts.seen and facts.add(atom):
                        new.append(atom)
        if not new:
            break
        changed = {a[0] for a in new}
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
    eff_patterns: dict[str, list[tuple[Tup, dict]]] = {}
    for op in ops:
        types = dict(zip(op.variables, op.var_types))
        for e in (*op.add, *op.delete):
            eff_patterns.setdefault(e[0], []).append((e, types))
    fluent_cache: dict[Tup, bool] = {}

    def fluent(atom: Tup) -> bool:
        r = fluent_cache.get(atom)
        if r is None:
            r = any(may_unify(atom, {}, p, pt, const_ok) for p, pt in eff_patterns.get(atom[0], ()))
            fluent_cache[atom] = r
        return r

    static_true = {a for a in task.init if not fluent(a)}

    # 3. ground relevance (worklist over (atom, polarity))
    achievers: dict[tuple[Tup, bool], list[tuple[int, tuple]]] = {}
    for si, s in enumerate(schemas):
        if not all(bindings[si]) or any(not s.domains[v] for v in s.free):
            continue
        for polarity, temps in ((True, s.add), (False, s.delete)):
            for t in temps:
                for atom, keys in _instances(s, t, bindings[si], meter):
                    achievers.setdefault((atom, polarity), []).append((si, keys))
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
    proj_index: dict[tuple[int, int, tuple[int, ...]], dict[tuple[str, ...], list[int]]] = {}

    def mark(si: int, ci: int, bi: int) -> None:
        if marked[si][ci][bi]:
            return
        marked[si][ci][bi] = 1
        s = schemas[si]
        b = bindings[si][ci][bi]
        comp = s.components[ci]
        val = dict(zip(comp.vars, b))
        for pred, args in comp.literals:
            atom = (pred, *(a if isinstance(a, str) else val[a] for a in args))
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
        for si, keys in achievers.get(k, ()):
            make_relevant(si)
            s = schemas[si]
            touched = set()
            for ci, tvars, key in keys:
                touched.add(ci)
                pidx = proj_index.get((si, ci, tvars))
                if pidx is None:
                    positions = [s.var_pos[v] for v in tvars]
                    pidx = {}
                    for bi, b in enumerate(bindings[si][ci]):
                        pidx.setdefault(tuple(b[p] for p in positions), []).append(bi)
                    proj_index[(si, ci, tvars)] = pidx
                for bi in pidx.get(key, ()):
                    mark(si, ci, bi)
            for ci in range(len(s.components)):
                if ci not in touched and not all_marked[si][ci]:
                    all_marked[si][ci] = True
                    for bi in range(len(bindings[si][ci])):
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
            for bi, b in enumerate(bindings[si][ci]):
                if not marked[si][ci][bi]:
                    continue
                val = dict(zip(comp.vars, b))
                ids = []
                for pred, args in comp.literals:
                    atom = (pred, *(a if isinstance(a, str) else val[a] for a in args))
                    i = atom_id.get(atom)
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
