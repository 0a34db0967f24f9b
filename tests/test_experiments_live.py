"""Table 1 with your own model: ``experiments/table1-live.toml``, ``ada experiment run FILE --llm SPEC``
and ``--dry-run`` (the cells, requests, tokens, dollars and wall time before the first request).

The estimates read a small recorded experiment made here (``--estimate-from``), never the local
``runs/`` folder; the shipped figures file is checked only where it exists."""

from __future__ import annotations

import socket
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from ada.errors import ConfigError
from ada.experiments.cells import CellSpec, expand_cells
from ada.experiments.cli import experiment_app
from ada.experiments.config import ExperimentConfigError, load_config
from ada.experiments.dry_run import plan_dry_run, pricing_for
from ada.experiments.estimate import DEFAULT_RECORDED, estimate_cell, export_recorded, load_recorded
from ada.experiments.override import check_llm_spec, out_for, with_llm
from ada.experiments.results import CellResult, IterationPoint
from ada.experiments.store import ExperimentDir, dump_json
from ada.io.paths import PROJECT_ROOT

LIVE = PROJECT_ROOT / "experiments" / "table1-live.toml"
OFFLINE = PROJECT_ROOT / "experiments" / "table1-offline.toml"
MINI = "openai:gpt-4o-mini"


def _app() -> typer.Typer:
    app = typer.Typer()
    app.add_typer(experiment_app, name="experiment")
    return app


def _result(system, bench, llm, seed, points, *, dataset=None, iterations=2, variant="standard", kind=None):
    dataset = dataset or {"crafting": "crafting-exists"}.get(bench, bench)
    cell = CellSpec(system, bench, dataset, seed, llm, iterations, variant=variant)
    curve = tuple(IterationPoint(i, 10 * (i + 1), 0, llm_calls=n, prompt_tokens=p, completion_tokens=c)
                  for i, (n, p, c) in enumerate(points))
    key = f"{abs(hash(cell.id)):064d}"[-64:]
    return CellResult(cell.id, key, cell.to_dict(), "ok", system, bench, dataset, seed, kind or llm.split(":")[0],
                      llm, llm == "simulated", 100, 100, curve=curve, tokens_estimated=True), cell


def _recorded(tmp_path: Path) -> Path:
    """A recorded experiment: Ada Mining (published, stopped after 1 iteration), Ada Crafting
    (published, 3 iterations), Subgoals Mining (simulated seeds 0 and 1), Ada ALFRED (published and
    simulated), Ada Compositional's union (no calls)."""
    rows = [
        _result("ada", "mining", "published", 0, [(100, 200_000, 10_000)]),
        _result("ada", "crafting", "published", 0, [(50, 100_000, 5_000), (20, 40_000, 2_000), (5, 9_000, 500)],
                iterations=3),
        _result("subgoals", "mining", "simulated", 0, [(40, 80_000, 4_000), (2, 4_000, 200)]),
        _result("subgoals", "mining", "simulated", 1, [(999, 999_999, 99_999)]),
        _result("ada", "alfred", "published", 0, [(300, 1_000_000, 1_000), (10, 30_000, 100)]),
        _result("ada", "alfred", "simulated", 0, [(200, 900_000, 50_000), (20, 90_000, 5_000)]),
    ]
    union, ucell = _result("ada", "compositional", "published", 0, [(0, 0, 0)], kind="union")
    union = CellResult.from_dict({**union.to_dict(), "llm_kind": "union", "curve": []})
    d = ExperimentDir(tmp_path / "recorded")
    results = [r for r, _ in rows] + [union]
    cells = [c for _, c in rows] + [ucell]
    d.path.mkdir(parents=True)
    d.write_manifest({"name": "fixture"}, cells, {c.id: r.key for c, r in zip(cells, results)}, "test")
    for r, s in zip(results, (60, 120, 30, 30, 400, 300, 90)):
        d.write_result(r)
        d.log_execution({"cell_id": r.cell_id, "key": r.key, "status": "ok", "seconds": s})
    return d.path


def _tree(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.fixture
def no_network(monkeypatch):
    """Any connection or any backend built fails the test."""
    def refuse(*a, **k):
        raise AssertionError("the dry run opened a connection or built an LLM backend")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)
    import ada.llm.spec as spec

    for kind in list(spec._BACKENDS):
        monkeypatch.setitem(spec._BACKENDS, kind, refuse)
    monkeypatch.setattr("ada.llm.spec.make_llm", refuse)
    monkeypatch.setattr("ada.experiments.runner.run_experiment", refuse)
    monkeypatch.setenv("OPENAI_API_KEY", "")


# ----------------------------------------------------------------------------- the shipped file


def test_the_live_file_needs_llm_and_gives_every_cell_that_llm():
    cfg = load_config(LIVE)
    assert cfg.llm_from_command_line and cfg.seeds == (0,) and cfg.iterations == 2
    with pytest.raises(ExperimentConfigError, match="pass --llm SPEC"):
        expand_cells(cfg)
    cells = expand_cells(with_llm(cfg, MINI))
    assert {c.llm for c in cells} == {MINI} and {c.seed for c in cells} == {0}
    assert {c.iterations for c in cells} == {2}
    assert {c.llm_kind for c in cells} == {"live"}  # no published, no simulated cell
    standard = {(c.system, c.benchmark) for c in cells if c.variant == "standard"}
    assert standard == {(s, b) for s in ("ada", "lowlevel", "subgoals", "codepolicy")
                        for b in ("mining", "crafting", "compositional", "alfred")}
    assert {(c.benchmark, c.variant) for c in cells if c.variant != "standard"} == {
        ("compositional", "learn"), ("alfred", "true-goals")}
    header = LIVE.read_text().split("[experiment]")[0]
    assert "--llm SPEC" in header and "--dry-run" in header and "cost" in header.lower()


# ----------------------------------------------------------------------------- --llm


@pytest.mark.parametrize("spec, words", [
    ("gpt-4o-mini", "unknown LLM backend 'gpt-4o-mini'"),
    ("openai:gpt-4o-mini?concurency=4", "unknown option 'concurency'"),
    ("openai:m@ftp://host", "must start with http"),
    ("", "must not be empty"),
    ("command-line", "placeholder"),
    ("openai:m?api_key=sk-1", "credential"),
])
def test_a_bad_llm_spec_is_one_clear_error(spec, words, tmp_path):
    with pytest.raises(ExperimentConfigError, match="--llm") as e:
        check_llm_spec(spec)
    assert words in str(e.value) and isinstance(e.value, ConfigError)
    r = CliRunner().invoke(_app(), ["experiment", "run", str(LIVE), "--llm", spec, "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and words in r.output and "Traceback" not in r.output
    assert r.output.count("error:") == 1 and not (tmp_path / "o").exists()


def test_llm_is_refused_for_a_file_whose_cells_keep_their_own_source(tmp_path):
    with pytest.raises(ExperimentConfigError, match=r"cell\[0\] \(ada × mining\): llm = 'published'"):
        with_llm(load_config(OFFLINE), MINI)
    r = CliRunner().invoke(_app(), ["experiment", "run", str(OFFLINE), "--llm", MINI, "--dry-run"])
    assert r.exit_code == 2 and "run this one without --llm" in r.output


def test_a_file_without_cell_llms_takes_the_override(tmp_path):
    f = tmp_path / "x.toml"
    f.write_text('[experiment]\nname = "x"\nsystems = ["ada"]\nbenchmarks = ["mining", "crafting"]\n'
                 'llm = ["simulated", "published"]\n[[cell]]\nbenchmark = "crafting"\niterations = 3\n')
    cells = expand_cells(with_llm(load_config(f), "simulated:4"))
    assert [(c.benchmark, c.llm, c.iterations) for c in cells] == [("mining", "simulated:4", 2),
                                                                  ("crafting", "simulated:4", 3)]
    assert out_for(load_config(f), "simulated:4").name.startswith("x-simulated")


def test_a_command_line_file_may_not_name_a_cell_llm(tmp_path):
    f = tmp_path / "x.toml"
    f.write_text('[experiment]\nname = "x"\nsystems = ["ada"]\nbenchmarks = ["mining"]\nllm = "command-line"\n'
                 '[[cell]]\nllm = "published"\n')
    with pytest.raises(ExperimentConfigError, match=r"experiment.cell\[0\].llm|cell\[0\].llm"):
        load_config(f)


# ----------------------------------------------------------------------------- --dry-run


def test_dry_run_prints_cells_requests_tokens_and_dollars_without_network_or_files(tmp_path, no_network):
    rec = _recorded(tmp_path)
    before = _tree(tmp_path)
    out = tmp_path / "out"
    r = CliRunner().invoke(_app(), ["experiment", "run", str(LIVE), "--llm", MINI, "--dry-run",
                                    "--estimate-from", str(rec), "--out", str(out), "--assume-latency", "2",
                                    "--llm-concurrency", "4"])
    assert r.exit_code == 0, r.output
    text = r.output
    assert "18 cells asking openai:gpt-4o-mini" in text and "DRY RUN" in text
    lines = text.splitlines()

    def row(label):
        return next(line.split() for line in lines if line.startswith(label + " "))

    # Ada Mining: the published cell, which stopped after its first iteration
    assert row("ada-mining-s0")[1:4] == ["100", "~200,000", "~10,000"]
    assert f"${200_000 * 0.15e-6 + 10_000 * 0.6e-6:.2f}" == row("ada-mining-s0")[4]
    # Ada Crafting: the first 2 of the recorded 3 iterations
    assert row("ada-crafting-s0")[1:4] == ["70", "~140,000", "~7,000"]
    # Subgoals Mining: seed 0 (the cell's seed), not seed 1
    assert row("subgoals-mining-s0")[1:4] == ["42", "~84,000", "~4,200"]
    # ALFRED: the simulated cell (the published run answers only a part of the tasks)
    assert row("ada-alfred-s0")[1:4] == ["220", "~990,000", "~55,000"]
    assert "from fixture's simulated test double cell ada-alfred-simulated-s0" in text
    assert "from fixture's published GPT-3.5 cell ada-crafting-published-s0 (iterations 1-2 of its 3)" in text
    # no LLM calls for the union and true-goals cells; no record: unknown, never a guess
    assert row("ada-compositional-s0")[1:5] == ["0", "0", "0", "$0.00"]
    assert row("ada-alfred-s0-true-goals")[1] == "0"
    assert row("codepolicy-alfred-s0")[1:5] == ["unknown"] * 4
    assert "unknown: no recorded run of codepolicy on alfred" in text
    # the total: the known cells only, priced at gpt-4o-mini's list price
    p, c = 200_000 + 140_000 + 84_000 + 990_000, 10_000 + 7_000 + 4_200 + 55_000
    tot = row("total")
    assert "(6 of 18 cells)" in " ".join(tot) and tot[-4:] == ["432", f"~{p:,}", f"~{c:,}", f"${p * 0.15e-6 + c * 0.6e-6:.2f}"]
    assert "12 cell(s) unknown, not in the total" in text
    assert "$0.15 / $0.6 per 1M" in text and "DEFAULT_PRICES" in text
    assert "assuming 2 s per request (--assume-latency) at 4 requests in flight (--llm-concurrency)" in text
    # nothing written: not the run directory, not the recorded one
    assert not out.exists() and _tree(tmp_path) == before


def test_dry_run_without_out_writes_no_default_directory(tmp_path, no_network):
    default = out_for(load_config(LIVE), MINI)
    if default.exists():
        pytest.skip(f"{default} exists already (a live run was made here)")
    r = CliRunner().invoke(_app(), ["experiment", "run", str(LIVE), "--llm", MINI, "--dry-run",
                                    "--estimate-from", str(_recorded(tmp_path))])
    assert r.exit_code == 0, r.output
    assert default.name in r.output
    assert not default.exists()


def test_an_unknown_model_says_its_price_is_unknown(tmp_path, no_network):
    r = CliRunner().invoke(_app(), ["experiment", "run", str(LIVE), "--llm", "openai:my-model@http://127.0.0.1:9/v1",
                                    "--dry-run", "--estimate-from", str(_recorded(tmp_path))])
    assert r.exit_code == 0, r.output
    assert "price unknown for model 'my-model'" in r.output and "pass --prices FILE" in r.output
    total = next(line for line in r.output.splitlines() if line.startswith("total"))
    assert total.split()[-1] == "unknown"
    prices = tmp_path / "prices.toml"
    prices.write_text('["my-model"]\ninput_per_1m = 1.0\noutput_per_1m = 2.0\n')
    r = CliRunner().invoke(_app(), ["experiment", "run", str(LIVE), "--llm", "openai:my-model@http://127.0.0.1:9/v1",
                                    "--dry-run", "--estimate-from", str(_recorded(tmp_path / "b")), "--prices", str(prices)])
    assert r.exit_code == 0, r.output
    assert "my-model: $1 / $2 per 1M" in r.output and "price unknown" not in r.output


def test_unbilled_backends_cost_nothing_and_take_no_latency():
    assert pricing_for("simulated").dollars(10**6, 10**6) == 0.0
    assert pricing_for("published:mining").billed is False
    assert pricing_for(MINI).price is not None


def test_estimate_from_a_missing_directory_is_an_error(tmp_path):
    r = CliRunner().invoke(_app(), ["experiment", "run", str(LIVE), "--llm", MINI, "--dry-run",
                                    "--estimate-from", str(tmp_path / "nothing")])
    assert r.exit_code == 2 and "no experiment directory or figures file" in r.output


def test_exported_figures_stand_in_for_the_directory(tmp_path):
    run = load_recorded(_recorded(tmp_path))
    f = tmp_path / "figures.json"
    dump_json(f, export_recorded(run, code_version="test"))
    again = load_recorded(f)
    assert again is not None and again.name == "fixture" and "exported from" in again.describe()
    cells = expand_cells(with_llm(load_config(LIVE), MINI))
    for c in cells:
        a, b = estimate_cell(c, [run]), estimate_cell(c, [again])
        assert (a.figures is None) == (b.figures is None)
        if a.figures is not None:
            assert (a.figures.requests, a.figures.prompt_tokens, a.figures.completion_tokens,
                    a.figures.compute_seconds) == (b.figures.requests, b.figures.prompt_tokens,
                                                   b.figures.completion_tokens, b.figures.compute_seconds)


def test_an_earlier_run_of_the_same_model_comes_first(tmp_path):
    rec = _recorded(tmp_path)
    d = ExperimentDir(rec)
    mine, cell = _result("ada", "mining", MINI, 0, [(7, 700, 70), (3, 300, 30)], kind="live")
    d.write_result(mine)
    d.write_manifest({"name": "fixture"}, [cell], {cell.id: mine.key}, "test")  # the manifest's cells only
    [c] = [c for c in expand_cells(with_llm(load_config(LIVE), MINI)) if c.id == cell.id]
    e = estimate_cell(c, [load_recorded(rec)])
    assert (e.figures.requests, e.figures.prompt_tokens) == (10, 1000)


def test_plan_over_the_shipped_figures_knows_every_cell():
    sources = [r for r in (load_recorded(p) for p in DEFAULT_RECORDED) if r is not None]
    if not sources:
        pytest.skip("neither runs/experiments/table1-offline nor experiments/table1-offline.figures.json is here")
    cfg = with_llm(load_config(LIVE), MINI)
    plan = plan_dry_run(cfg.name, MINI, expand_cells(cfg), Path("unused"), sources[:1])
    assert all(e.figures is not None for e in plan.estimates), [e.why_unknown for e in plan.estimates if e.figures is None]
    assert "unknown" not in plan.render().split("total")[1].splitlines()[0]


def test_llm_concurrency_reaches_every_cell_s_llm_and_no_key(tmp_path, monkeypatch):
    from ada.experiments.cells import cell_keys
    from ada.experiments.runner import run_experiment

    seen = {}

    def learn(*a, llm_options=None, **k):
        seen["ada"] = llm_options.concurrency
        raise RuntimeError("spy: stop before any work")

    def baseline_llm(spec, tasks, **k):
        seen["subgoals"] = k.get("concurrency")
        raise RuntimeError("spy: stop before any work")

    monkeypatch.setattr("ada.runs.learning.learn_benchmark", learn)
    monkeypatch.setattr("ada.baselines.make_baseline_llm", baseline_llm)
    f = tmp_path / "tiny.toml"
    f.write_text('[experiment]\nname = "tiny"\nsystems = ["ada", "subgoals"]\nbenchmarks = ["mining"]\n'
                 'iterations = 1\nlimit = 2\nsource = "generated"\nllm = "command-line"\n')
    cfg = with_llm(load_config(f), MINI)
    out = run_experiment(cfg, tmp_path / "a", engine="sequential", llm_concurrency=3)
    assert seen == {"ada": 3, "subgoals": 3}
    assert all("spy" in why for why in out.errors.values()) and len(out.errors) == 2
    assert cell_keys(out.cells, "c") == cell_keys(expand_cells(cfg), "c")  # the concurrency is in no key


def test_dry_run_of_a_file_with_its_own_sources_prices_each_cell_by_its_source(tmp_path, no_network):
    r = CliRunner().invoke(_app(), ["experiment", "run", str(OFFLINE), "--dry-run", "--estimate-from",
                                    str(_recorded(tmp_path)), "--out", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    assert "asking published, simulated" in r.output and "published: not billed" in r.output
    assert "ada-alfred-s0 [published]" in r.output and "ada-alfred-s0 [simulated]" in r.output
    # the recorded published ALFRED cell is the same cell here: its own figures, not the simulated one's
    row = next(line.split() for line in r.output.splitlines() if line.startswith("ada-alfred-s0 [published]"))
    assert row[2:4] == ["310", "~1,030,000"]
    assert not (tmp_path / "o").exists()
