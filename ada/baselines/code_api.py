"""The imperative API generated code runs against: one "world" class per environment.

A world owns a simulator and a current state; its *queries* read the state, its *actions* are the
simulator's primitive actions (with the implicit arguments — the agent's tile — filled in). Every
action that succeeds is appended to ``trace`` (as the simulator's own ``PlanStep``); an invalid one
raises :class:`ActionError` with the simulator's reason and leaves the state unchanged; more than
``max_actions`` actions raise :class:`ActionLimitExceeded` (a ``BaseException``, so a generated
``except Exception`` cannot swallow it).

In the Code Policy baseline a world lives only in the sandbox's child process (built there from a
picklable :class:`WorldSpec`); the parent replays the returned trace in its own simulator, so nothing
the child reports is trusted without that check. The API text the model sees (:func:`api_doc`) is
rendered from the methods' signatures and docstrings, so documentation and behaviour cannot drift.

Registered worlds: ``minecraft`` (:class:`MinecraftWorld`) and ``alfred`` (:class:`AlfredWorld`); a
PDDL world's API (``pddl:<domain>``, one function per primitive action) is built from its domain by
``ada.baselines.pddl_code`` and registered when its first ``WorldSpec`` is made.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from ada.core.problem import PlanStep


class ActionError(Exception):
    """An API action the simulator rejected (the message is the simulator's reason)."""


class ActionLimitExceeded(BaseException):
    """The program asked for more primitive actions than the sandbox allows."""


@dataclass(frozen=True, slots=True)
class WorldSpec:
    """What the child needs to build the world: the API name and picklable constructor arguments."""

    api: str
    payload: tuple[tuple[str, Any], ...] = field(default=())

    def kwargs(self) -> dict[str, Any]:
        return dict(self.payload)


class World:
    """Base class: the state, the trace and the action plumbing. Subclasses list their API."""

    api_name = ""
    QUERIES: tuple[str, ...] = ()
    ACTIONS: tuple[str, ...] = ()

    def __init__(self, simulator: Any, max_actions: int = 1000):
        self._sim = simulator
        self._state = simulator.initial_state()
        self._max_actions = max_actions
        self.trace: list[PlanStep] = []
        self.rejected: list[tuple[PlanStep, str]] = []

    @property
    def state(self) -> Any:
        return self._state

    def _do(self, step: PlanStep) -> bool:
        if len(self.trace) >= self._max_actions:
            raise ActionLimitExceeded(f"more than {self._max_actions} primitive actions")
        out = self._sim.step(self._state, step)
        if not out.ok:
            self.rejected.append((step, out.reason))
            raise ActionError(out.reason or f"{step.to_pddl()} is not possible")
        self._state = out.state
        self.trace.append(step)
        return True

    @classmethod
    def api_names(cls) -> tuple[str, ...]:
        return cls.QUERIES + cls.ACTIONS

    def functions(self) -> dict[str, Callable[..., Any]]:
        """Name -> bound method, for the generated code's globals."""
        return {n: getattr(self, n) for n in self.api_names()}


def _str(x: Any) -> str:
    if not isinstance(x, str):
        raise ActionError(f"expected a name (str), got {type(x).__name__}")
    return x


# ----------------------------------------------------------------------------- Mini Minecraft


class MinecraftWorld(World):
    """Mini Minecraft: a line of tiles (the agent teleports), objects on tiles, inventory slots."""

    api_name = "minecraft"
    QUERIES = ("agent_location", "tiles", "inventory", "empty_slots", "objects_at", "objects_of_type",
               "type_of", "location_of", "slot_of")
    ACTIONS = ("move_to", "pick_up", "place_down", "mine", "craft")

    def __init__(self, problem: Any, check_station: bool = True, max_actions: int = 1000):
        from ada.envs.minecraft import MinecraftSimulator

        super().__init__(MinecraftSimulator(problem, check_station=check_station), max_actions)

    # -- queries
    def agent_location(self) -> str:
        """The tile the agent is on."""
        return self._state.agent

    def tiles(self) -> list:
        """All tiles of the map."""
        return list(self._sim.tiles)

    def inventory(self) -> dict:
        """Slot -> the object it holds, or None for an empty slot."""
        return dict(self._state.inventory)

    def empty_slots(self) -> list:
        """The empty inventory slots."""
        return list(self._state.empty_slots())

    def objects_at(self, tile: str) -> list:
        """The objects lying on ``tile``."""
        return list(self._state.objects_at(_str(tile)))

    def objects_of_type(self, type_name: str) -> list:
        """The objects of type ``type_name`` (on the map or held), e.g. ``objects_of_type("Tree")``.
        ``"Hypothetical"`` gives the objects that do not exist yet: the possible products of mine/craft."""
        t = _str(type_name)
        if t == "Hypothetical":
            return list(self._state.hypotheticals())
        return list(self._state.objects_of_type(t))

    def type_of(self, obj: str) -> Any:
        """The type of ``obj`` (e.g. ``"Axe"``), or None for an unknown name."""
        return self._state.type_of(_str(obj))

    def location_of(self, obj: str) -> Any:
        """The tile ``obj`` lies on, or None (held, or not on the map)."""
        return self._state.tile_of(_str(obj))

    def slot_of(self, obj: str) -> Any:
        """The inventory slot holding ``obj``, or None."""
        return self._state.slot_of(_str(obj))

    # -- actions
    def move_to(self, tile: str) -> bool:
        """Teleport to ``tile``."""
        return self._do(PlanStep("move-to", (self._state.agent, _str(tile))))

    def pick_up(self, slot: str, obj: str) -> bool:
        """Pick up ``obj`` from the agent's tile into the empty ``slot``."""
        return self._do(PlanStep("pick-up", (_str(slot), _str(obj), self._state.agent)))

    def place_down(self, slot: str, obj: str) -> bool:
        """Put ``obj``, held in ``slot``, onto the agent's tile."""
        return self._do(PlanStep("place-down", (_str(slot), _str(obj), self._state.agent)))

    def mine(self, resource: str, target_slot: str, target: str, tool_slot: Any = None, tool: Any = None) -> bool:
        """At ``resource`` (on the agent's tile), holding ``tool`` in ``tool_slot`` if one is needed, turn
        the hypothetical object ``target`` into the mined product, held in the empty ``target_slot``."""
        args = (self._state.agent, _str(resource), _str(target_slot), _str(target))
        if tool_slot is not None or tool is not None:
            args += (_str(tool_slot), _str(tool))
        return self._do(PlanStep("mine", args))

    def craft(self, station: str, product: str, target_slot: str, target: str, ingredients: Any) -> bool:
        """At ``station`` (on the agent's tile), consume the held ``ingredients`` — a list of (slot,
        object) pairs — and turn the hypothetical ``target`` into ``product`` (a type name such as
        ``"WoodPlank"``), held in the empty ``target_slot``."""
        flat: tuple[str, ...] = ()
        try:
            pairs = [tuple(p) for p in ingredients]
        except TypeError:
            raise ActionError("ingredients must be a list of (slot, object) pairs") from None
        for p in pairs:
            if len(p) != 2:
                raise ActionError("ingredients must be a list of (slot, object) pairs")
            flat += (_str(p[0]), _str(p[1]))
        args = (self._state.agent, _str(station), _str(product), _str(target_slot), _str(target)) + flat
        return self._do(PlanStep("craft", args))


# ----------------------------------------------------------------------------- ALFRED


class AlfredWorld(World):
    """ALFRED (symbolic): locations, receptacles, objects; the agent holds at most one object."""

    api_name = "alfred"
    QUERIES = ("agent_location", "locations", "holding", "objects_of_type", "type_of", "location_of",
               "container_of", "contents", "facts_about")
    ACTIONS = ("goto", "pickup", "put", "open_receptacle", "close_receptacle", "toggle_on", "toggle_off",
               "slice_object")

    def __init__(self, scene: Any, alfworld_initial_cool: bool = False, macros: bool = False, max_actions: int = 1000):
        from ada.envs.alfred import AlfredSimulator

        kwargs: dict[str, Any] = {"alfworld_initial_cool": alfworld_initial_cool}
        if macros:
            kwargs["macros"] = True
        super().__init__(AlfredSimulator(scene, **kwargs), max_actions)

    def _kinds(self) -> Mapping[str, str]:
        return self._sim.objects(self._state)

    # -- queries
    def agent_location(self) -> str:
        """The agent's location."""
        return self._sim.locations[self._state.agent]

    def locations(self) -> list:
        """Every location."""
        return list(self._sim.locations)

    def holding(self) -> Any:
        """The object the agent holds, or None."""
        return self._sim.holding(self._state)

    def objects_of_type(self, type_name: str) -> list:
        """Objects and receptacles of ALFRED class ``type_name`` (e.g. ``"Apple"``, ``"Fridge"``)."""
        t = _str(type_name)
        names = [n for n, c in zip(self._sim.rec_names, self._sim.rec_cls) if c == t]
        kinds = self._kinds()
        names += [n for n, c in zip(self._sim.obj_names, self._sim.obj_cls) if c == t and n in kinds]
        return names

    def type_of(self, name: str) -> Any:
        """The ALFRED class of an object or receptacle, or None."""
        n = _str(name)
        for names, classes in ((self._sim.rec_names, self._sim.rec_cls), (self._sim.obj_names, self._sim.obj_cls)):
            if n in names:
                return classes[names.index(n)]
        return None

    def location_of(self, name: str) -> Any:
        """Where an object or receptacle is now (None for a held object)."""
        return self._sim.location_of(self._state, _str(name))

    def container_of(self, obj: str) -> Any:
        """The receptacle or receptacle object directly holding ``obj``, or None."""
        n = _str(obj)
        if n not in self._sim.obj_names:
            return None
        return self._sim.container_of(self._state, n)

    def contents(self, receptacle: str) -> list:
        """The objects in ``receptacle``."""
        n = _str(receptacle)
        if n not in self._sim.rec_names:
            raise ActionError(f"{n} is not a receptacle")
        return list(self._sim.contents(self._state, n))

    def facts_about(self, name: str) -> list:
        """The true facts (PDDL atoms, as text) that mention ``name``, e.g. ``"(isHot apple_1)"``."""
        n = _str(name)
        return sorted(a.to_pddl() for a in self._sim.abstract(self._state) if n in a.args)

    # -- actions
    def goto(self, target: str) -> bool:
        """Go to a location, or to where a receptacle or object is."""
        return self._do(PlanStep("goto", (_str(target),)))

    def pickup(self, obj: str) -> bool:
        """Pick up ``obj`` (hand empty, ``obj`` here and reachable)."""
        return self._do(PlanStep("pickup", (_str(obj),)))

    def put(self, obj: str, receptacle: str) -> bool:
        """Put the held ``obj`` into or onto ``receptacle`` (here, open if openable)."""
        return self._do(PlanStep("put", (_str(obj), _str(receptacle))))

    def open_receptacle(self, receptacle: str) -> bool:
        """Open an openable receptacle here."""
        return self._do(PlanStep("open", (_str(receptacle),)))

    def close_receptacle(self, receptacle: str) -> bool:
        """Close an open receptacle here."""
        return self._do(PlanStep("close", (_str(receptacle),)))

    def toggle_on(self, thing: str) -> bool:
        """Switch on a toggleable object or a microwave here."""
        return self._do(PlanStep("toggle_on", (_str(thing),)))

    def toggle_off(self, thing: str) -> bool:
        """Switch off a toggleable object or a microwave here."""
        return self._do(PlanStep("toggle_off", (_str(thing),)))

    def slice_object(self, obj: str) -> bool:
        """Slice ``obj`` here while holding a knife."""
        return self._do(PlanStep("slice", (_str(obj),)))


# ----------------------------------------------------------------------------- registry

WORLDS: dict[str, type[World]] = {"minecraft": MinecraftWorld, "alfred": AlfredWorld}


def make_world(spec: WorldSpec, max_actions: int = 1000) -> World:
    cls = WORLDS.get(spec.api)
    if cls is None and spec.api.startswith("pddl:"):  # a PDDL world's API is built from its domain
        from ada.baselines.pddl_code import class_for_spec

        cls = class_for_spec(spec)
    if cls is None:
        raise KeyError(f"no code API named {spec.api!r} (known: {', '.join(sorted(WORLDS))})")
    return cls(**spec.kwargs(), max_actions=max_actions)


def world_spec_for(simulator: Any) -> WorldSpec:
    """The :class:`WorldSpec` that rebuilds ``simulator``'s world in another process."""
    from ada.envs.minecraft import MinecraftSimulator

    if isinstance(simulator, MinecraftSimulator):
        return WorldSpec("minecraft", (("problem", simulator.problem), ("check_station", simulator.check_station)))
    try:
        from ada.envs.alfred import AlfredSimulator
    except ImportError:  # pragma: no cover
        AlfredSimulator = None  # type: ignore[assignment]
    if AlfredSimulator is not None and isinstance(simulator, AlfredSimulator):
        payload: tuple[tuple[str, Any], ...] = (("scene", simulator.scene),
                                                ("alfworld_initial_cool", simulator.alfworld_initial_cool))
        if getattr(simulator, "macros", False):
            payload += (("macros", True),)
        return WorldSpec("alfred", payload)
    from ada.envs.pddl.simulator import PDDLSimulator

    if isinstance(simulator, PDDLSimulator):
        from ada.baselines.pddl_code import world_spec

        return world_spec(simulator)
    raise TypeError(f"no code API for simulator {type(simulator).__name__}")


def api_doc(api: str) -> str:
    """The API as Python stubs with docstrings (what the model is shown)."""
    cls = WORLDS[api]
    lines = [f"# {cls.__doc__.strip()}" if cls.__doc__ else ""]
    for title, names in (("Queries (read the current state)", cls.QUERIES),
                         ("Actions (change the state; raise ActionError when not possible)", cls.ACTIONS)):
        lines.append(f"# {title}")
        for n in names:
            fn = getattr(cls, n)
            sig = inspect.signature(fn)
            params = [p for p in sig.parameters.values() if p.name != "self"]
            text = ", ".join(str(p.replace(annotation=inspect.Parameter.empty)) for p in params)
            doc = " ".join((inspect.getdoc(fn) or "").split())
            lines.append(f"def {n}({text}):\n    \"\"\"{doc}\"\"\"")
    return "\n".join(l for l in lines if l)


__all__ = [
    "WORLDS", "ActionError", "ActionLimitExceeded", "AlfredWorld", "MinecraftWorld", "World", "WorldSpec",
    "api_doc", "make_world", "world_spec_for",
]
