"""A user's domain end to end, from files only: a small domain and its problems written to a temporary
directory, registered with ``world_from_files``, learned with ``learn_benchmark`` (simulated model, a
TEST DOUBLE), evaluated and audited; the same world rebuilt from a card in another process."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from ada.audit import audit_run
from ada.envs.registry import environment_for, load_tasks
from ada.envs.pddl import export_world, register_from_card, world_card, world_from_files
from ada.errors import ConfigError
from ada.pddl.check import ProblemMismatch
from ada.runs.learning import evaluate_library, learn_benchmark
from ada.learner.state import base_name

DOMAIN = """;; Keys and doors: walk between rooms, take keys, unlock doors.
(define (domain keys)
  (:requirements :strips :typing :negative-preconditions)
  (:types room key)
  (:predicates
    (at ?r - room)
    (door ?from - room ?to - room)
    (locked ?from - room ?to - room)
    (has ?k - key)
    (key-at ?k - key ?r - room)
    (opens ?k - key ?from - room ?to - room))
  (:action walk
    :parameters (?from - room ?to - room)
    :precondition (and (at ?from) (door ?from ?to) (not (locked ?from ?to)))
    :effect (and (at ?to) (not (at ?from))))
  (:action take
    :parameters (?k - key ?r - room)
    :precondition (and (at ?r) (key-at ?k ?r))
    :effect (and (has ?k) (not (key-at ?k ?r))))
  (:action unlock
    :parameters (?k - key ?from - room ?to - room)
    :precondition (and (at ?from) (has ?k) (opens ?k ?from ?to) (locked ?from ?to))
    :effect (not (locked ?from ?to))))
"""

LANGUAGE = """goal = "Find your way so that {goal}."
[predicates]
at = "you are in {r}"
has = "you hold {k}"
"""


def corridor(n: int, locked: set[int], goal_key: bool = False) -> str:
    """Rooms r0..r(n-1) in a row; the door i -> i+1 locked for i in ``locked``, its key in room i."""
    rooms = [f"r{i}" for i in range(n)]
    keys = [f"k{i}" for i in sorted(locked)]
    init = ["(at r0)"]
    for i in range(n - 1):
        init += [f"(door r{i} r{i + 1})", f"(door r{i + 1} r{i})"]
    for i in sorted(locked):
        init += [f"(locked r{i} r{i + 1})", f"(key-at k{i} r{i})", f"(opens k{i} r{i} r{i + 1})"]
    goal = f"(at r{n - 1})" if not goal_key or not keys else f"(and (at r{n - 1}) (has {keys[-1]}))"
    return (f"(define (problem corridor-{n}-{len(locked)}) (:domain keys)\n"
            f"  (:objects {' '.join(rooms)} - room{' ' + ' '.join(keys) + ' - key' if keys else ''})\n"
            f"  (:init {' '.join(init)})\n  (:goal {goal}))\n")


PROBLEMS = {f"p{k:02d}.pddl": corridor(n, locked, k % 2 == 1) for k, (n, locked) in enumerate(
    [(2, {0}), (3, {1}), (3, {0, 1}), (4, {2}), (4, {0, 2}), (5, {1, 3}), (5, {0, 1, 2}), (6, {2, 4})])}


@pytest.fixture()
def files(tmp_path: Path) -> Path:
    (tmp_path / "keys.pddl").write_text(DOMAIN)
    (tmp_path / "keys.language.toml").write_text(LANGUAGE)
    probs = tmp_path / "problems"
    probs.mkdir()
    for name, text in PROBLEMS.items():
        (probs / name).write_text(text)
    (probs / "keys.pddl").write_text(DOMAIN)  # a domain file among the problems is skipped
    return tmp_path


def test_user_domain_end_to_end_from_files(files: Path):
    spec = world_from_files(files / "keys.pddl", files / "problems", given=["walk"])
    assert spec.name == "pddl:keys" and spec.family == "pddl" and spec.sources == ("files",)
    tasks = load_tasks(spec.name)
    assert [t.id for t in tasks] == [Path(n).stem for n in sorted(PROBLEMS)]
    assert tasks[1].language == "Find your way so that you are in r2 and you hold k1."  # the language file beside the domain
    env = environment_for(spec.name)
    assert env.initial_library.names() == ("walk",) and set(env.ground_truth_library.names()) == {"walk", "take", "unlock"}

    run = files / "run"
    state, setup = learn_benchmark(spec.name, run, llm="simulated:0")
    assert setup.source == "files" and setup.simulated
    learned = {base_name(n) for n in state.library.names() if n not in env.initial_library}
    assert learned == {"take", "unlock"}
    assert len(state.solved_ids) >= 0.95 * len(tasks)
    assert json.loads((run / "config.json").read_text())["benchmark"] == "pddl:keys"

    res = evaluate_library(state.library, spec.name)
    assert res.rate >= 0.95
    audit = audit_run(run)
    assert {a.truth for a in audit.library if a.status != "given"} == {"take", "unlock"}
    assert 0.0 <= audit.library_summary.micro.pre.recall <= 1.0


def test_glob_and_explicit_files_and_errors(files: Path):
    spec = world_from_files(files / "keys.pddl", str(files / "problems" / "p0*.pddl"), given=["walk"], name="pddl:keys-glob")
    assert len(load_tasks(spec.name)) == len(PROBLEMS)
    with pytest.raises(ConfigError, match="not actions of"):
        world_from_files(files / "keys.pddl", files / "problems", given=["fly"])
    with pytest.raises(ConfigError, match="taken by minecraft:mining"):
        world_from_files(files / "keys.pddl", files / "problems", name="mining")
    with pytest.raises(ConfigError, match="no problem files"):
        world_from_files(files / "keys.pddl", str(files / "nothing-*.pddl"))
    bad = files / "bad"
    bad.mkdir()
    (bad / "p.pddl").write_text(PROBLEMS["p00.pddl"].replace("(at r0)", "(at k0)"))
    world_from_files(files / "keys.pddl", bad, name="pddl:keys-bad")
    with pytest.raises(ProblemMismatch, match=r"p.pddl: the problem does not fit the domain: .*k0 is a key, at expects a room"):
        load_tasks("pddl:keys-bad")


def test_world_card_rebuilds_the_world_in_another_process(files: Path, tmp_path: Path):
    spec = world_from_files(files / "keys.pddl", files / "problems", given=["walk"], name="pddl:keys-card")
    card = world_card(spec.name)
    assert register_from_card(card).name == spec.name
    toml = tmp_path / "world.toml"
    toml.write_text(f'[world]\nname = "pddl:keys-elsewhere"\ndomain = "{files / "keys.pddl"}"\n'
                    f'problems = "{files / "problems"}"\ngiven = ["walk"]\n')
    code = ("from ada.envs.registry import load_tasks, environment_for\n"
            "ts = load_tasks('pddl:keys-elsewhere'); env = environment_for('pddl:keys-elsewhere')\n"
            "print(len(ts), env.initial_library.names())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                         env={**os.environ, "ADA_PDDL_WORLDS": str(toml)})
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == f"{len(PROBLEMS)} ('walk',)"


def test_export_builtin_world_and_read_it_back(tmp_path: Path):
    root = export_world("gripper", tmp_path / "gripper")
    spec = world_from_files(root / "domain.pddl", root / "train", given=["move"], name="pddl:gripper-copy")
    mine = {t.id: t for t in load_tasks(spec.name)}
    for t in load_tasks("gripper"):
        copy = mine[t.id]
        assert copy.problem.init == t.problem.init and copy.problem.goal == t.problem.goal
        assert copy.language == t.language


def test_ada_export_writes_your_own_domain_and_its_problems(files: Path, tmp_path: Path):
    out = tmp_path / "exported"
    r = subprocess.run([sys.executable, "-m", "ada", "export", "--domain", str(files / "keys.pddl"),
                        "--problems", str(files / "problems"), "--out", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    index = json.loads((out / "tasks.json").read_text())
    assert [e["id"] for e in index] == [Path(n).stem for n in sorted(PROBLEMS)]
    assert index[1]["instruction"] == "Find your way so that you are in r2 and you hold k1."
    first = subprocess.run([sys.executable, "-m", "ada", "plan", str(out / "domain.pddl"), str(out / index[0]["file"])],
                           capture_output=True, text=True, timeout=120)
    assert first.returncode == 0 and "plan valid" in first.stdout, first.stdout + first.stderr
