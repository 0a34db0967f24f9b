"""Object symmetries: interchangeable objects and a canonical state form for duplicate detection.

Two objects of the same declared type are *interchangeable* when no operator or goal names them and
they have the same initial-state signature (the init atoms of predicates that preconditions use,
with the object replaced by ``*``). No init atom mentions both, so swapping them maps the initial
state, the goal and the operator set onto themselves: an automorphism of the task. Equal
signatures form classes, and every permutation within a class is an automorphism; so is every
product of such permutations (the group G).

``canonical(state)`` renames, class by class, the objects sorted by their signature in ``state``
onto the class members sorted by name. The renaming is an element of G, so two states with the same
canonical form are symmetric: whatever plan exists from one exists, renamed, from the other (goal
included, since G fixes it). Pruning a state whose canonical form was already seen therefore loses
no plan; the stored states and actions stay real ones, so every returned plan is a real path.
"""

from __future__ import annotations

from ada.core.formula import is_variable
from ada.planning.lifted.grounding import GroundTask
from ada.planning.lifted.normalize import NormalOperator, NormalTask


def interchangeable_classes(task: NormalTask, ops: tuple[NormalOperator, ...]) -> list[list[str]]:
    """Classes (size >= 2, members sorted by name) of interchangeable objects."""
    named: set[str] = set()
    used_preds: set[str] = set()
    for op in ops:
        for tup in (*op.pos, *op.neg, *op.add, *op.delete):
            named.update(a for a in tup[1:] if not is_variable(a))
        for tup in (*op.pos, *op.neg):
            used_preds.add(tup[0])
        for a, b in op.neq:
            named.update(t for t in (a, b) if not is_variable(t))
        named.update(a for a in op.plan_args if not is_variable(a))
    sig: dict[str, list[tuple[str, ...]]] = {o: [] for o, _ in task.objects}
    for atom in sorted(task.init):
        if atom[0] not in used_preds:
            continue
        for o in dict.fromkeys(atom[1:]):
            if o in sig:
                sig[o].append((atom[0], *("*" if a == o else a for a in atom[1:])))
    groups: dict[tuple, list[str]] = {}
    for o, t in task.objects:
        if o in named:
            continue
        groups.setdefault((t, tuple(sig[o])), []).append(o)
    return [sorted(g) for g in groups.values() if len(g) >= 2]


MEMO_STATES = 200_000
"""States whose canonical form a ``Canonicalizer`` remembers (a bound on its memory; the form is a
pure function of the state, so the bound changes no result)."""


class Canonicalizer:
    """Maps a state bitmask to the bitmask of its canonical renaming."""

    def __init__(self, gtask: GroundTask, classes: list[list[str]]) -> None:
        self.classes = classes
        label = {o: f"#{k}" for k, cls in enumerate(classes) for o in cls}
        self.members = [o for cls in classes for o in cls]
        # per atom id: (member, abstract key) for each class member in the atom (the key ranked)
        contrib: list[tuple[tuple[str, tuple[str, ...]], ...]] = []  # ranked below
        for atom in gtask.atoms:
            out = []
            for o in dict.fromkeys(a for a in atom[1:] if a in label):
                key = (atom[0], *("*" if a == o else label.get(a, a) for a in atom[1:]))
                out.append((o, key))
            contrib.append(tuple(out))
        # the abstract keys as their ranks among all keys: a member's signature (its keys, sorted)
        # compares the same as a list of ranks, and ints compare faster than tuples of names
        rank = {k: r for r, k in enumerate(sorted({k for c in contrib for _, k in c}))}
        self.contrib = [tuple((o, rank[k]) for o, k in c) for c in contrib]
        self.with_members = sum(1 << i for i, c in enumerate(contrib) if c)  # the atoms naming a class member
        self.atoms = gtask.atoms
        self.atom_id = gtask.atom_id
        self.memo: dict[int, int] = {}  # a search generates the same child again and again

    def __call__(self, state: int) -> int:
        if not self.classes:
            return state
        hit = self.memo.get(state)
        if hit is None:
            hit = self._canonical(state)
            if len(self.memo) < MEMO_STATES:
                self.memo[state] = hit
        return hit

    def _canonical(self, state: int) -> int:
        contrib = self.contrib
        sig: dict[str, list[int]] = {o: [] for o in self.members}
        touched: list[int] = []
        bits = bin(state & self.with_members)[:1:-1]  # only these atoms contribute
        i = bits.find("1")
        while i >= 0:
            touched.append(i)
            for o, key in contrib[i]:
                sig[o].append(key)
            i = bits.find("1", i + 1)
        mapping: dict[str, str] = {}
        for cls in self.classes:
            keyed = sorted((sorted(sig[o]), o) for o in cls)
            for target, (_, src) in zip(cls, keyed):
                if src != target:
                    mapping[src] = target
        if not mapping:
            return state
        # only the atoms naming a renamed object move (the renaming is injective on atoms, so an
        # image never lands on an atom that stays)
        atoms, atom_id = self.atoms, self.atom_id
        gone = came = 0
        for i in touched:
            for o, _ in contrib[i]:
                if o in mapping:
                    break
            else:
                continue
            a = atoms[i]
            j = atom_id.get((a[0], *(mapping.get(x, x) for x in a[1:])))
            if j is None:  # the table is closed under G; never happens, but stay safe
                return state
            gone |= 1 << i
            came |= 1 << j
        return (state & ~gone) | came
