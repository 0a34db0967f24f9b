"""High-level planners side by side, and how the lifted planner's cost grows.

    .venv/bin/python benchmarks/planners.py                     # side by side (sample of each set)
    .venv/bin/python benchmarks/planners.py --per-set 0         # every task of every set (hours)
    .venv/bin/python benchmarks/planners.py --quick             # CI smoke: ada only, 3 tasks
    .venv/bin/python benchmarks/planners.py --planners lifted,powerlifted --per-set 6   # ada vs Powerlifted
    .venv/bin/python benchmarks/planners.py --whole-process --planners lifted,powerlifted --per-set 12   # whole processes, interleaved
    .venv/bin/python benchmarks/planners.py --whole-process --quick   # smoke: 2 tasks (ada alone without Powerlifted's build)
    .venv/bin/python benchmarks/planners.py --growth            # cost vs library size, map size, plan length
    .venv/bin/python benchmarks/planners.py --growth-call 70 train_11 --seed 1 --timeout 900   # one growth call

**Side by side.** Planners: ``lifted`` (ada's lifted planner, ``ada.planning.lifted``), ``fd`` (Fast
Downward ``lama-first`` through up-fast-downward, ``ada.planning.fast_downward``), ``pymimir`` (a
lifted planner on PyPI: its lazy GBFS with its FF heuristic in lifted mode) and ``pyperplan`` (GBFS
with h_FF, pure Python, grounding; run only where its grounding is feasible: at most
``--pyperplan-max`` reachable ground actions by ``ada.planning.auto.estimate_ground_actions``) and
``powerlifted`` (Powerlifted, Corrêa et al. ICAPS 2020/2021, C++; one row per configuration of
``--powerlifted-configs``, see ``POWERLIFTED_CONFIGS``; built by ``benchmarks/peers/build_powerlifted.sh``
with ``benchmarks/peers/powerlifted-rule-base.patch``; it reads no ``exists``: a goal that is not a
conjunction of atoms is compiled into a goal action, :func:`powerlifted_task`, stripped from the plan
before validation). The peers are optional (``pip install -e '.[peers]'``; Powerlifted: the build
script); a missing one is skipped with a note. Sets: the
four reference Mini Minecraft sets with the ground-truth library, the reference compositional set
with the union of the published-run libraries (the first planner call of ``ada evaluate
compositional --run MINING --run CRAFTING --no-check-station`` per task: injective parameters
compiled in), and ALFRED-223 with the ground-truth library on the relevance-pruned problem (what the
ALFRED environment plans). ``--per-set K`` plans K tasks evenly spread over each set (0: all).

Every planner call runs in its own process with the same caps: ``--timeout`` seconds of wall clock
(the process is killed after it) and ``--memory-mb`` of address space (``RLIMIT_AS``, inherited by
Fast Downward's own processes). Per planner and set the script prints: solved (valid plans, checked
by ``ada.planning.validate``), median / p95 / max time of the solved calls — CPU seconds of the call
(the process and its children: robust to other jobs on the machine) and, in brackets, the median
wall clock — expansions (median), peak RSS of the process (median / max, interpreter included) and
the ratios of median time and median peak RSS to ada's lifted planner on the same set. A call that
hits a cap counts as unsolved; after ``--give-up`` consecutive cap hits a planner's remaining tasks of
that set are not run (and count as unsolved: the "skip" column).

**Whole process** (``--whole-process``, the Mini Minecraft sets, ada against Powerlifted): per task, ada
is run as a user runs it — a fresh ``python -m ada plan DOMAIN PROBLEM --planner lifted --timeout T``
on the PDDL written for the peers (``_write_pddl``; the plan read from its printed answer) — and each
Powerlifted configuration as its driver's whole process tree (translator and search, the goal
compiled as above), task by task interleaved: ada and the configurations in an order rotated by one
per task. Every call gets the same caps (``--timeout``: the process group killed 5 s after it, and a
call over it counts as capped; ``RLIMIT_AS`` of ``--memory-mb``) and is timed from before its start
to its exit: wall clock, CPU seconds of the process and its children (``os.wait4``), its planner's
own reported time (ada's ``time:``; Powerlifted's translation plus search ``Total time``); plans are
validated by ``ada.planning.validate``. The processes read bytecode from a ``.pyc`` cache of the run
(``PYTHONPYCACHEPREFIX``; one untimed warm-up call per planner fills it) and find this interpreter
first on ``PATH`` (Powerlifted's translator starts with ``#!/usr/bin/env python3``). Per set and
configuration the script prints solved counts, the median over tasks both solved of the per-task
ratios Powerlifted ÷ ada of wall clock and CPU, and both sides' medians; a "per-task best" row takes,
per task, the fastest configuration that solved it. ``--extra-tasks SET=ID,...`` adds named tasks to
a set's evenly spread ones (both modes); ``--give-up 0`` runs every call.

**Growth** (``--growth``, ada's lifted planner only, one process per point): time and evaluations
against (a) library size — the ground truth plus 0, 70 and 270 distractor operators of the kind an
LLM writes (:func:`distractors`: renamed copies, extra or missing preconditions, other stations or
ingredients), 29 -> 99 -> 299 operators, on compositional reference tasks; (b) map size — generated
compositional tasks on 15, 25, 49 and 100 tiles with 1, 1, 2 and 4 copies of every location and item
(``ada.envs.minecraft.generator.scaled_records``); (c) plan length — the compositional reference
tasks with the ground-truth library, by the length of the plan found. Each curve is plotted into
``--plots`` (default ``docs/``) as ``planner_growth_{library,map,length}.png``.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import random
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from _machine import load_average  # noqa: E402  (benchmarks/_machine.py, beside this script)

MINECRAFT = ("mining", "crafting", "crafting-exists", "compositional")
SETS = MINECRAFT + ("union", "alfred")
PLANNERS = ("lifted", "fd", "pymimir", "pyperplan", "powerlifted")
# Powerlifted configurations (-s search, -e evaluator, -g successor generator), from its papers:
# GBFS + h_add (ICAPS 2021, the delete-relaxation heuristics), the same with h_FF, lazy GBFS with a
# boosted dual queue of preferred operators + h_FF (AAAI 2022, the lifted FF heuristic) and alternated
# BFWS(R_x) + h_FF
# (ICAPS 2022; the README's best satisficing configuration and the driver's default), all with the
# Yannakakis successor generator.
POWERLIFTED_CONFIGS = {
    "gbfs-add": ("gbfs", "add", "yannakakis"),
    "gbfs-ff": ("gbfs", "ff", "yannakakis"),
    "lazy-po-ff": ("lazy-po", "ff", "yannakakis"),
    "alt-bfws1-ff": ("alt-bfws1", "ff", "yannakakis"),
}
POWERLIFTED_DEFAULT = ("gbfs-add", "gbfs-ff", "lazy-po-ff", "alt-bfws1-ff")
POWERLIFTED_BUILD = "benchmarks/peers/build_powerlifted.sh"
CAPPED = ("timeout", "memory")


# ----------------------------------------------------------------------------- worker side


def _rusage() -> tuple[float, float]:
    """(CPU seconds, peak RSS MB) of this process and its waited-for children."""
    me, ch = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = me.ru_utime + me.ru_stime + ch.ru_utime + ch.ru_stime
    return cpu, max(me.ru_maxrss, ch.ru_maxrss) / 1024


def _name_maps(domain, problem):
    ops = {o.name.lower(): o.name for o in domain.library}
    objs = {o.name.lower(): o.name for o in problem.objects}
    objs.update({c.name.lower(): c.name for c in domain.vocabulary.constants})
    return ops, objs


def _plan_from(steps, domain, problem):
    from ada.core.problem import Plan, PlanStep

    ops, objs = _name_maps(domain, problem)
    return Plan(tuple(PlanStep(ops.get(a.lower(), a), tuple(objs.get(x.lower(), x) for x in args)) for a, args in steps))


def _write_pddl(domain, problem, tmp: Path) -> tuple[Path, Path]:
    from ada.planning.fd_pddl import fd_domain_and_problem

    d, p = fd_domain_and_problem(domain, problem)
    dp, pp = tmp / "domain.pddl", tmp / "problem.pddl"
    dp.write_text(d)
    pp.write_text(p)
    return dp, pp


def run_lifted(domain, problem, timeout, memory_mb):
    from ada.planning.lifted import LiftedPlanner

    r = LiftedPlanner().plan(domain, problem, timeout)
    return r.status.value, r.plan, r.expanded, r.evaluated, r.message


def run_fd(domain, problem, timeout, memory_mb):
    from ada.planning.fast_downward import FastDownwardPlanner

    r = FastDownwardPlanner(memory_limit_mb=memory_mb).plan(domain, problem, timeout)
    status = r.status.value
    if r.status.value == "error" and "out of memory" in r.message:
        status = "memory"
    return status, r.plan, r.expanded, None, r.message


def run_pymimir(domain, problem, timeout, memory_mb):
    import pymimir as pm

    with tempfile.TemporaryDirectory() as tmp:
        dp, pp = _write_pddl(domain, problem, Path(tmp))
        d = pm.Domain(str(dp))
        p = pm.Problem(d, str(pp), mode="lifted")
        h = pm.FFHeuristic(p)
        expanded = [0]

        def on_expand(_state):
            expanded[0] += 1

        res = pm.gbfs_lazy(p, p.get_initial_state(), h, max_time_seconds=timeout, on_expand_state=on_expand)
        if res.solution is None:
            status = {"unsolvable": "unsolvable", "exhausted": "unsolvable"}.get(res.status, res.status)
            return status, None, expanded[0], None, f"pymimir: {res.status}"
        steps = [(a.get_action().get_name(), [o.get_name() for o in a.get_objects()]) for a in res.solution]
        # the action's objects may include existential-precondition variables: keep the parameters
        arity = {o.name.lower(): len(o.parameters) for o in domain.library}
        steps = [(n, args[: arity.get(n.lower(), len(args))]) for n, args in steps]
        return "solved", _plan_from(steps, domain, problem), expanded[0], None, ""


def run_pyperplan(domain, problem, timeout, memory_mb):
    from pyperplan import grounding
    from pyperplan.heuristics.relaxation import hFFHeuristic
    from pyperplan.pddl.parser import Parser
    from pyperplan.search import greedy_best_first_search

    with tempfile.TemporaryDirectory() as tmp:
        dp, pp = _write_pddl(domain, problem, Path(tmp))
        parser = Parser(str(dp), str(pp))
        dom = parser.parse_domain()
        prob = parser.parse_problem(dom)
        task = grounding.ground(prob)
        inner = hFFHeuristic(task)
        evals = [0]

        def heuristic(node):
            evals[0] += 1
            return inner(node)

        sol = greedy_best_first_search(task, heuristic)
    if sol is None:
        return "unsolvable", None, None, evals[0], ""
    steps = []
    for op in sol:
        parts = op.name.strip("()").split()
        steps.append((parts[0], parts[1:]))
    return "solved", _plan_from(steps, domain, problem), None, evals[0], ""


def powerlifted_driver() -> Path:
    """Where ``benchmarks/peers/build_powerlifted.sh`` puts Powerlifted's driver (``powerlifted.py``)."""
    cache = os.environ.get("ADA_POWERLIFTED_CACHE") or str(Path.home() / ".cache" / "ada" / "peers" / "powerlifted")
    return Path(cache) / "src" / "powerlifted.py"


def _fresh(name: str, taken) -> str:
    taken = {t.lower() for t in taken}
    while name.lower() in taken:
        name += "_"
    return name


def _plain_goal(goal) -> bool:
    """A conjunction of atoms (or one atom): what Powerlifted's goal reader takes as it is."""
    from ada.core.formula import And, Atom

    if isinstance(goal, Atom):
        return True
    return isinstance(goal, And) and all(_plain_goal(a) for a in goal.args)


def _prenex(formula, taken: set[str]) -> tuple[tuple, object]:
    """(variables, body): ``formula`` with its existential quantifiers pulled out of conjunctions
    (variables renamed apart from ``taken``, which grows), so that the variables can become
    parameters. ValueError for an ``exists`` under ``or``, ``not`` or ``forall``."""
    from ada.core.formula import And, Exists, Param

    if isinstance(formula, Exists):
        binding, variables = {}, []
        for v in formula.variables:
            name = v.name
            while name.lower() in taken:
                name += "_"
            taken.add(name.lower())
            binding[v.name] = name
            variables.append(Param(name, v.type))
        inner, body = _prenex(formula.body.substitute(binding), taken)
        return tuple(variables) + inner, body
    if isinstance(formula, And):
        variables, bodies = (), []
        for a in formula.args:
            vs, b = _prenex(a, taken)
            variables += vs
            bodies.append(b)
        return variables, And(tuple(bodies))
    if "(exists" in formula.to_pddl():
        raise ValueError(f"an exists under {type(formula).__name__.lower()}")
    return (), formula


def powerlifted_task(domain, problem):
    """(domain, problem, goal action name or None) for Powerlifted.

    Powerlifted reads no ``exists`` (its translator stops: 'PDDL feature "exists" not supported
    yet') and no goal but a conjunction of atoms. So a goal that is not one (an ``exists``, as in
    Crafting-exists and ALFRED) is compiled into a goal action: a new operator whose precondition
    is the goal, its existential variables made the operator's parameters, and whose effect is a
    fresh 0-ary atom ``(goal-reached)``; the problem's goal becomes that atom. Plans then end with
    the goal action, which :func:`run_powerlifted` strips before the plan is validated against the
    original task. A plain conjunctive goal is passed as it is (``None``: no goal action). An
    operator precondition's existential variables become extra parameters the same way, appended
    after the operator's own (the plan keeps only the operator's own arguments). ValueError where
    that is impossible (an ``exists`` under ``or``, ``not`` or ``forall``).
    """
    from dataclasses import replace

    from ada.core.domain import Domain, Operator, Predicate
    from ada.core.formula import Atom, Literal

    ops = []
    for op in domain.library:
        if "(exists" not in op.precondition.to_pddl():
            ops.append(op)
            continue
        variables, body = _prenex(op.precondition, {p.name.lower() for p in op.parameters})
        ops.append(replace(op, parameters=tuple(op.parameters) + variables, precondition=body))
    vocab = domain.vocabulary
    if _plain_goal(problem.goal):
        return Domain(vocab, replace(domain.library, operators=tuple(ops))), problem, None
    pred = _fresh("goal-reached", [p.name for p in vocab.predicates])
    action = _fresh("reach-goal", [o.name for o in domain.library] + [p.name for p in vocab.predicates])
    variables, body = _prenex(problem.goal, set())
    ops.append(Operator(action, variables, body, (Literal(Atom(pred, ())),)))
    new_vocab = replace(vocab, predicates=tuple(vocab.predicates) + (Predicate(pred, ()),))
    new_domain = Domain(new_vocab, replace(domain.library, operators=tuple(ops)))
    return new_domain, replace(problem, goal=Atom(pred, ())), action


def _unsupported_by_powerlifted(domain) -> str | None:
    """Why Powerlifted cannot read ``domain``'s preconditions (it takes no negation but ``(not (=
    ..))`` and no ``forall``; its README), or None."""
    from ada.core.formula import And, Atom, Exists, Forall, Not, Or

    def bad(f) -> str | None:
        if isinstance(f, Forall):
            return "forall"
        if isinstance(f, Not):
            return None if isinstance(f.arg, Atom) and f.arg.predicate == "=" else "negation"
        if isinstance(f, (And, Or)):
            return next((b for b in map(bad, f.args) if b), None)
        if isinstance(f, Exists):
            return bad(f.body)
        return None

    for op in domain.library:
        why = bad(op.precondition)
        if why:
            return f"{why} in a precondition ({op.name}): Powerlifted reads only (not (= ..)), no forall"
    return None


def powerlifted_input(domain, problem, tmp: Path) -> tuple[Path, Path, str | None]:
    """Powerlifted's domain and problem files in ``tmp`` (the PDDL written for the other peers, goal
    compiled by :func:`powerlifted_task`) and the goal action's name (or None). ValueError
    ``unsupported: ...`` for a domain Powerlifted cannot read."""
    why = _unsupported_by_powerlifted(domain)
    if why:
        raise ValueError(f"unsupported: {why}")
    try:
        pl_domain, pl_problem, goal_action = powerlifted_task(domain, problem)
    except ValueError as e:
        raise ValueError(f"unsupported: {e}") from None
    dp, pp = _write_pddl(pl_domain, pl_problem, tmp)
    return dp, pp, goal_action


def powerlifted_command(dp: Path, pp: Path, config: str, timeout: float, out_dir: Path) -> tuple[list[str], Path]:
    """(the driver's command line for ``config``, its plan file); its files go into ``out_dir``."""
    import math

    search, evaluator, generator = POWERLIFTED_CONFIGS[config]
    plan_file = out_dir / "plan"
    cmd = [sys.executable, str(powerlifted_driver()), "-d", str(dp), "-i", str(pp), "-s", search, "-e", evaluator,
           "-g", generator, "--time-limit", str(max(1, math.ceil(timeout))), "--plan-file", str(plan_file),
           "--translator-output-file", str(out_dir / "output.lifted")]
    return cmd, plan_file


def powerlifted_outcome(out: str, code: int, plan_file: Path, goal_action, domain, problem):
    """(status, plan, expanded, evaluated, message) from the driver's output, exit code and plan file."""
    import re

    found = re.findall(r"^Expanded (\d+) state", out, re.M)
    expanded = int(found[-1]) if found else None
    found = re.findall(r"^Evaluated (\d+) state", out, re.M)
    evaluated = int(found[-1]) if found else None
    tail = " | ".join(line for line in out.strip().splitlines()[-3:])[:300]
    if code != 0 or not plan_file.exists():
        if "out of time" in out or code == 23:
            return "timeout", None, expanded, evaluated, tail
        if code == 22 or "MemoryError" in out or "bad_alloc" in out:
            return "memory", None, expanded, evaluated, tail
        if code in (11, 12):
            return "unsolvable", None, expanded, evaluated, tail
        return "error", None, expanded, evaluated, f"exit {code}: {tail}"
    steps = []
    for line in plan_file.read_text().splitlines():
        m = re.match(r"\s*\d+:\s*\((\S+)([^)]*)\)", line)
        if m:
            steps.append((m.group(1), m.group(2).split()))
    if goal_action is not None:
        if not steps or steps[-1][0].lower() != goal_action.lower():
            return "error", None, expanded, evaluated, "powerlifted: plan does not end with the goal action"
        steps = steps[:-1]
    arity = {o.name.lower(): len(o.parameters) for o in domain.library}
    steps = [(n, args[: arity.get(n.lower(), len(args))]) for n, args in steps]
    return "solved", _plan_from(steps, domain, problem), expanded, evaluated, ""


def run_powerlifted(domain, problem, timeout, memory_mb, config="lazy-po-ff"):
    """Powerlifted's driver (translator in Python, search in C++) on the PDDL written for the other
    peers, goal compiled by :func:`powerlifted_task`; its own process group, killed at ``timeout``."""
    import signal

    with tempfile.TemporaryDirectory() as tmp:
        try:
            dp, pp, goal_action = powerlifted_input(domain, problem, Path(tmp))
        except ValueError as e:
            return "error", None, None, None, str(e)
        cmd, plan_file = powerlifted_command(dp, pp, config, timeout, Path(tmp))
        proc = subprocess.Popen(cmd, cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                start_new_session=True)
        try:
            out, _ = proc.communicate(timeout=timeout + 5)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
            return "timeout", None, None, None, f"powerlifted killed after {timeout:g} s"
        finally:
            try:
                os.killpg(proc.pid, signal.SIGKILL)  # the search, if the driver left it behind
            except ProcessLookupError:
                pass
        return powerlifted_outcome(out, proc.returncode, plan_file, goal_action, domain, problem)


RUNNERS = {"lifted": run_lifted, "fd": run_fd, "pymimir": run_pymimir, "pyperplan": run_pyperplan,
           "powerlifted": run_powerlifted}


def runner_for(planner: str):
    """The runner of ``planner`` (``powerlifted:CONFIG`` runs Powerlifted with that configuration)."""
    base, _, config = planner.partition(":")
    if base == "powerlifted":
        return lambda d, p, t, m: run_powerlifted(d, p, t, m, config=config or "lazy-po-ff")
    return RUNNERS[base]


def worker(job_file: Path) -> None:
    """Plan every job of ``job_file`` (a pickle) in this process, one JSON line each."""
    from ada.planning.validate import validate_plan

    jobs = pickle.loads(job_file.read_bytes())
    imports = {"lifted": "ada.planning.lifted", "fd": "ada.planning.fast_downward", "pymimir": "pymimir",
               "pyperplan": "pyperplan.search", "powerlifted": "ada.planning.fd_pddl"}
    for p in {j["planner"].partition(":")[0] for j in jobs}:  # imports are not part of a planner call's time
        try:
            __import__(imports[p])
        except ImportError:
            pass
    for job in jobs:
        planner, domain, problem = job["planner"], job["domain"], job["problem"]
        c0, w0 = _rusage()[0], time.perf_counter()
        try:
            status, plan, expanded, evaluated, message = runner_for(planner)(domain, problem, job["timeout"],
                                                                             job["memory_mb"])
        except MemoryError:
            status, plan, expanded, evaluated, message = "memory", None, None, None, "MemoryError"
        except Exception as e:  # a peer that cannot read the input: an error result, not a crash
            status, plan, expanded, evaluated, message = "error", None, None, None, f"{type(e).__name__}: {e}"[:300]
        wall = time.perf_counter() - w0
        cpu, peak = _rusage()
        valid = None
        if plan is not None:
            valid = validate_plan(domain, problem, plan).valid
        print(json.dumps({"id": job["id"], "planner": planner, "status": status, "valid": valid,
                          "cpu": round(cpu - c0, 4), "wall": round(wall, 4), "peak_mb": round(peak, 1),
                          "expanded": expanded, "evaluated": evaluated,
                          "length": len(plan) if plan is not None else None, "message": message[:200]}), flush=True)


# ----------------------------------------------------------------------------- parent side


def _limit_memory(mb: int):
    def set_limit():
        b = mb * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (b, b))
    return set_limit


def run_jobs(jobs: list[dict], timeout: float, memory_mb: int, tmp: Path) -> list[dict]:
    """Run ``jobs`` in one fresh process (killed ``timeout`` + 15 s after its start); rows per job."""
    path = tmp / f"jobs-{os.getpid()}-{time.monotonic_ns()}.pkl"
    path.write_bytes(pickle.dumps(jobs))
    cmd = [sys.executable, __file__, "--worker", str(path)]
    cap = timeout * len(jobs) + 15.0
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=cap, preexec_fn=_limit_memory(memory_mb),
                             cwd=ROOT)
        rows = [json.loads(line) for line in out.stdout.splitlines() if line.startswith("{")]
        if len(rows) < len(jobs):
            status = "memory" if ("MemoryError" in out.stderr or out.returncode < 0) else "error"
            done = {r["id"] for r in rows}
            rows += [{"id": j["id"], "planner": j["planner"], "status": status, "valid": None, "cpu": None,
                      "wall": None, "peak_mb": None, "expanded": None, "evaluated": None, "length": None,
                      "message": out.stderr.strip().splitlines()[-1][:200] if out.stderr.strip() else ""}
                     for j in jobs if j["id"] not in done]
    except subprocess.TimeoutExpired:
        rows = [{"id": j["id"], "planner": j["planner"], "status": "timeout", "valid": None, "cpu": None,
                 "wall": None, "peak_mb": None, "expanded": None, "evaluated": None, "length": None,
                 "message": f"killed after {cap:g} s"} for j in jobs]
    finally:
        path.unlink(missing_ok=True)
    for r in rows:
        if r["status"] == "timeout" or (r["wall"] is not None and r["wall"] > timeout):
            r["status"] = "timeout"
    return rows


def spread(items: list, k: int) -> list:
    """``k`` items evenly spread over ``items`` (all when ``k`` is 0 or too large)."""
    if k <= 0 or k >= len(items):
        return list(items)
    return [items[(i * len(items)) // k] for i in range(k)]


def minecraft_jobs(bench: str, per_set: int, data, extra: tuple[str, ...] = ()) -> list[tuple[str, object, object]]:
    """``per_set`` tasks evenly spread over the reference set, then the tasks ``extra`` names that are
    not among them (in the set's order), with the ground-truth library."""
    from ada.core.domain import Domain
    from ada.envs.registry import environment_for, load_tasks

    env = environment_for(bench)
    domain = Domain(env.vocabulary, env.ground_truth_library)
    every = list(load_tasks(bench, source="reference", splits=None, data_root=data))
    tasks = spread(every, per_set)
    unknown = sorted(set(extra) - {t.id for t in every})
    if unknown:
        raise SystemExit(f"error: --extra-tasks: no task {', '.join(unknown)} in {bench}")
    chosen = {t.id for t in tasks}
    tasks += [t for t in every if t.id in set(extra) and t.id not in chosen]
    return [(t.id, domain, t.problem) for t in tasks]


def extra_tasks(args, set_name: str) -> tuple[str, ...]:
    """The task ids ``--extra-tasks SET=ID,...`` adds to ``set_name``."""
    return tuple(getattr(args, "extra_tasks", {}).get(set_name, ()))


def _extra_tasks_arg(text: str) -> tuple[str, tuple[str, ...]]:
    name, sep, ids = text.partition("=")
    if not sep or name not in MINECRAFT or not ids:
        raise argparse.ArgumentTypeError(f"expected SET=ID[,ID...] with SET one of {', '.join(MINECRAFT)}: {text!r}")
    return name, tuple(i for i in ids.split(",") if i)


def union_jobs(per_set: int, data, runs: list[Path]) -> list[tuple[str, object, object]]:
    """The first lifted-planner call of ``ada evaluate compositional`` with the union, per task."""
    from ada.learner.config import AdaConfig
    from ada.envs.registry import load_tasks
    from ada.runs.learning import evaluate_library, load_runs
    from ada.planning.budget import PlanningBudget
    from ada.planning.lifted.planner import LiftedPlanner

    lib, policy = load_runs(runs)
    ids = [t.id for t in spread(list(load_tasks("compositional", source="reference", splits=None, data_root=data)),
                                per_set)]
    captured: dict[str, tuple] = {}
    orig = LiftedPlanner.plan
    current = [""]

    def capture(self, domain, problem, timeout=None):
        captured.setdefault(current[0], (domain, problem))
        return orig(self, domain, problem, timeout)

    LiftedPlanner.plan = capture
    try:
        for tid in ids:  # one evaluation per task, with a 1-evaluation budget: only the call is wanted
            current[0] = tid
            evaluate_library(lib, "compositional", check_station=False, policy=policy, task_ids=[tid], data_root=data,
                             config=AdaConfig(operator_retries=0, planning=PlanningBudget(max_evaluations=1)))
    finally:
        LiftedPlanner.plan = orig
    return [(tid, *captured[tid]) for tid in ids if tid in captured]


def alfred_jobs(per_set: int, data) -> list[tuple[str, object, object]]:
    from ada.core.domain import Domain
    from ada.envs.alfred.pruning import prune_problem
    from ada.envs.registry import environment_for, load_tasks

    env = environment_for("alfred")
    domain = Domain(env.vocabulary, env.ground_truth_library)
    tasks = spread(list(load_tasks("alfred", data_root=data, splits=None)), per_set)
    return [(t.id, domain, prune_problem(domain, t.problem)) for t in tasks]


def available(planner: str) -> str | None:
    """None if ``planner`` can run here, else why not."""
    if planner.partition(":")[0] == "powerlifted":
        driver = powerlifted_driver()
        if not driver.is_file() or not (driver.parent / "builds" / "release" / "search" / "search").is_file():
            return f"Powerlifted not built at {driver.parent} (build it: {POWERLIFTED_BUILD})"
        return None
    mod = {"pymimir": "pymimir", "pyperplan": "pyperplan"}.get(planner)
    if mod is None:
        return None
    try:
        __import__(mod)
    except ImportError:
        return f"{planner} not installed (pip install -e '.[peers]')"
    return None


def pct(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[max(0, -(-int(q * 100) * len(xs) // 100) - 1)] if xs else float("nan")


def summarise(rows: list[dict], n_tasks: int) -> dict:
    ok = [r for r in rows if r["status"] == "solved" and r["valid"]]
    cpu = [r["cpu"] for r in ok]
    wall = [r["wall"] for r in ok]
    mem = [r["peak_mb"] for r in rows if r["peak_mb"] is not None]
    exp = [r["expanded"] if r["expanded"] is not None else r["evaluated"] for r in ok]
    exp = [e for e in exp if e is not None]
    return {
        "tasks": n_tasks, "run": len(rows), "solved": len(ok),
        "capped": sum(r["status"] in CAPPED for r in rows),
        "invalid": sum(r["status"] == "solved" and not r["valid"] for r in rows),
        "cpu_median": statistics.median(cpu) if cpu else None, "cpu_p95": pct(cpu, 0.95) if cpu else None,
        "cpu_max": max(cpu) if cpu else None, "wall_median": statistics.median(wall) if wall else None,
        "expanded_median": statistics.median(exp) if exp else None,
        "peak_mb_median": statistics.median(mem) if mem else None, "peak_mb_max": max(mem) if mem else None,
        "statuses": sorted({r["status"] for r in rows} - {"solved"}),
        "first_error": next((r["message"] for r in rows if r["status"] == "error"), ""),
    }


def fmt(x, spec: str = ".2f", none: str = "-") -> str:
    return none if x is None else format(x, spec)


def side_by_side(args, tmp: Path) -> int:
    planners = []
    for p in args.planners:  # "powerlifted": one row per configuration
        planners += [f"powerlifted:{c}" for c in args.powerlifted_configs] if p == "powerlifted" else [p]
    notes = []
    for p in list(planners):
        why = available(p)
        if why:
            notes.append(f"skipped {p}: {why}")
            planners.remove(p)
    print(f"caps per planner call: {args.timeout:g} s wall clock, {args.memory_mb} MB address space; "
          f"{'all tasks' if args.per_set == 0 else f'{args.per_set} tasks per set (evenly spread)'}")
    for n in notes:
        print(n)
    pw = max([10] + [len(p) for p in planners])
    header = (f"{'set':16} {'planner':{pw}} {'solved':>9} {'skip':>4} {'cpu med':>8} {'p95':>7} {'max':>7} "
              f"{'(wall med)':>10} {'expanded':>8} {'RSS MB med':>10} {'max':>6} {'t/ada':>7} {'RSS/ada':>7}  notes")
    print(header, flush=True)
    all_rows, summaries = [], []
    from ada.planning.auto import estimate_ground_actions

    for set_name in args.sets:
        t0 = time.perf_counter()
        if set_name in MINECRAFT:
            jobs = minecraft_jobs(set_name, args.per_set, args.data, extra_tasks(args, set_name))
        elif set_name == "union":
            jobs = union_jobs(args.per_set, args.data, args.union_runs)
        else:
            jobs = alfred_jobs(args.per_set, args.data)
        prep = time.perf_counter() - t0
        ada_summary = None
        for planner in planners:
            rows = []
            streak = 0
            skipped = 0
            note = ""
            for tid, domain, problem in jobs:
                if args.give_up and streak >= args.give_up:
                    skipped += 1
                    continue
                if planner == "pyperplan":
                    n = estimate_ground_actions(domain, problem)
                    if n > args.pyperplan_max:
                        note = f"grounding infeasible (~{n:,} ground actions > {args.pyperplan_max:,})"
                        skipped += 1
                        continue
                job = {"id": tid, "planner": planner, "domain": domain, "problem": problem,
                       "timeout": args.timeout, "memory_mb": args.memory_mb}
                r = run_jobs([job], args.timeout, args.memory_mb, tmp)[0]
                r["set"] = set_name
                rows.append(r)
                streak = streak + 1 if r["status"] in CAPPED else 0
            all_rows += rows
            s = summarise(rows, len(jobs))
            s.update(set=set_name, planner=planner, skipped=skipped)
            if planner == "lifted":
                ada_summary = s
            tr = rr = None
            if ada_summary and s["cpu_median"] is not None and ada_summary["cpu_median"]:
                tr = s["cpu_median"] / ada_summary["cpu_median"]
            if ada_summary and s["peak_mb_median"] and ada_summary["peak_mb_median"]:
                rr = s["peak_mb_median"] / ada_summary["peak_mb_median"]
            s.update(time_ratio=tr, rss_ratio=rr)
            summaries.append(s)
            if s["first_error"].startswith("unsupported:"):
                note = s["first_error"]
                s["first_error"] = ""
            if skipped and not note:
                note = f"{skipped} not run after {args.give_up} cap hits in a row"
            if s["statuses"]:
                note = (note + "; " if note else "") + "other outcomes: " + ",".join(s["statuses"])
            if s["first_error"]:
                note += f" ({s['first_error'][:90]})"
            print(f"{set_name:16} {planner:{pw}} {s['solved']:>4}/{s['tasks']:<4} {skipped:>4} {fmt(s['cpu_median'], '.3f'):>8} "
                  f"{fmt(s['cpu_p95'], '.3f'):>7} {fmt(s['cpu_max'], '.3f'):>7} {'(' + fmt(s['wall_median']) + ')':>10} "
                  f"{fmt(s['expanded_median'], '.0f'):>8} {fmt(s['peak_mb_median'], '.0f'):>10} {fmt(s['peak_mb_max'], '.0f'):>6} "
                  f"{fmt(tr):>7} {fmt(rr):>7}  {note}", flush=True)
        print(f"{'':16} (tasks prepared in {prep:.1f} s)")
    print("time = CPU seconds of the planner call in its own process (children included), solved calls only; "
          "wall clock in brackets; expanded = expansions (pyperplan: heuristic evaluations); "
          "t/ada, RSS/ada = ratio of medians to ada's lifted planner on the same set.")
    if args.json:
        Path(args.json).write_text(json.dumps({"summaries": summaries, "rows": all_rows}, indent=1))
    bad = [s for s in summaries if s["invalid"]]
    return 1 if bad else 0


# ----------------------------------------------------------------------------- whole process


def whole_process_env(tmp: Path) -> dict[str, str]:
    """The environment of every timed process: bytecode cached as an installed program has it (a
    ``.pyc`` cache of this run, ``PYTHONPYCACHEPREFIX``, filled by the untimed warm-up, so nothing is
    written beside the sources), and this interpreter's folder first on ``PATH``, so that
    Powerlifted's translator (``#!/usr/bin/env python3``) runs on this interpreter, not through a
    version manager's shim (pyenv's costs 60-160 ms a start here)."""
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = str(tmp / "pycache")
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", "")
    return env


def whole_call(cmd: list[str], cwd: Path, env: dict[str, str], timeout: float, memory_mb: int) -> dict:
    """Run ``cmd`` as one fresh process (its own session, ``RLIMIT_AS`` of ``memory_mb``, its process
    group killed ``timeout`` + 5 s after the start); wall clock from before the start to the exit,
    CPU and peak RSS from ``os.wait4`` (the process and its waited-for children). The peak RSS is
    floored by this process's own RSS at the fork (Linux keeps the pre-exec high-water mark), so it is
    recorded in the rows but not printed."""
    import signal
    import threading

    cwd.mkdir(parents=True, exist_ok=True)
    out_path = cwd / "output.txt"
    killed = threading.Event()
    with open(out_path, "wb") as out_f:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdin=subprocess.DEVNULL, stdout=out_f,
                                stderr=subprocess.STDOUT, start_new_session=True,
                                preexec_fn=_limit_memory(memory_mb))

        def kill():
            killed.set()
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass

        timer = threading.Timer(timeout + 5, kill)
        timer.start()
        _, status, ru = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        timer.cancel()
        timer.join()  # no thread left when the next call forks (preexec_fn)
        proc.returncode = os.waitstatus_to_exitcode(status)
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # anything the process left behind
    except ProcessLookupError:
        pass
    return {"code": proc.returncode, "out": out_path.read_text(errors="replace"), "wall": wall,
            "cpu": ru.ru_utime + ru.ru_stime, "peak_mb": ru.ru_maxrss / 1024,
            "killed": killed.is_set() or wall > timeout}


def ada_command(dp: Path, pp: Path, timeout: float) -> list[str]:
    """``ada plan DOMAIN PROBLEM --planner lifted`` as a user runs it (``python -m ada`` is what the
    ``ada`` script runs), the cap as its wall-clock safety net."""
    return [sys.executable, "-m", "ada", "plan", str(dp), str(pp), "--planner", "lifted", "--timeout", f"{timeout:g}"]


def ada_outcome(out: str, code: int, domain, problem):
    """(status, plan, expanded, evaluated, own seconds, message) from ``ada plan``'s printed answer:
    ``;; planner: NAME  status: S  time: Ts``, ``;; work: E evaluations, X expansions, ...``, the
    plan's lines ``(action arg ...)``."""
    import re

    head = re.search(r"^;; planner: \S+\s+status: (\S+)\s+time: ([\d.]+)s", out, re.MULTILINE)
    work = re.search(r"^;; work: ([\d,]+) evaluations, ([\d,]+) expansions", out, re.MULTILINE)
    evaluated, expanded = (int(work.group(1).replace(",", "")), int(work.group(2).replace(",", ""))) if work else (None, None)
    tail = " | ".join(out.strip().splitlines()[-2:])[:300]
    if head is None:
        status = "memory" if "MemoryError" in out else "error"
        return status, None, expanded, evaluated, None, f"exit {code}: {tail}"
    status, own = head.group(1), float(head.group(2))
    if status != "solved":
        return status, None, expanded, evaluated, own, tail
    steps = [(parts[0], parts[1:]) for line in out.splitlines() if line.startswith("(")
             for parts in [line.strip().strip("()").split()]]
    return "solved", _plan_from(steps, domain, problem), expanded, evaluated, own, ""


def powerlifted_own_time(out: str) -> float | None:
    """Powerlifted's own reported time: the translator's ``Total translation time`` plus the search's
    ``Total time`` (seconds), or None when either is missing."""
    import re

    tr = re.findall(r"^Total translation time: ([\d.]+)s", out, re.MULTILINE)
    se = re.findall(r"^Total time: ([\d.]+)", out, re.MULTILINE)
    return float(tr[-1]) + float(se[-1]) if tr and se else None


def whole_process_call(planner: str, task: dict, timeout: float, memory_mb: int, env: dict, call_dir: Path) -> dict:
    """One timed whole-process call of ``planner`` (``lifted`` or ``powerlifted:CONFIG``) on ``task``
    (its PDDL files written beforehand), its plan validated against the original task."""
    from ada.planning.validate import validate_plan

    domain, problem = task["domain"], task["problem"]
    base, _, config = planner.partition(":")
    row = {"id": task["id"], "set": task["set"], "planner": planner, "status": "error", "valid": None, "wall": None,
           "cpu": None, "peak_mb": None, "own": None, "expanded": None, "evaluated": None, "length": None,
           "message": ""}
    if base == "lifted":
        r = whole_call(ada_command(task["ada_files"][0], task["ada_files"][1], timeout), call_dir, env, timeout,
                       memory_mb)
        status, plan, expanded, evaluated, own, message = ada_outcome(r["out"], r["code"], domain, problem)
    else:
        if isinstance(task["pl_files"], str):  # why Powerlifted cannot read it
            row["message"] = task["pl_files"]
            return row
        dp, pp, goal_action = task["pl_files"]
        cmd, plan_file = powerlifted_command(dp, pp, config, timeout, call_dir)
        r = whole_call(cmd, call_dir, env, timeout, memory_mb)
        status, plan, expanded, evaluated, message = powerlifted_outcome(r["out"], r["code"], plan_file, goal_action,
                                                                         domain, problem)
        own = powerlifted_own_time(r["out"])
    if r["killed"]:
        status, plan = "timeout", None
        message = message or f"killed after {timeout:g} s"
    valid = validate_plan(domain, problem, plan).valid if plan is not None else None
    row.update(status=status, valid=valid, wall=round(r["wall"], 4), cpu=round(r["cpu"], 4),
               peak_mb=round(r["peak_mb"], 1), own=own, expanded=expanded, evaluated=evaluated,
               length=len(plan) if plan is not None else None, message=message[:200])
    return row


def whole_process_tasks(set_name: str, args, tmp: Path) -> list[dict]:
    """The set's tasks with their files: ada's input (the PDDL written for the peers, ``_write_pddl``)
    and Powerlifted's (goal compiled, :func:`powerlifted_input`; a string where it cannot read it)."""
    tasks = []
    for tid, domain, problem in minecraft_jobs(set_name, args.per_set, args.data, extra_tasks(args, set_name)):
        d = tmp / "tasks" / set_name / tid
        (d / "ada").mkdir(parents=True)
        (d / "pl").mkdir()
        try:
            pl_files = powerlifted_input(domain, problem, d / "pl")
        except ValueError as e:
            pl_files = str(e)
        tasks.append({"id": tid, "set": set_name, "domain": domain, "problem": problem,
                      "ada_files": _write_pddl(domain, problem, d / "ada"), "pl_files": pl_files})
    return tasks


def _med(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def compare(ada_rows: dict, pl_rows: dict) -> dict:
    """ada against one Powerlifted configuration (rows by task id): solved counts, and over the tasks
    both solved the median of the per-task ratios PL ÷ ada (wall, CPU) and each side's medians."""
    def ok(r) -> bool:
        return r is not None and r["status"] == "solved" and bool(r["valid"])

    ids = list(ada_rows)
    both = [i for i in ids if ok(ada_rows[i]) and ok(pl_rows.get(i))]
    a, p = [ada_rows[i] for i in both], [pl_rows[i] for i in both]
    return {
        "tasks": len(ids), "ada_solved": sum(ok(ada_rows[i]) for i in ids),
        "pl_solved": sum(ok(pl_rows.get(i)) for i in ids), "both": len(both),
        "wall_ratio": _med([y["wall"] / x["wall"] for x, y in zip(a, p)]),
        "cpu_ratio": _med([y["cpu"] / x["cpu"] for x, y in zip(a, p) if x["cpu"] > 0]),
        "pl_faster": sum(y["wall"] < x["wall"] for x, y in zip(a, p)),
        "ada_wall": _med([x["wall"] for x in a]), "pl_wall": _med([y["wall"] for y in p]),
        "ada_cpu": _med([x["cpu"] for x in a]), "pl_cpu": _med([y["cpu"] for y in p]),
        "ada_own": _med([x["own"] for x in a]), "pl_own": _med([y["own"] for y in p]),
        "ada_invalid": sum(r["status"] == "solved" and not r["valid"] for r in ada_rows.values()),
        "pl_invalid": sum(r["status"] == "solved" and not r["valid"] for r in pl_rows.values()),
        "pl_unsolved": [f"{i} ({pl_rows[i]['status']})" if i in pl_rows else f"{i} (not run)"
                        for i in ids if not ok(pl_rows.get(i))],
        "ada_unsolved": [f"{i} ({ada_rows[i]['status']})" for i in ids if not ok(ada_rows[i])],
    }


def best_of(pl: dict[str, dict], ids: list[str]) -> dict:
    """The per-task best Powerlifted configuration: per task, the solved call with the least wall
    clock among the configurations (rows by configuration, then task id)."""
    best = {}
    for i in ids:
        cands = [rows[i] for rows in pl.values() if i in rows and rows[i]["status"] == "solved" and rows[i]["valid"]]
        best[i] = min(cands, key=lambda r: r["wall"]) if cands else {"status": "unsolved", "valid": None}
    return best


def whole_process(args, tmp: Path) -> int:
    """ada and each Powerlifted configuration as whole processes, task by task interleaved."""
    t_start = time.perf_counter()
    planners = ["lifted"] if "lifted" in args.planners else []
    if "powerlifted" in args.planners:
        planners += [f"powerlifted:{c}" for c in args.powerlifted_configs]
    notes = []
    ignored = [p for p in args.planners if p not in ("lifted", "powerlifted")]
    if ignored and args.planners != list(PLANNERS):
        notes.append(f"not run: {', '.join(ignored)} (--whole-process compares ada with Powerlifted)")
    for p in list(planners):
        why = available(p)
        if why:
            notes.append(f"skipped {p}: {why}")
            planners.remove(p)
    if "lifted" not in planners:
        print("--whole-process compares against ada's lifted planner: add lifted to --planners", file=sys.stderr)
        return 2
    env = whole_process_env(tmp)
    sampling = "all tasks" if args.per_set == 0 else f"{args.per_set} tasks per set (evenly spread)"
    extras = "; ".join(f"{s}: + {', '.join(ids)}" for s, ids in sorted(args.extra_tasks.items()))
    print(f"whole process per call (ada: python -m ada plan DOMAIN PROBLEM --planner lifted; Powerlifted: its "
          f"driver, translator and search); caps per call: {args.timeout:g} s wall clock, {args.memory_mb} MB "
          f"address space; {sampling}{'; ' + extras if extras else ''}", flush=True)
    print(f"start: {load_average()}", flush=True)
    for n in notes:
        print(n)
    all_rows: list[dict] = []
    rows: dict[tuple[str, str], dict[str, dict]] = {}
    set_tasks: dict[str, list[dict]] = {}
    k = 0  # tasks so far, over all sets: the rotation of the call order
    for set_name in args.sets:
        t0 = time.perf_counter()
        tasks = whole_process_tasks(set_name, args, tmp)
        set_tasks[set_name] = tasks
        print(f"{set_name}: {len(tasks)} tasks ({', '.join(t['id'] for t in tasks)}), files written in "
              f"{time.perf_counter() - t0:.1f} s", flush=True)
        if k == 0:  # untimed warm-up: page cache and the run's .pyc cache, once per planner
            for p in planners:
                whole_process_call(p, tasks[0], args.timeout, args.memory_mb, env,
                                   tmp / "calls" / "warm-up" / p.replace(":", "-"))
        streak = {p: 0 for p in planners}
        for task in tasks:
            order = planners[k % len(planners):] + planners[:k % len(planners)]
            k += 1
            for p in order:
                if args.give_up and streak[p] >= args.give_up:
                    r = {"id": task["id"], "set": set_name, "planner": p, "status": "skipped", "valid": None,
                         "wall": None, "cpu": None, "peak_mb": None, "own": None, "expanded": None,
                         "evaluated": None, "length": None, "message": f"not run after {args.give_up} cap hits"}
                else:
                    r = whole_process_call(p, task, args.timeout, args.memory_mb, env,
                                           tmp / "calls" / set_name / task["id"] / p.replace(":", "-"))
                    streak[p] = streak[p] + 1 if r["status"] in CAPPED else 0
                rows.setdefault((set_name, p), {})[task["id"]] = r
                all_rows.append(r)
                mark = "ok" if r["status"] == "solved" and r["valid"] else ("INVALID" if r["status"] == "solved" else r["status"])
                print(f"  {set_name:15} {task['id']:9} {p:25} {mark:8} wall {fmt(r['wall'], '.3f'):>7} "
                      f"cpu {fmt(r['cpu'], '.3f'):>7} own {fmt(r['own'], '.3f'):>7}"
                      + (f"  {r['message'][:120]}" if r["message"] and mark != "ok" else ""), flush=True)
        print(f"  ({set_name} done, {load_average()})", flush=True)

    summaries = []
    print()
    print(f"end: {load_average()}; {time.perf_counter() - t_start:.0f} s in all")
    pw = max([12] + [len(p) for p in planners])
    print(f"{'set':16} {'Powerlifted':{pw}} {'ada':>7} {'PL':>7} {'wall PL/ada':>11} {'CPU PL/ada':>10} "
          f"{'PL faster':>9} {'ada wall':>8} {'PL wall':>8} {'ada CPU':>8} {'PL CPU':>8} {'ada own':>8} {'PL own':>8}  "
          "PL unsolved")
    for set_name in args.sets:
        ids = [t["id"] for t in set_tasks[set_name]]
        ada_rows = rows[(set_name, "lifted")]
        pl = {p: rows[(set_name, p)] for p in planners if p != "lifted"}
        entries = [(p.partition(":")[2], pl[p]) for p in pl]
        if len(pl) > 1:
            entries.append(("per-task best", best_of(pl, ids)))
        if not entries:
            a = compare(ada_rows, {})
            print(f"{set_name:16} {'-':{pw}} {str(a['ada_solved']) + '/' + str(a['tasks']):>7} (ada alone: wall median "
                  f"{fmt(_med([r['wall'] for r in ada_rows.values() if r['status'] == 'solved']), '.3f')} s)")
            summaries.append({"set": set_name, "powerlifted": None, **a})
        for name, pl_rows in entries:
            c = compare(ada_rows, pl_rows)
            c.update(set=set_name, powerlifted=name)
            summaries.append(c)
            unsolved = ", ".join(c["pl_unsolved"])
            print(f"{set_name:16} {name:{pw}} {str(c['ada_solved']) + '/' + str(c['tasks']):>7} "
                  f"{str(c['pl_solved']) + '/' + str(c['tasks']):>7} "
                  f"{fmt(c['wall_ratio']):>11} {fmt(c['cpu_ratio']):>10} {str(c['pl_faster']) + '/' + str(c['both']):>9} "
                  f"{fmt(c['ada_wall'], '.3f'):>8} {fmt(c['pl_wall'], '.3f'):>8} {fmt(c['ada_cpu'], '.3f'):>8} "
                  f"{fmt(c['pl_cpu'], '.3f'):>8} {fmt(c['ada_own'], '.3f'):>8} {fmt(c['pl_own'], '.3f'):>8}  "
                  f"{unsolved}", flush=True)
        if compare(ada_rows, {})["ada_unsolved"]:
            print(f"{'':16} ada unsolved: {', '.join(compare(ada_rows, {})['ada_unsolved'])}")
    print("ada, PL = tasks solved (plan valid by ada.planning.validate); wall / CPU PL/ada = median over the tasks "
          "both solved of the per-task ratio Powerlifted ÷ ada of the whole process's wall clock / CPU seconds "
          "(the process and its children, os.wait4); PL faster = tasks (of those) where Powerlifted's wall clock "
          "was less; medians of wall, CPU and own time (the planner's reported time: ada's 'time:', Powerlifted's "
          "translation + search 'Total time') over the tasks both solved; per-task best = the fastest solved "
          "configuration per task.")
    if args.json:
        Path(args.json).write_text(json.dumps({"summaries": summaries, "rows": all_rows}, indent=1))
    bad = any(r["status"] == "solved" and not r["valid"] for r in all_rows)
    return 1 if bad else 0


# ----------------------------------------------------------------------------- growth


def distractors(library, vocabulary, n: int, seed: int = 0) -> tuple:
    """``n`` operators of the kind an LLM writes beside the right ones, from ``library`` (seeded):
    renamed copies, variants with an extra or a missing precondition, and variants with one constant
    of the precondition replaced by another of the same type (another station, another ingredient)."""
    from ada.core.domain import Operator
    from ada.core.formula import And, Atom, conjuncts

    rng = random.Random(f"ada-distractors:{seed}")
    ops = list(library)
    consts_by_type: dict[str, list[str]] = {}
    for c in vocabulary.constants:
        consts_by_type.setdefault(c.type, []).append(c.name)
    const_type = {c.name: c.type for c in vocabulary.constants}
    preds = list(vocabulary.predicates)
    out = []
    k = 0
    while len(out) < n:
        op = ops[k % len(ops)]
        kind = ("copy", "extra", "missing", "swap")[(k // len(ops) + k) % 4]
        k += 1
        pre = list(conjuncts(op.precondition))
        if kind == "extra":
            p = rng.choice(preds)
            args = []
            for q in p.params:
                cands = [x.name for x in op.parameters if x.type == q.type or vocabulary.is_subtype(x.type, q.type)]
                cands += consts_by_type.get(q.type, []) if not cands or rng.random() < 0.5 else []
                if not cands:
                    break
                args.append(rng.choice(cands))
            if len(args) != len(p.params):
                continue
            pre.append(Atom(p.name, tuple(args)))
        elif kind == "missing":
            if len(pre) < 2:
                continue
            pre.pop(rng.randrange(len(pre)))
        elif kind == "swap":
            spots = [(i, j) for i, lit in enumerate(pre) if isinstance(lit, Atom)
                     for j, a in enumerate(lit.args) if a in const_type and len(consts_by_type[const_type[a]]) > 1]
            if not spots:
                continue
            i, j = rng.choice(spots)
            lit = pre[i]
            old = lit.args[j]
            new = rng.choice([c for c in consts_by_type[const_type[old]] if c != old])
            pre[i] = Atom(lit.predicate, lit.args[:j] + (new,) + lit.args[j + 1:])
        out.append(Operator(f"{op.name}-{kind}{k}", op.parameters, And(tuple(pre)), op.effects))
    return tuple(out)


def growth(args, tmp: Path) -> int:
    from ada.core.domain import Domain, Library
    from ada.envs.registry import environment_for, load_tasks
    from ada.envs.minecraft.datasets import records_to_tasks
    from ada.envs.minecraft.generator import scaled_records

    env = environment_for("compositional")
    gt = env.ground_truth_library
    tasks = spread(list(load_tasks("compositional", source="reference", splits=None, data_root=args.data)),
                   args.growth_tasks)
    results: dict[str, list] = {"library": [], "map": [], "length": []}

    def point(jobs) -> list[dict]:
        return run_jobs(jobs, args.timeout, args.memory_mb, tmp)

    def summary_line(label: str, rows: list[dict]) -> dict:
        ok = [r for r in rows if r["status"] == "solved" and r["valid"]]
        cpu = [r["cpu"] for r in ok]
        ev = [r["evaluated"] for r in ok]
        worst = max(ok, key=lambda r: (r["evaluated"], r["cpu"]), default=None)
        s = {"label": label, "tasks": len(rows), "solved": len(ok),
             "cpu_median": statistics.median(cpu) if cpu else None, "cpu_max": max(cpu) if cpu else None,
             "eval_median": statistics.median(ev) if ev else None, "eval_max": max(ev) if ev else None,
             "peak_mb": max((r["peak_mb"] or 0) for r in rows), "worst": worst["id"] if worst else None,
             "unsolved": [f"{r['id']} ({r['status']})" for r in rows if not (r["status"] == "solved" and r["valid"])]}
        print(f"  {label:28} solved {s['solved']:>3}/{s['tasks']:<3} cpu median {fmt(s['cpu_median'], '.3f'):>7} "
              f"max {fmt(s['cpu_max']):>6}  evaluations median {fmt(s['eval_median'], '.0f'):>5} max "
              f"{fmt(s['eval_max'], '.0f'):>6}  peak RSS {s['peak_mb']:.0f} MB  most evaluations: {s['worst']}"
              + (f"  unsolved: {', '.join(s['unsolved'])}" if s["unsolved"] else ""), flush=True)
        return s

    print(f"(a) library size: compositional reference tasks ({len(tasks)}), ground truth + distractors")
    for extra in (0, 70, 270):
        lib = Library(tuple(gt) + distractors(gt, env.vocabulary, extra, seed=args.seed))
        domain = Domain(env.vocabulary, lib)
        jobs = [{"id": t.id, "planner": "lifted", "domain": domain, "problem": t.problem, "timeout": args.timeout,
                 "memory_mb": args.memory_mb} for t in tasks]
        s = summary_line(f"{len(lib)} operators", point(jobs))
        s["x"] = len(lib)
        results["library"].append(s)

    print(f"(b) map size: generated compositional tasks ({args.growth_tasks} per size, seed {args.seed})")
    domain = Domain(env.vocabulary, gt)
    for tiles, copies in ((15, 1), (25, 1), (49, 2), (100, 4)):
        recs = scaled_records(tiles, copies, seed=args.seed, n_tasks=args.growth_tasks)
        ts = records_to_tasks(recs, "compositional", "generated", f"scaled:{tiles}x{copies}")
        jobs = [{"id": t.id, "planner": "lifted", "domain": domain, "problem": t.problem, "timeout": args.timeout,
                 "memory_mb": args.memory_mb} for t in ts]
        n_obj = recs[0]["nr_objects"]
        s = summary_line(f"{tiles} tiles, {n_obj} objects", point(jobs))
        s["x"] = tiles
        results["map"].append(s)

    print("(c) plan length: compositional reference tasks, ground truth (every task)")
    all_tasks = list(load_tasks("compositional", source="reference", splits=None, data_root=args.data))
    jobs = [{"id": t.id, "planner": "lifted", "domain": domain, "problem": t.problem, "timeout": args.timeout,
             "memory_mb": args.memory_mb} for t in all_tasks]
    rows = [r for r in point(jobs) if r["status"] == "solved" and r["valid"]]
    by_len: dict[int, list[dict]] = {}
    for r in rows:
        by_len.setdefault(r["length"], []).append(r)
    for length in sorted(by_len):
        rs = by_len[length]
        s = {"x": length, "tasks": len(rs), "cpu_median": statistics.median(r["cpu"] for r in rs),
             "cpu_max": max(r["cpu"] for r in rs), "eval_median": statistics.median(r["evaluated"] for r in rs),
             "eval_max": max(r["evaluated"] for r in rs)}
        results["length"].append(s)
        print(f"  plan length {length:3}: {len(rs):3} tasks, cpu median {s['cpu_median']:.3f} max {s['cpu_max']:.2f}, "
              f"evaluations median {s['eval_median']:.0f} max {s['eval_max']}")
    results["length_points"] = [(r["length"], r["cpu"], r["evaluated"]) for r in rows]
    plot(results, Path(args.plots))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    return 0


def growth_call(args) -> int:
    """One growth point's call, in this process with the default work budget (``--growth-call EXTRA
    TASK``: the ground truth plus EXTRA distractors of ``--seed``, on compositional reference task
    TASK; ``--timeout`` is the safety net): status, work counts and the pipeline's timings."""
    from ada.core.domain import Domain, Library
    from ada.envs.registry import environment_for, load_tasks, select_tasks
    from ada.planning.lifted import LiftedPlanner

    extra, task_id = int(args.growth_call[0]), args.growth_call[1]
    env = environment_for("compositional")
    gt = env.ground_truth_library
    from ada.errors import ConfigError

    try:
        (task,) = select_tasks(load_tasks("compositional", source="reference", splits=None, data_root=args.data),
                               [task_id], "compositional (reference)")
    except ConfigError as e:
        raise SystemExit(f"error: {e}") from None
    lib = Library(tuple(gt) + distractors(gt, env.vocabulary, extra, seed=args.seed))
    c0 = time.process_time()
    r = LiftedPlanner().plan(Domain(env.vocabulary, lib), task.problem, args.timeout)
    timings = ", ".join(f"{k} {v:.2f} s" for k, v in r.timings)
    print(f"{task_id} with {len(lib)} operators (distractor seed {args.seed}): {r.status.value}, "
          f"{r.evaluated or 0:,} evaluations, {r.expanded or 0:,} expansions; CPU {time.process_time() - c0:.1f} s "
          f"({timings}){'; ' + r.message[:160] if r.message else ''}")
    return 0


def plot(results: dict, out: Path) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no plots")
        return
    out.mkdir(parents=True, exist_ok=True)
    specs = [("library", "operators in the library", "planner_growth_library.png"),
             ("map", "tiles (objects grow in proportion)", "planner_growth_map.png")]
    for key, xlabel, name in specs:
        pts = [s for s in results[key] if s["cpu_median"] is not None]
        fig, ax = plt.subplots(1, 2, figsize=(9, 3.4))
        xs = [s["x"] for s in pts]
        ax[0].plot(xs, [s["cpu_median"] for s in pts], "o-", label="median")
        ax[0].plot(xs, [s["cpu_max"] for s in pts], "s--", label="max")
        ax[0].set_xlabel(xlabel)
        ax[0].set_ylabel("CPU seconds per call")
        ax[0].legend()
        ax[1].plot(xs, [s["eval_median"] for s in pts], "o-", label="median")
        ax[1].plot(xs, [s["eval_max"] for s in pts], "s--", label="max")
        ax[1].set_xlabel(xlabel)
        ax[1].set_ylabel("evaluations per call")
        ax[1].legend()
        fig.suptitle(f"ada lifted planner: cost vs {key} size")
        fig.tight_layout()
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        print(f"wrote {out / name}")
    pts = results["length_points"]
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.4))
    ax[0].scatter([p[0] for p in pts], [p[1] for p in pts], s=12)
    ax[0].set_xlabel("plan length")
    ax[0].set_ylabel("CPU seconds per call")
    ax[1].scatter([p[0] for p in pts], [p[2] for p in pts], s=12)
    ax[1].set_xlabel("plan length")
    ax[1].set_ylabel("evaluations per call")
    fig.suptitle("ada lifted planner: cost vs plan length (compositional, ground truth)")
    fig.tight_layout()
    fig.savefig(out / "planner_growth_length.png", dpi=110)
    plt.close(fig)
    print(f"wrote {out / 'planner_growth_length.png'}")


# ----------------------------------------------------------------------------- main


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sets", nargs="+", choices=SETS, default=list(SETS))
    ap.add_argument("--planners", nargs="+", default=list(PLANNERS),
                    help=f"any of {', '.join(PLANNERS)} (space- or comma-separated)")
    ap.add_argument("--powerlifted-configs", nargs="+", choices=sorted(POWERLIFTED_CONFIGS),
                    default=list(POWERLIFTED_DEFAULT), help="Powerlifted configurations (one table row each)")
    ap.add_argument("--per-set", type=int, default=10, help="tasks per set, evenly spread (0: all)")
    ap.add_argument("--extra-tasks", type=_extra_tasks_arg, action="append", default=[], metavar="SET=ID,...",
                    help="also plan these tasks of a Mini Minecraft set (beside the evenly spread ones); repeatable")
    ap.add_argument("--whole-process", action="store_true",
                    help="ada (python -m ada plan ... --planner lifted) and each Powerlifted configuration as whole "
                         "processes, task by task interleaved (Mini Minecraft sets)")
    ap.add_argument("--timeout", type=float, default=60.0, help="wall-clock cap per planner call (s)")
    ap.add_argument("--memory-mb", type=int, default=4096, help="address-space cap per planner process (MB)")
    ap.add_argument("--give-up", type=int, default=3, help="stop a planner on a set after N cap hits in a row (0: never)")
    ap.add_argument("--pyperplan-max", type=int, default=50_000, help="pyperplan only up to this many ground actions")
    ap.add_argument("--union-runs", nargs=2, type=Path, metavar=("MINING_RUN", "CRAFTING_RUN"), default=None,
                    help="published-run directories (ada learn mining|crafting --llm published); default: learn them")
    ap.add_argument("--data", default=None)
    ap.add_argument("--json", default=None, help="write summaries and per-call rows here")
    ap.add_argument("--quick", action="store_true", help="CI smoke: ada's lifted planner on 3 reference tasks")
    ap.add_argument("--growth", action="store_true", help="cost vs library size, map size and plan length")
    ap.add_argument("--growth-tasks", type=int, default=20, help="tasks per growth point")
    ap.add_argument("--growth-call", nargs=2, metavar=("EXTRA", "TASK"), default=None,
                    help="plan one growth call in this process: ground truth + EXTRA distractors on TASK")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--plots", default=str(ROOT / "docs"), help="where the growth plots go")
    ap.add_argument("--worker", type=Path, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        worker(args.worker)
        return 0
    extras: dict[str, tuple[str, ...]] = {}
    for name, ids in args.extra_tasks:
        extras[name] = extras.get(name, ()) + tuple(i for i in ids if i not in extras.get(name, ()))
    args.extra_tasks = extras
    args.planners = [p for item in args.planners for p in item.split(",") if p]
    bad = [p for p in args.planners if p not in PLANNERS]
    if bad:
        ap.error(f"unknown planner(s) {', '.join(bad)}: choose from {', '.join(PLANNERS)}")
    from ada.io.paths import data_root

    args.data = str(data_root(args.data))
    with tempfile.TemporaryDirectory(prefix="ada-planners-") as tmp_name:
        tmp = Path(tmp_name)
        if args.quick and args.whole_process:  # smoke: one Mining and one Crafting-exists task (its goal compiled)
            args.sets, args.per_set, args.extra_tasks = ["mining", "crafting-exists"], 1, {}
            args.planners = ["lifted", "powerlifted"]  # Powerlifted skipped with a note where it is not built
        elif args.quick:
            args.sets, args.planners, args.per_set = ["mining", "compositional"], ["lifted"], 2
        if args.whole_process:
            if args.sets == list(SETS):
                args.sets = list(MINECRAFT)
            others = [s for s in args.sets if s not in MINECRAFT]
            if others:
                ap.error(f"--whole-process runs the Mini Minecraft sets ({', '.join(MINECRAFT)}), not {', '.join(others)}")
            return whole_process(args, tmp)
        if args.growth_call:
            return growth_call(args)
        if args.growth:
            return growth(args, tmp)
        if "union" in args.sets and args.union_runs is None:
            from ada.runs.learning import learn_benchmark

            runs = [tmp / "mining-published", tmp / "crafting-published"]
            print("learning the published-run libraries for the union (ada learn ... --llm published) ...", flush=True)
            learn_benchmark("mining", runs[0], llm="published", iterations=2, data_root=args.data)
            learn_benchmark("crafting", runs[1], llm="published", iterations=3, data_root=args.data)
            args.union_runs = runs
        return side_by_side(args, tmp)


if __name__ == "__main__":
    raise SystemExit(main())
