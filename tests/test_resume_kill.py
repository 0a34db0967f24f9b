"""Resume as if never stopped (issue: nothing a user types loses work or prints a traceback).

``ada learn`` is killed at seeded points (``benchmarks/kill_resume.py``: in the middle of an LLM
batch, after a progress line, just before an atomic rename; SIGKILL, and SIGINT once), then resumed
with ``ada learn --resume RUN``: the run directory must be byte-identical to an uninterrupted run's
and no (request key, sample) answered before the kill may be asked again — counted at the simulated
model's local HTTP endpoint (a TEST DOUBLE, not an LLM).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _kill_resume():
    name = "kill_resume"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / "kill_resume.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


kr = _kill_resume()


def _assert_resumed_as_if_never_stopped(ref, results):
    assert ref.requests > 0 and ref.tree
    for r in results:
        assert r.killed, r.line()
        assert r.ok, r.line()
        assert not r.repeated and not r.missing and not r.asked_twice and not r.differing, r.line()


def test_killed_in_a_batch_or_at_the_last_rename_resumes_byte_identical(tmp_path):
    # 1 iteration on 2 tasks; SIGKILL while the 9th request is held (the others of its batch in
    # flight), and just before the run's last rename (the cache's canonical rewrite, after the last
    # state.json: the resume has no iteration left to do, yet must finish the files — it did not)
    sc = kr.TINY
    with sc.server() as server:
        ref = kr.reference_run(server, sc, tmp_path)
        assert ref.requests >= 9
        points = [kr.KillPoint("request", 9), kr.KillPoint("write", ref.replaces)]
        results = [kr.run_point(server, sc, ref, p, tmp_path) for p in points]
    _assert_resumed_as_if_never_stopped(ref, results)
    assert all(r.answered_before > 0 and r.resumed_with == "resumed" for r in results)


@pytest.mark.slow
def test_five_seeded_kill_points_of_the_ci_scenario(tmp_path):
    # benchmarks/kill_resume.py --small --points 5: 2 iterations on 4 tasks; request, progress and
    # write points, the first one a SIGINT (exit 130 with the resume hint, no traceback)
    ref, results = kr.campaign(kr.SMALL, 5, 17, tmp_path, log=lambda *_: None)
    assert len(results) == 5
    assert {r.point.kind for r in results} == {"request", "progress", "write"}
    assert [r.point.sig for r in results].count("INT") == 1
    _assert_resumed_as_if_never_stopped(ref, results)


def test_kill_points_are_seeded_and_cover_every_kind():
    ref = kr.Reference(tree={"x": b""}, answers=kr.Counter(), requests=40, replaces=12,
                       plan_lines=["iteration 0: plan 1/2 (solved 0)", "iteration 0: plan 2/2 (solved 1)"], seconds=0)
    a, b = kr.kill_points(ref, 20, 17), kr.kill_points(ref, 20, 17)
    assert a == b and len(a) == 20
    assert {p.kind for p in a} == {"request", "progress", "write"}
    assert [p.sig for p in a].count("INT") == 1 and a[0].sig == "INT"
    assert all(1 <= p.at <= 40 for p in a if p.kind == "request")
    assert all(1 <= p.at <= 12 for p in a if p.kind == "write")
    assert all(p.at in ref.plan_lines for p in a if p.kind == "progress")


def test_request_ids_name_their_samples():
    assert kr.samples_of("operator:mine-iron@1#0x3") == [("operator", "mine-iron", 1, k) for k in range(3)]
    assert kr.samples_of("goal:train_1@0#2") == [("goal", "train_1", 0, 2)]
    assert kr.samples_of("no tag") == [("untagged", "no tag", 0, 0)]
