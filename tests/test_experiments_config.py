"""Experiment files: validation errors name the key; cells expand as configured; keys address content."""

from __future__ import annotations

import pytest

from ada.errors import ConfigError
from ada.experiments.cells import CellSpec, cell_key, cell_keys, expand_cells, llm_kind
from ada.experiments.config import ExperimentConfigError, load_config, parse_config, parse_config_text

BASE = """
[experiment]
name = "t"
systems = ["ada", "lowlevel", "subgoals", "codepolicy"]
benchmarks = ["mining", "crafting", "compositional"]
seeds = [0, 1, 2]
iterations = 2
llm = "simulated"
"""


def error_for(text: str) -> ExperimentConfigError:
    with pytest.raises(ExperimentConfigError) as e:
        expand_cells(parse_config_text(text))
    return e.value


@pytest.mark.parametrize("text, key, words", [
    ("[experiment]\nsystems=['ada']\nbenchmarks=['mining']", "experiment.name", "missing"),
    ("[experiment]\nname='a b'\nsystems=['ada']\nbenchmarks=['mining']", "experiment.name", "letters"),
    ("[experiment]\nname='x'\nsystems=['ada']\nbenchmarks=['mining']\nseed=[1]", "experiment.seed", "unknown key"),
    ("[experiment]\nname='x'\nsystems=['adda']\nbenchmarks=['mining']", "experiment.systems[0]", "unknown system"),
    ("[experiment]\nname='x'\nsystems=['ada']\nbenchmarks=['mining', 'minig']", "experiment.benchmarks[1]", "unknown benchmark"),
    ("[experiment]\nname='x'\nsystems=[]\nbenchmarks=['mining']", "experiment.systems", "non-empty"),
    ("[experiment]\nname='x'\nsystems=['ada','ada']\nbenchmarks=['mining']", "experiment.systems[1]", "twice"),
    ("[experiment]\nname='x'\nsystems=['ada']\nbenchmarks=['mining']\nseeds=[0,-1]", "experiment.seeds[1]", "non-negative"),
    ("[experiment]\nname='x'\nsystems=['ada']\nbenchmarks=['mining']\niterations=0", "experiment.iterations", "at least 1"),
    ("[experiment]\nname='x'\nsystems=['ada']\nbenchmarks=['mining']\niterations='2'", "experiment.iterations", "integer"),
    ("[experiment]\nname='x'\nsystems=['ada']\nbenchmarks=['mining']\nengine='spark'", "experiment.engine", "not one of"),
    ("[experiment]\nname='x'\nsystems=['ada']\nbenchmarks=['mining']\nllm=''", "experiment.llm", "empty"),
    ("[experiment]\nname='x'\nsystems=['ada']\nbenchmarks=['mining']\n[cell]\nsystem='ada'", "cell", "[[cell]]"),
    ("[experiment]\nname='x'\nsystems=['ada']\nbenchmarks=['mining']\n[[cell]]\nsystem='subgoals'", "cell[0].system",
     "not in experiment.systems"),
    ("[experiment]\nname='x'\nsystems=['ada']\nbenchmarks=['mining']\n[[cell]]\nbenchmark='mining'\nlimt=3", "cell[0].limt",
     "unknown key"),
    ("[experiment]\nname='x'\nsystems=['ada']\nbenchmarks=['mining']\n[[cell]]\nbenchmark='mining'\ndataset='crafting'",
     "cell[0].dataset", "cannot fill"),
    ("[experiment]\nname='x'\nsystems=['ada']\nbenchmarks=['mining']\n[[cell]]\nskip='yes'", "cell[0].skip", "true or false"),
    ("[experiment\nname='x'", "<toml>", "not valid TOML"),
    ("[[experiment]]\nname='x'", "experiment", "table"),
])
def test_validation_errors_name_the_key(text, key, words):
    err = error_for(text)
    assert err.key == key
    assert words in str(err)
    assert str(err).startswith(key) and isinstance(err, ConfigError)


def test_unsupported_published_cells_are_rejected_with_the_cell():
    err = error_for(BASE + '[[cell]]\nsystem = "subgoals"\nllm = "published"\n')
    assert "subgoals-mining-published-s0" in str(err) and "no published LLM outputs" in str(err)
    err = error_for(BASE.replace('"simulated"', '"published"').replace('["ada", "lowlevel", "subgoals", "codepolicy"]', '["lowlevel"]'))
    assert "lowlevel on compositional" in str(err)


def test_ada_compositional_needs_its_mining_and_crafting_cells():
    text = BASE.replace('["mining", "crafting", "compositional"]', '["mining", "compositional"]')
    err = error_for(text)
    assert "ada-crafting-simulated-s0" in str(err) and err.key == "experiment.benchmarks"
    # a compositional cell with another LLM than its sources is rejected the same way
    err = error_for(BASE + '[[cell]]\nsystem = "ada"\nbenchmark = "compositional"\nllm = "published"\nseeds=[0]\n')
    assert "ada-mining-published-s0" in str(err)


def test_load_config_missing_file(tmp_path):
    with pytest.raises(ExperimentConfigError, match="not found"):
        load_config(tmp_path / "nope.toml")


def test_expansion_counts_order_and_dependencies():
    cells = expand_cells(parse_config_text(BASE))
    assert len(cells) == 4 * 3 * 3
    assert len({c.id for c in cells}) == len(cells)
    pos = {c.id: i for i, c in enumerate(cells)}
    comp = [c for c in cells if c.system == "ada" and c.benchmark == "compositional"]
    assert len(comp) == 3
    for c in comp:
        assert c.depends == (f"ada-mining-simulated-s{c.seed}", f"ada-crafting-simulated-s{c.seed}")
        assert all(pos[d] < pos[c.id] for d in c.depends)
    assert not any(c.depends for c in cells if not c.is_derived)
    assert {c.dataset for c in cells if c.benchmark == "crafting"} == {"crafting-exists"}


def test_overrides_apply_in_order_and_skip():
    text = BASE + """
[[cell]]
system = "ada"
llm = "published"
seeds = [0]
[[cell]]
system = "ada"
benchmark = "crafting"
iterations = 3
[[cell]]
system = "codepolicy"
skip = true
[[cell]]
benchmark = "mining"
limit = 5
llm = ["simulated", "simulated?rates=none"]
system = "subgoals"
"""
    cells = expand_cells(parse_config_text(text))
    ada = [c for c in cells if c.system == "ada"]
    assert {(c.benchmark, c.llm, c.seed, c.iterations) for c in ada} == {
        ("mining", "published", 0, 2), ("crafting", "published", 0, 3), ("compositional", "published", 0, 2)}
    assert not [c for c in cells if c.system == "codepolicy"]
    sub_mining = [c for c in cells if c.system == "subgoals" and c.benchmark == "mining"]
    assert len(sub_mining) == 6 and {c.limit for c in sub_mining} == {5}
    assert {c.llm_spec for c in sub_mining if c.seed == 2} == {"simulated:2", "simulated:2?rates=none"}
    assert {c.limit for c in cells if c.system == "subgoals" and c.benchmark != "mining"} == {None}


def test_llm_spec_fills_the_replication_seed():
    c = CellSpec("ada", "mining", "mining", 7, "simulated", 1)
    assert c.llm_spec == "simulated:7"
    assert CellSpec("ada", "mining", "mining", 7, "simulated:3", 1).llm_spec == "simulated:3"
    assert CellSpec("ada", "mining", "mining", 7, "cassette", 1).llm_spec is None
    assert CellSpec("ada", "mining", "mining", 7, "published", 1).llm_spec == "published"
    assert [llm_kind(s) for s in ("published", "simulated:1", "cassette", "openai:gpt-4", "cassette:x.json")] == [
        "published", "simulated", "cassette", "live", "other"]
    assert CellSpec.from_dict(c.to_dict()) == c


def test_keys_change_with_settings_code_and_dependencies():
    c = CellSpec("lowlevel", "mining", "mining", 0, "simulated", 2)
    k = cell_key(c, (), "v1")
    assert k == cell_key(CellSpec("lowlevel", "mining", "mining", 0, "simulated", 2), (), "v1")
    assert k != cell_key(c, (), "v2")
    assert k != cell_key(CellSpec("lowlevel", "mining", "mining", 0, "simulated", 2, limit=3), (), "v1")
    assert k != cell_key(CellSpec("lowlevel", "mining", "mining", 1, "simulated", 2), (), "v1")
    cells = expand_cells(parse_config_text(BASE))
    k1, k2 = cell_keys(cells, "a"), cell_keys(cells, "b")
    assert len(set(k1.values())) == len(cells) and set(k1.values()).isdisjoint(k2.values())
    comp = next(c for c in cells if c.is_derived)
    assert k1[comp.id] == cell_key(comp, [k1[d] for d in comp.depends], "a")
    assert k1[comp.id] != cell_key(comp, [k2[d] for d in comp.depends], "a")


def test_config_round_trips_through_to_dict():
    cfg = parse_config_text(BASE + '[[cell]]\nsystem = "ada"\nbenchmark="crafting"\niterations = 3\ncheck_station=false\n')
    again = parse_config({"experiment": {k: v for k, v in cfg.to_dict().items() if k != "cell" and v is not None},
                          "cell": cfg.to_dict()["cell"]})
    assert again == cfg


def test_the_shipped_offline_config_is_valid():
    from ada.io.paths import PROJECT_ROOT

    cfg = load_config(PROJECT_ROOT / "experiments" / "table1-offline.toml")
    cells = expand_cells(cfg)
    published = {c.id for c in cells if c.llm_kind == "published"}
    assert published == {"ada-mining-published-s0", "ada-crafting-published-s0", "ada-compositional-published-s0",
                         "lowlevel-mining-published-s0", "lowlevel-crafting-published-s0",
                         "ada-alfred-published-s0", "lowlevel-alfred-published-s0", "ada-alfred-published-s0-true-goals"}
    assert all(c.llm_kind == "simulated" for c in cells if c.id not in published)
    alfred = {c.id for c in cells if c.benchmark == "alfred"}
    assert alfred == {"ada-alfred-published-s0", "ada-alfred-simulated-s0", "lowlevel-alfred-published-s0",
                      "lowlevel-alfred-simulated-s0", "subgoals-alfred-simulated-s0", "codepolicy-alfred-simulated-s0",
                      "ada-alfred-published-s0-true-goals"}
    by_id = {c.id: c for c in cells}
    # both Ada Compositional entries: the paper's union (true goals) and Ada proposing the goals with the
    # baselines' LLM source
    assert by_id["ada-compositional-published-s0"].is_union
    learn = by_id["ada-compositional-simulated-s0-learn"]
    assert not learn.is_derived and learn.llm_kind == "simulated" and learn.iterations == 2
    assert {c.llm_kind for c in cells if c.benchmark == "compositional" and c.system != "ada"} == {"simulated"}
    assert by_id["ada-alfred-published-s0-true-goals"].depends == ("ada-alfred-published-s0",)
    assert {c.seed for c in cells if c.llm_kind == "simulated" and c.benchmark != "alfred" and c.variant == "standard"} == {0, 1, 2}


def test_variant_tables_add_cells_and_need_their_source_cell():
    text = BASE.replace('benchmarks = ["mining", "crafting", "compositional"]', 'benchmarks = ["mining", "crafting", "compositional"]') + """
[[cell]]
system = "ada"
benchmark = "mining"
variant = "true-goals"
seeds = [1]
"""
    cells = expand_cells(parse_config_text(text))
    assert len(cells) == 4 * 3 * 3 + 1  # added, nothing replaced
    [tg] = [c for c in cells if c.variant == "true-goals"]
    assert tg.id == "ada-mining-simulated-s1-true-goals" and tg.depends == ("ada-mining-simulated-s1",)
    assert tg.is_derived and not tg.is_union
    assert CellSpec.from_dict(tg.to_dict()) == tg
    # its source cell must be in the experiment
    e = error_for(text.replace("seeds = [1]", "seeds = [7]"))
    assert "ada-mining-simulated-s7" in str(e)
    # variants are Ada's
    e = error_for(BASE + '[[cell]]\nsystem = "lowlevel"\nbenchmark = "mining"\nvariant = "learn"\n')
    assert e.key == "cell.variant"
