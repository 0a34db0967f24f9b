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
