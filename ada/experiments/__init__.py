"""Experiments: declarative configurations (TOML), a cached, resumable runner over local processes
or a Dask cluster, and the Table 1 report. See docs/experiments.md.

    from ada.experiments import load_config, run_experiment, write_report
    outcome = run_experiment(load_config("experiments/table1-offline.toml"), "runs/experiments/table1")
    write_report(outcome.path, "docs/table1.md")
"""

# Every name is imported on first use: `ada experiment --help` (whose package this is) then pays
# for none of them, and the report pulls in matplotlib only when used.
_LAZY = {
    **dict.fromkeys(("CellSpec", "cell_key", "cell_keys", "expand_cells", "llm_kind"), "ada.experiments.cells"),
    **dict.fromkeys(("BENCHMARKS", "SYSTEMS", "CellOverride", "ExperimentConfig", "ExperimentConfigError",
                     "load_config", "parse_config", "parse_config_text"), "ada.experiments.config"),
    "make_engine": "ada.experiments.engines",
    **dict.fromkeys(("execute_cell", "run_cell"), "ada.experiments.execute"),
    **dict.fromkeys(("CellResult", "IterationPoint"), "ada.experiments.results"),
    **dict.fromkeys(("ExperimentOutcome", "default_out", "run_experiment"), "ada.experiments.runner"),
    "ExperimentDir": "ada.experiments.store",
    "code_version": "ada.experiments.version",
    **dict.fromkeys(("write_report", "build_report", "aggregate"), "ada.experiments.report"),
    "PAPER_TABLE1": "ada.experiments.paper",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'ada.experiments' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "BENCHMARKS", "PAPER_TABLE1", "SYSTEMS", "CellOverride", "CellResult", "CellSpec", "ExperimentConfig",
    "ExperimentConfigError", "ExperimentDir", "ExperimentOutcome", "IterationPoint", "aggregate", "build_report",
    "cell_key", "cell_keys", "code_version", "default_out", "execute_cell", "expand_cells", "llm_kind",
    "load_config", "make_engine", "parse_config", "parse_config_text", "run_cell", "run_experiment", "write_report",
]
