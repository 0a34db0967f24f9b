"""Seeded Gripper problems: ``n`` balls in ``r`` rooms, the robot (two grippers, ``left`` and
``right``) in a random room, every ball in a random room; the goal sends each ball of a random
non-empty subset (at least half of the balls) to a random other room."""

from __future__ import annotations

import random

from ada.core.formula import And, Atom, Param
from ada.core.problem import Problem

DOMAIN = "gripper"
GRIPPERS = ("left", "right")


def problem(name: str, n: int, r: int, rng: random.Random) -> Problem:
    """A problem with balls ``ball1 .. balln`` and rooms ``room1 .. roomr`` (``r >= 2``)."""
    rooms = [f"room{i}" for i in range(1, r + 1)]
    balls = [f"ball{i}" for i in range(1, n + 1)]
    where = {b: rng.choice(rooms) for b in balls}
    init = {Atom("at-robby", (rng.choice(rooms),))} | {Atom("free", (g,)) for g in GRIPPERS}
    init |= {Atom("at", (b, where[b])) for b in balls}
    k = rng.randint((n + 1) // 2, n)
    moved = sorted(rng.sample(balls, k), key=balls.index)
    goal = tuple(Atom("at", (b, rng.choice([x for x in rooms if x != where[b]]))) for b in moved)
    objects = tuple(Param(x, "room") for x in rooms) + tuple(Param(b, "ball") for b in balls) + \
        tuple(Param(g, "gripper") for g in GRIPPERS)
    return Problem(name, DOMAIN, objects, frozenset(init), And(goal))


__all__ = ["DOMAIN", "GRIPPERS", "problem"]
