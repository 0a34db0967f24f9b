"""The Code Policy sandbox stops misbehaving generated code, records why, and keeps working.

Limits are small so the tests are fast (1 s CPU, 256 MB)."""

from __future__ import annotations

import pytest

from ada.baselines.code_api import world_spec_for
from ada.baselines.sandbox import SandboxLimits, probe_os_limits, run_program
from ada.envs.minecraft import MinecraftSimulator, generate_benchmark
from ada.prompts.baseline_code import SkillSource

LIMITS = SandboxLimits(cpu_seconds=1, memory_mb=256, wall_seconds=10, max_actions=50)


@pytest.fixture(scope="module")
def task():
    return generate_benchmark("mining", seed=7)[0]


@pytest.fixture(scope="module")
def spec(task):
    return world_spec_for(MinecraftSimulator(task.problem))


def _pick_tool_program(task):
    sim = MinecraftSimulator(task.problem)
    s = sim.initial_state()
    tool = s.objects_of_type("Pickaxe")[0]
    return tool, s.empty_slots()[0]


def test_good_program_returns_trace_and_skill_counts(task, spec):
    tool, slot = _pick_tool_program(task)
    defs = "def fetch(o, slot):\n    \"\"\"doc\"\"\"\n    t = location_of(o)\n    if t != agent_location():\n        move_to(t)\n    pick_up(slot, o)\n"
    r = run_program(spec, defs, f"fetch({tool!r}, {slot!r})\nprint(inventory()[{slot!r}])", limits=LIMITS)
    assert r.ok, r.describe()
    assert [a.action for a in r.actions][-1] == "pick-up"
    assert r.skill("fetch").calls == 1 and r.skill("fetch").ran
    assert r.output.strip() == tool
    # the trace replays in the parent's own simulator
    sim = MinecraftSimulator(task.problem)
    out, done = sim.run(sim.initial_state(), r.actions)
    assert out.ok and done == len(r.actions) and out.state.slot_of(tool) == slot


def test_infinite_loop_is_stopped_and_recorded(spec):
    r = run_program(spec, "def spin():\n    while True:\n        pass\n", "spin()", limits=LIMITS)
    assert r.status == "cpu-timeout", r.describe()
    assert r.skill("spin").calls == 1 and r.skill("spin").raises == 1
    assert "<program>" in r.traceback or "<main>" in r.traceback


def test_loop_that_swallows_the_timeout_is_killed(spec):
    src = "while True:\n    try:\n        while True:\n            pass\n    except:\n        pass\n"
    r = run_program(spec, "", src, limits=LIMITS)
    assert r.status == "cpu-timeout", r.describe()


def test_unbounded_allocation_is_stopped_and_recorded(spec):
    r = run_program(spec, "", "a = []\nwhile True:\n    a.append([0] * 100000)\n", limits=LIMITS)
    assert r.status == "memory", r.describe()
    assert "MemoryError" in r.message


def test_opening_a_file_is_rejected_statically(spec):
    r = run_program(spec, "", "f = open('/etc/passwd')\nprint(f.read())", limits=LIMITS)
    assert r.status == "forbidden-call" and "open" in r.message
    assert r.exit_code is None  # no process was started


def test_opening_a_file_fails_at_run_time_too(spec):
    # the second layer alone (static check skipped): no ``open`` among the builtins
    r = run_program(spec, "", "f = open('/etc/passwd')", limits=LIMITS, check=False)
    assert r.status == "forbidden-call" and "open" in r.message


@pytest.mark.parametrize("module", ["os", "subprocess", "socket"])
def test_forbidden_imports_are_rejected_statically(spec, module):
    r = run_program(spec, "", f"import {module}\n{module}.anything()", limits=LIMITS)
    assert r.status == "forbidden-import" and module in r.message


@pytest.mark.parametrize("src", ["import os", "import subprocess", "import socket\nsocket.socket()",
                                 "__import__('os').system('true')", "from os import system"])
def test_forbidden_imports_fail_at_run_time_too(spec, src):
    r = run_program(spec, "", src, limits=LIMITS, check=False)
    assert r.status == "forbidden-import", r.describe()


def test_os_limits_block_files_sockets_and_memory_without_the_other_layers():
    got = probe_os_limits(LIMITS)
    assert got["open"].startswith("blocked"), got
    assert got["socket"].startswith("blocked"), got
    assert got["alloc"] == "blocked", got


def test_wall_clock_limit_kills(spec):
    limits = SandboxLimits(cpu_seconds=5, memory_mb=256, wall_seconds=0.5)
    r = run_program(spec, "", "while True:\n    pass", limits=limits)
    assert r.status == "wall-timeout", r.describe()


def test_action_failure_is_recorded_with_traceback(task, spec):
    tool, slot = _pick_tool_program(task)
    r = run_program(spec, "def grab(o, s):\n    pick_up(s, o)\n", f"grab({tool!r}, {slot!r})", limits=LIMITS)
    assert r.status == "action-failed"
    assert "ActionError" in r.message and "grab" in r.traceback
    assert r.rejected_actions and r.skill("grab").raises == 1


def test_action_limit(spec):
    src = "t = tiles()\nfor i in range(1000):\n    move_to(t[i % 2])\n"
    r = run_program(spec, "", src, limits=LIMITS)
    assert r.status == "action-limit" and len(r.actions) == LIMITS.max_actions


def test_exception_excerpt_names_the_line(spec):
    r = run_program(spec, "def f():\n    x = 1\n    return x / 0\n", "f()", limits=LIMITS)
    assert r.status == "exception" and "ZeroDivisionError" in r.message
    assert r.line == 3 and "return x / 0" in r.traceback


def test_library_skills_are_defined_first_and_tracked(task, spec):
    lib = (SkillSource("where", "def where(o):\n    return location_of(o)\n"),)
    tool, _ = _pick_tool_program(task)
    r = run_program(spec, "", f"print(where({tool!r}))", library=lib, limits=LIMITS)
    assert r.ok and r.output.strip().startswith("t") and r.skill("where").calls == 1


def test_runs_go_on_after_failures(spec):
    bad = run_program(spec, "", "while True:\n    pass", limits=LIMITS)
    good = run_program(spec, "", "print(agent_location())", limits=LIMITS)
    assert bad.status == "cpu-timeout" and good.ok and good.output.strip()


def test_alfred_world_through_the_sandbox(shared_data):
    if not (shared_data / "alfred").exists():
        pytest.skip("ALFRED scenes not in the shared data")
    from ada.envs.alfred import load_benchmark, simulator_for

    task = load_benchmark("alfred-223", limit=1).tasks[0]
    sim = simulator_for(task)
    spec = world_spec_for(sim)
    obj = next(n for n, ok in zip(sim.obj_names, sim.pickupable) if ok)
    src = f"o = {obj!r}\ngoto(o)\npickup(o)\nprint(holding() == o, type_of(o))\n"
    r = run_program(spec, "", src, limits=LIMITS)
    assert r.ok, r.describe()
    assert [a.action for a in r.actions] == ["goto", "pickup"] and r.output.startswith("True")
    state = sim.initial_state()
    for a in r.actions:
        step = sim.step(state, a)
        assert step.ok
        state = step.state
    assert sim.holding(state) == obj


def test_runner_is_restarted_if_it_dies(spec):
    from ada.baselines import sandbox

    assert run_program(spec, "", "x = 1", limits=LIMITS).ok
    proc = sandbox._RUNNER._proc
    assert proc is not None
    proc.kill()
    proc.wait(timeout=5)
    assert run_program(spec, "", "print(2)", limits=LIMITS).output == "2\n"
    assert sandbox._RUNNER._proc is not proc


def test_an_escaped_program_still_cannot_touch_files(spec, tmp_path):
    """Without the static check, attribute traversal reaches a module that imported ``os``; the OS
    layer still stops file access (no new descriptors; and as root, the child is ``nobody``)."""
    import os

    victim = tmp_path / "victim.txt"
    victim.write_text("keep me")
    escape = "osm = move_to.__self__.__class__.__init__.__globals__['inspect'].os\n"
    opened = run_program(spec, "", escape + f"osm.open({str(victim)!r}, osm.O_RDONLY)", limits=LIMITS, check=False)
    assert opened.status == "exception" and "OSError" in opened.message, opened.describe()
    if os.geteuid() == 0:
        removed = run_program(spec, "", escape + f"osm.remove({str(victim)!r})", limits=LIMITS, check=False)
        assert removed.status == "exception" and "PermissionError" in removed.message, removed.describe()
    assert victim.read_text() == "keep me"
    # and the static check rejects the traversal in the first place
    assert run_program(spec, "", escape, limits=LIMITS).status == "forbidden-attribute"
