"""A small hand-written kitchen in ALFWorld's ``initial_state.pddl`` format, with its own ALFRED
tables: lets tests and examples exercise the reader and the simulator without the shared data.

Counter (with an apple, a knife and a butter knife) and a closed cabinet (a mug with a fork in it)
share one location; a closed fridge holds a tomato; a microwave; a sink basin whose faucet ALFWorld
leaves without facts; a dining table with a book and a floor lamp beside it.
"""

from __future__ import annotations

from ada.envs.alfred.scene import Scene, parse_scene
from ada.envs.alfred.tables import AlfredTables

C = "CounterTop_bar__plus_00_dot_00_bar__plus_00_dot_90_bar__plus_00_dot_00"
CAB = "Cabinet_bar__plus_00_dot_00_bar__plus_00_dot_40_bar__plus_00_dot_00"
FRIDGE = "Fridge_bar__plus_02_dot_00_bar__plus_00_dot_00_bar__plus_00_dot_00"
MW = "Microwave_bar__plus_00_dot_00_bar__plus_01_dot_50_bar__plus_02_dot_00"
SINK = "Sink_bar__plus_04_dot_00_bar__plus_00_dot_90_bar__plus_00_dot_00_bar_SinkBasin"
TABLE = "DiningTable_bar__plus_06_dot_00_bar__plus_00_dot_00_bar__plus_00_dot_00"
APPLE = "Apple_bar__plus_00_dot_10_bar__plus_00_dot_95_bar__plus_00_dot_00"
KNIFE = "Knife_bar__plus_00_dot_20_bar__plus_00_dot_95_bar__plus_00_dot_00"
BKNIFE = "ButterKnife_bar__plus_00_dot_30_bar__plus_00_dot_95_bar__plus_00_dot_00"
MUG = "Mug_bar__plus_00_dot_00_bar__plus_00_dot_30_bar__plus_00_dot_00"
FORK = "Fork_bar__plus_00_dot_00_bar__plus_00_dot_32_bar__plus_00_dot_00"
TOMATO = "Tomato_bar__plus_02_dot_00_bar__plus_00_dot_50_bar__plus_00_dot_00"
BOOK = "Book_bar__plus_06_dot_00_bar__plus_00_dot_80_bar__plus_00_dot_00"
LAMP = "FloorLamp_bar__plus_06_dot_50_bar__plus_00_dot_00_bar__plus_00_dot_00"
FAUCET = "Faucet_bar__plus_04_dot_10_bar__plus_01_dot_00_bar__plus_00_dot_00"
L_COUNTER, L_FRIDGE, L_MW, L_SINK, L_TABLE, L_START = (
    "loc_counter", "loc_fridge", "loc_microwave", "loc_sink", "loc_table", "loc_start",
)

TOY_TEXT = f"""
(define (problem plan_toy_kitchen)
(:domain alfred)
(:objects
agent1 - agent
Apple - object
{APPLE} - object
{KNIFE} - object
{BKNIFE} - object
{MUG} - object
{FORK} - object
{TOMATO} - object
{BOOK} - object
{LAMP} - object
{FAUCET} - object
AppleType - otype
KnifeType - otype
ButterKnifeType - otype
MugType - otype
ForkType - otype
TomatoType - otype
BookType - otype
FloorLampType - otype
CounterTopType - rtype
CabinetType - rtype
FridgeType - rtype
MicrowaveType - rtype
SinkBasinType - rtype
DiningTableType - rtype
{C} - receptacle
{CAB} - receptacle
{FRIDGE} - receptacle
{MW} - receptacle
{SINK} - receptacle
{TABLE} - receptacle
{L_COUNTER} - location
{L_FRIDGE} - location
{L_MW} - location
{L_SINK} - location
{L_TABLE} - location
{L_START} - location
)
(:init
(atLocation agent1 {L_START})
(receptacleType {C} CounterTopType)
(receptacleType {CAB} CabinetType)
(receptacleType {FRIDGE} FridgeType)
(receptacleType {MW} MicrowaveType)
(receptacleType {SINK} SinkBasinType)
(receptacleType {TABLE} DiningTableType)
(receptacleAtLocation {C} {L_COUNTER})
(receptacleAtLocation {CAB} {L_COUNTER})
(receptacleAtLocation {FRIDGE} {L_FRIDGE})
(receptacleAtLocation {MW} {L_MW})
(receptacleAtLocation {SINK} {L_SINK})
(receptacleAtLocation {TABLE} {L_TABLE})
(openable {CAB})
(openable {FRIDGE})
(openable {MW})
(objectType {APPLE} AppleType)
(objectType {KNIFE} KnifeType)
(objectType {BKNIFE} ButterKnifeType)
(objectType {MUG} MugType)
(objectType {FORK} ForkType)
(objectType {TOMATO} TomatoType)
(objectType {BOOK} BookType)
(objectType {LAMP} FloorLampType)
(pickupable {APPLE})
(pickupable {KNIFE})
(pickupable {BKNIFE})
(pickupable {MUG})
(pickupable {FORK})
(pickupable {TOMATO})
(pickupable {BOOK})
(isReceptacleObject {MUG})
(sliceable {APPLE})
(sliceable {TOMATO})
(heatable {APPLE})
(heatable {MUG})
(heatable {TOMATO})
(coolable {APPLE})
(coolable {MUG})
(coolable {TOMATO})
(cleanable {APPLE})
(cleanable {MUG})
(cleanable {FORK})
(cleanable {KNIFE})
(toggleable {LAMP})
(isCool {TOMATO})
(canContain CounterTopType AppleType)
(canContain CounterTopType MugType)
(canContain CounterTopType BookType)
(canContain CabinetType MugType)
(canContain FridgeType AppleType)
(canContain FridgeType TomatoType)
(canContain FridgeType MugType)
(canContain MicrowaveType AppleType)
(canContain MicrowaveType MugType)
(canContain MicrowaveType TomatoType)
(canContain SinkBasinType AppleType)
(canContain SinkBasinType MugType)
(canContain SinkBasinType ForkType)
(canContain DiningTableType AppleType)
(canContain DiningTableType MugType)
(canContain DiningTableType TomatoType)
(inReceptacle {APPLE} {C})
(inReceptacle {KNIFE} {C})
(inReceptacle {BKNIFE} {C})
(inReceptacle {MUG} {CAB})
(inReceptacle {FORK} {CAB})
(inReceptacleObject {FORK} {MUG})
(inReceptacle {TOMATO} {FRIDGE})
(inReceptacle {BOOK} {TABLE})
(objectAtLocation {APPLE} {L_COUNTER})
(objectAtLocation {KNIFE} {L_COUNTER})
(objectAtLocation {BKNIFE} {L_COUNTER})
(objectAtLocation {MUG} {L_COUNTER})
(objectAtLocation {FORK} {L_COUNTER})
(objectAtLocation {TOMATO} {L_FRIDGE})
(objectAtLocation {BOOK} {L_TABLE})
(objectAtLocation {LAMP} {L_TABLE})
)
(:goal (and (exists (?o - object) (isHot ?o))))
)
"""

TOY_TABLES = AlfredTables(
    receptacle_objects=(
        ("CounterTop", ("Apple", "AppleSliced", "Book", "Fork", "Mug", "Tomato", "TomatoSliced")),
        ("DiningTable", ("Apple", "AppleSliced", "Book", "Mug", "Tomato", "TomatoSliced")),
        ("Fridge", ("Apple", "AppleSliced", "Mug", "Tomato", "TomatoSliced")),
        ("Microwave", ("Apple", "AppleSliced", "Mug", "Tomato", "TomatoSliced")),
        ("Mug", ("Fork",)),
        ("SinkBasin", ("Apple", "AppleSliced", "Fork", "Mug", "Tomato", "TomatoSliced")),
    ),
    heatable=frozenset({"Apple", "AppleSliced", "Mug", "Tomato", "TomatoSliced"}),
    coolable=frozenset({"Apple", "AppleSliced", "Mug", "Tomato", "TomatoSliced"}),
    cleanable=frozenset({"Apple", "AppleSliced", "Fork", "Knife", "Mug", "Tomato", "TomatoSliced"}),
    sliceable=frozenset({"Apple", "Tomato"}),
    toggleable=frozenset({"DeskLamp", "FloorLamp"}),
    openable=frozenset({"Fridge", "Cabinet", "Microwave", "Drawer", "Safe", "Box"}),
    movable_receptacles=frozenset({"Bowl", "Box", "Cup", "Mug", "Plate", "Pan", "Pot"}),
)


def toy_scene() -> Scene:
    return parse_scene(TOY_TEXT, trial="toy/kitchen/trial_0", source="<toy kitchen>", tables=TOY_TABLES)
