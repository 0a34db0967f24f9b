"""Bi-level planning and execution on the toy corridor with a tiny exhaustive high-level planner."""

from __future__ import annotations

import itertools
from collections import deque

import pytest

from ada.steps.bilevel import OperatorOutcome, TaskFailure, ground_effects, operator_counts, solve_task
from ada.core.domain import Domain
from ada.core.env import Task
from ada.core.evaluate import holds
from ada.core.formula import Atom, Literal
from ada.core.problem import Plan, PlanStep
from ada.lowlevel import Policy, SearchMethod, simulate
from ada.lowlevel.toyworld import LIBRARY, VOCABULARY, corridor
from ada.pddl import parse_formula
from ada.planning.base import PlanResult, PlanStatus

DOMAIN = Domain(VOCABULARY, LIBRARY)


class ToyPlanner:
    """Breadth-first search over ground operators (fine for a handful of objects)."""

    name = "toy-bfs"

    def __init__(self, max_states: int = 50_000):
        self.max_states = max_states
        self.calls = []

    def plan(self, domain, problem, timeout=60.0):
        self.calls.append(problem)
        voc = domain.vocabulary
        objs = {o.name: o.type for o in problem.objects}
        ground = []
        for op in domain.library:
            choices = [[o for o, t in sorted(objs.items()) if voc.is_subtype(t, p.type)] for p in op.parameters]
            for args in itertools.product(*choices):
                b = {p.name: a for p, a in zip(op.parameters, args)}
                ground.append((PlanStep(op.name, args), op.precondition.substitute(b), [e.substitute(b) for e in op.effects]))
        start = frozenset(problem.init)
        parent = {start: None}
        q = deque([start])
        while q:
            s = q.popleft()
            if holds(problem.goal, s, objs, voc.is_subtype):
                steps = []
                while parent[s] is not None:
                    s, step = parent[s]
                    steps.append(step)
                return PlanResult(PlanStatus.SOLVED, self.name, Plan(tuple(reversed(steps))))
            for step, pre, eff in ground:
                if holds(pre, s, objs, voc.is_subtype):
                    n = (s - {e.atom for e in eff if not e.positive}) | {e.atom for e in eff if e.positive}
                    if n not in parent:
                        parent[n] = (s, step)
                        q.append(n)
            if len(parent) > self.max_states:
                return PlanResult(PlanStatus.TIMEOUT, self.name, message="state limit")
        return PlanResult(PlanStatus.UNSOLVABLE, self.name)


class ScriptedPlanner:
    """Returns the given plans in turn (and records the problems it was asked)."""

    name = "scripted"

    def __init__(self, *plans: str):
        self.plans = [Plan(tuple(PlanStep(s.split()[0], tuple(s.split()[1:])) for s in p.split(";") if s.strip())) for p in plans]
        self.calls = []

    def plan(self, domain, problem, timeout=60.0):
        self.calls.append(problem)
        return PlanResult(PlanStatus.SOLVED, self.name, self.plans[len(self.calls) - 1])


def world():
    return corridor(7, 0, keys={"k1": 2}, doors={"d1": 3}, opens={"k1": "d1"})


def task_for(w, hidden: str, tid="t") -> Task:
    return Task(tid, "get to the end", w.problem(parse_formula(hidden)))


def test_solves_a_task_that_needs_every_operator():
    w = world()
    t = task_for(w, "(and (agent-at c6) (holding k1) (not (locked d1)))")
    res, policy = solve_task(t, DOMAIN, w, ToyPlanner(), budget=1000, policy=Policy.empty())
    assert res.success and res.failure is None and res.failed_step is None
    assert res.plan_status is PlanStatus.SOLVED
    names = [s.operator for s in res.steps]
    assert sorted(set(names)) == ["go-to", "pick-up", "unlock"]
    assert all(s.success for s in res.steps)
    assert res.operator_outcomes == tuple(OperatorOutcome(n, True, True) for n in names)
    assert res.nodes_expanded == sum(s.nodes_expanded for s in res.steps) > 0
    # the recorded low-level actions replay from the initial state to a hidden-goal state
    ok, final, _ = simulate(w, w.initial_state(), res.actions)
    assert ok and final == res.final_state and holds(t.hidden_goal, w.abstract(final))
    assert res.actions == tuple(a for s in res.steps for a in s.actions)
    assert len(policy) > 0
    # the step subgoals are the grounded effects
    for s in res.steps:
        assert s.subgoal == ground_effects(LIBRARY.get(s.operator), s.args)


def stuck_world():
    """The key opens nothing: the door between c3 and c4 stays locked."""
    return corridor(7, 0, keys={"k1": 2}, doors={"d1": 3})


def test_failure_at_a_step_reports_its_index():
    w = stuck_world()
    t = task_for(w, "(and (holding k1) (agent-at c6))")
    res, _ = solve_task(t, DOMAIN, w, ToyPlanner())
    assert not res.success
    assert res.failure is TaskFailure.SUBGOAL_FAILED
    assert res.failed_step == 2
    assert [s.operator for s in res.steps] == ["go-to", "pick-up", "go-to"]
    assert [s.success for s in res.steps] == [True, True, False]
    assert res.steps[2].reason == "space-exhausted" and res.steps[2].actions == ()
    assert res.operator_outcomes[-1] == OperatorOutcome("go-to", True, False)
    assert holds(parse_formula("(holding k1)"), w.abstract(res.final_state))  # the prefix was executed


def test_hidden_goal_failure_when_planned_goal_differs():
    w = world()
    t = task_for(w, "(agent-at c6)")
    res, _ = solve_task(t, DOMAIN, w, ToyPlanner(), goal=parse_formula("(agent-at c2)"))
    assert not res.success
    assert res.failure is TaskFailure.HIDDEN_GOAL_NOT_REACHED
    assert res.failed_step is None and res.planned_goal_reached
    assert all(o.achieved for o in res.operator_outcomes)
    assert res.goal == parse_formula("(agent-at c2)")


def test_candidate_goal_equal_to_hidden_goal_succeeds():
    w = world()
    t = task_for(w, "(holding k1)")
    res, _ = solve_task(t, DOMAIN, w, ToyPlanner(), goal=parse_formula("(holding k1)"))
    assert res.success and [s.operator for s in res.steps] == ["go-to", "pick-up"]


def test_plan_not_found():
    w = world()
    t = task_for(w, "(holding k1)")
    res, p = solve_task(t, Domain(VOCABULARY, LIBRARY.without(["pick-up"])), w, ToyPlanner(), policy=Policy.empty())
    assert not res.success and res.failure is TaskFailure.PLAN_NOT_FOUND
    assert res.plan_status is PlanStatus.UNSOLVABLE and res.steps == () and len(p) == 0


def test_unknown_operator_and_bad_arity():
    w = world()
    t = task_for(w, "(agent-at c1)")
    res, _ = solve_task(t, DOMAIN, w, ScriptedPlanner("go-to c0 c1; teleport c6"))
    assert res.failure is TaskFailure.UNKNOWN_OPERATOR and res.failed_step == 1
    res2, _ = solve_task(t, DOMAIN, w, ScriptedPlanner("go-to c0"))
    assert res2.failure is TaskFailure.BAD_STEP and res2.failed_step == 0


def test_step_whose_effects_already_hold_is_trivially_achieved():
    w = world()
    t = task_for(w, "(agent-at c1)")
    res, _ = solve_task(t, DOMAIN, w, ScriptedPlanner("go-to c0 c0; go-to c0 c1"))
    assert res.success
    assert res.steps[0].method is SearchMethod.SATISFIED and res.steps[0].nodes_expanded == 0
    assert res.steps[0].actions == ()


def test_later_steps_after_a_failure_count_as_unattempted():
    w = stuck_world()
    t = task_for(w, "(agent-at c6)")
    res, _ = solve_task(t, DOMAIN, w, ScriptedPlanner("go-to c0 c6; pick-up k1 c2"))
    assert res.failed_step == 0
    assert res.operator_outcomes == (OperatorOutcome("go-to", True, False), OperatorOutcome("pick-up", False, False))
    assert operator_counts([res]) == {"go-to": (1, 0)}
    assert operator_counts([res], count_unattempted=True) == {"go-to": (1, 0), "pick-up": (1, 0)}


def test_replanning_from_the_current_state():
    w = world()
    t = task_for(w, "(agent-at c6)")
    script = ("go-to c0 c1; go-to c1 c6", "go-to c1 c2; pick-up k1 c2; unlock d1 k1; go-to c2 c6")
    # with 10 expansions BFS cannot do "c1 -> c6" (key, door and walk) in one go, but each small step
    off, _ = solve_task(t, DOMAIN, w, ScriptedPlanner(*script), budget=10)
    assert not off.success and off.failed_step == 1 and len(off.plan_results) == 1
    assert off.steps[1].reason == "budget-exhausted"
    planner = ScriptedPlanner(*script)
    on, _ = solve_task(t, DOMAIN, w, planner, budget=10, replan=True, max_replans=1)
    assert on.success and len(on.plan_results) == 2
    assert [(s.plan_index, s.index, s.success) for s in on.steps] == [
        (0, 0, True), (0, 1, False), (1, 0, True), (1, 1, True), (1, 2, True), (1, 3, True)]
    # the replan started from what the agent observed after the executed prefix
    assert planner.calls[1].init == w.abstract(w.step(w.initial_state(), PlanStep("move", ("c0", "c1"))).state)
    assert operator_counts([on])["go-to"] == (4, 3)


def test_replanning_gives_up_after_max_replans():
    w = corridor(4, 0, doors={"d": 1})
    t = task_for(w, "(agent-at c3)")
    planner = ToyPlanner()
    res, _ = solve_task(t, DOMAIN, w, planner, replan=True, max_replans=2)
    assert not res.success and res.failure is TaskFailure.SUBGOAL_FAILED
    assert len(res.plan_results) == 3 and len(planner.calls) == 3


def test_policy_threads_through_tasks_and_cuts_search():
    a = world()
    b = corridor(9, 1, keys={"kk": 3}, doors={"dd": 4}, opens={"kk": "dd"}, cell_prefix="y")
    tb = task_for(b, "(agent-at y7)", "b")
    fresh, _ = solve_task(tb, DOMAIN, b, ToyPlanner(), policy=Policy.empty())
    _, learned = solve_task(task_for(a, "(agent-at c6)", "a"), DOMAIN, a, ToyPlanner(), policy=Policy.empty())
    before = learned.to_json()
    reused, after = solve_task(tb, DOMAIN, b, ToyPlanner(), policy=learned)
    assert fresh.success and reused.success
    assert reused.nodes_expanded < fresh.nodes_expanded
    assert any(s.method is SearchMethod.POLICY for s in reused.steps)
    assert learned.to_json() == before and after != learned


def test_accepts_a_problem_and_a_library_with_its_vocabulary():
    w = world()
    prob = w.problem(parse_formula("(holding k1)"))
    res, _ = solve_task(prob, LIBRARY, w, ToyPlanner(), vocabulary=VOCABULARY)
    assert res.success and res.task_id == prob.name
    with pytest.raises(ValueError):
        solve_task(prob, LIBRARY, w, ToyPlanner())


def test_init_from_problem_or_simulator():
    w = world()
    stale = w.problem(parse_formula("(agent-at c6)")).with_init(
        w.abstract(w.initial_state()) - {Atom("locked", ("d1",))} | {Atom("holding", ("k1",))} - {Atom("key-at", ("k1", "c2"))})
    t = Task("stale", "", stale)
    p1, p2 = ScriptedPlanner("go-to c0 c6"), ScriptedPlanner("go-to c0 c6")
    solve_task(t, DOMAIN, w, p1, init="problem")
    solve_task(t, DOMAIN, w, p2)
    assert p1.calls[0].init == stale.init
    assert p2.calls[0].init == w.abstract(w.initial_state())


def test_ground_effects_add_after_delete():
    op = LIBRARY.get("go-to")
    assert ground_effects(op, ("c1", "c1")) == (Literal(Atom("agent-at", ("c1",))),)
    assert ground_effects(op, ("c0", "c1")) == (Literal(Atom("agent-at", ("c0",)), False), Literal(Atom("agent-at", ("c1",))))
    with pytest.raises(ValueError):
        ground_effects(op, ("c0",))


def test_deterministic():
    w = world()
    t = task_for(w, "(agent-at c6)")
    r1, p1 = solve_task(t, DOMAIN, w, ToyPlanner())
    r2, p2 = solve_task(t, DOMAIN, w, ToyPlanner())
    strip = lambda r: (r.success, r.steps, r.actions, r.operator_outcomes, r.nodes_expanded)
    assert strip(r1) == strip(r2) and p1.to_json() == p2.to_json()


class SafetyNetPlanner:
    """A planner whose every call hits its wall-clock safety net."""

    name = "safety-net"

    def plan(self, domain, problem, timeout=None):
        from ada.planning.base import PlanResult, PlanStatus

        return PlanResult(PlanStatus.TIMEOUT, self.name, message="safety net: no answer within 0 s (non-reproducible)")


def test_safety_net_hit_is_non_reproducible_not_unsolved():
    w = world()
    res, _ = solve_task(task_for(w, "(agent-at c6)"), DOMAIN, w, SafetyNetPlanner())
    assert res.failure is TaskFailure.NON_REPRODUCIBLE and res.non_reproducible and not res.success
    assert res.failure.value == "non-reproducible"


def test_solve_task_has_no_overall_clock():
    # the timeout is only each planner call's safety net: a task is never failed for "no time left"
    w = world()
    res, _ = solve_task(task_for(w, "(agent-at c6)"), DOMAIN, w, ToyPlanner(), timeout=0.0)
    assert res.success




# -- Mini Minecraft integration (reference tasks, ground-truth library and goals) ----------------------

try:
    from ada.envs import minecraft
    from ada.envs.minecraft.paths import has_reference_data, shared_data_root

    _DATA, _WHERE = has_reference_data(), shared_data_root()
except ImportError:  # pragma: no cover - the environment package is part of the project
    minecraft, _DATA, _WHERE = None, False, "(ada.envs.minecraft not importable)"

needs_data = pytest.mark.skipif(not _DATA, reason=f"shared data not found at {_WHERE}")


def as_literals_or_skip(formula):
    from ada.core.formula import as_literals

    lits = as_literals(formula)
    if lits is None:
        pytest.skip("goal is not a conjunction of literals")
    return lits


def _reference_train(benchmark: str, n: int):
    return [t for t in minecraft.load_benchmark(benchmark) if t.split == "train"][:n]


@needs_data
@pytest.mark.shared_data
@pytest.mark.parametrize("benchmark,n", [("mining", 4), ("crafting", 3), ("crafting-exists", 2)])
def test_minecraft_reference_tasks_with_ground_truth_library(benchmark, n):
    from ada.planning.lifted import LiftedPlanner

    domain = minecraft.ground_truth_domain()
    policy = Policy.empty(c.name for c in domain.vocabulary.constants)
    for task in _reference_train(benchmark, n):
        sim = minecraft.MinecraftSimulator(task.problem)
        res, policy = solve_task(task, domain, sim, LiftedPlanner(), budget=1000, policy=policy, timeout=60)
        assert res.plan_status is PlanStatus.SOLVED, (task.id, res.message)
        assert res.success, (task.id, res.failure, res.message)
        assert all(s.success for s in res.steps)
        assert [o.operator for o in res.operator_outcomes] == [s.action for s in res.plan.steps]
        ok, final, _ = simulate(sim, sim.initial_state(), res.actions)
        assert ok and sim.goal_satisfied(final)
    assert len(policy) > 0


@needs_data
@pytest.mark.shared_data
def test_minecraft_wrong_candidate_goal_fails_the_hidden_goal():
    from ada.planning.lifted import LiftedPlanner

    task = _reference_train("mining", 1)[0]
    hidden = [l for l in as_literals_or_skip(task.hidden_goal) if l.atom.predicate == "object-of-type"]
    other = "Potato" if hidden[0].atom.args[1] != "Potato" else "SugarCane"
    obj = hidden[0].atom.args[0]
    slot = [l.atom.args[0] for l in as_literals_or_skip(task.hidden_goal) if l.atom.predicate == "inventory-holding"][0]
    wrong = parse_formula(f"(and (inventory-holding {slot} {obj}) (object-of-type {obj} {other}))")
    sim = minecraft.MinecraftSimulator(task.problem)
    res, _ = solve_task(task, minecraft.ground_truth_domain(), sim, LiftedPlanner(), goal=wrong, timeout=60)
    assert res.planned_goal_reached and not res.success
    assert res.failure is TaskFailure.HIDDEN_GOAL_NOT_REACHED


@needs_data
@pytest.mark.shared_data
def test_minecraft_policy_reuse_cuts_goal_only_search():
    """Low-level search straight for the hidden goal (no high-level plan) on the first Mining tasks:
    threading the policy through solves at least as many and expands fewer nodes in total."""
    from ada.lowlevel import as_subgoal, search_subgoal

    tasks = _reference_train("mining", 12)
    totals = {}
    for use in (False, True):
        policy, solved, nodes = Policy.empty(), 0, 0
        for task in tasks:
            sim = minecraft.MinecraftSimulator(task.problem)
            r, new = search_subgoal(sim, sim.initial_state(), as_subgoal(task.hidden_goal), 1000, policy)
            if use:
                policy = new
            solved += r.success
            nodes += r.nodes_expanded
        totals[use] = (solved, nodes)
    assert totals[True][0] >= totals[False][0]
    assert totals[True][1] < totals[False][1]
