"""The built-in PDDL worlds: three classic planning domains written for ada, each with a seeded
problem generator of growing size.

============  =========  =====================================  ==========================
world         operators  given (the initial library)            learned
============  =========  =====================================  ==========================
blocksworld   4          pick-up, put-down                      stack, unstack
gripper       3          move                                   pick, drop
logistics     6          drive-truck, fly-airplane              load-/unload-truck,
                                                                load-/unload-airplane
============  =========  =====================================  ==========================

Why these operators are given: as in the paper's initial libraries (Mini Minecraft's movement
operators), the learner starts with the operators that move things about and must learn the ones
that every task's goal needs — no Blocksworld ``on`` goal, Gripper delivery or Logistics
delivery can be reached without the learned operators, so every training task exercises them.

Sizes (``BuiltinDomain.train`` / ``.test``): each training set grows from the smallest
interesting problem to the size where the simulated-model learning run stays within a few minutes
on 2 cores (``benchmarks/pddl_worlds.py`` prints the measurements); the test split is larger than
any training problem, to check that learned operators generalise. Problem ``k`` of a split is drawn
with ``random.Random`` seeded by sha256 of (seed, world, split, k): the same problems in every process.
"""

from __future__ import annotations

import hashlib
import random
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Callable

from ada.core.problem import Problem
from ada.envs.pddl.domains import blocksworld, gripper, logistics


def problem_rng(seed: int, world: str, split: str, index: int) -> random.Random:
    digest = hashlib.sha256(repr((seed, world, split, index)).encode()).digest()
    return random.Random(int.from_bytes(digest[:8], "big"))


@dataclass(frozen=True)
class BuiltinDomain:
    """A built-in world: its PDDL and language files (beside this module), the operators the
    learner is given, and the generator with the problem sizes per split."""

    name: str
    given: tuple[str, ...]
    make: Callable[..., Problem]
    """``make(problem_name, *size, rng)``."""
    train: tuple[tuple[int, ...], ...]
    test: tuple[tuple[int, ...], ...]
    size_names: tuple[str, ...]
    description: str
    example: tuple[int, ...]
    """Size of the decomposition-example problem (drawn with its own seed, never a task)."""

    @property
    def pddl_path(self) -> Path:
        return Path(str(resources.files("ada.envs.pddl.domains").joinpath(f"{self.name}.pddl")))

    @property
    def language_path(self) -> Path:
        return Path(str(resources.files("ada.envs.pddl.domains").joinpath(f"{self.name}.language.toml")))

    def sizes(self, split: str) -> tuple[tuple[int, ...], ...]:
        return {"train": self.train, "test": self.test}[split]

    def size_label(self, size: tuple[int, ...]) -> str:
        return ",".join(f"{n}={v}" for n, v in zip(self.size_names, size))

    def generate(self, split: str, index: int, seed: int = 0) -> Problem:
        size = self.sizes(split)[index]
        return self.make(f"{self.name}-{split}-{index}", *size, problem_rng(seed, self.name, split, index))

    def example_problem(self, seed: int = 0) -> Problem:
        return self.make(f"{self.name}-example", *self.example, problem_rng(seed, self.name, "example", 0))


def _grow(lo: int, hi: int, n: int) -> tuple[int, ...]:
    """``n`` sizes from ``lo`` to ``hi``, non-decreasing, as evenly spread as integers allow."""
    if n == 1:
        return (lo,)
    return tuple(lo + (hi - lo) * i // (n - 1) for i in range(n))


BLOCKSWORLD = BuiltinDomain(
    name="blocksworld", given=("pick-up", "put-down"), make=blocksworld.problem,
    train=tuple((n,) for n in _grow(3, 10, 20)), test=tuple((n,) for n in _grow(11, 14, 10)),
    size_names=("blocks",), example=(3,),
    description="Blocksworld (4 operators): rebuild towers of blocks with one hand",
)
GRIPPER = BuiltinDomain(
    name="gripper", given=("move",), make=gripper.problem,
    train=tuple((n, 2 + (i >= 10)) for i, n in enumerate(_grow(1, 12, 20))),
    test=tuple((n, 3) for n in _grow(13, 16, 10)),
    size_names=("balls", "rooms"), example=(1, 2),
    description="Gripper (3 operators): a two-handed robot carries balls between rooms",
)
LOGISTICS = BuiltinDomain(
    name="logistics", given=("drive-truck", "fly-airplane"), make=logistics.problem,
    train=tuple((2 + (i >= 10), 2 + (i >= 15), p, 1) for i, p in enumerate(_grow(1, 6, 20))),
    test=tuple((3, 3, p, 2) for p in _grow(7, 9, 10)),
    size_names=("cities", "places", "packages", "airplanes"), example=(2, 2, 1, 1),
    description="Logistics (6 operators, typed): trucks and airplanes deliver packages between cities",
)

BUILTIN_DOMAINS: dict[str, BuiltinDomain] = {d.name: d for d in (BLOCKSWORLD, GRIPPER, LOGISTICS)}


__all__ = ["BLOCKSWORLD", "BUILTIN_DOMAINS", "GRIPPER", "LOGISTICS", "BuiltinDomain", "problem_rng"]
