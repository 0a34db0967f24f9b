"""The symbolic ALFRED simulator: ALFRED's object-interaction semantics on a parsed scene.

Primitive actions (``PlanStep``):

=====================  =====================================================================
``goto(L)``            teleport to location ``L`` (listed: every receptacle's location and the
                       location of every object in no receptacle; ``step`` also accepts the name
                       of a receptacle or an object and goes to where it is)
``pickup(O)``          hand empty, ``O`` pickupable, here, not inside a closed receptacle
``put(O, R)``          holding ``O``; ``R`` a receptacle here (opened if openable) or a receptacle
                       object here; ``canContain(class R, class O)``
``open(R)``/``close``  an openable receptacle here
``toggle_on(X)``       a toggleable object here (lamp, faucet) or a microwave here (door closed;
                       opening a running microwave switches it off, as in AI2-THOR)
``toggle_off(X)``      the same, switched on
``slice(O)``           holding a knife (class contains ``Knife``); ``O`` sliceable, unsliced, here
=====================  =====================================================================

With ``macros=True`` three more actions run ALFRED's expert procedures as one step, ending with the
object in the hand and the appliance closed and off: ``heat(O, Microwave)`` (open, put, close, on,
off, open, pick up, close), ``cool(O, Fridge)`` (open, put, close, open, pick up, close) and
``clean(O, SinkBasin)`` (put, faucet on, faucet off, pick up). They are off by default; they make the
reference domain's "holding the object at the appliance" operators refinable within the budget.

ALFRED's state rules: a microwave switched on heats everything inside any microwave; closing a
fridge cools everything inside any fridge; switching a faucet on cleans everything in its sink
basin (contents include objects inside receptacle objects in it). Slicing turns ``O`` into pieces:
piece 0 keeps ``O``'s name (so a plan written before the cut still names an object), pieces 1.. are
``O|<Class>Sliced_k``; all are sliced, none is hot, cold or clean. Lamps, faucets and microwaves
start off; receptacles start closed. An invalid action returns ``ok=False``, the unchanged state and
the reason.

States are small frozen values (a location index, the held object, one container code per object
and a few frozensets), so they hash fast; Φ (``abstract``) is cached per state.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType
from typing import Mapping, Sequence

from ada.core.env import StepOutcome
from ada.core.formula import Atom
from ada.core.problem import PlanStep
from ada.envs.alfred.scene import Scene, object_static_atoms, static_atoms_of_scene
from ada.envs.alfred.tables import is_knife, sliced_class
from ada.envs.alfred.vocabulary import AGENT
from ada.errors import SimulatorError

HELD = -1
ABSENT = -2  # a slice piece that does not exist yet
FREE = -3  # in no container: at the object's static location

ACTION_NAMES = ("goto", "pickup", "put", "open", "close", "toggle_on", "toggle_off", "slice")
MACRO_NAMES = ("heat", "cool", "clean")
_MACRO_APPLIANCE = {"heat": "Microwave", "cool": "Fridge", "clean": "SinkBasin"}


@dataclass(frozen=True, slots=True)
class AlfredState:
    agent: int  # location index
    held: int  # object index, or -1
    where: tuple[int, ...]  # per object: receptacle index, R + object index, HELD, ABSENT or FREE
    opened: frozenset[int] = frozenset()  # receptacle indices
    on: frozenset[int] = frozenset()  # toggled-on objects
    on_receptacles: frozenset[int] = frozenset()  # switched-on microwaves
    hot: frozenset[int] = frozenset()
    cold: frozenset[int] = frozenset()
    clean: frozenset[int] = frozenset()
    sliced: frozenset[int] = frozenset()


@dataclass(frozen=True, slots=True)
class _View:
    """Derived per-state facts: for each object its location, base receptacle, direct container
    object and whether a closed receptacle hides it (-1 = none)."""

    loc: tuple[int, ...]
    base: tuple[int, ...]
    outer: tuple[int, ...]
    hidden: tuple[bool, ...]
    here: tuple[int, ...]  # visible active objects at the agent's location, by index


class AlfredSimulator:
    """``ada.core.env.Simulator`` over ``AlfredState`` for one scene."""

    def __init__(self, scene: Scene, *, alfworld_initial_cool: bool = False, macros: bool = False,
                 cache_size: int = 2048):
        self.scene = scene
        self.alfworld_initial_cool = alfworld_initial_cool
        self.macros = macros
        self.locations: tuple[str, ...] = tuple(sorted(set(scene.locations) | {scene.agent_start}))
        self._loc = {n: i for i, n in enumerate(self.locations)}
        recs = scene.receptacles
        self.R = len(recs)
        self.rec_names = tuple(r.name for r in recs)
        self._rec = {n: i for i, n in enumerate(self.rec_names)}
        self.rec_cls = tuple(r.cls for r in recs)
        self.rec_loc = tuple(self._loc[r.location] for r in recs)
        self.rec_openable = tuple(r.openable for r in recs)
        objs = scene.objects
        self.N = len(objs)
        self.obj_names = tuple(o.name for o in objs)
        self._obj = {n: i for i, n in enumerate(self.obj_names)}
        self.obj_cls = tuple(o.cls for o in objs)
        self.obj_sliced_cls = tuple(o.cls if o.kind == "piece" else sliced_class(o.cls) for o in objs)
        self.obj_static_loc = tuple(self._loc[o.location] if o.location in self._loc else -1 for o in objs)
        self.pickupable = tuple(o.has("pickupable") for o in objs)
        self.recobj = tuple(o.has("isReceptacleObject") for o in objs)
        self.sliceable = tuple(o.has("sliceable") for o in objs)
        self.toggleable = tuple(o.has("toggleable") for o in objs)
        self.is_piece = tuple(o.kind == "piece" for o in objs)
        self.pieces_of: tuple[tuple[int, ...], ...] = tuple(
            tuple(self._obj[p] for p in scene.pieces(o.name)) if o.has("sliceable") and o.kind != "piece" else ()
            for o in objs
        )
        self.faucet_basin = tuple(self._rec[o.parent] if o.kind == "faucet" and o.parent in self._rec else -1 for o in objs)
        self.can_contain = scene.can_contain
        self.fridges = tuple(i for i, c in enumerate(self.rec_cls) if c == "Fridge")
        self.microwaves = frozenset(i for i, c in enumerate(self.rec_cls) if c == "Microwave")
        self.recs_at: dict[int, tuple[int, ...]] = {}
        for i, l in enumerate(self.rec_loc):
            self.recs_at.setdefault(l, ())
            self.recs_at[l] += (i,)
        targets = set(self.rec_loc) | {l for i, l in enumerate(self.obj_static_loc) if l >= 0 and not self.is_piece[i]}
        self.goto_targets: tuple[int, ...] = tuple(sorted(targets, key=lambda i: self.locations[i]))
        self._goto_set = frozenset(self.goto_targets)

        # atoms
        self._static = static_atoms_of_scene(scene)
        self._piece_static = {i: object_static_atoms(objs[i]) for i in range(self.N) if self.is_piece[i]}
        self._atoms: dict[tuple, Atom] = {}
        self._view = lru_cache(maxsize=cache_size)(self._compute_view)
        self._abstract = lru_cache(maxsize=cache_size)(self._compute_abstract)
        self._objects_cache: dict[frozenset[int], Mapping[str, str]] = {}
        self._initial = self._make_initial()

    # ------------------------------------------------------------------ protocol

    def initial_state(self) -> AlfredState:
        return self._initial

    def actions(self, state: AlfredState) -> Sequence[PlanStep]:
        v = self._view(state)
        here_recs = self.recs_at.get(state.agent, ())
        cands: list[tuple[str, tuple[int, ...]]] = []
        for r in here_recs:
            cands += [("open", (r,)), ("close", (r,))]
        for o in v.here:
            cands.append(("pickup", (o,)))
        if state.held >= 0:
            for r in here_recs:
                cands.append(("put_r", (state.held, r)))
            for o in v.here:
                cands.append(("put_o", (state.held, o)))
        for o in v.here:
            cands += [("toggle_on", (o,)), ("toggle_off", (o,))]
        for r in here_recs:
            if r in self.microwaves:
                cands += [("toggle_on_r", (r,)), ("toggle_off_r", (r,))]
        if state.held >= 0 and is_knife(self.obj_cls[state.held]):
            for o in v.here:
                cands.append(("slice", (o,)))
        out = [self._to_step(k, a) for k, a in cands if self._check(state, v, k, a) is None]
        if self.macros and state.held >= 0:
            for name in MACRO_NAMES:
                for r in here_recs:
                    if self.rec_cls[r] == _MACRO_APPLIANCE[name] and not isinstance(self._macro(state, name, state.held, r), str):
                        out.append(PlanStep(name, (self.obj_names[state.held], self.rec_names[r])))
        out += [PlanStep("goto", (self.locations[l],)) for l in self.goto_targets if l != state.agent]
        return out

    def step(self, state: AlfredState, action: PlanStep) -> StepOutcome[AlfredState]:
        if self.macros and action.action in MACRO_NAMES:
            if len(action.args) != 2 or action.args[0] not in self._obj or action.args[1] not in self._rec:
                return StepOutcome(False, state, f"{action.action} takes an object and a receptacle")
            out = self._macro(state, action.action, self._obj[action.args[0]], self._rec[action.args[1]])
            return StepOutcome(False, state, out) if isinstance(out, str) else StepOutcome(True, out)
        try:
            kind, args = self._resolve(state, action)
        except _Invalid as e:
            return StepOutcome(False, state, str(e))
        v = self._view(state)
        reason = self._check(state, v, kind, args)
        if reason is not None:
            return StepOutcome(False, state, reason)
        return StepOutcome(True, self._apply(state, v, kind, args))

    def abstract(self, state: AlfredState) -> frozenset[Atom]:
        return self._abstract(state)

    def objects(self, state: AlfredState | None = None) -> Mapping[str, str]:
        state = state if state is not None else self._initial
        active = frozenset(i for i in range(self.N) if self.is_piece[i] and state.where[i] != ABSENT)
        got = self._objects_cache.get(active)
        if got is None:
            got = {AGENT: "agent"}
            got.update((l, "location") for l in self.locations)
            got.update((r, "receptacle") for r in self.rec_names)
            got.update((self.obj_names[i], "object") for i in range(self.N) if not self.is_piece[i] or i in active)
            got.update(self.scene.type_constants())
            got = self._objects_cache[active] = MappingProxyType(got)
        return got

    def _macro(self, s: AlfredState, name: str, o: int, r: int) -> AlfredState | str:
        """ALFRED's expert procedure for heat / cool / clean as one action (``macros=True``):
        the final state or the reason it fails. Ends holding ``o``, the appliance closed and off."""
        if s.held != o:
            return f"{name}: not holding {self.obj_names[o]}"
        if self.rec_cls[r] != _MACRO_APPLIANCE[name]:
            return f"{name} needs a {_MACRO_APPLIANCE[name]}, {self.rec_names[r]} is a {self.rec_cls[r]}"
        seq: list[tuple[str, tuple[int, ...]]] = []
        if name in ("heat", "cool"):
            if r not in s.opened:
                seq.append(("open", (r,)))
            seq += [("put_r", (o, r)), ("close", (r,))]
            if name == "heat":
                seq += [("toggle_on_r", (r,)), ("toggle_off_r", (r,))]
            seq += [("open", (r,)), ("pickup", (o,)), ("close", (r,))]
        else:
            faucets = [i for i in range(self.N) if self.faucet_basin[i] == r]
            if not faucets:
                return f"clean: {self.rec_names[r]} has no faucet"
            f = faucets[0]
            seq.append(("put_r", (o, r)))
            if f in s.on:
                seq.append(("toggle_off", (f,)))
            seq += [("toggle_on", (f,)), ("toggle_off", (f,)), ("pickup", (o,))]
        for kind, args in seq:
            v = self._view(s)
            reason = self._check(s, v, kind, args)
            if reason is not None:
                return f"{name}: {reason}"
            s = self._apply(s, v, kind, args)
        return s

    # ------------------------------------------------------------------ helpers (public)

    def object_index(self, name: str) -> int:
        return self._obj[name]

    def receptacle_index(self, name: str) -> int:
        return self._rec[name]

    def location_of(self, state: AlfredState, name: str) -> str | None:
        """Where a receptacle or object is now (None for a held or absent object)."""
        if name in self._rec:
            return self.locations[self.rec_loc[self._rec[name]]]
        if name in self._obj:
            l = self._view(state).loc[self._obj[name]]
            return self.locations[l] if l >= 0 else None
        if name in self._loc:
            return name
        return None

    def holding(self, state: AlfredState) -> str | None:
        return self.obj_names[state.held] if state.held >= 0 else None

    def container_of(self, state: AlfredState, name: str) -> str | None:
        c = state.where[self._obj[name]]
        if 0 <= c < self.R:
            return self.rec_names[c]
        if c >= self.R:
            return self.obj_names[c - self.R]
        return None

    def contents(self, state: AlfredState, receptacle: str) -> tuple[str, ...]:
        r = self._rec[receptacle]
        v = self._view(state)
        return tuple(self.obj_names[i] for i in range(self.N) if v.base[i] == r)

    def describe(self, state: AlfredState) -> str:
        held = self.holding(state) or "nothing"
        return f"at {self.locations[state.agent]}, holding {held}"

    # ------------------------------------------------------------------ internals

    def _make_initial(self) -> AlfredState:
        where = [FREE] * self.N
        for i in range(self.N):
            if self.is_piece[i]:
                where[i] = ABSENT
        for obj, cont in self.scene.containers:
            i = self._obj[obj]
            if cont in self._rec:
                where[i] = self._rec[cont]
            elif cont in self._obj:
                where[i] = self.R + self._obj[cont]
            else:
                raise SimulatorError(f"{obj}: unknown container {cont}")
        cold = frozenset(self._obj[o] for o in self.scene.alfworld_cool if o in self._obj) if self.alfworld_initial_cool else frozenset()
        return AlfredState(self._loc[self.scene.agent_start], HELD, tuple(where), cold=cold)

    def _compute_view(self, state: AlfredState) -> _View:
        N, R, where = self.N, self.R, state.where
        loc = [-1] * N
        base = [-1] * N
        outer = [-1] * N
        hidden = [False] * N
        opened = state.opened
        for i in range(N):
            c = where[i]
            if c == ABSENT or c == HELD:
                continue
            last = i
            depth = 0
            while c >= R and depth <= N:
                m = c - R
                if outer[i] < 0:
                    outer[i] = m
                last = m
                c = where[m]
                depth += 1
            if c >= 0:
                base[i] = c
                loc[i] = self.rec_loc[c]
                hidden[i] = self.rec_openable[c] and c not in opened
            elif c == FREE:
                loc[i] = self.obj_static_loc[last]
            # c == HELD: inside the held object: no location
        here = tuple(i for i in range(N) if loc[i] == state.agent and loc[i] >= 0 and not hidden[i])
        return _View(tuple(loc), tuple(base), tuple(outer), tuple(hidden), here)

    def _cls(self, state: AlfredState, i: int) -> str:
        return self.obj_sliced_cls[i] if i in state.sliced else self.obj_cls[i]

    def _to_step(self, kind: str, args: tuple[int, ...]) -> PlanStep:
        if kind == "goto":
            return PlanStep("goto", (self.locations[args[0]],))
        if kind in ("open", "close", "toggle_on_r", "toggle_off_r"):
            return PlanStep(kind.removesuffix("_r"), (self.rec_names[args[0]],))
        if kind == "put_r":
            return PlanStep("put", (self.obj_names[args[0]], self.rec_names[args[1]]))
        if kind == "put_o":
            return PlanStep("put", (self.obj_names[args[0]], self.obj_names[args[1]]))
        return PlanStep(kind, tuple(self.obj_names[a] for a in args))

    def _resolve(self, state: AlfredState, action: PlanStep) -> tuple[str, tuple[int, ...]]:
        name, args = action.action, action.args
        arity = {"goto": 1, "pickup": 1, "put": 2, "open": 1, "close": 1, "toggle_on": 1, "toggle_off": 1, "slice": 1}
        if name not in arity:
            raise _Invalid(f"unknown action {name!r}")
        if len(args) != arity[name]:
            raise _Invalid(f"{name} takes {arity[name]} argument(s), got {len(args)}")
        if name == "goto":
            target = args[0]
            if target in self._loc:
                return "goto", (self._loc[target],)
            where = self.location_of(state, target) if (target in self._rec or target in self._obj) else None
            if where is None:
                raise _Invalid(f"cannot go to {target}: no such location, receptacle or placed object")
            return "goto", (self._loc[where],)
        if name in ("open", "close"):
            if args[0] not in self._rec:
                raise _Invalid(f"{args[0]} is not a receptacle")
            return name, (self._rec[args[0]],)
        if name in ("toggle_on", "toggle_off"):
            if args[0] in self._rec:
                return name + "_r", (self._rec[args[0]],)
            if args[0] in self._obj:
                return name, (self._obj[args[0]],)
            raise _Invalid(f"unknown thing {args[0]}")
        if name == "put":
            if args[0] not in self._obj:
                raise _Invalid(f"unknown object {args[0]}")
            if args[1] in self._rec:
                return "put_r", (self._obj[args[0]], self._rec[args[1]])
            if args[1] in self._obj:
                return "put_o", (self._obj[args[0]], self._obj[args[1]])
            raise _Invalid(f"unknown receptacle {args[1]}")
        if args[0] not in self._obj:
            raise _Invalid(f"unknown object {args[0]}")
        return name, (self._obj[args[0]],)

    def _check(self, s: AlfredState, v: _View, kind: str, a: tuple[int, ...]) -> str | None:
        """None if the action is valid in ``s``, else the reason."""
        if kind == "goto":
            l = a[0]
            if l not in self._goto_set:
                return f"{self.locations[l]} is not the location of any receptacle or object"
            if l == s.agent:
                return f"already at {self.locations[l]}"
            return None
        if kind in ("open", "close", "toggle_on_r", "toggle_off_r", "put_r"):
            r = a[-1]
            rn = self.rec_names[r]
            if self.rec_loc[r] != s.agent:
                return f"{rn} is not here"
            if kind == "open":
                if not self.rec_openable[r]:
                    return f"{rn} cannot be opened"
                return f"{rn} is already open" if r in s.opened else None
            if kind == "close":
                if not self.rec_openable[r]:
                    return f"{rn} cannot be closed"
                return None if r in s.opened else f"{rn} is already closed"
            if kind in ("toggle_on_r", "toggle_off_r"):
                if r not in self.microwaves:
                    return f"{rn} cannot be switched on or off"
                if kind == "toggle_on_r":
                    if r in s.on_receptacles:
                        return f"{rn} is already on"
                    if r in s.opened:
                        return f"{rn} is open (close it before switching it on)"
                    return None
                return None if r in s.on_receptacles else f"{rn} is already off"
            o = a[0]
            if s.held != o:
                return f"not holding {self.obj_names[o]}"
            if self.rec_openable[r] and r not in s.opened:
                return f"{rn} is closed"
            if (self.rec_cls[r], self._cls(s, o)) not in self.can_contain:
                return f"a {self.rec_cls[r]} cannot contain a {self._cls(s, o)}"
            return None
        # object-targeted actions
        o = a[-1]
        on = self.obj_names[o]
        if s.where[o] == ABSENT:
            return f"{on} does not exist (yet)"
        if kind == "put_o":
            h = a[0]
            if s.held != h:
                return f"not holding {self.obj_names[h]}"
            if o == h:
                return f"cannot put {on} into itself"
            if not self.recobj[o]:
                return f"{on} is not a receptacle object"
        elif o == s.held:
            return f"{on} is in the hand" if kind != "pickup" else f"already holding {on}"
        if v.loc[o] != s.agent:
            return f"{on} is not here"
        if v.hidden[o]:
            return f"{on} is inside a closed receptacle"
        if kind == "put_o":
            if (self.obj_cls[o], self._cls(s, a[0])) not in self.can_contain:
                return f"a {self.obj_cls[o]} cannot contain a {self._cls(s, a[0])}"
            return None
        if kind == "pickup":
            if s.held >= 0:
                return f"the hand holds {self.obj_names[s.held]}"
            if not self.pickupable[o]:
                return f"{on} cannot be picked up"
            return None
        if kind in ("toggle_on", "toggle_off"):
            if not self.toggleable[o]:
                return f"{on} cannot be switched on or off"
            if kind == "toggle_on":
                return f"{on} is already on" if o in s.on else None
            return None if o in s.on else f"{on} is already off"
        if kind == "slice":
            if s.held < 0 or not is_knife(self.obj_cls[s.held]):
                return "slicing needs a knife in the hand"
            if not self.sliceable[o]:
                return f"{on} cannot be sliced"
            if o in s.sliced:
                return f"{on} is already sliced"
            return None
        return f"unknown action {kind}"

    def _contents(self, s: AlfredState, v: _View, recs) -> frozenset[int]:
        return frozenset(i for i in range(self.N) if v.base[i] in recs and s.where[i] != ABSENT)

    def _apply(self, s: AlfredState, v: _View, kind: str, a: tuple[int, ...]) -> AlfredState:
        if kind == "goto":
            return _replace(s, agent=a[0])
        if kind == "open":  # opening a running microwave switches it off (AI2-THOR)
            return _replace(s, opened=s.opened | {a[0]}, on_receptacles=s.on_receptacles - {a[0]})
        if kind == "close":
            r = a[0]
            new = _replace(s, opened=s.opened - {r})
            if self.rec_cls[r] == "Fridge":
                nv = self._view(new)
                new = _replace(new, cold=new.cold | self._contents(new, nv, set(self.fridges)))
            return new
        if kind == "toggle_on_r":
            new = _replace(s, on_receptacles=s.on_receptacles | {a[0]})
            return _replace(new, hot=new.hot | self._contents(new, v, self.microwaves))
        if kind == "toggle_off_r":
            return _replace(s, on_receptacles=s.on_receptacles - {a[0]})
        if kind == "toggle_on":
            o = a[0]
            new = _replace(s, on=s.on | {o})
            b = self.faucet_basin[o]
            if b >= 0:
                new = _replace(new, clean=new.clean | self._contents(new, v, {b}))
            return new
        if kind == "toggle_off":
            return _replace(s, on=s.on - {a[0]})
        if kind == "pickup":
            o = a[0]
            where = list(s.where)
            where[o] = HELD
            return _replace(s, held=o, where=tuple(where))
        if kind in ("put_r", "put_o"):
            o, t = a
            where = list(s.where)
            where[o] = t if kind == "put_r" else self.R + t
            return _replace(s, held=HELD, where=tuple(where))
        if kind == "slice":
            o = a[0]
            where = list(s.where)
            pieces = self.pieces_of[o]
            for p in pieces:
                where[p] = s.where[o]
            return _replace(
                s, where=tuple(where), sliced=s.sliced | {o} | set(pieces),
                hot=s.hot - {o}, cold=s.cold - {o}, clean=s.clean - {o},
            )
        raise SimulatorError(f"unknown action kind {kind}")

    def _atom(self, pred: str, *args: str) -> Atom:
        key = (pred, *args)
        a = self._atoms.get(key)
        if a is None:
            a = self._atoms[key] = Atom(pred, args)
        return a

    def _compute_abstract(self, s: AlfredState) -> frozenset[Atom]:
        v = self._view(s)
        A = self._atom
        names = self.obj_names
        out = [A("atLocation", AGENT, self.locations[s.agent])]
        if s.held >= 0:
            out.append(A("holds", AGENT, names[s.held]))
            out.append(A("holdsAny", AGENT))
            if self.recobj[s.held]:
                out.append(A("holdsAnyReceptacleObject", AGENT))
        extra: set[Atom] = set()
        for i in range(self.N):
            if s.where[i] == ABSENT:
                continue
            n = names[i]
            if v.loc[i] >= 0:
                out.append(A("objectAtLocation", n, self.locations[v.loc[i]]))
            if v.base[i] >= 0:
                out.append(A("inReceptacle", n, self.rec_names[v.base[i]]))
            if v.outer[i] >= 0:
                out.append(A("inReceptacleObject", n, names[v.outer[i]]))
            if self.is_piece[i]:
                extra |= self._piece_static[i]
        for r in s.opened:
            out.append(A("opened", self.rec_names[r]))
        for o in s.on:
            out.append(A("isOn", names[o]))
            out.append(A("isToggled", names[o]))
        for pred, group in (("isHot", s.hot), ("isCool", s.cold), ("isClean", s.clean), ("isSliced", s.sliced)):
            for o in group:
                if s.where[o] != ABSENT:
                    out.append(A(pred, names[o]))
        return self._static.union(out, extra)


class _Invalid(Exception):
    pass


def _replace(s: AlfredState, **changes) -> AlfredState:
    fields = {
        "agent": s.agent, "held": s.held, "where": s.where, "opened": s.opened, "on": s.on,
        "on_receptacles": s.on_receptacles, "hot": s.hot, "cold": s.cold, "clean": s.clean,
        "sliced": s.sliced,
    }
    fields.update(changes)
    return AlfredState(**fields)
