"""The authors' compositional check (``generated/_cw_final_solutions.txt``): parse, rebuild, replay.

The file is a printed table per goal — ``goal`` in the planner's notation
(``exists(?i: inventory: exists(?o: object: and(inventory-holding(V::?i, V::?o), object-of-type(V::?o, OBJ::Wood))))``),
``plan_length`` and ``plan`` rows of ``action::NAME(?param=value, ...)`` — over the *learned*
library (names like ``mine-wood_2``, ``craft-stick_0``), ending in ``Success rate: 23 / 23``.

The file does not contain the problems. Their layout is implied by the plans and the object
numbering they use: ``o1..o10`` the ten resource sites (in the benchmarks' order), ``o11`` the one
station every craft uses (the learned operators do not check the station type), ``o12`` an axe,
``o13`` a pickaxe, ``o14..`` hypothetical objects, slots ``i1..i6`` and 25 tiles. We rebuild each
problem from that: every object's tile is read off the first step that touches it (mine/craft site,
pick-up), untouched sites go to free tiles, ``o11`` becomes a ``WorkStation``. Replaying therefore
needs ``check_station=False``; what it checks is everything else — tools, recipes, slots, hypothetical
objects, the object numbering — and that the goal is reached.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass

from ada.core import And, Atom, Exists, Forall, Formula, Not, Or, Param, Problem
from ada.core.env import Task
from ada.envs.minecraft.generator import PROBLEM_DOMAIN
from ada.envs.minecraft.paths import reference_file
from ada.envs.minecraft.reference_plans import NamedStep, PlanExecution, execute_reference_plan
from ada.envs.minecraft.rules import HYPOTHETICAL, MINING_LOCATIONS, pascal_to_snake, pascal_to_words
from ada.envs.minecraft.simulator import MinecraftSimulator
from ada.errors import ParseError
from ada.io.files import read_text

SOLUTIONS_FILE = "generated/_cw_final_solutions.txt"

STATION = "o11"
AXE = "o12"
PICKAXE = "o13"
FIRST_HYPOTHETICAL = 14


@dataclass(frozen=True, slots=True)
class ReferenceSolution:
    index: int
    goal: Formula
    goal_item: str
    plan_length: int
    steps: tuple[NamedStep, ...]


# --------------------------------------------------------------------------- goal notation


class _GoalParser:
    """Recursive descent over the planner's printed goal notation."""

    def __init__(self, text: str):
        self.s = text
        self.i = 0

    def error(self, msg: str) -> ParseError:
        return ParseError(msg, line=1, column=self.i + 1, text=self.s[self.i:self.i + 40], source=SOLUTIONS_FILE)

    def ws(self) -> None:
        while self.i < len(self.s) and self.s[self.i].isspace():
            self.i += 1

    def expect(self, ch: str) -> None:
        self.ws()
        if not self.s.startswith(ch, self.i):
            raise self.error(f"expected {ch!r}")
        self.i += len(ch)

    def name(self) -> str:
        self.ws()
        m = re.compile(r"[A-Za-z0-9_?\-]+(::[A-Za-z0-9_?\-]+)?").match(self.s, self.i)
        if not m:
            raise self.error("expected a name")
        self.i = m.end()
        return m.group(0)

    def formula(self) -> Formula:
        head = self.name()
        self.expect("(")
        if head in ("exists", "forall"):
            var = self.name()
            self.expect(":")
            typ = self.name()
            self.expect(":")
            body = self.formula()
            self.expect(")")
            cls = Exists if head == "exists" else Forall
            return cls((Param(var, typ),), body)
        if head in ("and", "or", "not"):
            args = [self.formula()]
            while True:
                self.ws()
                if self.s.startswith(",", self.i):
                    self.i += 1
                    args.append(self.formula())
                    continue
                break
            self.expect(")")
            if head == "not":
                if len(args) != 1:
                    raise self.error("not takes one argument")
                return Not(args[0])
            return (And if head == "and" else Or)(tuple(args))
        terms = []
        self.ws()
        if not self.s.startswith(")", self.i):
            terms.append(self.term())
            while True:
                self.ws()
                if self.s.startswith(",", self.i):
                    self.i += 1
                    terms.append(self.term())
                    continue
                break
        self.expect(")")
        return Atom(head, tuple(terms))

    def term(self) -> str:
        t = self.name()
        return t.split("::", 1)[1] if "::" in t else t


def parse_goal_notation(text: str) -> Formula:
    p = _GoalParser(text.strip())
    f = p.formula()
    p.ws()
    if p.i != len(p.s):
        raise p.error("trailing text after the goal")
    return f


_STEP = re.compile(r"action::([A-Za-z0-9_\-]+)\((.*)\)\s*$")


def parse_step(text: str) -> NamedStep:
    m = _STEP.search(text.strip())
    if not m:
        raise ParseError("expected action::NAME(?p=v, ...)", text=text.strip()[:80], source=SOLUTIONS_FILE)
    pairs = []
    if m.group(2).strip():
        for part in m.group(2).split(","):
            if "=" not in part:
                raise ParseError("expected ?param=value", text=part.strip(), source=SOLUTIONS_FILE)
            k, v = part.split("=", 1)
            pairs.append((k.strip(), v.strip()))
    return NamedStep(m.group(1), tuple(pairs))


def parse_solutions(text: str) -> tuple[ReferenceSolution, ...]:
    """Every (goal, plan) table of the solutions file, in file order."""
    blocks: list[dict] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if stripped.startswith("goal ") or stripped == "goal":
            blocks.append({"goal": stripped[4:].strip(), "length": None, "steps": [], "line": lineno})
        elif stripped.startswith("plan_length"):
            if not blocks:
                raise ParseError("plan_length before any goal", line=lineno, source=SOLUTIONS_FILE)
            blocks[-1]["length"] = int(stripped.split()[1])
        elif "action::" in stripped:
            if not blocks:
                raise ParseError("plan step before any goal", line=lineno, source=SOLUTIONS_FILE)
            body = stripped[stripped.index("action::"):]
            try:
                blocks[-1]["steps"].append(parse_step(body))
            except ParseError as e:
                raise ParseError(e.message, line=lineno, text=e.text, source=SOLUTIONS_FILE) from None
    out = []
    for k, b in enumerate(blocks):
        goal = parse_goal_notation(b["goal"])
        items = [a.args[1] for a in goal.atoms() if a.predicate == "object-of-type" and len(a.args) == 2]
        if len(items) != 1:
            raise ParseError("goal does not name one item type", line=b["line"], source=SOLUTIONS_FILE)
        steps = tuple(b["steps"])
        if b["length"] is not None and b["length"] != len(steps):
            raise ParseError(f"plan_length {b['length']} but {len(steps)} steps", line=b["line"], source=SOLUTIONS_FILE)
        out.append(ReferenceSolution(k, goal, items[0], len(steps), steps))
    return tuple(out)


def load_reference_solutions(data_root: str | os.PathLike | None = None) -> tuple[ReferenceSolution, ...]:
    path = reference_file(SOLUTIONS_FILE, data_root)
    return parse_solutions(read_text(path, "reference solutions"))


# --------------------------------------------------------------------------- problem reconstruction


def _index(name: str, prefix: str) -> int | None:
    m = re.fullmatch(re.escape(prefix) + r"(\d+)", name)
    return int(m.group(1)) if m else None


def reconstruct_problem(solution: ReferenceSolution, n_tiles: int = 25, min_slots: int = 6) -> Problem:
    """A problem on which ``solution`` was plausibly run (see the module docstring)."""
    used_slots = [i for s in solution.steps for _, v in s.bindings if (i := _index(v, "i")) is not None]
    used_objs = [i for s in solution.steps for _, v in s.bindings if (i := _index(v, "o")) is not None]
    used_tiles = [i for s in solution.steps for _, v in s.bindings if (i := _index(v, "t")) is not None]
    n_slots = max([min_slots, *used_slots])
    n_tiles = max([n_tiles, *used_tiles])
    n_hyp = max(n_slots, max(used_objs, default=0) - FIRST_HYPOTHETICAL + 1)
    types: dict[str, str] = {f"o{k}": t for k, t in enumerate(MINING_LOCATIONS, start=1)}
    types.update({STATION: "WorkStation", AXE: "Axe", PICKAXE: "Pickaxe"})
    hyps = [f"o{FIRST_HYPOTHETICAL + k}" for k in range(n_hyp)]
    types.update({h: HYPOTHETICAL for h in hyps})

    tile_of: dict[str, str] = {}
    touched: set[str] = set()
    for step in solution.steps:
        b = step.binding()
        for role in ("?x", "?station"):
            o = b.get(role)
            if o is not None and o not in touched and types.get(o) != HYPOTHETICAL and "?t" in b:
                tile_of[o] = b["?t"]
        touched.update(v for k, v in b.items() if k in ("?x", "?station", "?tool", "?target")
                       or k.startswith("?ingredient"))
    placed = [o for o in types if types[o] != HYPOTHETICAL]
    taken = {t for o, t in tile_of.items() if o in types and types[o] != HYPOTHETICAL}
    free = [f"t{k}" for k in range(1, n_tiles + 1) if f"t{k}" not in taken]
    for o in placed:
        if o not in tile_of:
            tile_of[o] = free.pop(0) if free else "t1"

    objects = [Param(o, "object") for o in types]
    objects += [Param(f"i{k}", "inventory") for k in range(1, n_slots + 1)]
    objects += [Param(f"t{k}", "tile") for k in range(1, n_tiles + 1)]
    init = {Atom("object-of-type", (o, t)) for o, t in types.items()}
    init |= {Atom("object-at", (o, tile_of[o])) for o in placed}
    init |= {Atom("inventory-empty", (f"i{k}",)) for k in range(1, n_slots + 1)}
    for k in range(2, n_tiles + 1):
        init |= {Atom("tile-right", (f"t{k - 1}", f"t{k}")), Atom("tile-left", (f"t{k}", f"t{k - 1}"))}
    init.add(Atom("agent-at", ("t1",)))
    name = f"{PROBLEM_DOMAIN}-composition-{solution.index}-{pascal_to_snake(solution.goal_item)}"
    return Problem(name, PROBLEM_DOMAIN, tuple(objects), frozenset(init), solution.goal)


def solution_task(solution: ReferenceSolution) -> Task:
    item = solution.goal_item
    meta = {
        "goal_item": pascal_to_snake(item),
        "source": "reference-reconstructed",
        "dataset": SOLUTIONS_FILE,
        "check_station": "false",
        "reference_plan_length": str(solution.plan_length),
    }
    return Task(
        id=f"composition_{solution.index}_{pascal_to_snake(item)}",
        language=f"Mine or craft a {pascal_to_words(item)}.",
        problem=reconstruct_problem(solution),
        split="test",
        benchmark="compositional-23",
        metadata=tuple(sorted(meta.items())),
    )


def reference_composition_tasks(data_root: str | os.PathLike | None = None) -> tuple[Task, ...]:
    """The 23 compositional problems rebuilt from the authors' solutions file."""
    return tuple(solution_task(s) for s in load_reference_solutions(data_root))


def replay_reference_solutions(
    data_root: str | os.PathLike | None = None,
) -> tuple[tuple[ReferenceSolution, Task, PlanExecution], ...]:
    """Run every authors' plan on its rebuilt problem (``check_station=False``)."""
    out = []
    for sol in load_reference_solutions(data_root):
        task = solution_task(sol)
        sim = MinecraftSimulator(task.problem, check_station=False)
        out.append((sol, task, execute_reference_plan(sim, sol.steps)))
    return tuple(out)
