"""Experiments: declarative configurations (TOML), a cached, resumable runner over local processes
or a Dask cluster, and the Table 1 report. See docs/experiments.md.

    from ada.experiments import load_config, run_experiment, write_report
    outcome = run_experiment(load_config("experiments/table1-offline.toml"), "runs/experiments/table1")
    write_report(outcome.path, "docs/table1.md")
"""

from ada.experiments.cells import CellSpec, cell_key, cell_keys, expand_cells, llm_kind
from ada.experiments.config import (
    BENCHMARKS,
    SYSTEMS,
    CellOverride,
    ExperimentConfig,
    ExperimentConfigError,
    load_config,
    parse_config,
    parse_config_text,
)
from ada.experiments.engines import make_engine
from ada.experiments.execute import execute_cell, run_cell
from ada.experiments.results import CellResult, IterationPoint
from ada.experiments.runner import ExperimentOutcome, default_out, run_experiment
from ada.experiments.store import ExperimentDir
from ada.experiments.version import code_version

_LAZY = {"write_report": "ada.experiments.report", "build_report": "ada.experiments.report",
         "aggregate": "ada.experiments.report", "PAPER_TABLE1": "ada.experiments.paper"}


def __getattr__(name: str):  # the report pulls in matplotlib only when used
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'ada.experiments' has no attribute {name!r}")


__all__ = [
    "BENCHMARKS", "PAPER_TABLE1", "SYSTEMS", "CellOverride", "CellResult", "CellSpec", "ExperimentConfig",
    "ExperimentConfigError", "ExperimentDir", "ExperimentOutcome", "IterationPoint", "aggregate", "build_report",
    "cell_key", "cell_keys", "code_version", "default_out", "execute_cell", "expand_cells", "llm_kind",
    "load_config", "make_engine", "parse_config", "parse_config_text", "run_cell", "run_experiment", "write_report",
]
