"""The distributed engine (Dask, an optional extra) on a local cluster gives the numbers of local
processes. Skipped when dask.distributed is not installed."""

from __future__ import annotations

import pytest

distributed = pytest.importorskip("distributed")

from ada.experiments import ExperimentDir, parse_config_text, run_experiment  # noqa: E402

SMALL = """
[experiment]
name = "small"
systems = ["ada", "lowlevel"]
benchmarks = ["mining", "crafting", "compositional"]
seeds = [0]
iterations = 1
llm = "simulated"
limit = 2
source = "generated"

[[cell]]
system = "lowlevel"
benchmark = "crafting"
skip = true
[[cell]]
system = "lowlevel"
benchmark = "compositional"
skip = true
"""


def test_dask_local_cluster_equals_local_processes(tmp_path):
    cfg = parse_config_text(SMALL)
    local = run_experiment(cfg, tmp_path / "local", engine="local", workers=2)
    dask = run_experiment(cfg, tmp_path / "dask", engine="dask", workers=2)
    assert not local.errors and not dask.errors
    assert sorted(dask.computed) == sorted(local.computed) and len(dask.computed) == 4
    assert {k: r.to_dict() for k, r in dask.results.items()} == {k: r.to_dict() for k, r in local.results.items()}
    # the cells ran in the cluster's worker processes, not here
    import os

    assert os.getpid() not in {e["pid"] for e in ExperimentDir(tmp_path / "dask").executions()}
    again = run_experiment(cfg, tmp_path / "dask", engine="dask", workers=2)
    assert again.computed == ()


def test_ray_is_refused_with_a_clear_error(tmp_path):
    from ada.errors import ConfigError

    with pytest.raises(ConfigError, match="ray"):
        run_experiment(parse_config_text(SMALL), tmp_path / "r", engine="ray")
