"""The experiment directory: one folder per cell, named by the cell's content address.

Layout of ``EXP_DIR``::

    experiment.json                the normalised config, the code version, every cell with its key
    experiment.toml                the config file as given
    cells/<cell id>-<key[:12]>/
        result.json                the CellResult (written last: its presence marks the cell done)
        error.json                 the last failure, if the cell failed (failed cells run again)
        run/                       Ada cells: the ada run directory (library.pddl, iterations/, ...)
        baseline.json, skills.py   baseline cells: the full BaselineResult; Code Policy's skills
    executions.jsonl               one line per cell execution: id, key, status, wall seconds, pid
    runs.jsonl                     one line per ``ada experiment run``: engine, workers, wall time,
                                   cells computed / taken from the cache

A changed setting or code version gives a cell a new key, hence a new folder: finished cells are
never recomputed, stale ones are never reused. Writes go through a temporary file and a rename.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Iterable, Mapping

from ada.errors import DataNotFound, FileFormatError
from ada.experiments.cells import CellSpec
from ada.experiments.results import CellResult
from ada.io.files import read_bytes, read_json, read_text

MANIFEST = "experiment.json"
RESULT = "result.json"
ERROR = "error.json"
EXECUTIONS = "executions.jsonl"
RUNS = "runs.jsonl"


def dump_json(path: Path, data: Any) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=1, sort_keys=True, ensure_ascii=False) + "\n")
    os.replace(tmp, path)


def append_jsonl(path: Path, record: dict) -> None:
    """One line, one ``write`` on an ``O_APPEND`` descriptor (lines from several processes do not mix)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    line = (json.dumps(record, sort_keys=True) + "\n").encode()
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, line)
    finally:
        os.close(fd)


def read_jsonl(path: Path) -> list[dict]:
    if not path.exists():
        return []
    out = []
    for line in read_text(path, "experiment log").splitlines():
        line = line.strip()
        if line:
            try:
                out.append(json.loads(line))
            except ValueError:  # a line cut by a crash
                continue
    return out


def cell_dirname(cell_id: str, key: str) -> str:
    return f"{cell_id}-{key[:12]}"


class ExperimentDir:
    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)

    def cell_dir(self, cell_id: str, key: str) -> Path:
        return self.path / "cells" / cell_dirname(cell_id, key)

    def load_result(self, cell_id: str, key: str) -> CellResult | None:
        f = self.cell_dir(cell_id, key) / RESULT
        if not f.exists():
            return None
        try:
            r = CellResult.from_dict(json.loads(read_text(f, "cell result")))
        except (ValueError, KeyError, FileFormatError):
            return None
        return r if r.key == key else None

    def write_result(self, result: CellResult) -> Path:
        d = self.cell_dir(result.cell_id, result.key)
        if result.status == "error":
            dump_json(d / ERROR, result.to_dict())
        else:
            dump_json(d / RESULT, result.to_dict())
            if (d / ERROR).exists():
                (d / ERROR).unlink()
        return d

    def write_manifest(self, config: dict, cells: Iterable[CellSpec], keys: dict[str, str], code: str,
                       config_text: str | None = None) -> None:
        cells = list(cells)
        dump_json(self.path / MANIFEST, {
            "config": config, "code_version": code,
            "cells": [{**c.to_dict(), "key": keys[c.id], "dir": f"cells/{cell_dirname(c.id, keys[c.id])}"} for c in cells],
        })
        if config_text is not None:
            (self.path / "experiment.toml").write_text(config_text)

    def manifest(self) -> dict:
        f = self.path / MANIFEST
        if not f.exists():
            raise DataNotFound(f"no experiment at {self.path} (missing {MANIFEST})")
        return read_json(f, "experiment manifest")

    def results(self) -> list[CellResult]:
        """The current manifest's cells that have a result (others are left out)."""
        out = []
        for c in self.manifest()["cells"]:
            r = self.load_result(c["id"], c["key"])
            if r is not None:
                out.append(r)
        return out

    def load_error(self, cell_id: str, key: str) -> CellResult | None:
        f = self.cell_dir(cell_id, key) / ERROR
        if not f.exists():
            return None
        try:
            return CellResult.from_dict(json.loads(read_text(f, "cell error record")))
        except (ValueError, KeyError, FileFormatError):
            return None

    def outcomes(self) -> list[tuple[dict, CellResult | None]]:
        """Every cell of the current manifest with its result, else its last error, else None."""
        out = []
        for c in self.manifest()["cells"]:
            out.append((c, self.load_result(c["id"], c["key"]) or self.load_error(c["id"], c["key"])))
        return out

    def missing(self) -> list[str]:
        return [c["id"] for c in self.manifest()["cells"] if self.load_result(c["id"], c["key"]) is None]

    def log_execution(self, record: dict) -> None:
        append_jsonl(self.path / EXECUTIONS, record)

    def executions(self) -> list[dict]:
        return read_jsonl(self.path / EXECUTIONS)

    def log_run(self, record: dict) -> None:
        append_jsonl(self.path / RUNS, record)

    def runs(self) -> list[dict]:
        return read_jsonl(self.path / RUNS)


def file_tree(root: str | os.PathLike) -> dict[str, bytes]:
    """Every file under ``root`` as {relative POSIX path: bytes}, sorted: what "byte-identical run
    directories" compares (``ada experiment compare``, the determinism benchmarks, the tests)."""
    root = Path(root)
    return {p.relative_to(root).as_posix(): read_bytes(p, "experiment file") for p in sorted(root.rglob("*")) if p.is_file()}


def differing_files(a: Mapping[str, object], b: Mapping[str, object]) -> list[str]:
    """The paths whose contents differ between two ``file_tree``-style mappings (a file present in
    one only counts as differing), sorted."""
    return sorted(n for n in a.keys() | b.keys() if a.get(n) != b.get(n))


__all__ = ["ExperimentDir", "append_jsonl", "cell_dirname", "differing_files", "dump_json", "file_tree", "read_jsonl"]

