"""Replaying ALFRED's expert trajectories in the symbolic simulator reaches the hidden goal."""

from __future__ import annotations

import pytest

from ada.envs.alfred.replay import replay_expert, scene_name
from ada.envs.alfred.trials import list_trials, load_trial


def test_scene_names_of_slice_pieces():
    assert scene_name("Apple|+01.00|+00.90|-00.10|AppleSliced_0") == "Apple_bar__plus_01_dot_00_bar__plus_00_dot_90_bar__minus_00_dot_10"
    assert scene_name("Apple|+01.00|+00.90|-00.10|AppleSliced_2").endswith("_bar_AppleSliced_2")


def one_per_descriptor_type(ids):
    seen, out = set(), []
    for t in ids:
        key = (t.split("/")[0], t.split("/")[1].split("-")[0], "Sliced" in t)
        if key not in seen:
            seen.add(key)
            out.append(t)
    return out


def test_replay_sample(shared_data):
    ids = one_per_descriptor_type(list_trials(data_root=shared_data))
    assert len(ids) >= 10
    for t in ids:
        r = replay_expert(load_trial(t, shared_data))
        assert r.success, (t, r.reason)
        assert not r.unknown


def test_replay_fails_without_the_last_interaction(shared_data):
    """The goal check is not vacuous: dropping the expert's final put leaves the goal false."""
    from dataclasses import replace

    ids = [t for t in list_trials("train", shared_data) if "pick_and_place_simple" in t and "Sliced" not in t][:3]
    for t in ids:
        tr = load_trial(t, shared_data)
        low = tr.traj.low_actions
        last_put = max(i for i, a in enumerate(low) if a.action == "PutObject")
        cut = replace(tr, traj=replace(tr.traj, low_actions=low[:last_put]))
        assert not replay_expert(cut).success


@pytest.mark.slow
def test_replay_all_trials(shared_data):
    ids = list_trials(data_root=shared_data)
    failed = []
    for t in ids:
        r = replay_expert(load_trial(t, shared_data))
        if not r.success:
            failed.append((t, r.reason))
    assert len(failed) <= 0.01 * len(ids), failed
