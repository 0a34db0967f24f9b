"""Quick smoke runs of the benchmark scripts: each must exit 0 and print its figures — the rows it
promises, with the counts that must hold whatever the machine (every task solved where the inputs
are solvable); timings are measured by hand, never asserted."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

N = r"[\d.]+"
SMOKES = [
    # (script, arguments, needs ../shared/data, lines the output must contain (regular expressions))
    # whole-process start-up of the cheap commands (printed, never asserted)
    ("startup.py", ["--quick"], True,
     [rf"^{re.escape(c)}\s+1\s+{N}\s+{N}$" for c in ("ada --version", "ada --help", "ada plan --help",
                                                      "ada plan <Mining train_0> (lifted)", "ada experiment --help")]
     + [r"^target: ada plan <Mining train_0> \(lifted\) median [\d.]+ s <= 0\.5 s: (met|not met)$"]),
    ("minecraft_planning.py", ["--limit", "2", "--phases", "--slowest", "1"], True,
     [rf"^{b}\s+2\s+2\s+{N}" for b in ("mining", "crafting", "crafting-exists", "compositional")]
     + [rf"^    phases, s summed over tasks: prune {N}  ground {N}  heuristic {N}  search {N}; evaluations \d+",
        rf"^    slowest \(CPU, evaluations\): (train|valid)/\S+ {N} s / \d+ ev$"]),
    ("learn_minecraft.py", ["--limit", "5"], True,
     [rf"^mining\s+5\s.*->.*\s{N}\s+{N}\s+[\d,]+\s+[\d,]+\s+{N}$", rf"^crafting\s+5\s.*->.*\s{N}\s+{N}\s+[\d,]+\s+[\d,]+\s+{N}$"]),
    ("alfred_planning.py", ["--benchmark", "alfred-223", "--limit", "3"], True,
     [r"^all\s+3\s+3\s+100\.0%", r"planning time per task: median"]),
    ("bench_lowlevel.py", ["--tasks", "3", "--bilevel", "2"], True,
     [rf"{b}\s*: solved 2/2" for b in ("mining", "crafting", "crafting-exists", "compositional")]
     + [r"BFS throughput", r"bfs observe=True : \d+ expansions"]),
    ("bench_minecraft_simulator.py", [], False,
     [r"plans reaching the hidden goal: (\d+)/\1 ", r"load compositional\s+\d+ tasks"]),
    # idle vs 2 CPU-bound competitors: the same results (solved ids, failures, per-task work)
    ("determinism_under_load.py", ["evaluate", "--quick"], False,
     [r"^\s+as is .*solved 3/3\s+non-reproducible 0", r"^\s+2 CPU-bound competitors .*solved 3/3\s+non-reproducible 0",
      r"identical: True"]),
    ("planner_budgets.py", ["--quick"], True,
     [rf"^reference {b} \(ground truth\)\s+3\s+3\s+0\s+0\s+0\s" for b in ("mining", "crafting", "compositional")]
     + [r"safety-net hits: 0"]),
    # the compiled propagation gives every evaluation the reference gives
    ("propagation.py", ["--limit", "2", "--benchmarks", "crafting"], True,
     [rf"^crafting\s+2\s+\d+\s+{N}\s+{N}\s+{N}\s+{N}\s+{N}\s+{N}\s+0$"]),
    # the learning run's planner work by outcome (Mining's default cassette run: 100 tasks solved)
    ("learning_cost.py", ["--smoke"], False,
     [r"^\| all \| \| [\d,]+ \| 100 / [\d,]+ \| [\d,]+ / [\d,]+ \| [\d,]+ / [\d,]+ \| 0 / 0 \| 0 / 0 \| 0 / 0 \| [\d,]+ \|$"]),
    # no published completion would have been cut by ada's default max_tokens (the script exits 1 if one would)
    ("completion_lengths.py", [], True,
     [rf"^\| {step} \| \d+ \| \d+ \| \d+ \|$" for step in ("goal", "decompose", "operator")]
     + [r"^\| mining \| operator \| \d+ \|"]),
    ("llm_seam_concurrency.py", ["--quick"], False,
     [r"^\s+8\s+[\d.]+\s+[\d.]+x\s.*\byes$", r"result: identical responses, cache, cassette and accounting"]),
    # each baseline at concurrency 1 and 8 against the simulated endpoint: identical run directories;
    # a round is one batch (its tasks x 4 samples) for Low-level Planning Only (2 tasks: the third is
    # goal-supervised), Subgoal Prediction and Code Policy's "independent" setting; one task's 4
    # samples at a time for Code Policy's default
    ("baseline_concurrency.py", ["--quick"], False,
     [rf"^{b}\s+{c}\s+{N}\s+{N}x\s+{N}\s+\d+\s+{k}\s+\d+\s+identical: True \(2 files\)$"
      for b, k in (("lowlevel-only", 8), ("subgoals", 12), ("code-policy", 4),
                   (r"code-policy \(independent\)", 12)) for c in (1, 8)]
     + [r"SIMULATED endpoint \(a test double", r"^result: every run directory identical at every concurrency$"]),
]


@pytest.mark.parametrize("script,args,needs_data,expected", SMOKES, ids=[s[0] for s in SMOKES])
def test_benchmark_script_prints_its_figures(script, args, needs_data, expected, request):
    if needs_data:
        request.getfixturevalue("shared_data")
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / script), *args],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-3000:]
    for pattern in expected:
        assert re.search(pattern, out.stdout, re.M), f"{script}: no line matching {pattern!r} in\n{out.stdout}"


def test_planners_quick_prints_checked_figures(shared_data):
    # benchmarks/planners.py --quick: ada's lifted planner on 2 tasks of two reference sets; the
    # figures it prints must be there and consistent (every task solved, ratios to itself 1.00)
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "planners.py"), "--quick"],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-3000:]
    rows = {}
    for line in out.stdout.splitlines():
        parts = line.split()
        if len(parts) >= 12 and parts[1] == "lifted":
            rows[parts[0]] = parts
    assert set(rows) == {"mining", "compositional"}, out.stdout
    for name, parts in rows.items():
        assert parts[2] == "2/2", " ".join(parts)
        assert parts[3] == "0"  # nothing skipped
        cpu_med, p95, mx = (float(x) for x in parts[4:7])
        assert 0 < cpu_med <= p95 <= mx
        assert parts[-2:] == ["1.00", "1.00"]  # time and memory ratios of ada to itself


def test_planners_whole_process_quick_solves_both_tasks(shared_data):
    # benchmarks/planners.py --whole-process --quick: `python -m ada plan` as a fresh process per task
    # (Mining and Crafting-exists train_0), beside each Powerlifted configuration when it is built
    # (ada alone otherwise); every ada call must solve with a valid plan, and the figures be printed
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "planners.py"), "--whole-process", "--quick"],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-3000:]
    rows = [r for r in (line.split() for line in out.stdout.splitlines())
            if r[:1] in (["mining"], ["crafting-exists"]) and any(re.fullmatch(r"\d+/\d+", x) for x in r[2:4])]
    assert {r[0] for r in rows} == {"mining", "crafting-exists"}, out.stdout
    for r in rows:
        if "(ada" in r:  # Powerlifted not built: "SET - 1/1 (ada alone: wall median X s)"
            assert r[2] == "1/1", " ".join(r)
        else:  # "SET CONFIG 1/1 1/1 RATIO ..." (per-task best is two words)
            ada = r[3] if r[1] == "per-task" else r[2]
            assert ada == "1/1", " ".join(r)


def test_growth_distractors_are_llm_style_variants_of_the_library():
    # benchmarks/planners.py --growth adds these to the ground truth (29 -> 99 -> 299 operators);
    # they must be distinct, well-formed operators over the same vocabulary, so that only size changes
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import planners
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    from ada.core.domain import Domain, Library
    from ada.envs.registry import environment_for
    from ada.pddl import parse_domain

    env = environment_for("compositional")
    gt = env.ground_truth_library
    extra = planners.distractors(gt, env.vocabulary, 70, seed=0)
    assert len(extra) == 70 and extra == planners.distractors(gt, env.vocabulary, 70, seed=0)  # seeded
    names = [o.name for o in gt] + [o.name for o in extra]
    assert len(set(names)) == len(names)
    kinds = {o.name.rsplit("-", 1)[1].rstrip("0123456789") for o in extra}
    assert kinds == {"copy", "extra", "missing", "swap"}
    originals = {(o.parameters, o.precondition, o.effects) for o in gt}
    assert sum((o.parameters, o.precondition, o.effects) in originals for o in extra) == \
        sum(o.name.rsplit("-", 1)[1].startswith("copy") for o in extra)  # only the renamed copies equal one
    back = parse_domain(Domain(env.vocabulary, Library(tuple(gt) + extra)).to_pddl())
    assert [o.name for o in back.library] == names
