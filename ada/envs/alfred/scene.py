"""A real ALFRED scene as frozen data: read from ALFWorld's ``initial_state.pddl``, plus the
simulator's completions (faucets, slice pieces, containment), with a compact JSON form.

Reading: the file is parsed with ``ada.pddl.parse_problem`` (which reports file, line and column on
malformed text); facts that name undeclared things and receptacles without a location are
``ParseError``s naming the file and the line. Then:

* every thing gets its ALFRED class (``objectType``/``receptacleType`` minus ``Type``; faucets,
  which ALFWorld declares with no facts at all, get ``Faucet`` from their id);
* each faucet is attached to its closest ``SinkBasin`` (ALFRED's own rule for which basin a faucet
  cleans) and placed at that basin's location; a basin with no faucet gets a synthetic one
  ``<basin>|Faucet``;
* containment becomes one direct container per object: an ``inReceptacleObject`` parent if it is a
  pickupable-in-receptacle-object fact without cycles, else the object's receptacle (ALFRED lists
  every receptacle an object touches, e.g. a pan on a burner *and* the counter: an openable one
  wins, so a closed safe on a dresser keeps its contents hidden; then the one at the object's own
  location; then the first by name); objects in no receptacle stay at their ``objectAtLocation``;
* every sliceable object of a class in ``SLICE_PIECES`` gets its future pieces
  ``<id>|<Class>Sliced_k`` for k >= 1 (piece 0 is the object itself, see ``simulator``);
* ``canContain`` becomes a class-level relation: ALFWorld's facts, ALFRED's
  ``VAL_RECEPTACLE_OBJECTS`` (which adds the sliced classes) and knives anywhere (ALFRED's expert
  stores knives in fridges, microwaves, cabinets and bins, which neither table lists).

ALFWorld's initial ``isCool`` facts (objects that start in the fridge) are kept in
``alfworld_cool`` but are not state: ALFRED marks an object cold only when a fridge is closed with
it inside.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from ada.core.formula import Atom
from ada.core.problem import Problem
from ada.envs.alfred.ids import decode_name, distance, encode_id, name_class, position
from ada.envs.alfred.tables import SLICE_PIECES, AlfredTables, is_knife, load_tables, sliced_class
from ada.envs.alfred.vocabulary import AGENT
from ada.errors import ParseError
from ada.io.files import read_text

SCHEMA = "ada.alfred.scene/1"

FLAG_PREDICATES = ("pickupable", "isReceptacleObject", "cleanable", "heatable", "coolable", "sliceable", "toggleable")


@dataclass(frozen=True, slots=True)
class ReceptacleSpec:
    name: str
    cls: str
    location: str
    openable: bool = False


@dataclass(frozen=True, slots=True)
class ObjectSpec:
    """An object. ``kind`` is ``object`` (ALFWorld's), ``faucet`` or ``piece`` (a future slice).

    ``location`` is the static location of an object in no container (a floor lamp, a faucet);
    ``parent`` is a piece's sliced object or a faucet's sink basin.
    """

    name: str
    cls: str
    kind: str = "object"
    flags: frozenset[str] = frozenset()
    location: str | None = None
    parent: str | None = None

    @property
    def otype(self) -> str:
        """The vocabulary type constant Φ states for it (a piece keeps its parent's: ``TomatoType``)."""
        base = self.cls
        for suffix in ("Sliced", "Cracked"):
            if self.kind == "piece" and base.endswith(suffix):
                base = base[: -len(suffix)]
        return f"{base}Type"

    def has(self, flag: str) -> bool:
        return flag in self.flags


@dataclass(frozen=True)
class Scene:
    """The static part of one trial's world. Object order is by name; pieces follow the objects."""

    trial: str  # split/descriptor/trial
    agent_start: str
    locations: tuple[str, ...]
    receptacles: tuple[ReceptacleSpec, ...]
    objects: tuple[ObjectSpec, ...]
    containers: tuple[tuple[str, str], ...]  # (object, direct container) initially
    can_contain: frozenset[tuple[str, str]]  # (container class, object class)
    alfworld_cool: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    source: str = field(default="", compare=False)

    @cached_property
    def object_by_name(self) -> dict[str, ObjectSpec]:
        return {o.name: o for o in self.objects}

    @cached_property
    def receptacle_by_name(self) -> dict[str, ReceptacleSpec]:
        return {r.name: r for r in self.receptacles}

    def faucets(self) -> tuple[tuple[str, str], ...]:
        return tuple((o.name, o.parent or "") for o in self.objects if o.kind == "faucet")

    def pieces(self, parent: str) -> tuple[str, ...]:
        return tuple(o.name for o in self.objects if o.kind == "piece" and o.parent == parent)

    def type_constants(self) -> tuple[tuple[str, str], ...]:
        """Every (constant, otype|rtype) Φ can mention for this scene, sorted."""
        out = {(o.otype, "otype") for o in self.objects}
        out |= {(f"{r.cls}Type", "rtype") for r in self.receptacles}
        return tuple(sorted(out))

    def to_json(self) -> dict:
        return scene_to_json(self)


# ------------------------------------------------------------------------------------------ reading


def _line_of(text: str, needle: str) -> int:
    i = text.find(needle)
    return text.count("\n", 0, i) + 1 if i >= 0 else 0


def _fail(msg: str, source: str, text: str, needle: str) -> ParseError:
    return ParseError(msg, line=_line_of(text, needle), column=1, text=needle[:80], source=source)


def parse_scene(
    text: str,
    trial: str = "",
    source: str = "",
    tables: AlfredTables | None = None,
) -> Scene:
    """Read one ``initial_state.pddl``. ``tables`` default: the shared ALFRED constants."""
    from ada.pddl import parse_problem

    tables = tables if tables is not None else load_tables()
    problem = parse_problem(text, source=source)
    return scene_from_problem(problem, text, trial, source, tables)


def scene_from_problem(problem: Problem, text: str, trial: str, source: str, tables: AlfredTables) -> Scene:
    kinds = {o.name: o.type for o in problem.objects}
    facts: dict[str, list[tuple[str, ...]]] = {}
    for atom in sorted(problem.init):
        for a in atom.args:
            if a not in kinds:
                raise _fail(f"fact {atom.to_pddl()} names undeclared {a!r}", source, text, f"({atom.predicate} {' '.join(atom.args)}")
        facts.setdefault(atom.predicate, []).append(atom.args)

    def unary(pred: str) -> set[str]:
        return {a[0] for a in facts.get(pred, ()) if len(a) == 1}

    def binary(pred: str) -> list[tuple[str, str]]:
        return [(a[0], a[1]) for a in facts.get(pred, ()) if len(a) == 2]

    notes: list[str] = []
    agent_locs = [l for a, l in binary("atLocation") if a == AGENT]
    if len(agent_locs) != 1:
        raise _fail(f"expected one (atLocation {AGENT} ...), found {len(agent_locs)}", source, text, "(atLocation")
    locations = tuple(sorted(n for n, t in kinds.items() if t == "location"))

    # receptacles
    rtypes = dict(binary("receptacleType"))
    rlocs: dict[str, str] = {}
    for r, l in binary("receptacleAtLocation"):
        rlocs.setdefault(r, l)
    openable = unary("openable")
    receptacles: list[ReceptacleSpec] = []
    for name in sorted(n for n, t in kinds.items() if t == "receptacle"):
        if name not in rlocs:
            raise _fail(f"receptacle {name} has no receptacleAtLocation", source, text, name)
        cls = rtypes[name][:-4] if name in rtypes else name_class(name)
        # ALFWorld omits ``openable`` for some drawers and cabinets that ALFRED's expert opens
        receptacles.append(ReceptacleSpec(name, cls, rlocs[name], name in openable or cls in tables.openable))
    rec_by_name = {r.name: r for r in receptacles}

    # objects
    otypes = dict(binary("objectType"))
    olocs: dict[str, str] = {}
    for o, l in binary("objectAtLocation"):
        olocs.setdefault(o, l)
    flag_sets = {p: unary(p) for p in FLAG_PREDICATES}
    mentioned = {a for atom in problem.init for a in atom.args}
    object_names = []
    for n in sorted(n for n, t in kinds.items() if t == "object"):
        # ALFWorld also declares every class name (``Candle - object``) as an object with no facts
        if n in mentioned or position(n) is not None:
            object_names.append(n)
    dropped = sum(1 for t in kinds.values() if t == "object") - len(object_names)
    if dropped:
        notes.append(f"dropped {dropped} declared objects with no id and no facts (class names)")

    def cls_of(name: str) -> str:
        return otypes[name][:-4] if name in otypes else name_class(name)

    # containment
    in_rec: dict[str, list[str]] = {}
    for o, r in binary("inReceptacle"):
        if o in kinds and kinds[o] == "object" and r in rec_by_name:
            in_rec.setdefault(o, []).append(r)
    parent_obj: dict[str, str] = {}
    for inner, outer in sorted(binary("inReceptacleObject")):
        ok = (
            inner != outer
            and kinds.get(inner) == kinds.get(outer) == "object"
            and outer in flag_sets["isReceptacleObject"]
            and inner in flag_sets["pickupable"]
            and inner not in parent_obj
        )
        chain, x = set(), outer
        while ok and x in parent_obj:
            x = parent_obj[x]
            if x == inner or x in chain:
                ok = False
            chain.add(x)
        if ok and x == inner:
            ok = False
        if ok:
            parent_obj[inner] = outer
        else:
            notes.append(f"ignored (inReceptacleObject {inner} {outer})")

    containers: dict[str, str] = {}
    for o in object_names:
        if o in parent_obj:
            containers[o] = parent_obj[o]
        elif o in in_rec:
            cands = sorted(
                set(in_rec[o]),
                key=lambda r: (not rec_by_name[r].openable, rec_by_name[r].location != olocs.get(o), r),
            )
            containers[o] = cands[0]
            if len(cands) > 1:
                notes.append(f"{o} is in {len(cands)} receptacles; kept {cands[0]}")

    # faucets: closest sink basin (ALFRED's rule), synthetic ones for basins without any
    basins = [r for r in receptacles if r.cls == "SinkBasin"]
    faucet_of: dict[str, str] = {}
    for o in object_names:
        if cls_of(o) == "Faucet" and basins:
            p = position(o)
            if p is None:
                continue
            best = min(basins, key=lambda b: (distance(p, position(b.name) or p), b.name))
            faucet_of[o] = best.name
    synthetic: list[str] = []
    for b in basins:
        if b.name not in faucet_of.values():
            f = encode_id(decode_name(b.name) + "|Faucet")
            synthetic.append(f)
            faucet_of[f] = b.name
            notes.append(f"synthetic faucet {f} for {b.name}")

    objects: list[ObjectSpec] = []
    for o in object_names + sorted(synthetic):
        cls = cls_of(o) if o in kinds else "Faucet"
        flags = {p for p in FLAG_PREDICATES if o in flag_sets[p]}
        if cls in tables.toggleable:
            flags.add("toggleable")
        if cls == "Faucet":
            basin = faucet_of.get(o)
            flags.add("toggleable")
            loc = rec_by_name[basin].location if basin else olocs.get(o)
            objects.append(ObjectSpec(o, cls, "faucet" if basin else "object", frozenset(flags), loc, basin))
            continue
        loc = None if o in containers else olocs.get(o)
        objects.append(ObjectSpec(o, cls, "object", frozenset(flags), loc))

    # future slice pieces (piece 0 is the object itself)
    pieces: list[ObjectSpec] = []
    for spec in objects:
        if spec.kind == "object" and spec.has("sliceable") and spec.cls in SLICE_PIECES:
            scls = sliced_class(spec.cls)
            pflags = {"pickupable", "sliceable"}
            pflags |= {f for f, table in (("heatable", tables.heatable), ("coolable", tables.coolable),
                                          ("cleanable", tables.cleanable)) if scls in table}
            for k in range(1, SLICE_PIECES[spec.cls]):
                name = encode_id(f"{decode_name(spec.name)}|{scls}_{k}")
                pieces.append(ObjectSpec(name, scls, "piece", frozenset(pflags), spec.location, spec.name))
    objects.extend(pieces)

    # class-level canContain
    container_classes = {r.cls for r in receptacles} | {o.cls for o in objects if o.has("isReceptacleObject")}
    object_classes = {o.cls for o in objects} | {sliced_class(o.cls) for o in objects if o.has("sliceable")}
    pairs = {(r[:-4], o[:-4]) for r, o in binary("canContain")}
    pairs |= tables.can_contain_pairs()
    pairs |= {(c, k) for c in container_classes for k in object_classes if is_knife(k)}
    can_contain = frozenset((c, o) for c, o in pairs if c in container_classes and o in object_classes)

    cool = tuple(sorted(a[0] for a in facts.get("isCool", ()) if a and a[0] in kinds))
    return Scene(
        trial=trial,
        agent_start=agent_locs[0],
        locations=locations,
        receptacles=tuple(receptacles),
        objects=tuple(objects),
        containers=tuple(sorted(containers.items())),
        can_contain=can_contain,
        alfworld_cool=cool,
        notes=tuple(notes),
        source=source,
    )


def load_scene(path: str | os.PathLike, trial: str = "", tables: AlfredTables | None = None) -> Scene:
    p = Path(path)
    return parse_scene(read_text(p, "scene"), trial=trial, source=str(p), tables=tables)


# ------------------------------------------------------------------------------------------ JSON


def scene_to_json(scene: Scene) -> dict:
    """The compact JSON form (schema ``ada.alfred.scene/1``, documented in docs/alfred.md)."""
    return {
        "schema": SCHEMA,
        "trial": scene.trial,
        "agent_start": scene.agent_start,
        "locations": list(scene.locations),
        "receptacles": [[r.name, r.cls, r.location, int(r.openable)] for r in scene.receptacles],
        "objects": [
            [o.name, o.cls, o.kind, sorted(o.flags), o.location, o.parent] for o in scene.objects
        ],
        "containers": [list(c) for c in scene.containers],
        "can_contain": sorted([list(p) for p in scene.can_contain]),
        "alfworld_cool": list(scene.alfworld_cool),
        "notes": list(scene.notes),
    }


def scene_from_json(data: dict | str) -> Scene:
    if isinstance(data, str):
        data = json.loads(data)
    if data.get("schema") != SCHEMA:
        raise ParseError(f"not an ALFRED scene (schema {data.get('schema')!r}, expected {SCHEMA!r})")
    return Scene(
        trial=data["trial"],
        agent_start=data["agent_start"],
        locations=tuple(data["locations"]),
        receptacles=tuple(ReceptacleSpec(n, c, l, bool(o)) for n, c, l, o in data["receptacles"]),
        objects=tuple(
            ObjectSpec(n, c, k, frozenset(f), loc, par) for n, c, k, f, loc, par in data["objects"]
        ),
        containers=tuple((a, b) for a, b in data["containers"]),
        can_contain=frozenset((a, b) for a, b in data["can_contain"]),
        alfworld_cool=tuple(data.get("alfworld_cool", ())),
        notes=tuple(data.get("notes", ())),
    )


def static_atoms_of_scene(scene: Scene) -> frozenset[Atom]:
    """Facts that never change: types, locations of receptacles, property flags (pieces excluded)."""
    out: set[Atom] = set()
    for r in scene.receptacles:
        out.add(Atom("receptacleType", (r.name, f"{r.cls}Type")))
        out.add(Atom("receptacleAtLocation", (r.name, r.location)))
        if r.openable:
            out.add(Atom("openable", (r.name,)))
    for o in scene.objects:
        if o.kind != "piece":
            out |= object_static_atoms(o)
    return frozenset(out)


def object_static_atoms(o: ObjectSpec) -> frozenset[Atom]:
    out = {Atom("objectType", (o.name, o.otype))}
    for f in ("isReceptacleObject", "cleanable", "heatable", "coolable", "toggleable", "sliceable"):
        if o.has(f):
            out.add(Atom(f, (o.name,)))
    return frozenset(out)
