"""Hidden goals from ALFRED task descriptors, as PDDL formulas over the vocabulary.

Goals match by type (any Mug, any CounterTop), so they are existentially quantified over typed
variables, in the form of the Ada authors' ground-truth goals:

* ``pick_and_place_simple``: some ``?o`` of the object type is in some ``?r`` of the receptacle type;
* ``pick_clean|heat|cool_then_place_in_recep``: the same, and ``?o`` is cleanable/heatable/coolable
  and clean/hot/cool;
* ``look_at_obj_in_light``: the agent holds some ``?o`` of the object type and stands at the
  location of a switched-on lamp of the toggle type;
* ``pick_two_obj_and_place``: two distinct objects of the type in one receptacle of the type;
* ``pick_and_place_with_movable_recep``: the object in a movable receptacle object of the
  ``mrecep`` type that is in a receptacle of the type;
* with ``object_sliced`` (the ``_slice`` variants) the object is also sliceable and sliced.
"""

from __future__ import annotations

from ada.core.formula import And, Atom, Exists, Formula, Not, Param
from ada.envs.alfred.traj import PddlParams
from ada.errors import AdaError

TASK_TYPES = (
    "pick_and_place_simple",
    "pick_clean_then_place_in_recep",
    "pick_heat_then_place_in_recep",
    "pick_cool_then_place_in_recep",
    "look_at_obj_in_light",
    "pick_two_obj_and_place",
    "pick_and_place_with_movable_recep",
)

_STATE = {
    "pick_clean_then_place_in_recep": ("cleanable", "isClean"),
    "pick_heat_then_place_in_recep": ("heatable", "isHot"),
    "pick_cool_then_place_in_recep": ("coolable", "isCool"),
}


class UnknownTaskType(AdaError):
    """A task descriptor names an ALFRED task type this package has no goal for."""


def nested_exists(variables: tuple[Param, ...], conjuncts: list[Formula]) -> Formula:
    """``(exists (v1 .. vn) (and c1 .. cm))`` with each conjunct moved to the outermost level where
    its variables are bound (miniscoping): the same formula, but evaluation by ``holds`` prunes
    early instead of enumerating every tuple of objects."""
    remaining = list(conjuncts)
    levels: list[tuple[Param, list[Formula]]] = []
    bound: set[str] = set()
    for v in variables:
        bound.add(v.name)
        here = [c for c in remaining if {a for a in _vars(c)} <= bound]
        remaining = [c for c in remaining if c not in here]
        levels.append((v, here))
    body: Formula | None = None
    for v, here in reversed(levels):
        parts = tuple(here) + ((body,) if body is not None else ())
        body = Exists((v,), parts[0] if len(parts) == 1 else And(parts))
    assert body is not None and not remaining
    return body


def _vars(f: Formula) -> set[str]:
    from ada.core.formula import free_variables

    return set(free_variables(f))


def _t(cls: str) -> str:
    return f"{cls}Type"


def _sliced(var: str, params: PddlParams) -> list[Formula]:
    return [Atom("sliceable", (var,)), Atom("isSliced", (var,))] if params.object_sliced else []


def hidden_goal(task_type: str, params: PddlParams) -> Formula:
    """The goal formula for an ALFRED task type and its ``pddl_params``."""
    o, r = "?o", "?r"
    ot = _t(params.object_target)
    if task_type == "pick_and_place_simple" or task_type in _STATE:
        body: list[Formula] = [
            Atom("objectType", (o, ot)),
            Atom("receptacleType", (r, _t(params.parent_target))),
            Atom("inReceptacle", (o, r)),
        ]
        if task_type in _STATE:
            flag, state = _STATE[task_type]
            body += [Atom(flag, (o,)), Atom(state, (o,))]
        body += _sliced(o, params)
        return nested_exists((Param(r, "receptacle"), Param(o, "object")), body)
    if task_type == "look_at_obj_in_light":
        lamp, a, l = "?ot", "?a", "?l"
        body = [
            Atom("objectType", (lamp, _t(params.toggle_target))),
            Atom("toggleable", (lamp,)),
            Atom("isToggled", (lamp,)),
            Atom("objectAtLocation", (lamp, l)),
            Atom("atLocation", (a, l)),
            Atom("objectType", (o, ot)),
            Atom("holds", (a, o)),
        ] + _sliced(o, params)
        return nested_exists((Param(a, "agent"), Param(o, "object"), Param(lamp, "object"), Param(l, "location")), body)
    if task_type == "pick_two_obj_and_place":
        o2 = "?o2"
        body = [
            Atom("objectType", (o, ot)),
            Atom("objectType", (o2, ot)),
            Not(Atom("=", (o, o2))),
            Atom("receptacleType", (r, _t(params.parent_target))),
            Atom("inReceptacle", (o, r)),
            Atom("inReceptacle", (o2, r)),
        ] + _sliced(o, params) + _sliced(o2, params)
        return nested_exists((Param(r, "receptacle"), Param(o, "object"), Param(o2, "object")), body)
    if task_type == "pick_and_place_with_movable_recep":
        m = "?m"
        body = [
            Atom("objectType", (o, ot)),
            Atom("objectType", (m, _t(params.mrecep_target))),
            Atom("receptacleType", (r, _t(params.parent_target))),
            Atom("inReceptacleObject", (o, m)),
            Atom("inReceptacle", (m, r)),
        ] + _sliced(o, params)
        return nested_exists((Param(r, "receptacle"), Param(m, "object"), Param(o, "object")), body)
    raise UnknownTaskType(f"no goal for ALFRED task type {task_type!r} (known: {', '.join(TASK_TYPES)})")
