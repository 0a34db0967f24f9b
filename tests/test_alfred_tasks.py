"""ALFRED benchmarks from the Ada JSONs joined with the scenes."""

from __future__ import annotations

from collections import Counter

import pytest

from ada.core.evaluate import holds
from ada.envs.alfred.tasks import clean_records, load_benchmark, load_records, parse_benchmark_name, simulator_for
from ada.envs.alfred.vocabulary import alfred_vocabulary
from ada.errors import ConfigError


def test_benchmark_names():
    assert parse_benchmark_name("alfred-223") == ("filtered", ("train",))
    assert parse_benchmark_name("alfred-clean:valid_seen") == ("clean", ("valid_seen",))
    assert parse_benchmark_name("alfred-all")[1] == ("train", "valid_seen", "valid_unseen")
    for bad in ("alfred-999", "minecraft", "alfred-clean:test", "alfred-223:valid_seen"):
        with pytest.raises(ConfigError):
            parse_benchmark_name(bad)


def test_record_counts(shared_data):
    filtered = [r for r in load_records("filtered", str(shared_data)) if r.split == "train"]
    assert len(filtered) == 223 and len({r.file_name for r in filtered}) == 151
    clean = clean_records(str(shared_data))
    assert Counter(r.split for r in clean) == {"train": 232, "valid_seen": 145, "valid_unseen": 155}
    assert len({r.file_name for r in clean}) == len(clean)


def test_alfred_223_sample(shared_data):
    b = load_benchmark("alfred-223", shared_data, limit=12)
    assert len(b) == 12 and b.records == 12
    v = alfred_vocabulary()
    for t in b:
        meta = dict(t.metadata)
        assert t.language and t.split == "train" and t.benchmark == "alfred-223"
        assert meta["goal_prefix"] == meta["record_goal_prefix"]
        sim = simulator_for(t, shared_data)
        s = sim.initial_state()
        assert t.problem.init == sim.abstract(s)
        names = {o.name for o in t.problem.objects}
        assert all(x in names or v.constant(x) for a in t.problem.init for x in a.args)
        assert not holds(t.hidden_goal, sim.abstract(s), sim.objects(s), v.is_subtype), t.id


def test_repeats_get_distinct_ids(shared_data):
    b = load_benchmark("alfred-223", shared_data, limit=40)
    ids = [t.id for t in b]
    assert len(ids) == len(set(ids))
    assert b.repeats == sum(1 for i in ids if "#" in i)


def test_valid_unseen_has_no_scenes(shared_data):
    b = load_benchmark("alfred-clean:valid_unseen", shared_data)
    assert len(b) == 0 and len(b.missing) == 155 and "without a scene" in b.summary()


@pytest.mark.slow
def test_all_benchmarks_load(shared_data):
    b223 = load_benchmark("alfred-223", shared_data)
    assert (len(b223), b223.repeats, b223.rejected) == (223, 72, 36)
    assert len(load_benchmark("alfred-clean", shared_data)) == 232
    assert len(load_benchmark("alfred-clean:valid_seen", shared_data)) == 145
    ball = load_benchmark("alfred-all", shared_data)
    assert len(ball) == 543 and Counter(t.split for t in ball) == {"train": 366, "valid_seen": 177}
    v = alfred_vocabulary()
    for t in ball:
        sim = simulator_for(t, shared_data)
        s = sim.initial_state()
        assert not holds(t.hidden_goal, sim.abstract(s), sim.objects(s), v.is_subtype), t.id
