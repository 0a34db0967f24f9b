"""Start-up (issue #35): ``import ada.cli`` and the cheap commands import none of the sub-command
packages; the lazy commands and groups still list, help and complete as eager ones did. Timings
are measured by benchmarks/startup.py, never asserted here."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import typer
import typer.main
from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parents[1]

SUB_COMMAND_MODULES = ("ada.experiments.cli", "ada.llm.cli", "ada.baselines.cli", "ada.audit.cli")
"""The sub-command packages' modules: imported only when their command is used."""

HEAVY = SUB_COMMAND_MODULES + ("ada.experiments", "ada.llm", "ada.baselines", "ada.audit", "ada.llm.client")
"""What none of ``import ada.cli``, ``ada --version``, ``ada --help`` and ``ada plan --help`` needs."""

EVERY_COMMAND = ("plan", "learn", "evaluate", "export", "report", "audit",
                 "cassettes", "docs", "experiment", "llm", "baseline")
"""``ada --help``'s listing, in its order: the commands, then the groups."""

runner = CliRunner()


def listed(output: str) -> list[str]:
    """The names a help text lists (the rows of its Options and Commands panels, or sections)."""
    return [n for n in re.findall(r"^(?:│ |  )(\S+)\s{2,}", output, re.M) if not n.startswith("-")]


def imported_by(*argv: str) -> set[str]:
    """The modules a fresh ``python`` holds after ``import ada.cli`` and, if ``argv``, ``ada ARGV``."""
    run = (["from ada.cli import main", f"sys.argv = ['ada', *{list(argv)!r}]",
            "try:\n    main()\nexcept SystemExit:\n    pass"] if argv else ["import ada.cli"])
    code = "\n".join(["import json, sys", *run, "print(json.dumps(sorted(sys.modules)), file=sys.stderr)"])
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120,
                         env={**os.environ, "COLUMNS": "120"})
    assert out.returncode == 0, out.stderr[-3000:]
    return set(json.loads(out.stderr.strip().splitlines()[-1]))


def test_import_ada_cli_imports_no_sub_command_package():
    assert not imported_by() & set(HEAVY)


@pytest.mark.parametrize("argv", [["--version"], ["--help"], [], ["plan", "--help"]], ids=" ".join)
def test_cheap_commands_import_no_sub_command_package(argv):
    assert not imported_by(*argv) & set(HEAVY)


def test_a_group_imports_its_own_package_only():
    mods = imported_by("llm", "--help")
    assert "ada.llm.cli" in mods
    assert not mods & {"ada.experiments.cli", "ada.baselines.cli", "ada.audit.cli"}


def test_top_level_help_lists_every_command_and_group_in_order():
    from ada.cli import app

    r = runner.invoke(app, ["--help"], env={"COLUMNS": "120"})
    assert r.exit_code == 0, r.output
    assert listed(r.output) == list(EVERY_COMMAND)
    registered = {c.name for c in app.registered_commands} | {g.name for g in app.registered_groups}
    assert registered == set(EVERY_COMMAND)


def _sub_commands(module: str, attribute: str) -> list[str]:
    import importlib

    group = typer.main.get_group(getattr(importlib.import_module(module), attribute))
    return list(group.commands)


@pytest.mark.parametrize("group,module,attribute", [
    ("experiment", "ada.experiments.cli", "experiment_app"),
    ("llm", "ada.llm.cli", "llm_app"),
    ("baseline", "ada.baselines.cli", "baseline_app"),
    ("cassettes", "ada.cli", "cassettes_app"),
    ("docs", "ada.cli", "docs_app"),
])
def test_group_help_lists_its_commands(group, module, attribute):
    from ada.cli import app

    names = _sub_commands(module, attribute)
    assert names
    r = runner.invoke(app, [group, "--help"], env={"COLUMNS": "120"})
    assert r.exit_code == 0, r.output
    assert listed(r.output) == names


@pytest.mark.parametrize("group", ["experiment", "llm", "baseline"])
def test_group_help_through_the_entry_point(group):
    # the real process, as `ada GROUP --help`: the group's commands listed
    out = subprocess.run([sys.executable, "-m", "ada", group, "--help"], capture_output=True, text=True,
                         cwd=ROOT, timeout=120, env={**os.environ, "COLUMNS": "120"})
    assert out.returncode == 0, out.stderr[-3000:]
    from ada.cli import LAZY

    assert listed(out.stdout) == _sub_commands(*LAZY[group][:2])


def test_every_lazy_entry_loads_and_its_listed_help_is_the_real_one():
    # a stand-in's one-line help is what the real command would list (`ada --help`, completion)
    import typer.core

    from ada.cli import LAZY, _load, app

    root = typer.main.get_command(app)
    assert set(LAZY) == {"plan", "learn", "evaluate", "report", "audit", "experiment", "llm", "baseline"}
    for name, (module, attribute, help) in LAZY.items():
        stub = root.commands[name]
        real = _load(name)
        assert type(stub).__name__ in ("_Unloaded", "_UnloadedGroup") and real.name == name
        assert isinstance(real, typer.core.TyperGroup) == isinstance(stub, typer.core.TyperGroup)
        assert stub.help == real.help.split("\n\n")[0] == help, name
        for limit in (20, 45, 80, 200):
            assert stub.get_short_help_str(limit) == real.get_short_help_str(limit), (name, limit)
        assert (stub.hidden, stub.deprecated, stub.short_help) == (real.hidden, real.deprecated, real.short_help)


def test_top_level_help_is_the_same_with_every_command_loaded(monkeypatch):
    import typer.testing

    from ada.cli import app

    lazy = runner.invoke(app, ["--help"], env={"COLUMNS": "120"})
    group = typer.main.get_command(app)
    for name in group.list_commands(None):
        group.get_command(None, name)  # resolving loads it
    assert not any(type(c).__name__.startswith("_Unloaded") for c in group.commands.values())
    monkeypatch.setattr(typer.testing, "_get_command", lambda _: group)
    loaded = runner.invoke(app, ["--help"], env={"COLUMNS": "120"})
    assert lazy.exit_code == loaded.exit_code == 0
    assert lazy.output == loaded.output and "experiment" in lazy.output


def test_unknown_command_still_suggests_lazy_ones():
    from ada.cli import app

    r = runner.invoke(app, ["experimnt"])
    assert r.exit_code == 2
    assert "Did you mean 'experiment'" in r.output


def _complete(words: str) -> list[str]:
    # ada does not install completion (add_completion=False); with typer's shells registered, as
    # an installed completion script would have them, a word completes as with eager commands
    code = ("from typer.completion import completion_init; completion_init(); "
            "from ada.cli import app; app(prog_name='ada')")
    cword = len(words.split()) - (0 if words.endswith(" ") else 1)
    env = {**os.environ, "_ADA_COMPLETE": "complete_bash", "COMP_WORDS": words, "COMP_CWORD": str(cword)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120, env=env)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout.split()


def test_shell_completion_of_lazy_commands_and_their_sub_commands():
    assert _complete("ada ") == list(EVERY_COMMAND)
    assert _complete("ada exp") == ["export", "experiment"]
    from ada.cli import LAZY

    assert _complete("ada experiment ") == _sub_commands(*LAZY["experiment"][:2])
    assert "--planner" in _complete("ada plan --")


def test_lazy_attributes_of_the_module():
    import ada.cli

    assert callable(ada.cli.plan_cmd) and callable(ada.cli.learn_cmd) and callable(ada.cli.evaluate_cmd)
    assert ada.cli.LEARN_DEFAULTS["benchmark"] == "mining"
    assert ada.cli.LEARN_DEFAULTS["iterations"] == ada.cli._ADA_DEFAULTS.iterations
    with pytest.raises(AttributeError):
        ada.cli.no_such_attribute
