"""Replaying the Ada authors' published GPT-3.5 runs through ada's own loop.

The published files hold real LLM outputs keyed by (iteration, task id or operator name, sample).
This module holds the settings the authors ran with, so ``ada learn mining --llm published``
reproduces their setting rather than a different one:

- the benchmark's published run (``mining`` -> the Mining run; ``crafting``/``crafting-exists`` ->
  the Crafting run, which used the crafting-exists dataset);
- their simulator: the Crafting run did not check the station type (``check_station=False``);
- their sampling: one proposal per completion, 4 goal and 5 decomposition completions per task,
  3 operator completions per name (``ada.learner.loop.PUBLISHED_REPLAY``);
- their goal supervision: the tasks the run never asked goals for (train_0..2 in both runs) were
  the supervised ones; they are supervised here too;
- answers missing at an iteration are taken from the nearest iteration that has them
  (``iterations=nearest``): the runs were resumed from checkpoints, and e.g. the Mining run's
  iteration-0 files hold goal and plan proposals for 2 tasks only. ``strict=True`` turns this off.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from ada.core.env import Task
from ada.errors import ConfigError
from ada.learner.config import AdaConfig, PUBLISHED_REPLAY

PUBLISHED_FOR_BENCHMARK = {"mining": "mining", "crafting": "crafting", "crafting-exists": "crafting",
                           "alfred": "alfred-dev", "alfred-223": "alfred-dev", "alfred-cot-250": "alfred-dev"}
PUBLISHED_DATASET = {"mining": "mining", "crafting": "crafting-exists", "alfred-dev": "alfred-cot-250"}
PUBLISHED_CHECK_STATION = {"mining": True, "crafting": False, "alfred-dev": True}
ALFRED_DEV_REPLAY = dict(goal_completions=4, n_plan_samples=1, operator_completions=5, n_definitions=5, balance="off")
"""The alfred-dev run's sampling: 4 goal completions, 1 decomposition per task, 5 definitions per
name (all became candidates ``name_0..4`` in the authors' run); ALFRED repairs with balance off."""
PUBLISHED_COUNTS = {"mining": (5, 100), "crafting": (81, 99, 100)}
"""Training tasks solved after each iteration, as the published logs report (out of 100)."""


def published_task_set(benchmark: str) -> str:
    """The task set a benchmark's published run was made on, which every ``--llm published`` command
    must load: the authors ran their Crafting experiment on the crafting-exists tasks
    (``PUBLISHED_DATASET``), so ``crafting`` means ``crafting-exists`` there (the published answers
    name those tasks' goals; on the plain crafting tasks almost none would match). Every other
    benchmark is its own: the ALFRED run's answers are replayed on the ALFRED task set asked."""
    if PUBLISHED_FOR_BENCHMARK.get(benchmark) == "crafting":
        return PUBLISHED_DATASET["crafting"]
    return benchmark


@dataclass(frozen=True, slots=True)
class ReplaySetting:
    run: str
    benchmark: str
    llm_spec: str
    check_station: bool
    config: AdaConfig
    notes: tuple[str, ...] = ()
    """What the published outputs cover (e.g. how many tasks have none and are counted unsolved)."""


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
        raise ConfigError(f"no published run for {benchmark!r} (published: mining, crafting, alfred)")
    run = PUBLISHED_FOR_BENCHMARK[benchmark]
    if run == "alfred-dev":
        return _alfred_dev_setting(benchmark, tasks, config, data_root)
    spec = f"published:{run}?on_miss=empty" + ("" if strict else "&iterations=nearest")
    base = config if config is not None else AdaConfig()
    cfg = base.updated(**PUBLISHED_REPLAY, supervised_ids=published_supervised_ids(run, tasks, data_root))
    station = PUBLISHED_CHECK_STATION[run] if check_station is None else check_station
    return ReplaySetting(run, benchmark, spec, station, cfg)


def _alfred_dev_setting(benchmark: str, tasks: Sequence[Task], config: AdaConfig | None, data_root) -> ReplaySetting:
    from ada.llm.published import PublishedRun

    r = PublishedRun("alfred-dev", data_root)
    covered = alfred_dev_coverage(tasks, data_root)
    base = config if config is not None else AdaConfig()
    cfg = base.updated(**PUBLISHED_REPLAY)
    cfg = cfg.updated(**ALFRED_DEV_REPLAY, supervised_ids=alfred_dev_supervised_ids(tasks, data_root))
    n_keys = len(r.keys("goal", 0))
    notes = (
        "published alfred-dev run: ONE development iteration of GPT-3.5 (not the paper's final ALFRED run); "
        f"it covered {n_keys} training tasks of the cot-250 file",
        f"{len(covered)} of {len(tasks)} tasks have published goal proposals and decompositions; "
        f"the other {len(tasks) - len(covered)} get no answer and are counted unsolved unless goal-supervised "
        f"({len(cfg.supervised_ids or ())} supervised: the annotations the run's goal prompts show as examples)",
        "published operator definitions: 5 for each of 9 names (ToggleObject, SliceObject, CoolObject, HeatObject, "
        "CutObject, CookObject, TurnOnObject, GoToLocation, WashObject); names without any get no definition",
    )
    return ReplaySetting("alfred-dev", benchmark, "published:alfred-dev?on_miss=empty", True, cfg, notes)


def alfred_dev_coverage(tasks: Sequence[Task], data_root=None) -> tuple[str, ...]:
    """Ids of ``tasks`` the alfred-dev run has goal proposals for (keyed by the trial's file name;
    repeated records ``<file_name>#k`` are other annotations, so they are not covered)."""
    from ada.llm.published import PublishedRun

    keys = set(PublishedRun("alfred-dev", data_root).keys("goal", 0))
    return tuple(t.id for t in tasks if t.id in keys)


def alfred_dev_supervised_ids(tasks: Sequence[Task], data_root=None) -> tuple[str, ...]:
    """Tasks whose annotation appears as a worked example (``;; Goal:`` followed by its PDDL goal) in
    the alfred-dev run's goal prompts: the goals the authors' run was given as supervision."""
    import re

    from ada.llm.published import PublishedRun

    r = PublishedRun("alfred-dev", data_root)
    shown: set[str] = set()
    for key in r.keys("goal", 0):
        prompt = r.raw_prompt("goal", 0, key) or ""
        goals = re.findall(r";; Goal:\s*\n(.*?)\n", prompt if isinstance(prompt, str) else "")
        shown |= {g.strip().lower() for g in goals[:-1]}  # the last one is the task asked
    return tuple(t.id for t in tasks if t.language.strip().lower() in shown)


# ----------------------------------------------------------------------------- operator audit


def type_signature(op) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(sorted type constants an operator requires, sorted type constants it produces), ignoring
    ``Hypothetical``: e.g. craft-iron-ingot -> ((Coal, Furnace, IronOre), (IronIngot,))."""
    from ada.core.formula import Atom, conjuncts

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
