"""What the audit compares against: the ground truth of a benchmark, or a PDDL file.

``ground-truth`` means the environment's true operators:

- Mini Minecraft: the 29 reference operators **with** the station check
  (``ground_truth_library(check_station=True)``), whatever the learning run's simulator did — the
  published Crafting replay learns without checking stations, but a recipe at the wrong station is
  still a wrong recipe, and the audit says so;
- ALFRED: ``ada.envs.alfred.operators.ground_truth_library()`` — ada's simulator-refined library
  (closed receptacles must be opened, a mug is heated inside the closed microwave). The reference
  domain's own Heat/Cool/Clean/Toggle/Slice (the object held at the appliance) are
  ``reference_skill_library()``: ``--against reference-domain`` audits against them;
- a PDDL world (``ada.envs.pddl``: the built-in ``blocksworld``, ``gripper``, ``logistics`` or a
  user's ``pddl:<domain>``): the actions of its ground-truth domain file (its
  ``LearningEnvironment.ground_truth_library``), injective when the world plans with injective
  parameters (the default);
- any other environment: its ``LearningEnvironment.ground_truth_library``.

A file is read with ``ada.pddl.parse_operators`` (a domain or bare ``(:action ...)`` blocks).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from ada.core import Library, Vocabulary
from ada.errors import ConfigError
from ada.io.files import read_text

GROUND_TRUTH = "ground-truth"
REFERENCE_DOMAIN = "reference-domain"


def family_of(name: str | None) -> str:
    """``minecraft``, ``alfred`` or ``generic``, from a benchmark or environment name."""
    from ada.envs.registry import ALFRED_BENCHMARKS, MINECRAFT_BENCHMARKS

    if not name:
        return "generic"
    bench = name.split(":", 1)[1] if ":" in name else name
    if name.startswith("minecraft:") or bench in MINECRAFT_BENCHMARKS:
        return "minecraft"
    if name.startswith("alfred:") or bench in ALFRED_BENCHMARKS:
        return "alfred"
    return "generic"


@dataclass(frozen=True)
class Truth:
    """A ground-truth library, the vocabulary to read operators over, and how to name it."""

    library: Library
    vocabulary: Vocabulary
    label: str
    family: str = "generic"
    injective: bool = True
    """Whether planning reads an operator's parameters as different objects (``ada.planning.distinct``):
    then an explicit ``(not (= ?a ?b))`` is never needed."""


def ground_truth(benchmark: str) -> Truth:
    """The ground truth of ``benchmark`` (module docstring)."""
    fam = family_of(benchmark)
    if fam == "minecraft":
        from ada.envs.minecraft import ground_truth_library, vocabulary

        return Truth(ground_truth_library(True), vocabulary(),
                     "ground truth (Mini Minecraft reference operators, station checked)", fam, True)
    if fam == "alfred":
        from ada.envs.alfred.operators import ground_truth_library
        from ada.envs.alfred.vocabulary import alfred_vocabulary

        return Truth(ground_truth_library(), alfred_vocabulary(),
                     "ground truth (ALFRED, ada's simulator-refined operators)", fam, False)
    world = _pddl_world(benchmark)
    if world is not None:
        return _pddl_truth(world)
    raise ConfigError(f"no ground truth known for benchmark {benchmark!r}")


def _pddl_world(name: str | None):
    """The PDDL world registered as ``name`` (or as the environment name ``pddl:NAME``), else None."""
    from ada.envs.registry import benchmark as spec_of

    if not name:
        return None
    for n in (name, name.split(":", 1)[1] if name.startswith("pddl:") else None):
        if n is None:
            continue
        try:
            spec = spec_of(n)
        except ConfigError:
            continue
        if spec.family == "pddl":
            from ada.envs.pddl import pddl_world

            return pddl_world(spec.name)
    return None


def _pddl_truth(world) -> Truth:
    return Truth(world.ground_truth, world.vocabulary, f"ground truth (PDDL world {world.name}: its domain's actions)",
                 "generic", world.distinct_parameters)


def truth_for_environment(env) -> Truth:
    """The ground truth of a ``LearningEnvironment`` (Mini Minecraft: station checked)."""
    fam = family_of(env.name)
    if fam in ("minecraft", "alfred"):
        t = ground_truth(env.name)
        return Truth(t.library, env.vocabulary, t.label, fam, t.injective)
    world = _pddl_world(env.name)
    if world is not None and env.ground_truth_library == world.ground_truth:
        t = _pddl_truth(world)
        return Truth(t.library, env.vocabulary, t.label, t.family, t.injective)
    if env.ground_truth_library is None:
        raise ConfigError(f"environment {env.name!r} has no ground-truth library; pass one")
    return Truth(env.ground_truth_library, env.vocabulary, f"ground truth of {env.name}", fam, True)


def truth_from_file(path: str | os.PathLike, vocabulary: Vocabulary, family: str = "generic") -> Truth:
    from ada.pddl import parse_operators

    p = Path(path)
    if not p.exists():
        raise ConfigError(f"--against file not found: {p}")
    ops = parse_operators(read_text(p, "operator file"), source=str(p))
    return Truth(Library(tuple(ops)), vocabulary, f"operators of {p}", family, family == "minecraft")


def reference_domain(benchmark: str) -> Truth:
    """The authors' reference domain: ALFRED's own Heat/Cool/Clean/Toggle/Slice operators (the object
    held at the appliance; ``reference_skill_library``) with the initial pick-and-place library;
    for Mini Minecraft the reference domain *is* the ground truth."""
    fam = family_of(benchmark)
    if fam == "alfred":
        from ada.envs.alfred.operators import reference_skill_library
        from ada.envs.alfred.vocabulary import alfred_vocabulary

        return Truth(reference_skill_library(), alfred_vocabulary(),
                     "the reference ALFRED domain's operators (object held at the appliance)", fam, False)
    return ground_truth(benchmark)


def resolve(against: str | None, benchmark: str, vocabulary: Vocabulary | None = None) -> Truth:
    """``ground-truth`` (or None) for the benchmark's truth, ``reference-domain`` for the authors'
    reference domain (``reference_domain``), else a PDDL file."""
    if against in (None, GROUND_TRUTH):
        return ground_truth(benchmark)
    if against == REFERENCE_DOMAIN:
        return reference_domain(benchmark)
    base = ground_truth(benchmark) if family_of(benchmark) != "generic" else None
    vocab = vocabulary if vocabulary is not None else (base.vocabulary if base else None)
    if vocab is None:
        raise ConfigError("a vocabulary is needed to audit against a file for this benchmark")
    return truth_from_file(against, vocab, family_of(benchmark))
