"""The public Python API: what ``import ada`` gives a user (``docs/api.md``).

Thin, typed entry points over the library's parts — learning (``ada.runs.learning``), evaluation with a
fixed library, planning one problem (``ada.planning``), environments and task sets by name
(``ada.envs.registry``). ``ada/__init__.py`` adds the operator audit (``ada.audit.api.audit_run``)
and LLM backends by spec (``ada.llm.make_llm``) under their own names: ``ada.audit`` and
``ada.llm`` are packages.
Each does what the ``ada`` command of the same name does, with the same defaults (the commands call
the same functions); nothing here decides a result on its own.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

if TYPE_CHECKING:  # the types named in the signatures, imported only for checkers
    from ada.core.domain import Domain, Library
    from ada.core.env import Task
    from ada.core.problem import Problem
    from ada.envs.base import LearningEnvironment
    from ada.runs.learning import EvaluationResult, LearnSetup
    from ada.planning.base import PlanResult
    from ada.planning.budget import PlanningBudget
    from ada.learner.state import LearnerState

PathLike = str | os.PathLike


def learn(benchmark: str, out: PathLike, *, llm: str | None = None, iterations: int | None = None, seed: int = 0,
          resume: bool = False, workers: int | None = None, **options) -> tuple["LearnerState", "LearnSetup"]:
    """Run (or ``resume``) Ada on ``benchmark``'s training tasks, writing the run directory ``out``
    (``ada learn``). ``llm``: a spec (``published``, ``simulated[:SEED]``, ``openai:MODEL@URL``,
    ``cassette:PATH``); None: the project's cassette of the benchmark's default run (the simulated
    model, a TEST DOUBLE). ``options``: the rest of ``ada.runs.learning.learn_benchmark``'s settings
    (``source`` — default ``generated``, as the command —, ``limit``, ``config``, ``planner``, budgets, ...).
    ``workers``: processes that plan independent tasks at once (None: ``ADA_WORKERS`` or the cores
    available); the results are the same at any count."""
    from ada.cli.learn import new_run_setup
    from ada.runs.learning import learn_benchmark

    if resume:
        return learn_benchmark(benchmark, out, resume=True, workers=workers, **options)
    # the command's defaults (e.g. the generated task set the project cassettes answer; iterations
    # None: AdaConfig's)
    asked = {"llm": llm, "seed": seed, **options} | ({} if iterations is None else {"iterations": iterations})
    settings = new_run_setup(asked)
    return learn_benchmark(benchmark, out, workers=workers, **settings)


def evaluate(benchmark: str, *, library: "Library | PathLike | Sequence[PathLike] | None" = None,
             runs: Sequence[PathLike] = (), **options) -> "EvaluationResult":
    """Solve ``benchmark``'s tasks with their true goals and a fixed library (``ada evaluate``): the
    operators of ``library`` (a ``Library``, or PDDL file(s)) and/or of the run directories ``runs``
    (their learned low-level policies too). ``options``: ``ada.runs.learning.evaluate_library``'s
    (``source``, ``splits``, ``check_station``, ``limit``, ``config``, ...)."""
    from ada.core.domain import Library as _Library
    from ada.errors import ConfigError
    from ada.runs.learning import evaluate_library, load_libraries, load_runs

    lib, policy = load_runs(list(runs)) if runs else (None, None)
    if library is not None:
        if isinstance(library, _Library):
            extra = library
        else:
            paths = [library] if isinstance(library, (str, os.PathLike)) else list(library)
            extra = load_libraries(paths)
        lib = extra if lib is None else lib.with_operators(o for o in extra if o.name not in lib)
    if lib is None:
        raise ConfigError("evaluate needs library= (a Library or PDDL files) or runs= (run directories)")
    if policy is not None:
        options.setdefault("policy", policy)
    return evaluate_library(lib, benchmark, **options)


def _text(value: str | PathLike) -> str:
    p = Path(value)
    if not str(value).lstrip().startswith("(") and p.exists():
        from ada.io.files import read_text

        return read_text(p, "PDDL file")
    return str(value)


def plan(domain: "Domain | str | PathLike", problem: "Problem | str | PathLike", *, planner: str = "lifted",
         budget: "PlanningBudget | None" = None, timeout: float | None = None) -> "PlanResult":
    """Plan one problem (``ada plan``): ``domain`` and ``problem`` as values, PDDL text or file paths;
    ``planner`` by name (``lifted``, ``fd``, ``auto``, ``up:ENGINE``); ``budget`` the work limits
    (default: ``PlanningBudget()``); ``timeout`` the wall-clock safety net in seconds. The domain is
    checked against itself and the problem against the domain first, whichever planner is asked
    (``DomainInconsistent``, ``ProblemMismatch``; ``ada.pddl.check``)."""
    from ada.core.domain import Domain as _Domain
    from ada.core.problem import Problem as _Problem
    from ada.pddl import parse_domain, parse_problem
    from ada.pddl.check import require_valid_problem
    from ada.planning import make_planner

    from ada.pddl.names import canonical_domain, canonical_problem  # PDDL names are case-insensitive

    # parse_domain already gives every use its declaration's spelling; a Domain value may not
    d = canonical_domain(domain) if isinstance(domain, _Domain) else parse_domain(_text(domain))
    p = canonical_problem(d, problem if isinstance(problem, _Problem) else parse_problem(_text(problem)))
    require_valid_problem(d, p)
    return make_planner(planner, budget).plan(d, p, timeout)


def environment(benchmark: str, **options) -> "LearningEnvironment":
    """The learning environment of a benchmark by name (``mining``, ``alfred``, ``blocksworld``, a
    registered ``pddl:NAME`` world, ...)."""
    from ada.envs.registry import environment_for

    return environment_for(benchmark, **options)


def tasks(benchmark: str, **options) -> "tuple[Task, ...]":
    """A benchmark's tasks (``source="reference"`` or ``"generated"``, ``splits``, ``seed``)."""
    from ada.envs.registry import load_tasks

    return load_tasks(benchmark, **options)


__all__ = ["environment", "evaluate", "learn", "plan", "tasks"]
