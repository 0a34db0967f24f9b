"""Replay ALFRED's expert trajectory in the symbolic simulator.

Every interaction of ``plan.low_actions`` becomes a primitive action; a run of navigation actions
(MoveAhead, Rotate*, Look*) becomes "go to the next interaction's target" (the receptacle for a put,
the object otherwise), and a target that is not where the agent stands is also gone to first.
AI2-THOR ids map to scene names (``ids.encode_id``); slice piece ``k`` of ``O`` maps to ``O`` for
k = 0 (piece 0 keeps the object's name) and to ``O|<Class>Sliced_k`` otherwise. Failed actions are
recorded with the simulator's reason and change nothing; the replay goes on.
"""

from __future__ import annotations

from dataclasses import dataclass

from ada.core.evaluate import holds
from ada.core.formula import Formula
from ada.core.problem import PlanStep
from ada.envs.alfred.goals import hidden_goal
from ada.envs.alfred.ids import encode_id, slice_suffix
from ada.envs.alfred.simulator import AlfredSimulator, AlfredState
from ada.envs.alfred.trials import Trial
from ada.envs.alfred.vocabulary import alfred_vocabulary

_PRIMITIVE = {
    "PickupObject": "pickup",
    "PutObject": "put",
    "OpenObject": "open",
    "CloseObject": "close",
    "ToggleObjectOn": "toggle_on",
    "ToggleObjectOff": "toggle_off",
    "SliceObject": "slice",
}


def scene_name(alfred_id: str) -> str:
    """The simulator's name for an AI2-THOR object id."""
    sl = slice_suffix(alfred_id)
    if sl is not None and sl[2] == 0:
        return encode_id(sl[0])
    return encode_id(alfred_id)


@dataclass(frozen=True)
class ReplayResult:
    trial: str
    success: bool  # the hidden goal holds at the end
    actions: tuple[PlanStep, ...]  # every primitive action tried, in order
    failures: tuple[tuple[int, PlanStep, str], ...]  # (index in actions, action, reason)
    final_state: AlfredState
    unknown: tuple[str, ...] = ()  # expert actions with no primitive counterpart

    @property
    def reason(self) -> str:
        if self.success:
            return ""
        if self.failures:
            i, a, why = self.failures[0]
            return f"hidden goal false; first failed action #{i} {a.to_pddl()}: {why}"
        return "hidden goal false; every action succeeded"


def replay_expert(trial: Trial, sim: AlfredSimulator | None = None, goal: Formula | None = None) -> ReplayResult:
    sim = sim if sim is not None else AlfredSimulator(trial.scene)
    goal = goal if goal is not None else hidden_goal(trial.traj.task_type, trial.traj.params)
    state = sim.initial_state()
    tried: list[PlanStep] = []
    failures: list[tuple[int, PlanStep, str]] = []
    unknown: list[str] = []
    navigating = False

    def run(step: PlanStep) -> None:
        nonlocal state
        out = sim.step(state, step)
        if not out.ok:
            failures.append((len(tried), step, out.reason))
        tried.append(step)
        state = out.state

    for la in trial.traj.low_actions:
        if la.is_navigation:
            navigating = True
            continue
        prim = _PRIMITIVE.get(la.action)
        if prim is None:
            unknown.append(la.action)
            continue
        obj = scene_name(la.object_id)
        target = scene_name(la.receptacle_id) if prim == "put" else obj
        where = sim.location_of(state, target)
        if where is not None and where != sim.locations[state.agent]:
            run(PlanStep("goto", (where,)))
        elif where is None and navigating:
            run(PlanStep("goto", (target,)))
        navigating = False
        run(PlanStep(prim, (obj, target) if prim == "put" else (obj,)))

    vocab = alfred_vocabulary()
    ok = holds(goal, sim.abstract(state), sim.objects(state), vocab.is_subtype)
    return ReplayResult(trial.id, ok, tuple(tried), tuple(failures), state, tuple(unknown))
