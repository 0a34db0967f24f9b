"""The Code Policy sandbox stops misbehaving generated code, records why, and keeps working.

Every limit that decides a result counts work (steps, call depth, actions, address space), so the
tests use the default budget and generous clocks; only the safety-net test uses tiny clocks. No
assertion depends on how long anything takes."""

from __future__ import annotations

import multiprocessing
import os

import pytest

from ada.baselines.code_api import world_spec_for
from ada.baselines.sandbox import SandboxLimits, probe_os_limits, run_program
from ada.core.work import NON_REPRODUCIBLE
from ada.envs.minecraft import MinecraftSimulator, generate_benchmark
from ada.prompts.baseline_code import SkillSource

LIMITS = SandboxLimits(max_actions=50)
ESCAPE = "osm = move_to.__self__.__class__.__init__.__globals__['inspect'].os\n"
"""Attribute traversal to the ``os`` module (only possible with the static check switched off)."""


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


def _same(a, b):
    return (a.status, a.steps, a.actions, a.output, a.skill_runs, a.message) == \
        (b.status, b.steps, b.actions, b.output, b.skill_runs, b.message)


def test_good_program_returns_trace_and_skill_counts(task, spec):
    tool, slot = _pick_tool_program(task)
    defs = "def fetch(o, slot):\n    \"\"\"doc\"\"\"\n    t = location_of(o)\n    if t != agent_location():\n        move_to(t)\n    pick_up(slot, o)\n"
    r = run_program(spec, defs, f"fetch({tool!r}, {slot!r})\nprint(inventory()[{slot!r}])", limits=LIMITS)
    assert r.ok and r.reproducible, r.describe()
    assert [a.action for a in r.actions][-1] == "pick-up"
    assert r.skill("fetch").calls == 1 and r.skill("fetch").ran
    assert r.output.strip() == tool
    assert 0 < r.steps < 100
    # the trace replays in the parent's own simulator
    sim = MinecraftSimulator(task.problem)
    out, done = sim.run(sim.initial_state(), r.actions)
    assert out.ok and done == len(r.actions) and out.state.slot_of(tool) == slot


def test_steps_count_lines_and_calls_of_the_program():
    # three lines of main, the loop header and body 10 times each, 10 calls of ``len`` (C: not a
    # step) and 10 of ``agent_location`` (an API method: one step each, its inside not counted)
    from ada.baselines.code_api import world_spec_for as wsf

    spec = wsf(MinecraftSimulator(generate_benchmark("mining", seed=7)[0].problem))
    base = run_program(spec, "", "x = 0", limits=LIMITS)
    loop = run_program(spec, "", "x = 0\nfor i in range(10):\n    y = agent_location()\n", limits=LIMITS)
    assert base.ok and loop.ok
    assert loop.steps - base.steps == 1 + 10 + 10 + 10  # header at exit, header and body per pass, API calls


def test_infinite_loop_is_stopped_by_the_step_budget_with_the_same_count_every_time(spec):
    limits = SandboxLimits(max_actions=50, max_steps=30_000)
    defs = "def spin():\n    move_to(tiles()[1])\n    while True:\n        here = agent_location()\n        t = tiles()\n"
    runs = [run_program(spec, defs, "n = 0\nwhile True:\n    n += 1\n    if n > 10:\n        spin()", limits=limits)
            for _ in range(2)]
    for r in runs:
        assert r.status == "step-limit" and r.reproducible, r.describe()
        assert r.steps == limits.max_steps and len(r.actions) == 1
        assert r.skill("spin").calls == 1 and r.skill("spin").raises == 1  # stopped inside it
        assert "<program>" in r.traceback and "spin" in r.traceback
    assert _same(*runs)


def test_a_loop_that_catches_everything_is_still_stopped(spec):
    src = "while True:\n    try:\n        while True:\n            pass\n    except:\n        pass\n"
    r = run_program(spec, "", src, limits=LIMITS)
    assert r.status == "step-limit" and r.steps == LIMITS.max_steps, r.describe()


def test_deep_recursion_is_stopped_at_the_call_depth_even_when_caught(spec):
    defs = "def down(n):\n    return down(n + 1)\n"
    plain = run_program(spec, defs, "down(0)", limits=LIMITS)
    caught = run_program(spec, defs, "while True:\n    try:\n        down(0)\n    except Exception:\n        pass\n",
                         limits=LIMITS)
    for r in (plain, caught):
        assert r.status == "recursion" and str(LIMITS.max_call_depth) in r.message, r.describe()
        assert r.steps < LIMITS.max_steps


def test_unbounded_allocation_is_stopped_by_the_memory_limit(spec):
    r = run_program(spec, "", "a = []\nwhile True:\n    a.append([0] * 100000)\n", limits=LIMITS)
    assert r.status == "memory" and r.reproducible, r.describe()
    assert "MemoryError" in r.message
    assert r.steps < LIMITS.max_steps // 10  # the budget was far from ending it


_PAD = "".join(f"    v{i} = {i} + {i}\n" for i in range(120))  # pushes the handlers past offset 256


@pytest.mark.parametrize("src", [
    "a = []\nwhile True:\n    try:\n        a.append([0] * 100000)\n    except Exception:\n        a = a[:1]\n",
    "def grow():\n" + _PAD + "    a = []\n    while True:\n        try:\n            a.append((1, len(a)))\n"
    "        except:\n            a = a[:10]\ngrow()\n",
    "def grow():\n" + _PAD + "    a = []\n    try:\n        while True:\n            a.append((1, len(a)))\n"
    "    except ActionError:\n        pass\n    finally:\n        v0 = 1\ngrow()\n",
])
def test_memory_ends_the_program_even_when_it_is_caught(spec, src):
    """A program that catches the MemoryError would otherwise go on (uncounted, if the error hit the
    step counter); in a long function CPython 3.11 can even spin forever re-raising it."""
    r = run_program(spec, "", src, limits=SandboxLimits(memory_mb=64, max_steps=10**8))
    assert r.status == "memory" and r.reproducible, r.describe()


def test_ordinary_exceptions_still_reach_the_programs_handlers(task, spec):
    tool, slot = _pick_tool_program(task)
    src = (f"try:\n    pick_up({slot!r}, {tool!r})\nexcept ActionError as e:\n    print('caught')\n"
           "finally:\n    print('finally')\n"
           "def f():\n    try:\n        return 1 / 0\n    except ZeroDivisionError:\n        return 'zero'\nprint(f())\n")
    r = run_program(spec, "", src, limits=LIMITS)
    assert r.ok and r.output == "caught\nfinally\nzero\n", r.describe()
    assert r.rejected_actions


@pytest.mark.parametrize("budget", [1, 255, 256, 257, 65536, 65537, 300_001])
def test_the_step_counter_stops_exactly_at_the_budget(budget):
    import sys

    from ada.baselines.sandbox_child import step_tracer

    class Stop(Exception):
        pass

    def stop(kind, frame):
        raise Stop(kind)

    code = compile("i = 0\nwhile True:\n    i += 1\n", "<main>", "exec")
    tracer, used = step_tracer(budget, 10, stop)
    ns: dict = {}
    sys.settrace(tracer)
    try:
        exec(code, ns)
    except Stop as e:
        kind = str(e)
    finally:
        sys.settrace(None)
    assert kind == "step-limit" and used() == budget
    # the module call, "i = 0", then two line events per pass (the body, the jump back to ``while``);
    # budget 1: stopped before "i = 0" (-1 // 2 == -1)
    assert ns.get("i", -1) == (budget - 2) // 2


def test_call_depth_must_fit_the_counter():
    from ada.errors import ConfigError

    with pytest.raises(ConfigError):
        SandboxLimits(max_call_depth=257)
    with pytest.raises(ConfigError):
        SandboxLimits(max_steps=0)


def _burn(started) -> None:  # a CPU-bound competitor
    started.set()
    x = 0
    while True:
        x += 1


def test_outcomes_and_step_counts_do_not_depend_on_the_machine_load(task, spec):
    tool, slot = _pick_tool_program(task)
    programs = [
        ("def scan():\n    seen = []\n    for t in tiles():\n        for o in objects_at(t):\n"
         "            seen.append((t, type_of(o)))\n    return seen\n",
         f"for k in range(200):\n    s = scan()\nmove_to(location_of({tool!r}))\npick_up({slot!r}, {tool!r})\nprint(len(s))"),
        ("def spin():\n    while True:\n        agent_location()\n", "spin()"),
        ("", "a = []\nwhile True:\n    a.append([0] * 100000)\n"),
    ]
    idle = [run_program(spec, d, m, limits=LIMITS) for d, m in programs]
    ctx = multiprocessing.get_context("fork")
    events = [ctx.Event() for _ in range(2)]
    competitors = [ctx.Process(target=_burn, args=(e,), daemon=True) for e in events]
    try:
        for p in competitors:
            p.start()
        for e in events:
            assert e.wait(60)
        loaded = [run_program(spec, d, m, limits=LIMITS) for d, m in programs]
        assert all(p.is_alive() for p in competitors)  # the load lasted through the runs
    finally:
        for p in competitors:
            p.kill()
            p.join(10)
    assert [r.status for r in idle] == ["ok", "step-limit", "memory"], [r.describe() for r in idle]
    assert idle[0].steps > 10_000 and idle[0].actions
    for a, b in zip(idle[:2], loaded[:2]):
        assert _same(a, b), (a.describe(), b.describe())
    assert loaded[2].status == "memory" and loaded[2].reproducible


def test_safety_nets_are_reported_as_non_reproducible(task, spec):
    tool, slot = _pick_tool_program(task)
    forever = f"move_to(location_of({tool!r}))\nwhile True:\n    pass\n"
    cpu = run_program(spec, "", forever, limits=SandboxLimits(max_steps=10**12, cpu_seconds=1, wall_seconds=600))
    assert cpu.status == "cpu-timeout" and not cpu.reproducible, cpu.describe()
    assert cpu.describe().startswith(NON_REPRODUCIBLE) and cpu.actions  # the trace so far is kept
    wall = run_program(spec, "", forever, limits=SandboxLimits(max_steps=10**12, cpu_seconds=600, wall_seconds=0.5))
    assert wall.status == "wall-timeout" and not wall.reproducible, wall.describe()
    # work the step budget cannot see (one C-level loop) is left to the CPU net: killed, no report
    c_loop = run_program(spec, "", "sum(range(10 ** 15))", limits=SandboxLimits(cpu_seconds=1, wall_seconds=600))
    assert c_loop.status == "cpu-timeout" and not c_loop.reproducible, c_loop.describe()
    assert run_program(spec, "", "x = 1", limits=LIMITS).reproducible


def test_opening_a_file_is_rejected_statically(spec):
    r = run_program(spec, "", "f = open('/etc/passwd')\nprint(f.read())", limits=LIMITS)
    assert r.status == "forbidden-call" and "open" in r.message
    assert r.exit_code is None  # no process was started


def test_opening_a_file_fails_at_run_time_too(spec):
    # the second layer alone (static check skipped): no ``open`` among the builtins
    r = run_program(spec, "", "f = open('/etc/passwd')", limits=LIMITS, check=False)
    assert r.status == "forbidden-call" and "open" in r.message


@pytest.mark.parametrize("module", ["os", "subprocess", "socket", "signal"])
def test_forbidden_imports_are_rejected_statically(spec, module):
    r = run_program(spec, "", f"import {module}\n{module}.anything()", limits=LIMITS)
    assert r.status == "forbidden-import" and module in r.message


@pytest.mark.parametrize("src", ["import os", "import subprocess", "import socket\nsocket.socket()",
                                 "__import__('os').system('true')", "from os import system", "import signal",
                                 "from posix import kill", "from functools import update_wrapper"])
def test_forbidden_imports_fail_at_run_time_too(spec, src):
    r = run_program(spec, "", src, limits=LIMITS, check=False)
    assert r.status == "forbidden-import", r.describe()


def test_format_string_traversal_is_rejected_before_any_process(spec):
    r = run_program(spec, "", "print('{0.__func__.__globals__}'.format(move_to))", limits=LIMITS)
    assert r.status == "forbidden-attribute" and "__globals__" in r.message and r.exit_code is None
    assert r.output == ""


@pytest.mark.parametrize("src", [
    "import functools\ndef g():\n    pass\nfunctools.update_wrapper(g, move_to, assigned=(), updated=('__globals__',))\n"
    "print(inspect.os.getpid())\n",
    "import functools\ndef base(x):\n    pass\ndef h(x: \"move_to.__self__.__class__.__init__.__globals__['inspect']"
    ".os.getpid()\"):\n    pass\nfunctools.singledispatch(base).register(h)\n",
    "import functools as f\nw = f.wraps(move_to, assigned=(), updated=('__globals__',))\n",
])
def test_allowed_modules_expose_only_safe_names(spec, src):
    """``functools.update_wrapper`` copies attributes named by strings (here the API module's globals
    into the program's) and ``singledispatch`` evaluates string annotations: both passed the check."""
    static = run_program(spec, "", src, limits=LIMITS)
    assert static.status in ("forbidden-attribute", "forbidden-import") and static.exit_code is None, static.describe()
    runtime = run_program(spec, "", src, limits=LIMITS, check=False)  # the proxy modules alone
    assert runtime.status == "exception" and "has no attribute" in runtime.message, runtime.describe()
    assert runtime.output == ""


def test_os_limits_block_files_sockets_memory_and_signals_without_the_other_layers():
    got = probe_os_limits(LIMITS)
    assert got["open"].startswith("blocked"), got
    assert got["socket"].startswith("blocked"), got
    assert got["alloc"] == "blocked", got
    assert got["own_session"] == "True", got
    assert got["signal_parent"].startswith("blocked"), got


def test_seccomp_alone_blocks_signals():
    got = probe_os_limits(SandboxLimits(drop_privileges=False))
    if got["seccomp"] != "blocked":
        pytest.skip(f"seccomp filter not available here: {got['seccomp']}")
    assert got["signal_parent"].startswith("blocked"), got
    # without the filter (and, as root, without dropping privileges) the same child may signal
    # the runner: the probe can fail
    bare = probe_os_limits(SandboxLimits(drop_privileges=False, block_signals=False))
    assert bare["signal_parent"] == "allowed" and bare["seccomp"] == "not requested", bare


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
    assert bad.status == "step-limit" and good.ok and good.output.strip()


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
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me")
    opened = run_program(spec, "", ESCAPE + f"osm.open({str(victim)!r}, osm.O_RDONLY)", limits=LIMITS, check=False)
    assert opened.status == "exception" and "OSError" in opened.message, opened.describe()
    if os.geteuid() == 0:
        removed = run_program(spec, "", ESCAPE + f"osm.remove({str(victim)!r})", limits=LIMITS, check=False)
        assert removed.status == "exception" and "PermissionError" in removed.message, removed.describe()
    assert victim.read_text() == "keep me"
    # and the static check rejects the traversal in the first place
    assert run_program(spec, "", ESCAPE, limits=LIMITS).status == "forbidden-attribute"


def _runner():
    from ada.baselines import sandbox

    return sandbox._RUNNER._proc


def test_an_escaped_program_cannot_signal_the_runner(spec):
    # default limits (as root: the child is nobody; and the seccomp filter), then the filter alone
    for limits in (LIMITS, SandboxLimits(max_actions=50, drop_privileges=False)):
        if probe_os_limits(limits)["signal_parent"] == "allowed":
            pytest.skip("neither nobody nor a seccomp filter here: the documented gap (docs/baselines.md)")
        assert run_program(spec, "", "x = 1", limits=limits).ok
        runner = _runner()
        r = run_program(spec, "", ESCAPE + "osm.kill(osm.getppid(), 9)", limits=limits, check=False)
        assert r.status == "exception" and "PermissionError" in r.message, r.describe()
        assert _runner() is runner and runner.poll() is None


def test_a_child_that_kills_its_own_process_group_kills_only_itself(spec):
    limits = SandboxLimits(max_actions=50, drop_privileges=False, block_signals=False)  # the OS lets it
    session = run_program(spec, "", ESCAPE + "print(osm.getsid(0) == osm.getpgrp() == osm.getpid())",
                          limits=limits, check=False)
    assert session.ok and session.output == "True\n", session.describe()
    runner = _runner()
    r = run_program(spec, "", ESCAPE + "osm.killpg(osm.getpgrp(), 9)", limits=limits, check=False)
    assert r.status == "crashed" and "SIGKILL" in r.message, r.describe()
    assert _runner() is runner and runner.poll() is None  # the runner (and this process) survived
    assert run_program(spec, "", "print(3)", limits=LIMITS).output == "3\n"


def test_a_program_that_kills_the_runner_is_recorded_and_the_run_goes_on(spec):
    limits = SandboxLimits(max_actions=50, drop_privileges=False, block_signals=False)  # the OS lets it
    assert run_program(spec, "", "x = 1", limits=limits).ok
    runner = _runner()
    r = run_program(spec, "", ESCAPE + "osm.kill(osm.getppid(), 9)", limits=limits, check=False)
    assert r.status == "crashed" and "runner died" in r.message, r.describe()
    runner.wait(timeout=10)
    assert run_program(spec, "", "print(4)", limits=LIMITS).output == "4\n"
    assert _runner() is not runner
