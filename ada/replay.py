"""Replaying the Ada authors' published GPT-3.5 runs through ada's own loop.

The published files hold real LLM outputs keyed by (iteration, task id or operator name, sample).
This module holds the settings the authors ran with, so ``ada learn mining --llm published``
reproduces their setting rather than a different one:

- the benchmark's published run (``mining`` -> the Mining run; ``crafting``/``crafting-exists`` ->
  the Crafting run, which used the crafting-exists dataset);
- their simulator: the Crafting run did not check the station type (``check_station=False``);
- their sampling: one proposal per completion, 4 goal and 5 decomposition completions per task,
  3 operator completions per name (``ada.loop.PUBLISHED_REPLAY``);
- their goal supervision: the tasks the run never asked goals for (train_0..2 in both runs) were
  the supervised ones; they are supervised here too;
- answers missing at an iteration are taken from the nearest iteration that has them
  (``iterations=nearest``): the runs were resumed from checkpoints, and e.g. the Mining run's
  iteration-0 files hold goal and plan proposals for 2 tasks only. ``strict=True`` turns this off.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

from ada.core.env import Task
from ada.errors import ConfigError
from ada.loop import PUBLISHED_REPLAY, AdaConfig

PUBLISHED_FOR_BENCHMARK = {"mining": "mining", "crafting": "crafting", "crafting-exists": "crafting"}
PUBLISHED_DATASET = {"mining": "mining", "crafting": "crafting-exists"}
PUBLISHED_CHECK_STATION = {"mining": True, "crafting": False}
PUBLISHED_COUNTS = {"mining": (5, 100), "crafting": (81, 99, 100)}
"""Training tasks solved after each iteration, as the published logs report (out of 100)."""


@dataclass(frozen=True, slots=True)
class ReplaySetting:
    run: str
    benchmark: str
    llm_spec: str
    check_station: bool
    config: AdaConfig


def published_supervised_ids(run: str, tasks: Sequence[Task], data_root=None) -> tuple[str, ...]:
    """Tasks the published run never asked a goal for in any iteration (its supervised tasks)."""
    from ada.llm.published import PublishedRun

    r = PublishedRun(run, data_root)
    asked: set[str] = set()
    for it in r.iterations():
        asked |= set(r.keys("goal", it))
    return tuple(t.id for t in tasks if t.id not in asked)


def replay_setting(
    benchmark: str, tasks: Sequence[Task], *, strict: bool = False, check_station: bool | None = None,
    config: AdaConfig | None = None, data_root=None,
) -> ReplaySetting:
    if benchmark not in PUBLISHED_FOR_BENCHMARK:
        raise ConfigError(f"no published run for {benchmark!r} (published: mining, crafting)")
    run = PUBLISHED_FOR_BENCHMARK[benchmark]
    spec = f"published:{run}?on_miss=empty" + ("" if strict else "&iterations=nearest")
    base = config if config is not None else AdaConfig()
    cfg = replace(base, **PUBLISHED_REPLAY, supervised_ids=published_supervised_ids(run, tasks, data_root))
    station = PUBLISHED_CHECK_STATION[run] if check_station is None else check_station
    return ReplaySetting(run, benchmark, spec, station, cfg)


# ----------------------------------------------------------------------------- operator audit


def type_signature(op) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(sorted type constants an operator requires, sorted type constants it produces), ignoring
    ``Hypothetical``: e.g. craft-iron-ingot -> ((Coal, Furnace, IronOre), (IronIngot,))."""
    from ada.core.formula import Atom, Not, conjuncts

    needs = sorted(a.args[1] for a in conjuncts(op.precondition)
                   if isinstance(a, Atom) and a.predicate == "object-of-type" and len(a.args) == 2
                   and not a.args[1].startswith("?") and a.args[1] != "Hypothetical")
    makes = sorted(e.atom.args[1] for e in op.effects
                   if e.positive and e.atom.predicate == "object-of-type" and len(e.atom.args) == 2
                   and e.atom.args[1] != "Hypothetical" and not e.atom.args[1].startswith("?"))
    return tuple(needs), tuple(makes)


def audit_published_operators(run: str, data_root=None) -> list[tuple[str, bool, int]]:
    """For each ground-truth Mini Minecraft operator whose product some published definition
    proposes: (operator, does any published definition require exactly its types?, definitions seen).
    A definition that names the wrong station or tool, or misses an ingredient, does not count."""
    from ada.envs.minecraft import ground_truth_library
    from ada.llm.published import PublishedRun
    from ada.prompts import parse_operator_completions

    r = PublishedRun(run, data_root)
    defs = []
    for it in r.iterations():
        for name in r.keys("operator", it):
            defs.extend(parse_operator_completions(list(r.outputs("operator", it, name)), name).definitions)
    sigs = [type_signature(d) for d in defs]
    out = []
    for gt in ground_truth_library():
        needs, makes = type_signature(gt)
        if not makes:
            continue
        same_product = [s for s in sigs if s[1] == makes]
        if same_product:
            out.append((gt.name, (needs, makes) in same_product, len(same_product)))
    return out
