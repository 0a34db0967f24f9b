"""ALFRED's trial record (``traj_data.json``) without images: task descriptor, human annotations,
the expert's high-level plan and its low-level actions (interaction targets only, masks dropped).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

from ada.errors import ParseError
from ada.io.files import read_text

NAVIGATION = frozenset({"MoveAhead", "RotateLeft", "RotateRight", "LookUp", "LookDown"})


@dataclass(frozen=True, slots=True)
class PddlParams:
    object_target: str
    parent_target: str
    mrecep_target: str = ""
    toggle_target: str = ""
    object_sliced: bool = False


@dataclass(frozen=True, slots=True)
class Annotation:
    task_desc: str
    high_descs: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class HighStep:
    action: str  # GotoLocation, PickupObject, ...
    args: tuple[str, ...]  # lower-case class names, as in ALFRED's discrete actions
    high_idx: int


@dataclass(frozen=True, slots=True)
class LowAction:
    action: str  # AI2-THOR action: MoveAhead, PickupObject, PutObject, ToggleObjectOn, ...
    object_id: str = ""
    receptacle_id: str = ""
    high_idx: int = 0

    @property
    def is_navigation(self) -> bool:
        return self.action in NAVIGATION


@dataclass(frozen=True, slots=True)
class TrajData:
    task_id: str
    task_type: str
    floor_plan: str
    params: PddlParams
    annotations: tuple[Annotation, ...]
    high_pddl: tuple[HighStep, ...]
    low_actions: tuple[LowAction, ...]


def traj_from_json(data: dict, source: str = "") -> TrajData:
    try:
        pp = data["pddl_params"]
        params = PddlParams(
            object_target=pp.get("object_target", "") or "",
            parent_target=pp.get("parent_target", "") or "",
            mrecep_target=pp.get("mrecep_target", "") or "",
            toggle_target=pp.get("toggle_target", "") or "",
            object_sliced=bool(pp.get("object_sliced", False)),
        )
        anns = tuple(
            Annotation(a.get("task_desc", "").strip(), tuple(a.get("high_descs", ())))
            for a in data.get("turk_annotations", {}).get("anns", ())
        )
        high = tuple(
            HighStep(h["discrete_action"]["action"], tuple(h["discrete_action"].get("args", ())), int(h["high_idx"]))
            for h in data["plan"]["high_pddl"]
        )
        low = tuple(
            LowAction(
                la["api_action"]["action"],
                la["api_action"].get("objectId", "") or "",
                la["api_action"].get("receptacleObjectId", "") or "",
                int(la.get("high_idx", 0)),
            )
            for la in data["plan"]["low_actions"]
        )
        return TrajData(
            task_id=data.get("task_id", ""),
            task_type=data["task_type"],
            floor_plan=data.get("scene", {}).get("floor_plan", ""),
            params=params,
            annotations=anns,
            high_pddl=high,
            low_actions=low,
        )
    except (KeyError, TypeError, ValueError) as e:
        raise ParseError(f"malformed traj_data.json: missing or bad field {e}", source=source) from None


def load_traj(path: str | os.PathLike) -> TrajData:
    p = Path(path)
    try:
        data = json.loads(read_text(p, "trajectory file"))
    except json.JSONDecodeError as e:
        raise ParseError(f"invalid JSON: {e.msg}", line=e.lineno, column=e.colno, source=str(p)) from None
    return traj_from_json(data, source=str(p))
