"""The command-line form of a user's PDDL world: ``--domain FILE --problems DIR_OR_GLOB [--given OP
...] [--language FILE]``, shared by ``ada evaluate`` and ``ada baseline run`` (``ada learn`` takes
the same options through ``ada.runs.learning.resolve_setup``).

    ada evaluate --domain keys.pddl --problems problems/ --given walk --run runs/keys
    ada baseline run subgoals --domain keys.pddl --problems problems/ --given walk
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from ada.errors import ConfigError


def command_benchmark(benchmark: str | None, domain: str | Path | None = None, problems: str | None = None,
                      given: Sequence[str] | None = None, language: str | Path | None = None) -> str:
    """The benchmark a command runs on: ``benchmark``, or — with ``domain`` — the PDDL world built
    from the files and registered in this process (``world_from_files``; its name, ``pddl:<domain
    name>``, unless ``benchmark`` names it). Misuse is a ``ConfigError`` saying which option is missing."""
    if domain is None:
        if any(x for x in (problems, given, language)):
            raise ConfigError("--problems, --given and --language go with --domain DOMAIN.pddl")
        if not benchmark:
            raise ConfigError("give a BENCHMARK, or your own domain with --domain DOMAIN.pddl --problems DIR_OR_GLOB")
        return benchmark
    if problems is None:
        raise ConfigError("--domain needs --problems DIR_OR_GLOB (the problem files)")
    for key, path in (("domain", domain), ("language", language)):
        if path is not None and not Path(path).is_file():
            raise ConfigError(f"--{key}: file not found: {path}")
    from ada.envs.pddl.learning import world_from_files

    return world_from_files(domain, problems, given=tuple(given or ()), language=language, name=benchmark or None).name


__all__ = ["command_benchmark"]
