"""PDDL worlds as benchmarks: the built-in ``blocksworld``, ``gripper`` and ``logistics``, and a
user's domain + problem files (``world_from_files``, ``register_pddl_world``).

Every world registers a ``BenchmarkSpec`` (family ``pddl``) in ``ada.envs.registry``, so
``ada.runs.learning.learn_benchmark(name, out, llm="simulated:0")``, ``evaluate_library``, the
baselines and the audit take it by name like any other benchmark. Registration lives in the
process: a user world registered in one Python process is unknown in the next. To rebuild it
elsewhere, keep its *card* (``world_card(name)``: the files and options it was built from) and call
``register_from_card(card)``, or list card TOML files in ``$ADA_PDDL_WORLDS`` (separated by
``os.pathsep``); this module registers them when it is imported (``load_world_card``)::

    [world]
    name = "pddl:mydomain"              # optional (default pddl:<domain name>)
    domain = "domain.pddl"              # paths relative to the card's directory
    problems = "problems/*.pddl"        # a directory, a glob, or a list of files
    given = ["pick-up", "put-down"]     # the learner's initial library (default: none)
    language = "domain.language.toml"   # optional (default: the file beside the domain, if any)
    test = "test/*.pddl"                # optional: problems of the "test" split

Task sources: a built-in world has one task set, its generator's (``generated``; the generator's
seed is ``load_tasks(seed=...)``, as for Mini Minecraft's generated datasets); a user world has its
files (``files``; the seed is ignored). The ``source`` argument of ``load_tasks`` is accepted for
the common signature — there is no other set to choose.
"""

from __future__ import annotations

import glob as globlib
import os
import re
import tomllib
from functools import lru_cache
from pathlib import Path
from typing import Callable, Mapping, Sequence

from ada.core.domain import Domain
from ada.core.problem import Problem
from ada.envs.pddl.domains import BUILTIN_DOMAINS, BuiltinDomain
from ada.envs.pddl.fragment import read_domain, read_problem
from ada.envs.pddl.oracle import pddl_oracle
from ada.envs.pddl.verbalise import Language, language_path, load_language
from ada.envs.pddl.world import PDDLWorld, WorldProblem
from ada.envs.registry import BenchmarkSpec, register
from ada.errors import ConfigError, DataNotFound
from ada.io.files import read_text

FAMILY = "pddl"
WORLDS_ENV = "ADA_PDDL_WORLDS"

_WORLDS: dict[str, PDDLWorld] = {}

CONFIG_DEFAULTS = {"balance": "off"}
"""Learning settings of every PDDL world (``BenchmarkSpec.config_defaults``): repair keeps a
definition's delete effects as written (``balance="off"``, as for ALFRED). With the project default
(``"drop"``), a definition that leaves out a precondition also loses the delete of that atom — an
``unstack`` without ``(handempty)`` then "keeps the hand empty", achieves its own subgoal, is
accepted, and breaks the next ``pick-up`` of every plan that uses it (Blocksworld, seeds 0-4: 12, 20,
16, 20, 20 of 20 training tasks with ``"drop"``, 20 each with ``"off"``:
``benchmarks/pddl_worlds.py --seeds 0 1 2 3 4 [--balance drop]``)."""


def pddl_world(name: str) -> PDDLWorld:
    """The registered PDDL world called ``name`` (a built-in, or one registered in this process)."""
    key = name if name in _WORLDS else (name.split(":", 1)[1] if name.startswith("pddl:") else f"pddl:{name}")
    world = _WORLDS.get(name) or _WORLDS.get(key)
    if world is None:
        broken = "".join(f"; ${WORLDS_ENV} card {c} failed: {e}" for c, e in CARD_ERRORS.items())
        raise ConfigError(f"no PDDL world {name!r} is registered (known: {', '.join(_WORLDS)}); "
                          f"register a user world with ada.envs.pddl.world_from_files(...){broken}")
    return world


def known_worlds() -> tuple[str, ...]:
    return tuple(_WORLDS)


def register_world(world: PDDLWorld, *, aliases: Sequence[str] = ()) -> BenchmarkSpec:
    """Register ``world`` as a benchmark (family ``pddl``; replaces a world of the same name)."""
    _WORLDS[world.name] = world
    spec = BenchmarkSpec(
        name=world.name, family=FAMILY,
        environment=lambda **kw: world.environment(**kw),
        tasks=lambda *, source="generated", data_root=None, splits=("train",), seed=0: world.tasks(seed=seed, splits=splits),
        oracle=lambda tasks, store=None, on_progress=None, planner=None, **_: pddl_oracle(
            world, tasks, planner=planner, store=store, on_progress=on_progress),
        sources=world.sources, aliases=tuple(aliases),
        description=world.description,
        config_defaults=dict(CONFIG_DEFAULTS),
    )
    return register(spec, replace=True)


# ----------------------------------------------------------------------------- built-in worlds


@lru_cache(maxsize=None)
def builtin_world(name: str) -> PDDLWorld:
    """The built-in world ``name`` (``blocksworld``, ``gripper``, ``logistics``)."""
    d = BUILTIN_DOMAINS.get(name)
    if d is None:
        raise ConfigError(f"no built-in PDDL world {name!r} (known: {', '.join(BUILTIN_DOMAINS)})")
    domain = read_domain(read_text(d.pddl_path, "domain file"), source=str(d.pddl_path))
    language = load_language(d.language_path, domain.vocabulary)

    def problems(seed: int, _d: BuiltinDomain = d) -> tuple[WorldProblem, ...]:
        out = []
        for split in ("train", "test"):
            for i, size in enumerate(_d.sizes(split)):
                out.append(WorldProblem(f"{split}_{i}", split, _d.generate(split, i, seed),
                                        f"generated:{_d.name}:seed={seed}", _d.size_label(size)))
        return tuple(out)

    return PDDLWorld(
        name=name, domain=domain, given=d.given, problems=_cached(problems), language=language,
        examples=lambda seed, _d=d: (_d.example_problem(10_000 + seed),),
        description=f"{d.description} (built-in PDDL world; generated problems, seeded)",
        sources=("generated",), card=(("builtin", name),),
    )


def _cached(fn):
    return lru_cache(maxsize=8)(fn)


# ----------------------------------------------------------------------------- user worlds


def natural_key(path: Path) -> tuple:
    """Sort key by path with runs of digits compared as numbers: ``s2-0`` before ``s10-0`` (as the
    competitions number their problems), ties broken by the plain text."""
    parts = re.split(r"(\d+)", str(path))
    return tuple((0, int(x), x) if x.isdigit() else (1, 0, x) for x in parts), str(path)


def _problem_files(problems: str | os.PathLike | Sequence[str | os.PathLike]) -> list[Path]:
    """A directory (its ``*.pddl`` files), a glob pattern, a file, or a list of files; in natural
    order of their paths (``--limit N`` takes the first N: ``p2`` comes before ``p10``)."""
    if isinstance(problems, (list, tuple)):
        files = [Path(p) for p in problems]
    else:
        p = Path(problems)
        if p.is_dir():
            files = sorted(p.glob("*.pddl"))
        elif p.is_file():
            files = [p]
        else:
            files = sorted(Path(x) for x in globlib.glob(str(problems), recursive=True))
    files = [f for f in files if f.is_file()]
    return sorted(dict.fromkeys(files), key=natural_key)


def _is_domain_file(text: str) -> bool:
    from ada.pddl.sexpr import find_blocks

    for block in find_blocks(text, "define"):
        head = block[len("(define"):].lstrip().lower()
        return head.startswith("(domain") or head.startswith("( domain")
    return False


def _read_problems(files: Sequence[Path], split: str, taken: set[str], domain: Domain) -> list[WorldProblem]:
    """The problems in ``files``, their names in ``domain``'s spelling (PDDL names are
    case-insensitive: ``ada.pddl.names``)."""
    from ada.pddl.names import canonical_problem

    out = []
    for f in files:
        text = read_text(f, "problem file")
        if _is_domain_file(text):  # a problems directory often holds the domain file too
            continue
        problem = canonical_problem(domain, read_problem(text, source=str(f)))
        pid = f.stem
        k = 2
        while pid in taken:
            pid = f"{f.stem}~{k}"
            k += 1
        taken.add(pid)
        out.append(WorldProblem(pid, split, problem, str(f)))
    return out


def register_pddl_world(
    name: str | None, domain_path: str | os.PathLike, problems, given: Sequence[str] = (),
    language: str | os.PathLike | None = None, *, test=None, distinct_parameters: bool | None = None,
    description: str = "", planner: str | None = None, semantics_store: str | os.PathLike | None = None,
    on_progress: Callable[[str, int, int], None] | None = None, decide: bool = True,
) -> BenchmarkSpec:
    """Register a user's PDDL world and return its ``BenchmarkSpec``.

    ``domain_path``: the ground-truth domain (its actions are the primitive actions); ``problems``:
    a directory, a glob or a list of problem files (the ``train`` split; ``test`` likewise for a
    ``test`` split); ``given``: names of the actions the learner starts with (the rest are
    learned); ``language``: the goal templates (default: ``<domain>.language.toml`` beside the domain
    if it exists, else the fallback only); ``name``: default ``pddl:<domain name>``.
    ``distinct_parameters`` None: decided from the domain's own plans (``parameter_semantics``, with
    ``planner``, ``semantics_store`` and ``on_progress``); ``decide=False`` registers such a world as
    injective without planning (only to name a run before its directory exists:
    ``ada.runs.learning.learn_benchmark`` then registers it again, decided).
    Outside the supported fragment: ``UnsupportedPDDL`` naming the construct and the line."""
    dpath = Path(domain_path)
    if not dpath.is_file():
        raise ConfigError(f"domain file not found: {dpath}")
    domain_text = read_text(dpath, "domain file")
    domain = read_domain(domain_text, source=str(dpath))
    lang_file = Path(language) if language is not None else language_path(dpath)
    if language is not None and not lang_file.is_file():
        raise ConfigError(f"language file not found: {lang_file}")
    lang = load_language(lang_file, domain.vocabulary) if lang_file.is_file() else Language()
    taken: set[str] = set()
    train_files = _problem_files(problems)
    wps = _read_problems(train_files, "train", taken, domain)
    if test is not None:
        wps += _read_problems(_problem_files(test), "test", taken, domain)
    if not any(w.split == "train" for w in wps):
        raise ConfigError(f"no problem files found for {problems!r} (a directory of *.pddl files, a glob, or a list)")
    world_name = name or f"pddl:{domain.name}"
    _check_name_free(world_name)
    fixed = tuple(wps)
    card: tuple[tuple[str, object], ...] = (
        ("name", world_name), ("domain", str(dpath.resolve())),
        ("problems", [str(f.resolve()) for f in train_files]),
        ("given", list(given)), ("language", str(lang_file.resolve()) if lang_file.is_file() else None),
        ("test", [str(f.resolve()) for f in _problem_files(test)] if test is not None else None),
        ("distinct_parameters", distinct_parameters),
    )
    smallest = min((w.problem for w in fixed if w.split == "train"), key=lambda p: (len(p.objects), p.name))
    if distinct_parameters is not None or not decide:
        distinct, notes = (True if distinct_parameters is None else distinct_parameters), ()
    else:
        distinct, notes = parameter_semantics(domain, [(w.id, w.problem) for w in fixed if w.split == "train"],
                                              planner=planner, store=semantics_store, on_progress=on_progress)
    from ada.pddl.costs import COST_NOTE, mentions_action_costs

    if mentions_action_costs(domain_text):
        notes = (*notes, COST_NOTE)
    world = PDDLWorld(
        name=world_name, domain=domain, given=tuple(given), problems=lambda seed: fixed, language=lang,
        examples=lambda seed: (smallest,),
        description=description or f"PDDL world from {dpath} ({sum(w.split == 'train' for w in fixed)} problems)",
        sources=("files",), card=card, distinct_parameters=distinct, notes=notes,
    )
    return register_world(world)


def parameter_semantics(domain: Domain, problems: Sequence[tuple[str, Problem]], *, planner: str | None = None,
                        store: str | os.PathLike | None = None,
                        on_progress: Callable[[str, int, int], None] | None = None,
                        ) -> tuple[bool, tuple[str, ...]]:
    """Whether a user's world plans with injective parameters, decided from its domain's own plans:
    every ``(id, problem)`` is planned with the ground-truth actions and injective parameters (ada's
    default, ``ada.planning.distinct``), and the ones that fail again with plain PDDL semantics. If
    plain semantics solves any of them, the domain needs coinciding parameters (IPC rovers:
    ``communicate_rock_data rover0 general waypoint0 waypoint1 waypoint0``) and the world plans with
    plain semantics; else injective. The second value: a note saying so, naming the problems (empty
    when injective). The plans are the simulated model's oracle's (``ada.envs.pddl.oracle.stored_plans``,
    ``planner`` default lifted): with the run's ``store`` each is planned once per run, and a resume
    reads them back; ``on_progress(stage, done, total)`` after each problem."""
    from ada.envs.pddl.oracle import stored_plans

    def progress(stage: str):
        return None if on_progress is None else (lambda done, total: on_progress(stage, done, total))

    first = stored_plans(domain, problems, distinct=True, planner=planner, store=store,
                         on_progress=progress("ground-truth plans, injective parameters"))
    failing = [(pid, p) for pid, p in problems if first[pid] is None]
    second = stored_plans(domain, failing, distinct=False, planner=planner, store=store,
                          on_progress=progress("ground-truth plans, plain parameters")) if failing else {}
    needs = [p.name for pid, p in failing if second[pid] is not None]
    if not needs:
        return True, ()
    shown = ", ".join(needs[:5]) + (f" and {len(needs) - 5} more" if len(needs) > 5 else "")
    return False, (f"plain PDDL parameter semantics: {len(needs)} problem(s) are solved by the domain's own "
                   f"actions only when an action's parameters may name the same object ({shown}); "
                   f"--distinct-parameters overrides",)


def _check_name_free(name: str) -> None:
    """A user world may replace a PDDL world of the same name, never another family's benchmark."""
    from ada.envs.registry import benchmark, names

    if name in names() and benchmark(name).family != FAMILY:
        raise ConfigError(f"benchmark name {name!r} is taken by {benchmark(name).family}:{benchmark(name).name}; "
                          f"name the PDDL world otherwise (default: pddl:<domain name>)")


def world_from_files(domain: str | os.PathLike, problems_dir_or_glob, given: Sequence[str] = (),
                     language: str | os.PathLike | None = None, name: str | None = None, *,
                     distinct_parameters: bool | None = None, **deciding) -> BenchmarkSpec:
    """Build and register a PDDL world from files only (``register_pddl_world``; ``deciding``: its
    ``planner``, ``semantics_store``, ``on_progress`` and ``decide``); the benchmark is named ``name``
    or ``pddl:<domain name>``: ``learn_benchmark(spec.name, out, llm="simulated:0")``."""
    return register_pddl_world(name, domain, problems_dir_or_glob, given, language,
                               distinct_parameters=distinct_parameters, **deciding)


# ----------------------------------------------------------------------------- cards


def world_card(name: str) -> dict:
    """The files and options world ``name`` was built from (JSON-ready; ``register_from_card``)."""
    return dict(pddl_world(name).card)


def register_from_card(card: Mapping, base: str | os.PathLike | None = None) -> BenchmarkSpec:
    """Register the world a card describes (``world_card``'s output or a ``[world]`` TOML table);
    relative paths are read from ``base``."""
    if "builtin" in card:
        return _register_builtin(str(card["builtin"]))
    root = Path(base) if base is not None else Path(".")

    def path(x):
        if x is None:
            return None
        if isinstance(x, (list, tuple)):
            return [str(root / p) for p in x]
        return str(root / x)

    unknown = sorted(set(card) - {"name", "domain", "problems", "given", "language", "test", "distinct_parameters"})
    if unknown:
        raise ConfigError(f"unknown world card key(s): {', '.join(unknown)}")
    if "domain" not in card or "problems" not in card:
        raise ConfigError("a world card needs 'domain' and 'problems'")
    return register_pddl_world(card.get("name"), path(card["domain"]), path(card["problems"]),
                               tuple(card.get("given") or ()), path(card.get("language")),
                               test=path(card.get("test")), distinct_parameters=card.get("distinct_parameters"))


def load_world_card(path: str | os.PathLike) -> BenchmarkSpec:
    """Register the world of a card TOML file (module docstring)."""
    p = Path(path)
    try:
        data = tomllib.loads(read_text(p, "world card"))
    except DataNotFound:
        raise ConfigError(f"world card not found: {p}") from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{p}: not valid TOML: {e}") from None
    if "world" not in data:
        raise ConfigError(f"{p}: a world card needs a [world] table")
    return register_from_card(data["world"], base=p.parent)


# ----------------------------------------------------------------------------- exporting


def export_world(name: str, out: str | os.PathLike, *, seed: int = 0, splits: Sequence[str] | None = None) -> Path:
    """Write a registered world as files: ``domain.pddl`` (the ground truth), its language file and
    one ``<task id>.pddl`` per problem (``train/``, ``test/``) — a starting point for a world of
    one's own, and a round trip for the tests."""
    world = pddl_world(name)
    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    (root / "domain.pddl").write_text(world.domain.to_pddl())
    if world.language.source:
        (root / "domain.language.toml").write_text(read_text(world.language.source, "language file"))
    for wp in world.problems(seed):
        if splits is not None and wp.split not in splits:
            continue
        d = root / wp.split
        d.mkdir(exist_ok=True)
        (d / f"{wp.id}.pddl").write_text(wp.problem.to_pddl())
    return root


# ----------------------------------------------------------------------------- registration


def _register_builtin(name: str) -> BenchmarkSpec:
    return register_world(builtin_world(name), aliases=(f"pddl:{name}",))


CARD_ERRORS: dict[str, str] = {}
"""Cards of ``$ADA_PDDL_WORLDS`` that could not be registered (path -> error), reported as a
warning: one broken card must not take the other benchmarks down with it."""


def _register_all() -> None:
    import warnings

    from ada.errors import AdaError

    for name in BUILTIN_DOMAINS:
        _register_builtin(name)
    for card in filter(None, os.environ.get(WORLDS_ENV, "").split(os.pathsep)):
        try:
            load_world_card(card)
        except (AdaError, OSError) as e:
            CARD_ERRORS[card] = str(e)
            warnings.warn(f"${WORLDS_ENV}: world card {card} not registered: {e}", stacklevel=2)


_register_all()


__all__ = [
    "FAMILY", "WORLDS_ENV", "builtin_world", "export_world", "known_worlds", "load_world_card", "pddl_world",
    "register_from_card", "register_pddl_world", "register_world", "world_card", "world_from_files",
]
