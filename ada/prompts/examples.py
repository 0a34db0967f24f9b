"""Few-shot decomposition examples constructed from the *initial* library only.

The paper's decomposition prompt shows (goal, plan) examples that use none of the skills to be
learned. Here they are built, not written by hand: a breadth-first search applies the initial
library's operators (e.g. ``move-to``, ``pick-up``, ``place-down``) symbolically to the initial
state of a given problem, and a few shortest plans that end in a state-changing step of a
different operator than they start with (so not "move, move") become examples; their goal text
is generated from the last step ("Pick up the axe.", "Place down the axe at t3.").

Everything is deterministic given the ``random.Random`` passed in.
"""

from __future__ import annotations

import random
import re
from collections import deque
from dataclasses import dataclass
from typing import Callable, Iterable, Iterator, Mapping, Sequence

from ada.core import Atom, Library, Operator, PlanStep, Problem, Vocabulary, conjuncts, is_variable
from ada.core.evaluate import holds
from ada.prompts.render import StateSpec, object_categories, render_state


@dataclass(frozen=True, slots=True)
class DecompositionExample:
    """One few-shot example: the goal in language, its plan, and (optionally) the rendered state."""

    goal: str
    plan: tuple[PlanStep, ...]
    state: str = ""


def example_from_solved(language: str, plan: Sequence[PlanStep], problem: Problem | None = None,
                        spec: StateSpec | None = None) -> DecompositionExample:
    """An example from a task solved in an earlier iteration (its language and high-level plan)."""
    state = render_state(problem, spec) if problem is not None and spec is not None else ""
    return DecompositionExample(language, tuple(plan), state)


def sample_examples(pool: Sequence[DecompositionExample], k: int, rng: random.Random) -> tuple[DecompositionExample, ...]:
    """``k`` examples drawn without replacement from ``pool`` (in the pool's given order)."""
    if k <= 0 or not pool:
        return ()
    return tuple(rng.sample(list(pool), min(k, len(pool))))


# --------------------------------------------------------------------------- symbolic execution


def _typed_objects(problem: Problem, vocabulary: Vocabulary) -> dict[str, str]:
    objs = {c.name: c.type for c in vocabulary.constants}
    objs.update({o.name: o.type for o in problem.objects})
    return objs


class _Objects:
    """The objects of one problem by type (subtypes included), computed once."""

    def __init__(self, objects: Mapping[str, str], vocabulary: Vocabulary):
        self.types = dict(objects)
        self.vocabulary = vocabulary
        self._of_type: dict[str, tuple[str, ...]] = {}

    def of_type(self, t: str) -> tuple[str, ...]:
        if t not in self._of_type:
            self._of_type[t] = tuple(sorted(
                o for o, ot in self.types.items() if ot == t or self.vocabulary.is_subtype(ot, t)
            ))
        return self._of_type[t]


def _index(state: frozenset[Atom]) -> dict[str, list[Atom]]:
    by_pred: dict[str, list[Atom]] = {}
    for a in sorted(state):
        by_pred.setdefault(a.predicate, []).append(a)
    return by_pred


def groundings(op: Operator, state: frozenset[Atom], objects: Mapping[str, str] | _Objects,
               vocabulary: Vocabulary, limit: int = 10_000,
               index: dict[str, list[Atom]] | None = None) -> Iterator[dict[str, str]]:
    """Bindings of ``op``'s parameters under which its precondition holds in ``state``.

    Positive top-level atoms are matched against the state first (a join), the parameters left
    unbound range over the objects of their type, and the full precondition is then checked.
    """
    objs = objects if isinstance(objects, _Objects) else _Objects(objects, vocabulary)
    by_pred = index if index is not None else _index(state)
    params = [p.name for p in op.parameters]
    ptype = {p.name: p.type for p in op.parameters}
    allowed = {n: frozenset(objs.of_type(t)) for n, t in ptype.items()}
    positives = [c for c in conjuncts(op.precondition) if isinstance(c, Atom)]
    count = 0

    def match(i: int, binding: dict[str, str]) -> Iterator[dict[str, str]]:
        if i == len(positives):
            yield from complete(0, binding)
            return
        atom = positives[i]
        for fact in by_pred.get(atom.predicate, ()):
            if len(fact.args) != len(atom.args):
                continue
            b = dict(binding)
            ok = True
            for term, value in zip(atom.args, fact.args):
                if is_variable(term):
                    if term not in ptype or value not in allowed[term]:
                        ok = False
                        break
                    if b.setdefault(term, value) != value:
                        ok = False
                        break
                elif term != value:
                    ok = False
                    break
            if ok:
                yield from match(i + 1, b)

    def complete(j: int, binding: dict[str, str]) -> Iterator[dict[str, str]]:
        if j == len(params):
            if holds(op.precondition.substitute(binding), state, objs.types, vocabulary.is_subtype):
                yield binding
            return
        name = params[j]
        if name in binding:
            yield from complete(j + 1, binding)
            return
        for o in objs.of_type(ptype[name]):
            yield from complete(j + 1, {**binding, name: o})

    for b in match(0, {}):
        yield b
        count += 1
        if count >= limit:
            return


def apply(op: Operator, binding: Mapping[str, str], state: frozenset[Atom]) -> frozenset[Atom]:
    """Delete-then-add application of ``op``'s effects under ``binding``."""
    dels = {e.atom.substitute(binding) for e in op.effects if not e.positive}
    adds = {e.atom.substitute(binding) for e in op.effects if e.positive}
    return frozenset((state - dels) | adds)


def reachable_plans(problem: Problem, library: Library, vocabulary: Vocabulary, *,
                    max_steps: int = 4, max_states: int = 20_000) -> list[tuple[PlanStep, ...]]:
    """Shortest plans (one per reached state, BFS order) of at most ``max_steps`` library steps."""
    objects = _Objects(_typed_objects(problem, vocabulary), vocabulary)
    start = frozenset(problem.init)
    seen = {start}
    frontier: deque[tuple[frozenset[Atom], tuple[PlanStep, ...]]] = deque([(start, ())])
    plans: list[tuple[PlanStep, ...]] = []
    while frontier and len(seen) < max_states:
        state, plan = frontier.popleft()
        if len(plan) >= max_steps:
            continue
        index = _index(state)
        for op in library:
            for b in groundings(op, state, objects, vocabulary, index=index):
                nxt = apply(op, b, state)
                if nxt in seen:
                    continue
                seen.add(nxt)
                step = PlanStep(op.name, tuple(b[p.name] for p in op.parameters))
                new_plan = plan + (step,)
                plans.append(new_plan)
                frontier.append((nxt, new_plan))
                if len(seen) >= max_states:
                    break
            if len(seen) >= max_states:
                break
    return plans


# --------------------------------------------------------------------------- goal text


def words(name: str) -> str:
    """``IronOreVein`` -> ``iron ore vein``; ``pick-up`` -> ``pick up``; ``AppleType`` -> ``apple``."""
    spaced = re.sub(r"(?<=[a-z0-9])(?=[A-Z])", " ", name).replace("-", " ").replace("_", " ")
    parts = spaced.lower().split()
    if len(parts) > 1 and parts[-1] == "type":
        parts = parts[:-1]
    return " ".join(parts)


def describe_step(step: PlanStep, problem: Problem, spec: StateSpec, hide_types: Iterable[str] = ()) -> str:
    """A goal sentence from a plan's last step: its verb, the categories of its arguments and the
    last argument without a category (a place; constants and ``hide_types`` are left out)."""
    cats = object_categories(problem, spec)
    hidden = set(hide_types)
    types = {o.name: o.type for o in problem.objects}
    things = [f"the {words(cats[a].split(', ')[0])}" for a in step.args if a in cats]
    places = [a for a in step.args if a not in cats and a in types and types[a] not in hidden]
    text = words(step.action)
    if things:
        text += " " + " and ".join(things)
    if places:  # only the last place: (move-to t1 t2) -> "move to t2"
        text += (" " if text.split()[-1] in _PREPOSITIONS else " at ") + places[-1]
    return text[:1].upper() + text[1:] + "."


_PREPOSITIONS = frozenset({"to", "at", "in", "into", "on", "onto", "from"})

Describer = Callable[[tuple[PlanStep, ...], Problem], str]


def constructed_examples(
    problems: Sequence[Problem],
    library: Library,
    vocabulary: Vocabulary,
    *,
    spec: StateSpec,
    rng: random.Random,
    n: int = 3,
    max_steps: int = 4,
    max_states: int = 3_000,
    hide_types: Iterable[str] = (),
    describe: Describer | None = None,
    with_state: bool = True,
) -> tuple[DecompositionExample, ...]:
    """Up to ``n`` examples whose plans use only ``library`` (pass the *initial* library).

    Problems are visited in the given order (cycling). For each, the plan's last operator is the one
    with the fewest examples so far (ties: the one whose shortest plan is longest, so the first
    examples are the most instructive — ``place-down`` before ``pick-up`` before ``move-to``; then
    library order), and one of the shortest plans ending in it is drawn with ``rng``. ``describe`` turns (plan,
    problem) into the goal text (default: :func:`describe_step` of the last step).
    """
    hide = tuple(hide_types)
    out: list[DecompositionExample] = []
    if not problems or not len(library) or n <= 0:
        return ()
    names = list(library.names())
    used: dict[str, int] = {}
    cache: dict[int, list[tuple[PlanStep, ...]]] = {}
    for attempt in range(4 * n * len(library)):
        if len(out) >= n:
            break
        problem = problems[attempt % len(problems)]
        key = attempt % len(problems)
        if key not in cache:
            cache[key] = reachable_plans(problem, library, vocabulary, max_steps=max_steps, max_states=max_states)
        plans = cache[key]
        shortest: dict[str, int] = {}
        for p in plans:
            shortest.setdefault(p[-1].action, len(p))
        if not shortest:
            continue
        # the operator with the fewest examples so far; then the longest shortest plan; then library order
        target = min(shortest, key=lambda a: (used.get(a, 0), -shortest[a], names.index(a)))
        pool = [p for p in plans if p[-1].action == target and len(p) == shortest[target]]
        plan = pool[rng.randrange(len(pool))]
        text = describe(plan, problem) if describe else describe_step(plan[-1], problem, spec, hide)
        used[target] = used.get(target, 0) + 1
        if any(e.goal == text for e in out):
            continue
        state = render_state(problem, spec) if with_state else ""
        out.append(DecompositionExample(text, plan, state))
    return tuple(out)


def uses_only(example: DecompositionExample, names: Iterable[str]) -> bool:
    """True if every step of the example is one of ``names`` (case-insensitive)."""
    allowed = {n.lower() for n in names}
    return all(s.action.lower() in allowed for s in example.plan)


__all__ = [
    "DecompositionExample", "constructed_examples", "describe_step", "example_from_solved",
    "reachable_plans", "sample_examples", "uses_only", "words", "groundings", "apply",
]
