"""ALFRED operator libraries as ``ada.core.Operator`` values over the reference vocabulary.

* ``initial_library()`` — what the paper's ALFRED runs start from (``--initial_pddl_operators
  GotoLocation PickupObjectInReceptacle PickupObjectNotInReceptacle PutObjectInReceptacle
  PutReceptacleObjectInReceptacle``): the reference domain's pick-and-place operators, written
  here as valid PDDL (the reference file's ``PutReceptacleObjectInReceptacle`` is commented out and
  uses ``forall``/``when`` effects; its version here moves only the held object).
* ``ground_truth_library()`` — for oracle checks: every operator is refined by one primitive action
  of the simulator, so bi-level planning with it tests the environment, not the 50-node search
  budget. It is the pick-and-place library made aware of closed
  receptacles (separate pick/put operators for openable receptacles, which must be opened),
  ``OpenObject``/``CloseObject``, and the five skills the learner is meant to acquire:
  ``ToggleObject`` (a lamp), ``SliceObject...`` (with a knife or a butter knife; one operator per
  kind of place the object is in, so that it is in view), ``HeatObject``
  (switch on the closed microwave the object is in), ``CoolObject`` (close the fridge the object is
  in) and ``CleanObject`` (turn on the faucet of the sink basin the object is in).
* ``reference_skill_library()`` — the reference domain's own Clean/Heat/Cool/Toggle/Slice
  definitions (agent holds the object, stands at the appliance), fixed to valid PDDL; their
  subgoals need several primitive actions each (e.g. open, put, close, switch on).
"""

from __future__ import annotations

from ada.core.domain import Domain, Library, Operator
from ada.core.formula import And, Atom, Forall, Formula, Literal, Not, Param
from ada.envs.alfred.vocabulary import alfred_vocabulary


def _A(pred: str, *args: str) -> Atom:
    return Atom(pred, args)


def _pre(*parts: Formula) -> And:
    return And(tuple(parts))


def _eff(*lits: Atom | Not) -> tuple[Literal, ...]:
    out = []
    for x in lits:
        out.append(Literal(x.arg, False) if isinstance(x, Not) else Literal(x, True))
    return tuple(out)


A, L, L2, O, R, OT, K = (
    Param("?a", "agent"), Param("?l", "location"), Param("?lEnd", "location"), Param("?o", "object"),
    Param("?r", "receptacle"), Param("?ot", "otype"), Param("?k", "object"),
)
LS = Param("?lStart", "location")


def goto_location() -> Operator:
    return Operator(
        "GotoLocation", (A, LS, L2),
        _pre(_A("atLocation", "?a", "?lStart")),
        _eff(_A("atLocation", "?a", "?lEnd"), Not(_A("atLocation", "?a", "?lStart"))),
    )


def _pickup_in(name: str, extra: tuple[Formula, ...]) -> Operator:
    return Operator(
        name, (A, L, O, R),
        _pre(
            _A("atLocation", "?a", "?l"), _A("objectAtLocation", "?o", "?l"), _A("inReceptacle", "?o", "?r"),
            Not(_A("holdsAny", "?a")), *extra,
        ),
        _eff(
            Not(_A("objectAtLocation", "?o", "?l")), Not(_A("inReceptacle", "?o", "?r")),
            _A("holds", "?a", "?o"), _A("holdsAny", "?a"),
        ),
    )


def pickup_not_in_receptacle() -> Operator:
    return Operator(
        "PickupObjectNotInReceptacle", (A, L, O),
        _pre(
            _A("atLocation", "?a", "?l"), _A("objectAtLocation", "?o", "?l"), Not(_A("holdsAny", "?a")),
            Forall((Param("?re", "receptacle"),), Not(_A("inReceptacle", "?o", "?re"))),
        ),
        _eff(Not(_A("objectAtLocation", "?o", "?l")), _A("holds", "?a", "?o"), _A("holdsAny", "?a")),
    )


def initial_library() -> Library:
    """The paper's initial ALFRED library (pick and place), as in the reference domain."""
    put = Operator(
        "PutObjectInReceptacle", (A, L, OT, O, R),
        _pre(
            _A("atLocation", "?a", "?l"), _A("receptacleAtLocation", "?r", "?l"), _A("objectType", "?o", "?ot"),
            _A("holds", "?a", "?o"), Not(_A("holdsAnyReceptacleObject", "?a")),
        ),
        _eff(
            _A("inReceptacle", "?o", "?r"), Not(_A("holds", "?a", "?o")), Not(_A("holdsAny", "?a")),
            _A("objectAtLocation", "?o", "?l"),
        ),
    )
    outer = Param("?outerO", "object")
    put_recobj = Operator(
        "PutReceptacleObjectInReceptacle", (A, L, OT, outer, R),
        _pre(
            _A("atLocation", "?a", "?l"), _A("receptacleAtLocation", "?r", "?l"), _A("objectType", "?outerO", "?ot"),
            _A("holds", "?a", "?outerO"), _A("holdsAnyReceptacleObject", "?a"), _A("isReceptacleObject", "?outerO"),
        ),
        _eff(
            Not(_A("holds", "?a", "?outerO")), _A("objectAtLocation", "?outerO", "?l"),
            _A("inReceptacle", "?outerO", "?r"), Not(_A("holdsAny", "?a")), Not(_A("holdsAnyReceptacleObject", "?a")),
        ),
    )
    return Library((
        goto_location(),
        _pickup_in("PickupObjectInReceptacle", ()),
        pickup_not_in_receptacle(),
        put,
        put_recobj,
    ))


def _put(name: str, extra: tuple[Formula, ...]) -> Operator:
    return Operator(
        name, (A, L, O, R),
        _pre(_A("atLocation", "?a", "?l"), _A("receptacleAtLocation", "?r", "?l"), _A("holds", "?a", "?o"), *extra),
        _eff(
            _A("inReceptacle", "?o", "?r"), _A("objectAtLocation", "?o", "?l"), Not(_A("holds", "?a", "?o")),
            Not(_A("holdsAny", "?a")), Not(_A("holdsAnyReceptacleObject", "?a")),
        ),
    )


def _at_receptacle(rtype: str | None = None) -> tuple[Formula, ...]:
    out: tuple[Formula, ...] = (_A("atLocation", "?a", "?l"), _A("receptacleAtLocation", "?r", "?l"))
    return ((_A("receptacleType", "?r", rtype),) if rtype else ()) + out


def _slice(name: str, knife_type: str, where: str) -> Operator:
    """Slicing needs the object in view: in a non-openable receptacle, an opened one, or none
    (three operators, so that no planner has to expand a quantified disjunction). The pieces are
    new objects: whatever was hot, cool or clean is gone (so: slice first)."""
    params: tuple[Param, ...] = (A, L, O, K)
    cond: tuple[Formula, ...]
    if where == "NotInReceptacle":
        cond = (Forall((Param("?re", "receptacle"),), Not(_A("inReceptacle", "?o", "?re"))),)
    else:
        params += (R,)
        state = Not(_A("openable", "?r")) if where == "InReceptacle" else _A("opened", "?r")
        cond = (_A("inReceptacle", "?o", "?r"), state)
    return Operator(
        name, params,
        _pre(
            _A("atLocation", "?a", "?l"), _A("objectAtLocation", "?o", "?l"), _A("sliceable", "?o"),
            Not(_A("isSliced", "?o")), _A("holds", "?a", "?k"), _A("objectType", "?k", knife_type), *cond,
        ),
        _eff(_A("isSliced", "?o"), Not(_A("isHot", "?o")), Not(_A("isCool", "?o")), Not(_A("isClean", "?o"))),
    )


def _slices() -> tuple[Operator, ...]:
    out = []
    for knife, suffix in (("KnifeType", ""), ("ButterKnifeType", "WithButterKnife")):
        for where, infix in (("InReceptacle", ""), ("InOpenedReceptacle", "InOpenedReceptacle"),
                             ("NotInReceptacle", "NotInReceptacle")):
            out.append(_slice(f"SliceObject{infix}{suffix}", knife, where))
    return tuple(out)


def ground_truth_library() -> Library:
    """Operators each refined by one primitive action of ``AlfredSimulator`` (see module doc)."""
    open_op = Operator(
        "OpenObject", (A, L, R),
        _pre(*_at_receptacle(), _A("openable", "?r"), Not(_A("opened", "?r"))),
        _eff(_A("opened", "?r")),
    )
    close_op = Operator(
        "CloseObject", (A, L, R),
        _pre(*_at_receptacle(), _A("openable", "?r"), _A("opened", "?r")),
        _eff(Not(_A("opened", "?r"))),
    )
    toggle = Operator(
        "ToggleObject", (A, L, O),
        _pre(_A("atLocation", "?a", "?l"), _A("objectAtLocation", "?o", "?l"), _A("toggleable", "?o"),
             Not(_A("isToggled", "?o"))),
        _eff(_A("isToggled", "?o"), _A("isOn", "?o")),
    )
    heat = Operator(
        "HeatObject", (A, L, R, O),
        _pre(*_at_receptacle("MicrowaveType"), _A("inReceptacle", "?o", "?r"), Not(_A("opened", "?r")),
             _A("heatable", "?o")),
        _eff(_A("isHot", "?o")),
    )
    cool = Operator(
        "CoolObject", (A, L, R, O),
        _pre(*_at_receptacle("FridgeType"), _A("inReceptacle", "?o", "?r"), _A("opened", "?r"),
             _A("coolable", "?o")),
        _eff(_A("isCool", "?o"), Not(_A("opened", "?r"))),
    )
    clean = Operator(
        "CleanObject", (A, L, R, O),
        _pre(*_at_receptacle("SinkBasinType"), _A("inReceptacle", "?o", "?r"), _A("cleanable", "?o")),
        _eff(_A("isClean", "?o")),
    )
    return Library((
        goto_location(),
        open_op,
        close_op,
        _pickup_in("PickupObjectInReceptacle", (Not(_A("openable", "?r")),)),
        _pickup_in("PickupObjectInOpenedReceptacle", (_A("opened", "?r"),)),
        pickup_not_in_receptacle(),
        _put("PutObjectInReceptacle", (Not(_A("openable", "?r")),)),
        _put("PutObjectInOpenedReceptacle", (_A("opened", "?r"),)),
        toggle,
        *_slices(),
        heat,
        cool,
        clean,
    ))


def reference_skill_library() -> Library:
    """The reference domain's Clean/Heat/Cool/Toggle/Slice operators (valid PDDL), plus the initial library."""
    def at_appliance(name: str, rtype: str, pred: str) -> Operator:
        return Operator(
            name, (A, L, R, O),
            _pre(*_at_receptacle(rtype), _A("holds", "?a", "?o")),
            _eff(_A(pred, "?o")),
        )

    toggle = Operator(
        "ToggleObject", (A, L, O),
        _pre(_A("atLocation", "?a", "?l"), _A("objectAtLocation", "?o", "?l"), _A("toggleable", "?o")),
        _eff(_A("isToggled", "?o")),
    )
    slice_op = Operator(
        "SliceObject", (A, L, Param("?co", "object"), Param("?ko", "object")),
        _pre(_A("objectType", "?ko", "KnifeType"), _A("atLocation", "?a", "?l"), _A("objectAtLocation", "?co", "?l"),
             _A("sliceable", "?co"), _A("holds", "?a", "?ko")),
        _eff(_A("isSliced", "?co")),
    )
    return initial_library().with_operators((
        at_appliance("CleanObject", "SinkBasinType", "isClean"),
        at_appliance("HeatObject", "MicrowaveType", "isHot"),
        at_appliance("CoolObject", "FridgeType", "isCool"),
        toggle,
        slice_op,
    ))


def alfred_domain(library: Library | None = None) -> Domain:
    """The vocabulary with ``library`` (default: the ground-truth library)."""
    return Domain(alfred_vocabulary(), library if library is not None else ground_truth_library())
