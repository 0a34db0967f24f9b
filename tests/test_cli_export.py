"""`ada export`: a benchmark's ground-truth domain and its problems as PDDL files that `ada plan`
(and strict standard-PDDL readers) take back."""

import json

from typer.testing import CliRunner

from ada.cli import app, export_file_names
from ada.envs.registry import environment_for, load_tasks
from ada.pddl import parse_domain, parse_problem

runner = CliRunner()


def test_export_generated_tasks_round_trip_and_plan(tmp_path):
    out = tmp_path / "mining"
    r = runner.invoke(app, ["export", "mining", "--source", "generated", "--seed", "3", "--limit", "2",
                            "--out", str(out)])
    assert r.exit_code == 0, r.output
    index = json.loads((out / "tasks.json").read_text())
    tasks = load_tasks("mining", source="generated", seed=3, splits=None)[:2]
    assert [e["id"] for e in index] == [t.id for t in tasks]
    env = environment_for("mining")
    domain = parse_domain((out / "domain.pddl").read_text())
    assert [o.name for o in domain.library] == [o.name for o in env.ground_truth_library]
    for entry, task in zip(index, tasks):
        assert entry["instruction"] == task.language and entry["split"] == task.split
        problem = parse_problem((out / entry["file"]).read_text())
        # the same problem, naming the exported domain
        assert problem.domain_name == domain.name
        assert (problem.objects, problem.init, problem.goal) == (task.problem.objects, task.problem.init,
                                                                  task.problem.goal)
    r = runner.invoke(app, ["plan", str(out / "domain.pddl"), str(out / index[0]["file"])])
    assert r.exit_code == 0, r.output
    assert "plan valid" in r.output and "warning" not in r.output


def test_exported_files_are_standard_pddl(tmp_path):
    from ada.pddl.strict import check_all

    out = tmp_path / "x"
    assert runner.invoke(app, ["export", "crafting", "--source", "generated", "--limit", "1", "--out", str(out)]).exit_code == 0
    entry = json.loads((out / "tasks.json").read_text())[0]
    report = check_all((out / "domain.pddl").read_text(), (out / entry["file"]).read_text())
    assert report.ok, report.lines()


def test_export_unknown_task_is_a_clear_error_and_writes_nothing(tmp_path):
    out = tmp_path / "none"
    r = runner.invoke(app, ["export", "mining", "--source", "generated", "--task", "nope", "--out", str(out)])
    assert r.exit_code == 2 and "unknown task id(s) for mining (generated): nope" in r.output
    assert not out.exists()


def test_export_unknown_benchmark_is_a_clear_error(tmp_path):
    r = runner.invoke(app, ["export", "no-such-benchmark", "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "error:" in r.output


def test_file_names_are_safe_and_distinct():
    [a] = export_file_names(["train/pick_and_place_simple-Pencil-None-Dresser-330/trial_T2019"])
    assert "/" not in a and a.endswith(".pddl")
    assert export_file_names(["train_0"]) == ["train_0.pddl"]
    # ids that map to one name get distinct files: no problem overwrites another
    assert export_file_names(["a/b", "a_b", "a b", "c"]) == ["a_b.pddl", "a_b-2.pddl", "a_b-3.pddl", "c.pddl"]


def test_alfred_task_exported_and_planned_by_the_planner_that_fits(shared_data, tmp_path):
    # ALFRED scenes ground to a few thousand actions: auto hands them to Fast Downward
    out = tmp_path / "alfred"
    r = runner.invoke(app, ["export", "alfred", "--limit", "1", "--out", str(out), "--data", str(shared_data)])
    assert r.exit_code == 0, r.output
    entry = json.loads((out / "tasks.json").read_text())[0]
    r = runner.invoke(app, ["plan", str(out / "domain.pddl"), str(out / entry["file"])])
    assert r.exit_code == 0, r.output
    assert "auto>fast-downward" in r.output and "plan valid" in r.output


def test_evaluate_seed_picks_the_generated_task_set(tmp_path, monkeypatch):
    """``ada evaluate --source generated --seed S`` evaluates seed S's task set (default: seed 0)."""
    import ada.runs.learning as learning
    from ada.envs.minecraft import ground_truth_library

    lib = tmp_path / "lib.pddl"
    lib.write_text("\n".join(o.to_pddl() for o in ground_truth_library()))
    loaded = []
    real = learning.load_tasks

    def load_tasks(*a, **k):
        tasks = real(*a, **k)
        loaded.append((k.get("seed"), [t.problem for t in tasks[:2]]))
        return tasks

    monkeypatch.setattr(learning, "load_tasks", load_tasks)
    for seed in ([], ["--seed", "7"]):
        r = runner.invoke(app, ["evaluate", "mining", "--library", str(lib), "--source", "generated", *seed,
                                "--limit", "2", "--json"])
        assert r.exit_code == 0, r.output
        assert json.loads(r.output)["solved"] == 2
    (s0, p0), (s7, p7) = loaded
    assert (s0, s7) == (0, 7) and p0 != p7
    assert p7 == [t.problem for t in real("mining", source="generated", seed=7, splits=None)[:2]]
