"""Seeded Blocksworld problems: random towers of ``n`` blocks, a random goal tower configuration.

A configuration is drawn by shuffling the blocks and cutting the sequence into towers (each gap
is a cut with probability 1/2), bottom block on the table. The goal is the ``on`` atoms of a
second configuration (the IPC convention: blocks not under another block in the goal are free);
a draw whose goal has no ``on`` atom or already holds initially is redrawn.
"""

from __future__ import annotations

import random

from ada.core.formula import And, Atom, Param
from ada.core.problem import Problem

DOMAIN = "blocksworld"


def towers(blocks: list[str], rng: random.Random) -> list[list[str]]:
    order = list(blocks)
    rng.shuffle(order)
    out: list[list[str]] = [[order[0]]]
    for b in order[1:]:
        if rng.random() < 0.5:
            out.append([b])
        else:
            out[-1].append(b)
    return out


def facts(config: list[list[str]]) -> set[Atom]:
    out: set[Atom] = {Atom("handempty")}
    for tower in config:
        out.add(Atom("ontable", (tower[0],)))
        out.add(Atom("clear", (tower[-1],)))
        out.update(Atom("on", (upper, lower)) for lower, upper in zip(tower, tower[1:]))
    return out


def problem(name: str, n: int, rng: random.Random) -> Problem:
    """A problem with ``n`` blocks ``b1 .. bn``."""
    blocks = [f"b{i}" for i in range(1, n + 1)]
    init = facts(towers(blocks, rng))
    while True:
        goal = sorted(a for a in facts(towers(blocks, rng)) if a.predicate == "on")
        if goal and not set(goal) <= init:
            break
    return Problem(name, DOMAIN, tuple(Param(b, "block") for b in blocks), frozenset(init), And(tuple(goal)))


__all__ = ["DOMAIN", "facts", "problem", "towers"]
