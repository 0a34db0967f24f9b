"""Successor generation over bitmask states from the grounded components.

An operator is applicable in a state when every component has a binding whose fluent atoms are all
in the state (a bitmask test), the combination satisfies the inequalities, and no negative literal
holds. Only the (few) combinations of applicable bindings are enumerated, never the full product of
parameter domains.
"""

from __future__ import annotations

import itertools

from ada.planning.lifted.complement import is_complement
from ada.planning.lifted.grounding import GroundTask, atom_builder

MEMO_BINDINGS = 16
"""Components with this many bindings or more keep their applicable bindings per projected state
(the same lists, in the same order, as scanning: a speed-up only)."""
MEMO_STATES = 4096
"""Projected states a component keeps at most (then it starts afresh): bounds the memory of a long call."""

# An action: (operator index, values per operator variable, add mask, delete mask)
Action = tuple[int, tuple[str, ...], int, int]


class SuccessorGenerator:
    def __init__(self, task: GroundTask) -> None:
        self.task = task
        self.ops = []
        for oi, gop in enumerate(task.operators):
            s = gop.schema
            comps = []
            for comp in gop.components:
                binds = list(zip(comp.masks, comp.values))
                union = 0
                for m in comp.masks:
                    union |= m
                # a component with many bindings remembers its applicable bindings by the state's
                # atoms it reads (``union``): neighbouring states mostly agree there
                comps.append((comp.vars, binds, union, {} if len(binds) >= MEMO_BINDINGS else None))
            # components with the fewest bindings first: cheap early exit
            comps.sort(key=lambda c: len(c[1]))
            # the literals' and effects' atoms from an action's values, compiled (``atom_builder``:
            # the same tuples as ``(pred, *(a if isinstance(a, str) else value[a] for a in args))``)
            self.ops.append((oi, len(s.op.variables), comps, [(v, s.domains[v]) for v in s.free],
                             s.neq, tuple(atom_builder(pred, args) for pred, args in s.neg),
                             tuple(atom_builder(pred, args) for pred, args in s.add),
                             tuple(atom_builder(pred, args) for pred, args in s.delete)))
        self.rel_add = task.relevant_add_mask
        self.complements = sum(1 << i for a, i in task.atom_id.items() if is_complement(a[0]))
        self.rel_del = task.relevant_del_mask

    def applicable(self, state: int) -> list[Action]:
        out: list[Action] = []
        atom_id = self.task.atom_id
        static_true = self.task.static_true
        rel_add, rel_del = self.rel_add, self.rel_del
        comp = self.complements
        for oi, nvars, comps, free, neq, neg, add, delete in self.ops:
            choices = []
            ok = True
            for vars_, binds, union, memo in comps:
                if memo is None:
                    app = [vals for m, vals in binds if m & state == m]
                else:
                    key = state & union
                    app = memo.get(key)
                    if app is None:
                        if len(memo) >= MEMO_STATES:
                            memo.clear()
                        app = memo[key] = [vals for m, vals in binds if m & key == m]
                if not app:
                    ok = False
                    break
                choices.append((vars_, app))
            if not ok:
                continue
            lists = [app for _, app in choices] + [[(x,) for x in dom] for _, dom in free]
            var_lists = [vars_ for vars_, _ in choices] + [(v,) for v, _ in free]
            for combo in itertools.product(*lists):
                value: list[str] = [""] * nvars
                for vars_, vals in zip(var_lists, combo):
                    for v, x in zip(vars_, vals):
                        value[v] = x
                if neq and any(
                    (value[a] if isinstance(a, int) else a) == (value[b] if isinstance(b, int) else b)
                    for a, b in neq
                ):
                    continue
                blocked = False
                for build in neg:
                    atom = build(value)
                    i = atom_id.get(atom)
                    if i is None:
                        if atom in static_true:
                            blocked = True
                            break
                    elif (state >> i) & 1:
                        blocked = True
                        break
                if blocked:
                    continue
                am = dm = 0
                for build in add:
                    i = atom_id.get(build(value))
                    if i is not None:
                        am |= 1 << i
                for build in delete:
                    i = atom_id.get(build(value))
                    if i is not None:
                        dm |= 1 << i
                # delete-then-add: an atom both deleted and added stays true, so its complement
                # atom (complement.py) ends false: for complement atoms the delete wins
                am &= ~(dm & comp)
                dm &= ~(am & ~comp)
                if not (am & rel_add) and not (dm & rel_del):
                    continue  # changes nothing the goal can need
                out.append((oi, tuple(value), am, dm))
        return out
