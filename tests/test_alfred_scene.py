"""Reading ALFWorld scenes: completions (faucets, pieces, containment), JSON form, error positions."""

from __future__ import annotations

import json

import pytest

from ada.envs.alfred import toy
from ada.envs.alfred.ids import decode_name, slice_suffix
from ada.envs.alfred.scene import parse_scene, scene_from_json, scene_to_json
from ada.envs.alfred.simulator import AlfredSimulator
from ada.envs.alfred.toy import TOY_TABLES, TOY_TEXT, toy_scene
from ada.errors import ParseError


def test_toy_scene_completions():
    sc = toy_scene()
    assert sc.agent_start == toy.L_START
    assert dict(sc.containers)[toy.FORK] == toy.MUG  # inReceptacleObject wins over the cabinet
    assert dict(sc.containers)[toy.MUG] == toy.CAB
    assert sc.faucets() == ((toy.FAUCET, toy.SINK),)
    assert sc.object_by_name[toy.FAUCET].location == toy.L_SINK
    assert "Apple" not in sc.object_by_name  # the bare class name ALFWorld declares is dropped
    pieces = sc.pieces(toy.APPLE)
    assert len(pieces) == 2 and all(slice_suffix(decode_name(p))[0] == decode_name(toy.APPLE) for p in pieces)
    assert ("Fridge", "Knife") in sc.can_contain and ("SinkBasin", "AppleSliced") in sc.can_contain
    assert ("SinkBasin", "Book") not in sc.can_contain
    assert sc.alfworld_cool == (toy.TOMATO,)


def test_json_round_trip_toy():
    sc = toy_scene()
    data = json.loads(json.dumps(scene_to_json(sc)))
    back = scene_from_json(data)
    assert back == sc
    s1, s2 = AlfredSimulator(sc), AlfredSimulator(back)
    assert s1.abstract(s1.initial_state()) == s2.abstract(s2.initial_state())


def test_json_schema_is_checked():
    with pytest.raises(ParseError):
        scene_from_json({"schema": "something/else"})


def test_parse_error_names_file_and_line():
    broken = TOY_TEXT.replace("(openable", "((openable", 1)
    with pytest.raises(ParseError) as e:
        parse_scene(broken, source="scene.pddl", tables=TOY_TABLES)
    assert e.value.source == "scene.pddl" and e.value.line > 0


def test_undeclared_name_is_reported_with_its_line():
    text = TOY_TEXT.replace("(toggleable", "(pickupable Ghost_bar_1_bar_2_bar_3)\n(toggleable", 1)
    with pytest.raises(ParseError) as e:
        parse_scene(text, source="scene.pddl", tables=TOY_TABLES)
    line = text.splitlines()[e.value.line - 1]
    assert "Ghost_bar_1" in line and "scene.pddl" in str(e.value)


def test_receptacle_without_location_is_an_error():
    text = "\n".join(l for l in TOY_TEXT.splitlines() if not l.startswith(f"(receptacleAtLocation {toy.TABLE}"))
    with pytest.raises(ParseError, match="no receptacleAtLocation"):
        parse_scene(text, source="x.pddl", tables=TOY_TABLES)


@pytest.fixture(scope="module")
def sample_trials(shared_data):
    from ada.envs.alfred.trials import list_trials, load_trial

    ids = list_trials(data_root=shared_data)
    return [load_trial(t, shared_data) for t in ids[:: max(1, len(ids) // 12)]]


def test_real_scenes(sample_trials):
    for tr in sample_trials:
        sc = tr.scene
        names = [o.name for o in sc.objects]
        assert len(names) == len(set(names))
        basins = [r.name for r in sc.receptacles if r.cls == "SinkBasin"]
        assert sorted({b for _, b in sc.faucets()}) == sorted(basins), tr.id
        conts = dict(sc.containers)
        for o, c in conts.items():
            assert c in sc.receptacle_by_name or c in sc.object_by_name
        for o in sc.objects:
            if o.kind == "piece":
                assert o.parent in sc.object_by_name and o.otype == sc.object_by_name[o.parent].otype
        assert scene_from_json(json.loads(json.dumps(scene_to_json(sc)))) == sc


def test_lamps_start_off_and_trial_join(sample_trials):
    for tr in sample_trials:
        sim = AlfredSimulator(tr.scene)
        phi = sim.abstract(sim.initial_state())
        assert not any(a.predicate in ("isToggled", "isOn", "opened") for a in phi)
        assert tr.traj.annotations and tr.traj.low_actions and tr.traj.task_type
        assert tr.descriptor.startswith(tr.traj.task_type)
