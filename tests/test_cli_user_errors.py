"""Regression tests for what a new user typed and got wrong (issue: nothing a user types loses work or
prints a traceback). Each case is the one reproduced in the issue; every error is one line, exit 2."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ada.cli import app
from _files import file_tree

RUN = ["--llm", "simulated", "--limit", "2"]


def ada(*args: str, cwd: Path | None = None):
    old = os.getcwd()
    if cwd is not None:
        os.chdir(cwd)
    try:
        return CliRunner().invoke(app, list(args))
    finally:
        os.chdir(old)


def no_traceback(r) -> None:
    assert r.exception is None or isinstance(r.exception, SystemExit), r.exception
    assert "Traceback" not in r.output


# 1. resume continues with the stored settings; a contradicting option is an error naming both values


def test_resume_keeps_the_stored_iterations(tmp_path):
    from ada.runs.learning import learn_benchmark

    class Stop(Exception):
        pass

    def stop_after_first(state, report):
        raise Stop()

    with pytest.raises(Stop):
        learn_benchmark("mining", tmp_path / "r", llm="simulated:3", source="generated", seed=3, iterations=3,
                        limit=8, on_iteration=stop_after_first)
    r = ada("learn", "--resume", str(tmp_path / "r"))
    no_traceback(r)
    assert r.exit_code == 0, r.output
    cfg = json.loads((tmp_path / "r/config.json").read_text())
    assert cfg["ada"]["iterations"] == 3
    r = ada("learn", "--resume", str(tmp_path / "r"), "--seed", "4")
    assert r.exit_code == 2 and "--seed 4" in r.output and "started with 3" in r.output


# 2. a failed start leaves nothing behind; run folders of different task sources do not collide


@pytest.mark.parametrize("args", [
    ["learn", "minig"],
    ["learn", "--llm", "nonsense:x"],
    ["learn", "--llm", "openai:gpt-4o-mini@http://127.0.0.1:9/v1?attempts=1", "--llm-timeout", "0.5", "--limit", "1"],
])
def test_a_failed_start_can_be_retried(tmp_path, args, monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test-not-a-real-key")
    for _ in range(2):  # the identical command fails the same way again: nothing "already holds a run"
        r = ada(*args, "--out", str(tmp_path / "run"))
        no_traceback(r)
        assert r.exit_code == 2 and "already holds a run" not in r.output, r.output
        assert not (tmp_path / "run").exists()


def test_out_into_a_folder_that_is_not_a_run_overwrites_nothing(tmp_path):
    # a folder of the user's own that happens to hold files a run writes (issue #32, item 2)
    mine = tmp_path / "results"
    (mine / "iterations" / "0").mkdir(parents=True)
    files = {mine / "library.pddl": "my library", mine / "summary.json": "{}",
             mine / "iterations" / "0" / "tasks.json": "[]"}
    for f, text in files.items():
        f.write_text(text)
    r = ada("learn", "mining", "--llm", "simulated", "--limit", "2", "--iterations", "1", "--out", str(mine))
    no_traceback(r)
    assert r.exit_code == 2 and "not empty and holds no ada run" in r.output, r.output
    assert all(f.read_text() == text for f, text in files.items())
    # a file as --out is refused too; an empty folder is fine
    r = ada("learn", "mining", "--llm", "simulated", "--limit", "2", "--iterations", "1",
            "--out", str(mine / "library.pddl"))
    assert r.exit_code == 2 and "is a file" in r.output, r.output
    empty = tmp_path / "empty"
    empty.mkdir()
    r = ada("learn", "mining", "--llm", "simulated", "--limit", "2", "--iterations", "1", "--out", str(empty))
    assert r.exit_code == 0 and (empty / "config.json").exists(), r.output


def test_record_onto_an_existing_cassette_replaces_nothing(tmp_path):
    # issue #32, item 1: --record at a file that exists (another run's paid answers) is refused
    first = tmp_path / "answers.json.gz"
    r = ada("learn", "mining", "--llm", "simulated", "--limit", "2", "--iterations", "1",
            "--out", str(tmp_path / "a"), "--record", str(first))
    assert r.exit_code == 0, r.output
    before = first.read_bytes()
    r = ada("learn", "crafting", "--llm", "simulated", "--limit", "1", "--iterations", "1",
            "--out", str(tmp_path / "b"), "--record", str(first))
    no_traceback(r)
    assert r.exit_code == 2 and "exists" in r.output and "would replace it" in r.output, r.output
    assert first.read_bytes() == before and not (tmp_path / "b").exists()


@pytest.mark.parametrize("damage", ["delete", "truncate", "empty-table"])
def test_resume_with_a_lost_cache_asks_nothing_again(tmp_path, damage):
    # issue #32, item 3: a lost cache is not taken for an empty one (every answer would be asked again)
    import sqlite3

    run = tmp_path / "run"
    r = ada("learn", "mining", "--llm", "simulated", "--limit", "3", "--iterations", "1", "--out", str(run))
    assert r.exit_code == 0, r.output
    cache = run / "llm-cache.sqlite"
    if damage == "delete":
        cache.unlink()
    elif damage == "truncate":
        cache.write_bytes(b"")
    else:
        with sqlite3.connect(cache) as conn:
            conn.execute("DELETE FROM completions")
    r = ada("learn", "--resume", str(run), "--iterations", "2")
    no_traceback(r)
    assert r.exit_code == 2 and "resuming would ask every answer again" in r.output, r.output
    assert not (run / "iterations" / "1").exists()


def test_default_run_folder_names_the_task_source():
    from ada.cli.learn import new_run_setup, run_dir_name

    a = run_dir_name(new_run_setup({"llm": "simulated"}), "mining")
    b = run_dir_name(new_run_setup({"llm": "simulated", "source": "reference"}), "mining")
    assert a != b and "generated" in str(a) and "reference" in str(b)


# 3. corrupt files: one line naming the file, exit 2, nothing overwritten


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("run") / "r"
    r = ada("learn", *RUN, "--iterations", "1", "--out", str(d))
    assert r.exit_code == 0, r.output
    return d


@pytest.mark.parametrize("name", ["config.json", "iterations/0/state.json", "summary.json",
                                  "iterations/0/tasks.json", "iterations/0/candidates.json", "llm-cache.sqlite"])
def test_truncated_run_files_are_named(tmp_path, finished_run, name):
    import shutil

    d = tmp_path / "r"
    shutil.copytree(finished_run, d)
    f = d / name
    f.write_bytes(f.read_bytes()[: len(f.read_bytes()) // 2])
    before = {p: p.read_bytes() for p in d.rglob("*") if p.is_file()}
    r = ada("learn", "--resume", str(d), "--iterations", "2")
    no_traceback(r)
    assert r.exit_code == 2 and name.split("/")[-1] in r.output, r.output
    assert len([ln for ln in r.output.splitlines() if ln.startswith("error:")]) == 1
    assert {p: p.read_bytes() for p in d.rglob("*") if p.is_file()} == before  # nothing overwritten


def test_truncated_and_empty_cassettes_are_named(tmp_path):
    from ada.llm.cassettes.format import FORMAT

    cut = tmp_path / "cut.json"
    cut.write_text('{"format": "' + FORMAT + '", "requests": {')
    empty = tmp_path / "empty.json"
    empty.write_text(json.dumps({"format": FORMAT, "namespace": "llm", "keyed_by_tag": False, "requests": {},
                                 "answers": []}))
    for f, words in ((cut, "not valid JSON"), (empty, "holds no answers")):
        r = ada("learn", "--llm", f"cassette:{f}", "--limit", "1", "--out", str(tmp_path / f.stem))
        no_traceback(r)
        assert r.exit_code == 2 and str(f) in r.output and words in r.output, r.output
        assert "options" not in r.output  # no misleading hint about other options
        assert not (tmp_path / f.stem).exists()


# 4. nonsense numbers are refused before anything is written


@pytest.mark.parametrize("args", [["--iterations", "0"], ["--iterations", "-1"], ["--limit", "-3"], ["--limit", "0"],
                                  ["--seed", "-2"], ["--learning-budget", "0"], ["--llm-concurrency", "0"]])
def test_nonsense_numbers(tmp_path, args):
    r = ada("learn", "--llm", "simulated", *args, "--out", str(tmp_path / "r"))
    assert r.exit_code == 2 and not (tmp_path / "r").exists()


# 5. the README's and the user guide's baseline names


@pytest.mark.parametrize("name", ["lowlevel", "lowlevel-only", "llm+p", "codepolicy", "code-policy", "subgoals"])
def test_baseline_names_of_the_docs(name):
    from ada.baselines.run import baseline_name

    assert baseline_name(name) in ("lowlevel-only", "subgoals", "code-policy")


def test_readme_baseline_example_runs():
    r = ada("baseline", "run", "lowlevel", "mining", "--llm", "simulated", "--limit", "2", "--iterations", "1")
    no_traceback(r)
    assert r.exit_code == 0, r.output


# 6. ada plan on wrong PDDL: one line, exit 2, for every planner


def _workshop(tmp_path, edit):
    from ada.cli import example_paths

    d, p = example_paths()
    bad = tmp_path / "problem.pddl"
    bad.write_text(edit(p.read_text()))
    return str(d), str(bad)


@pytest.mark.parametrize("edit, words", [
    (lambda t: t.replace("(:init", "(:init (flying g1)"), "undeclared predicate 'flying'"),
    (lambda t: t.replace("(:init", "(:init (at ghost hall)"), "undeclared object 'ghost'"),
])
@pytest.mark.parametrize("planner", ["lifted", "up", "fd"])
def test_plan_checks_the_problem_against_the_domain(tmp_path, edit, words, planner):
    d, p = _workshop(tmp_path, edit)
    r = ada("plan", d, p, "--planner", planner)
    no_traceback(r)
    assert r.exit_code == 2 and words in r.output and "plan valid" not in r.output, r.output


def test_plan_warns_about_a_different_domain_name_and_plans(tmp_path):
    # planners ignore a problem's (:domain ...) name and the authors' datasets disagree with their
    # domain files; a warning, not an error
    d, p = _workshop(tmp_path, lambda t: t.replace("(:domain workshop", "(:domain other"))
    r = ada("plan", d, p, "--planner", "lifted")
    no_traceback(r)
    assert r.exit_code == 0 and "warning: domain: the problem names domain 'other'" in r.output, r.output


def test_plan_on_a_file_that_is_not_utf8(tmp_path):
    from ada.cli import example_paths

    d, _ = example_paths()
    f = tmp_path / "latin1.pddl"
    f.write_bytes(b"\xff\xfe(define (problem x)")
    r = ada("plan", str(d), str(f))
    no_traceback(r)
    assert r.exit_code == 2 and "not UTF-8" in r.output


# 7. runs answered by the simulated model say so, however it was reached


def test_endpoint_and_recorded_cassette_runs_are_labelled_simulated(tmp_path):
    from ada.envs.minecraft.learning import minecraft_oracle
    from ada.envs.registry import load_tasks
    from ada.llm import SimulatedBackend, SimulatedServer

    tasks = load_tasks("mining", source="generated")[:2]
    with SimulatedServer(SimulatedBackend(minecraft_oracle(tasks), seed=0)) as srv:
        r = ada("learn", "--llm", srv.spec(), "--limit", "2", "--iterations", "1", "--out", str(tmp_path / "http"),
                "--record", str(tmp_path / "tape.json"))
    assert r.exit_code == 0, r.output
    summary = json.loads((tmp_path / "http/summary.json").read_text())
    assert summary["llm"]["simulated"] is True and "SIMULATED" in summary["llm"]["source"]
    r = ada("learn", "--llm", f"cassette:{tmp_path / 'tape.json'}", "--limit", "2", "--iterations", "1",
            "--out", str(tmp_path / "replay"))
    assert r.exit_code == 0, r.output
    cfg = json.loads((tmp_path / "replay/config.json").read_text())
    assert cfg["simulated"] is True and "SIMULATED" in r.output


# 9. progress reaches a log file; the README says where ada lives


def test_progress_lines_when_output_is_not_a_terminal(tmp_path):
    r = ada("learn", *RUN, "--iterations", "1", "--out", str(tmp_path / "r"))
    assert r.exit_code == 0
    assert "iteration 0: plan 2/2" in r.output and "iteration 0: solved" in r.output


def test_readme_usage_names_the_venv_binary():
    from ada.io.paths import PROJECT_ROOT

    readme = (PROJECT_ROOT / "README.md").read_text()
    assert ".venv/bin/ada" in readme
    assert "llm_cache.sqlite" not in (PROJECT_ROOT / "docs/llm.md").read_text()


# 8. Ctrl-C: exit 130 with the resume hint, no traceback; before the run started, nothing is written


def _interrupt_at(monkeypatch, when):
    """``ada learn`` gets a KeyboardInterrupt (Ctrl-C) at the first progress event ``when`` accepts."""
    import ada.runs.learning

    real = ada.runs.learning.learn_benchmark

    def learn(*a, on_event=None, **k):
        def event(kind, **info):
            if when(kind, info):
                raise KeyboardInterrupt
            if on_event is not None:
                on_event(kind, **info)

        return real(*a, on_event=event, **k)

    monkeypatch.setattr(ada.runs.learning, "learn_benchmark", learn)


def test_ctrl_c_prints_the_resume_hint_and_the_resumed_run_equals_an_uninterrupted_one(tmp_path, monkeypatch):
    args = ["learn", "--llm", "simulated:3", "--limit", "3", "--iterations", "1", "--seed", "3"]
    with monkeypatch.context() as m:  # Ctrl-C while planning: every answer of the iteration is kept
        _interrupt_at(m, lambda kind, info: kind == "plan" and info["done"] == 2)
        r = ada(*args, "--out", str(tmp_path / "stopped"))
    no_traceback(r)
    assert r.exit_code == 130 and f"Continue with: ada learn --resume {tmp_path / 'stopped'}" in r.output, r.output
    # 10. the resumed run equals one that was never stopped, byte for byte (token counts of the
    # answers it found in its cache included)
    r = ada("learn", "--resume", str(tmp_path / "stopped"))
    no_traceback(r)
    assert r.exit_code == 0, r.output
    r = ada(*args, "--out", str(tmp_path / "never-stopped"))
    assert r.exit_code == 0, r.output
    assert file_tree(tmp_path / "stopped") == file_tree(tmp_path / "never-stopped")


def test_ctrl_c_before_any_answer_leaves_nothing(tmp_path, monkeypatch):
    _interrupt_at(monkeypatch, lambda kind, info: True)
    r = ada("learn", *RUN, "--iterations", "1", "--out", str(tmp_path / "r"))
    no_traceback(r)
    assert r.exit_code == 130, r.output
    if (tmp_path / "r").exists():  # answers were received: the hint says how to go on
        assert "ada learn --resume" in r.output
    else:
        assert "nothing was written" in r.output


# 11. a damaged run-directory file: the hint says what to do (resuming as it is would fail again),
# nothing is overwritten, and following the hint gives the run that was never damaged
@pytest.mark.parametrize("damaged", ["iterations/0/audit.json", "summary.json", "config.json"])
def test_a_damaged_run_file_gets_a_hint_that_works(tmp_path, damaged):
    import shutil

    run = tmp_path / "r"
    r = ada("learn", *RUN, "--iterations", "1", "--out", str(run))
    assert r.exit_code == 0, r.output
    intact = file_tree(run)
    f = run / damaged
    f.write_bytes(f.read_bytes()[:40])
    before = file_tree(run)
    r = ada("learn", "--resume", str(run))
    no_traceback(r)
    assert r.exit_code == 2 and damaged in r.output and "nothing was overwritten" in r.output, r.output
    assert "continue with: ada learn" not in r.output  # resuming as it is would fail the same way
    assert file_tree(run) == before
    if damaged.startswith("iterations/"):
        assert f"remove {run / 'iterations' / '0'}" in r.output
        shutil.rmtree(run / "iterations" / "0")
    else:
        assert "restore it" in r.output
        f.write_bytes(intact[damaged])
    r = ada("learn", "--resume", str(run))
    assert r.exit_code == 0, r.output
    assert file_tree(run) == intact  # recomputed from the kept answers: nothing asked again, nothing different


def test_damaged_file_hint_only_for_the_run_directorys_own_files(tmp_path):
    from ada.cli.learn import damaged_file_hint
    from ada.errors import FileFormatError

    run = tmp_path / "r"
    assert damaged_file_hint(FileFormatError(tmp_path / "tape.json", "cut"), run) is None  # a cassette: not the run's
    assert damaged_file_hint(FileFormatError(run / "config.json", "cut"), None) is None
    hint = damaged_file_hint(FileFormatError(run / "iterations" / "3" / "tasks.json", "cut"), run)
    assert f"remove {run / 'iterations' / '3'}" in hint and "iteration 3 again" in hint
    assert "restore it" in damaged_file_hint(FileFormatError(run / "llm-cache.sqlite", "corrupt row"), run)
    from ada.errors import ConfigError

    assert damaged_file_hint(ConfigError("not a file error"), run) is None


def test_a_file_larger_than_ada_reads_is_refused_not_read(tmp_path, monkeypatch):
    # issue #32, item 9: /dev/zero (or a mistyped path to a disk image) would be read without limit
    domain = tmp_path / "d.pddl"
    domain.write_text("(define (domain d) (:predicates (p)) (:action a :parameters () :precondition () :effect (p)))")
    r = ada("plan", str(domain), "/dev/zero")
    no_traceback(r)
    assert r.exit_code != 0 and "larger than ada reads" in r.output, r.output
    monkeypatch.setenv("ADA_MAX_FILE_MB", "0.00001")  # about 10 bytes
    r = ada("plan", str(domain), str(domain))
    assert r.exit_code != 0 and "larger than ada reads" in r.output and "d.pddl" in r.output, r.output


BAD_DOMAIN = """(define (domain d) (:requirements :strips :typing) (:types box)
 (:constants lid - box)
 (:predicates (p ?x - box) (q))
 (:action a :parameters (?x - box ?y - crate) :precondition (and (p ?x) (p ?z))
   :effect (and (flying ?x) (q ?x ?x) (p lid2))))"""


@pytest.mark.parametrize("planner", ["lifted", "fd", "up", "auto"])
def test_a_domain_that_does_not_fit_itself_is_refused_by_every_planner(tmp_path, planner):
    # issue #32, item 7: an undeclared predicate in an effect was "plan valid" (lifted), exit code 31 (fd),
    # a traceback (up)
    d, p = tmp_path / "d.pddl", tmp_path / "p.pddl"
    d.write_text(BAD_DOMAIN)
    p.write_text("(define (problem pp) (:domain d) (:objects b1 - box) (:init (p b1)) (:goal (q)))")
    r = ada("plan", str(d), str(p), "--planner", planner)
    no_traceback(r)
    assert r.exit_code == 2 and "the domain does not fit its own declarations" in r.output, r.output
    for what in ("undeclared type 'crate'", "variable ?z is not bound", "undeclared predicate 'flying'",
                 "q takes 0 argument(s), got 2", "undeclared object 'lid2'"):
        assert what in r.output, (what, r.output)


@pytest.mark.parametrize("damage", ["library-deleted", "library-cut", "summary-deleted", "audit-wrong-shape",
                                    "iteration-library-cut"])
def test_resume_of_a_finished_run_notices_damaged_files(tmp_path, damage):
    # issue #32, item 8: a finished run with a damaged top-level file was "resumed" with rc 0
    run = tmp_path / "run"
    r = ada("learn", "mining", "--llm", "simulated", "--limit", "3", "--iterations", "1", "--out", str(run))
    assert r.exit_code == 0, r.output
    target = {"library-deleted": run / "library.pddl", "library-cut": run / "library.pddl",
              "summary-deleted": run / "summary.json", "audit-wrong-shape": run / "iterations" / "0" / "audit.json",
              "iteration-library-cut": run / "iterations" / "0" / "library.pddl"}[damage]
    if damage.endswith("deleted"):
        target.unlink()
    elif damage == "audit-wrong-shape":
        target.write_text('{"library": 3}')
    else:
        text = target.read_text()
        target.write_text(text[: len(text) // 2])
    r = ada("learn", "--resume", str(run))
    no_traceback(r)
    assert r.exit_code == 2 and target.name in r.output and "nothing was overwritten" in r.output, r.output


def test_unwritable_out_and_record_paths_are_one_line_each(tmp_path):
    # issue #32, item 10: --out under /proc or /sys, --record where nothing can be written
    for out in ("/proc/ada-run", "/sys/ada-run"):
        r = ada("learn", "mining", "--llm", "simulated", "--limit", "1", "--iterations", "1", "--out", out)
        no_traceback(r)
        assert r.exit_code == 2 and "cannot create the run directory" in r.output, r.output
    r = ada("learn", "mining", "--llm", "simulated", "--limit", "1", "--iterations", "1",
            "--out", str(tmp_path / "r"), "--record", "/proc/ada-tape.json")
    no_traceback(r)
    assert r.exit_code == 2 and "cannot record to /proc/ada-tape.json" in r.output, r.output
    assert not (tmp_path / "r").exists()  # refused before the run started


def test_two_runs_started_into_one_folder_at_once_do_not_share_it(tmp_path, monkeypatch):
    # the check-then-create gap: the first start writes its config.json after the second start
    # checked the folder; the second then meets it, created exclusively
    from pathlib import Path

    from ada.errors import ConfigError
    from ada.runs.directory import RunDirectory

    real_mkdir = Path.mkdir

    def racing_mkdir(self, *a, **k):
        real_mkdir(self, *a, **k)
        if self == tmp_path / "r":
            (self / "config.json").write_text('{"who": "first"}')

    monkeypatch.setattr(Path, "mkdir", racing_mkdir)
    with pytest.raises(ConfigError, match="another ada learn started a run here"):
        RunDirectory(tmp_path / "r").create({"who": "second"})
    assert (tmp_path / "r" / "config.json").read_text() == '{"who": "first"}'


def test_atomic_writes_use_a_temporary_name_of_their_own(tmp_path, monkeypatch):
    import os

    from ada.io.files import atomic_write_bytes

    seen = []
    real = os.replace
    monkeypatch.setattr(os, "replace", lambda a, b: (seen.append(str(a)), real(a, b)))
    atomic_write_bytes(tmp_path / "f.json", b"1")
    atomic_write_bytes(tmp_path / "f.json", b"2")
    assert len(set(seen)) == 2 and (tmp_path / "f.json").read_bytes() == b"2"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.json"]  # no temporary file left


def test_damaged_run_files_are_one_line_for_audit_and_resume(tmp_path):
    import json

    run = tmp_path / "run"
    assert ada("learn", "mining", "--llm", "simulated", "--limit", "2", "--iterations", "1",
               "--out", str(run)).exit_code == 0
    (run / "iterations" / "0" / "state.json").write_text('{"iteration": "two"')
    r = ada("audit", str(run))
    no_traceback(r)
    assert r.exit_code != 0 and "state.json" in r.output and "not valid JSON" in r.output, r.output
    run2 = tmp_path / "run2"
    assert ada("learn", "mining", "--llm", "simulated", "--limit", "2", "--iterations", "1",
               "--out", str(run2)).exit_code == 0
    cfg = json.loads((run2 / "config.json").read_text())
    cfg["setup"]["limit"] = "ten"
    (run2 / "config.json").write_text(json.dumps(cfg))
    r = ada("learn", "--resume", str(run2))
    no_traceback(r)
    assert r.exit_code == 2 and "setup.limit" in r.output, r.output


def test_export_writes_only_into_a_new_folder_or_over_an_earlier_export(tmp_path):
    # issue #32, item 2 (ada export --out likewise)
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "domain.pddl").write_text("my own domain")
    (mine / "notes.txt").write_text("my notes")
    r = ada("export", "mining", "--out", str(mine), "--limit", "2")
    no_traceback(r)
    assert r.exit_code == 2 and "not an earlier ada export" in r.output, r.output
    assert (mine / "domain.pddl").read_text() == "my own domain"
    out = tmp_path / "exported"
    assert ada("export", "mining", "--out", str(out), "--limit", "3").exit_code == 0
    assert ada("export", "mining", "--out", str(out), "--limit", "2").exit_code == 0  # over the earlier export
    assert len(list((out / "problems").iterdir())) == 2


def test_the_entry_point_turns_ctrl_c_into_exit_130_without_a_traceback(monkeypatch, capsys):
    # issue #32, item 10: Ctrl-C in the first second (while the command line is still importing)
    import sys
    import types

    import ada.__main__ as entry

    def interrupted():
        raise KeyboardInterrupt

    monkeypatch.setitem(sys.modules, "ada.cli", types.SimpleNamespace(main=interrupted))
    with pytest.raises(SystemExit) as e:
        entry.main()
    assert e.value.code == 130 and capsys.readouterr().err.strip() == "interrupted"


def test_user_text_is_printed_verbatim_not_as_markup_or_emoji(tmp_path):
    # issue #33 item 8 and #31: "pddl:satellite:" became an emoji; "[batch of N requests: ...]" a style tag
    from ada.cli.learn import LearnRequest, run_learn
    from ada.errors import ConfigError

    import ada.cli.learn as cl

    r = ada("learn", "pddl:satellite:", "--llm", "simulated", "--out", str(tmp_path / "r"))
    assert "pddl:satellite:" in r.output and "\N{SATELLITE ANTENNA}" not in r.output and "🛰" not in r.output, r.output
    line = cl._error_line(ConfigError("the step failed [batch of 8 requests: 3 timed out]"))
    assert line.plain == "error: the step failed [batch of 8 requests: 3 timed out]"
    del LearnRequest, run_learn


def test_problem_files_are_taken_in_natural_order():
    from pathlib import Path

    from ada.envs.pddl.learning import natural_key

    names = ["s10-0.pddl", "s2-0.pddl", "s2-10.pddl", "s2-2.pddl", "p01.pddl"]
    assert [str(p) for p in sorted(map(Path, names), key=natural_key)] == \
        ["p01.pddl", "s2-0.pddl", "s2-2.pddl", "s2-10.pddl", "s10-0.pddl"]
