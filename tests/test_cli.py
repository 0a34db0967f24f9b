from typer.testing import CliRunner

from ada import __version__
from ada.cli import app

runner = CliRunner()


def test_version():
    r = runner.invoke(app, ["--version"])
    assert r.exit_code == 0 and __version__ in r.stdout


def test_plan_example_prints_validated_plan():
    r = runner.invoke(app, ["plan", "--example"])
    assert r.exit_code == 0, r.stdout
    assert "(assemble" in r.stdout and "plan valid" in r.stdout


def test_plan_missing_file_is_a_clear_error(tmp_path):
    r = runner.invoke(app, ["plan", str(tmp_path / "nope.pddl"), str(tmp_path / "p.pddl")])
    assert r.exit_code != 0
    assert "not found" in r.output


def test_plan_malformed_pddl_reports_position(tmp_path):
    d = tmp_path / "d.pddl"
    d.write_text("(define (domain x)\n  (:predicates (p))\n  (:action a :parameters (?x) :effect (and (p)")
    p = tmp_path / "p.pddl"
    p.write_text("(define (problem y) (:domain x) (:init) (:goal (p)))")
    r = runner.invoke(app, ["plan", str(d), str(p)])
    assert r.exit_code == 2
    assert "1:1" in r.output and "unbalanced" in r.output


def test_plan_reference_dataset_record(shared_data):
    ref = shared_data / "ada-reference/data"
    r = runner.invoke(app, ["plan", str(ref / "domains/crafting_world_teleport/domain.pddl"),
                            str(ref / "dataset/crafting_world_v20230204_mining_only/dataset.json") + "#train_0"])
    assert r.exit_code == 0, r.output
    assert "plan valid" in r.stdout and "(mine-wood" in r.stdout


def test_learn_with_the_default_cassette_and_other_options_explains_the_miss(tmp_path):
    # the project cassette holds the default run's prompts; --limit changes the goal examples,
    # so strict replay misses: a clear error, a hint towards --llm simulated, exit code 2
    r = runner.invoke(app, ["learn", "--limit", "5", "--out", str(tmp_path / "run")])
    assert r.exit_code == 2
    text = " ".join(r.output.split())
    assert "strict replay" in text
    assert "--llm simulated" in text


def test_plan_default_picks_the_planner_that_fits(shared_data):
    # no --planner: `auto` estimates the grounding; a reference Crafting task (~2.6 M reachable ground
    # actions) goes to the lifted planner, answered within its work budget, and the answer says so
    ref = shared_data / "ada-reference/data"
    r = runner.invoke(app, ["plan", str(ref / "domains/crafting_world_teleport/domain.pddl"),
                            str(ref / "dataset/crafting_world_v20230829_crafting_only/dataset.json") + "#train_0"])
    assert r.exit_code == 0, r.output
    assert ";; planner: auto>lifted-gbfs" in r.output and "auto chose" in r.output and "plan valid" in r.output


def test_learn_says_why_each_unsolved_task_was_not_solved(tmp_path):
    # a work budget too small for any plan: every task is left unsolved, and the last lines say why,
    # per task, with what may help
    r = runner.invoke(app, ["learn", "pddl:blocksworld", "--llm", "simulated:0", "--limit", "3", "--iterations", "1",
                            "--max-evaluations", "1", "--out", str(tmp_path / "run")])
    assert r.exit_code == 0, r.output
    text = r.output
    assert "unsolved: 3 training task(s)" in text
    assert "plan-not-found (budget-exhausted)" in text and "a larger --max-evaluations" in text
    ok = runner.invoke(app, ["learn", "pddl:blocksworld", "--llm", "simulated:0", "--limit", "3", "--iterations", "1",
                             "--out", str(tmp_path / "ok")])
    assert ok.exit_code == 0 and "unsolved:" not in ok.output, ok.output


def test_a_run_started_before_completions_were_bounded_resumes_unbounded(tmp_path):
    # its answers were asked without max_tokens/stop; a resume must ask (and find in its cache) the same requests
    from pathlib import Path

    from ada.cli.learn import new_run_setup, resumed_setup

    assert new_run_setup({})["max_tokens"] is None  # a new run: the defaults (stored as given)
    old = {k: v for k, v in new_run_setup({}).items() if k != "max_tokens"}
    assert resumed_setup(old, {}, Path("r"))["max_tokens"] == "none"
    assert resumed_setup(new_run_setup({"max_tokens": "goal=9"}), {}, Path("r"))["max_tokens"] == "goal=9"
    r = runner.invoke(app, ["learn", "--max-tokens", "goal=0", "--out", str(tmp_path / "x")])
    assert r.exit_code == 2 and "--max-tokens" in r.output and not (tmp_path / "x").exists()


def test_a_slow_llm_batch_is_never_silent_and_a_fast_one_prints_nothing():
    import io
    import time as _time

    from rich.console import Console

    from ada.cli.learn import Progress

    buf = io.StringIO()
    progress = Progress(Console(file=buf, soft_wrap=True, markup=False, emoji=False, highlight=False), terminal=False)
    progress.HEARTBEAT = 0.2  # seconds between lines while a batch waits (10 s by default)
    with progress:
        progress.event("LLM answers", iteration=0, done=0, total=3, tokens=0)  # a fast batch
        progress.event("LLM answers", iteration=0, done=3, total=3, tokens=30)
        assert buf.getvalue() == ""
        progress.event("LLM answers", iteration=1, done=0, total=4, tokens=0)  # a slow one
        _time.sleep(0.3)
        progress.event("LLM answers", iteration=1, done=1, total=4, tokens=12)
        _time.sleep(0.5)
        progress.event("LLM answers", iteration=1, done=4, total=4, tokens=50)
    lines = buf.getvalue().splitlines()
    assert len(lines) >= 3 and all(ln.startswith("iteration 1: LLM ") for ln in lines), lines
    assert lines[0].endswith("(waiting)") and "/4 answers" in lines[0]
    assert lines[-1].startswith("iteration 1: LLM 4/4 answers, 50 completion tokens")
