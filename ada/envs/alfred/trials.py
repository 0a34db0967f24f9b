"""One ALFRED trial = its scene (``initial_state.pddl``) joined with its record (``traj_data.json``).

Trials are named like the Ada JSONs' ``file_name``: ``<split>/<descriptor>/<trial>``, e.g.
``train/pick_and_place_simple-Tomato-None-Microwave-8/trial_T20190907_205050_993517``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from ada.envs.alfred.paths import alfred_root
from ada.envs.alfred.scene import Scene, load_scene
from ada.envs.alfred.tables import AlfredTables, load_tables
from ada.envs.alfred.traj import TrajData, load_traj
from ada.errors import DataNotFound

SPLITS = ("train", "valid_seen", "valid_unseen")


@dataclass(frozen=True)
class Trial:
    id: str
    scene: Scene
    traj: TrajData

    @property
    def split(self) -> str:
        return self.id.split("/", 1)[0]

    @property
    def descriptor(self) -> str:
        return self.id.split("/")[1]

    @property
    def task_type(self) -> str:
        return self.traj.task_type

    @property
    def goal_prefix(self) -> str:
        """The Ada JSONs' task type: ALFRED's, with ``_slice`` when the target must be sliced."""
        return self.traj.task_type + ("_slice" if self.traj.params.object_sliced else "")


def trial_dir(trial_id: str, data_root: str | os.PathLike | None = None) -> Path:
    return alfred_root(data_root) / trial_id


def has_trial(trial_id: str, data_root: str | os.PathLike | None = None) -> bool:
    return (trial_dir(trial_id, data_root) / "initial_state.pddl").exists()


def list_trials(split: str | None = None, data_root: str | os.PathLike | None = None) -> tuple[str, ...]:
    """Every trial with a scene on disk (optionally of one split), sorted."""
    root = alfred_root(data_root)
    if not root.exists():
        raise DataNotFound(f"ALFRED trials not found at {root} (set ADA_DATA or pass data_root)")
    splits = [split] if split else sorted(p.name for p in root.iterdir() if p.is_dir())
    out = []
    for s in splits:
        sdir = root / s
        if not sdir.is_dir():
            continue
        for f in sdir.glob("*/*/initial_state.pddl"):
            out.append(f"{s}/{f.parent.parent.name}/{f.parent.name}")
    return tuple(sorted(out))


def load_trial(trial_id: str, data_root: str | os.PathLike | None = None, tables: AlfredTables | None = None) -> Trial:
    return _load_trial_cached(trial_id, str(data_root) if data_root is not None else None, tables)


@lru_cache(maxsize=64)
def _load_trial_cached(trial_id: str, data_root: str | None, tables: AlfredTables | None) -> Trial:
    d = trial_dir(trial_id, data_root)
    pddl, traj = d / "initial_state.pddl", d / "traj_data.json"
    if not pddl.exists():
        raise DataNotFound(f"no scene for trial {trial_id}: {pddl} does not exist")
    if not traj.exists():
        raise DataNotFound(f"no traj_data.json for trial {trial_id} at {traj}")
    tables = tables if tables is not None else load_tables(data_root)
    return Trial(trial_id, load_scene(pddl, trial=trial_id, tables=tables), load_traj(traj))
