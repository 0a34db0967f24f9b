"""The six steps of Algorithm 1 (ada.steps), each on hand-made inputs: a toy corridor world, hand-written
completions, no LLM and no files."""

from __future__ import annotations

import pytest

from ada.core.domain import Library
from ada.core.env import Task
from ada.envs.base import LearningEnvironment
from ada.learner.config import CompletionLimits
from ada.errors import ConfigError, SimulatorError
from ada.llm.types import ChatResponse, Completion, Provenance, Usage
from ada.learner.config import AdaConfig
from ada.lowlevel.toyworld import LIBRARY, VOCABULARY, corridor
from ada.pddl import parse_formula, parse_operator
from ada.planning.distinct import DistinctParametersPlanner
from ada.planning.lifted import LiftedPlanner
from ada.prompts.render import MINECRAFT_STATE
from ada.learner.state import Candidate, LearnerState, SolvedTask, initial_state
from ada.steps import (
    check_replay,
    decompose,
    decompose_requests,
    define_operators,
    execute,
    goal_requests,
    new_operator_uses,
    operator_requests,
    plan,
    propose_goals,
    score,
    solve,
)
from ada.steps.goal_planning import GoalPlan

WORLD = corridor(7, 0, keys={"k1": 1}, doors={"d1": 3}, opens={"k1": "d1"})  # one move from the key
INITIAL = Library((LIBRARY.get("go-to"),))
CONFIG = AdaConfig(n_plan_samples=2, goal_completions=2, operator_completions=2, n_definitions=2,
                   supervised_ids=(), n_constructed_examples=0, operator_retries=2, learning_budget=50)


def env() -> LearningEnvironment:
    return LearningEnvironment(
        name="corridor", vocabulary=VOCABULARY, initial_library=INITIAL, static_predicates=frozenset({"adjacent"}),
        state_spec=MINECRAFT_STATE, make_simulator=lambda task: WORLD,
        make_planner=lambda b: DistinctParametersPlanner(LiftedPlanner(budget=b)), low_level_budget=50, max_arity=4)


def task(tid: str, goal: str, language: str = "get the key") -> Task:
    return Task(tid, language, WORLD.problem(parse_formula(goal), name=tid))


TASKS = (task("t0", "(holding k1)"), task("t1", "(agent-at c2)", "walk to c2"))


def answers(*texts_per_request: tuple[str, ...]) -> tuple[ChatResponse, ...]:
    """Hand-written completions, one tuple of texts per request."""
    prov = Provenance("hand", "test")
    return tuple(ChatResponse(f"r{i}", tuple(Completion(t, k) for k, t in enumerate(texts)), Usage(), 0.0, prov)
                 for i, texts in enumerate(texts_per_request))


PICK = """(:action pick-up
  :parameters (?k - key ?c - cell)
  :precondition (and (agent-at ?c) (key-at ?k ?c))
  :effect (and (holding ?k) (not (key-at ?k ?c))))"""
PICK_INVENTED = PICK.replace("(and (agent-at ?c)", "(and (reachable ?c) (agent-at ?c)")
PICK_WRONG = """(:action pick-up
  :parameters (?k - key ?c - cell)
  :precondition (and (key-at ?k ?c))
  :effect (and (holding ?k)))"""


# -- 1. decompose ---------------------------------------------------------------------------------


def test_decompose_builds_one_request_per_pending_task_and_parses_sketches():
    state = initial_state(env())
    reqs = decompose_requests(TASKS, state, env(), CONFIG, "m")
    assert [r.tag.describe() for r in reqs] == ["decompose:t0@iter0", "decompose:t1@iter0"]
    assert all(r.n == 2 and r.model == "m" and r.temperature == CONFIG.temperature for r in reqs)
    assert "get the key" in reqs[0].prompt_text()
    sk = decompose(TASKS, answers(("(go-to c0 c2)\n(pick-up k1 c2)", "(pick-up k1 c2)"), ("(go-to c0 c2)",)))
    assert [len(sk.of("t0")), len(sk.of("t1"))] == [2, 1]
    uses = new_operator_uses(sk, state.library, CONFIG)
    assert list(uses) == ["pick-up"] and uses["pick-up"] == [("k1", "c2")]
    with pytest.raises(ValueError):  # one response per request
        decompose(TASKS, answers(("(go-to c0 c2)",)))


# -- 2. define operators --------------------------------------------------------------------------


def test_define_operators_repairs_dedups_names_and_records_rejections():
    state = initial_state(env())
    uses = {"pick-up": [("k1", "c2")], "unlock": [("d1", "k1")]}
    reqs = operator_requests(uses, state, env(), CONFIG, "m")
    assert [r.tag.describe() for r in reqs] == ["operator:pick-up@iter0", "operator:unlock@iter0"]
    assert "go-to" in reqs[0].prompt_text()  # the initial library is the example
    props = define_operators(uses, answers((PICK, PICK_INVENTED), ("this is not PDDL",)), state, env(), CONFIG)
    cands = [c for c in props if c.operator is not None]
    # the invented predicate is dropped by repair; the repaired copy equals the first: one candidate
    assert [c.name for c in cands] == ["pick-up_0"] and cands[0].status == "proposed"
    rejected = [c for c in props if c.operator is None]
    assert rejected and all(c.base == "unlock" and c.status == "rejected" and c.reason for c in rejected)


# -- 3. propose goals -----------------------------------------------------------------------------


def test_goal_requests_skip_supervised_tasks_and_goals_are_repaired():
    state = initial_state(env())
    cfg = CONFIG.updated(supervised_ids=("t1",))
    reqs = goal_requests(TASKS, TASKS, state, env(), cfg, "m")
    assert [r.tag.describe() for r in reqs] == ["goal:t0@iter0"]
    goals = propose_goals(TASKS, TASKS, answers(("(holding k1)", "(and (has k1))")), env(), cfg)
    assert [g.to_pddl() for g in goals.goals("t0")] == ["(holding k1)"]
    assert goals.rejections("t0") and goals.rejections("t0")[0].startswith("repair")
    assert goals.goals("t1") == (TASKS[1].problem.goal,)  # the supervision itself


def test_every_step_asks_a_bounded_completion_that_stops_at_the_prompts_end_marker():
    """max_tokens per item asked (AdaConfig.completion) and the stop sequence <END> on every step."""
    state = initial_state(env())
    lim = CONFIG.completion
    dec = decompose_requests(TASKS, state, env(), CONFIG, "m")
    ops = operator_requests({"pick-up": [("k1", "c2")]}, state, env(), CONFIG, "m")
    gls = goal_requests(TASKS, TASKS, state, env(), CONFIG, "m")
    assert {r.max_tokens for r in dec} == {lim.decompose}
    assert {r.max_tokens for r in ops} == {lim.operator * CONFIG.n_definitions}
    assert {r.max_tokens for r in gls} == {lim.goal * CONFIG.n_goals}
    assert all(r.stop == ("<END>",) for r in dec + ops + gls)
    unbounded = CONFIG.updated(completion=CompletionLimits.unbounded())
    assert {r.max_tokens for r in decompose_requests(TASKS, state, env(), unbounded, "m")} == {None}


def test_a_completion_cut_at_its_limit_is_rejected_saying_so():
    state = initial_state(env())
    uses = {"pick-up": [("k1", "c2")]}
    cut_pick = PICK[: len(PICK) // 2]  # the server stopped mid-definition
    prov = Provenance("hand", "test")
    resp = (ChatResponse("r0", (Completion(cut_pick, 0, "length"), Completion(PICK, 1)), Usage(), 0.0, prov),)
    props = define_operators(uses, resp, state, env(), CONFIG)
    rejected = [c for c in props if c.operator is None]
    assert [c.name for c in props if c.operator is not None] == ["pick-up_0"]  # the whole one is read
    assert len(rejected) == 1 and rejected[0].reason.startswith("parse-error") and "cut at its max_tokens" in rejected[0].reason
    # the same text, not cut by the server: rejected, with no word of a cut
    resp = (ChatResponse("r0", (Completion(cut_pick, 0), Completion(PICK, 1)), Usage(), 0.0, prov),)
    assert all("cut at" not in c.reason for c in define_operators(uses, resp, state, env(), CONFIG))
    goals = propose_goals(TASKS[:1], TASKS[:1], (ChatResponse("r", (Completion("(holding", 0, "length"),), Usage(), 0.0,
                                                                   prov),), env(), CONFIG.updated(supervised_ids=()))
    assert goals.rejections("t0") and "cut at its max_tokens" in goals.rejections("t0")[0]


def test_completion_limits_from_the_command_line_spec():
    assert CompletionLimits.from_spec("none") == CompletionLimits.unbounded()
    c = CompletionLimits.from_spec("operator=4000, goal=none")
    assert (c.goal, c.decompose, c.operator) == (None, CompletionLimits().decompose, 4000)
    assert CompletionLimits.from_spec(c.to_spec()) == c
    for bad in ("operator", "plan=3", "goal=0", "goal=-1", "", "goal=many"):
        with pytest.raises(ConfigError, match="--max-tokens"):
            CompletionLimits.from_spec(bad)


# -- 4. plan and 5. execute ------------------------------------------------------------------------


def test_plan_retries_without_a_failing_candidate_and_execute_judges_the_hidden_goal():
    e = env()
    wrong = parse_operator(PICK_WRONG).renamed("pick-up_0")  # no agent-at: direct execution fails
    right = parse_operator(PICK).renamed("pick-up_1")
    lib = INITIAL.with_operators([wrong, right])
    gp, _ = plan(TASKS[0], TASKS[0].problem.goal, lib, e, e.planner(), initial_state(e).policy, CONFIG, budget=1)
    tried = [o for a in gp.attempts for o in a.outcomes]
    assert len(gp.attempts) >= 2 and gp.attempts[1].excluded  # the failing definition was left out
    assert gp.result.success and execute(TASKS[0], gp).success and check_replay(TASKS[0], gp, e).success
    assert all(ok for name, ok in tried if name == "pick-up_1")
    forged = GoalPlan(gp.goal, gp.attempts, type(gp.result)(**{**{f: getattr(gp.result, f) for f in
                                                                  gp.result.__dataclass_fields__}, "actions": ()}))
    with pytest.raises(SimulatorError):
        check_replay(TASKS[0], forged, e)


def test_a_given_operator_keeps_its_place_but_its_failed_ground_step_is_planned_around():
    # go-to ignores doors: from c0 the step to c5 crosses the locked d1, and 10 low-level nodes cannot
    # fetch the key and unlock it; the retry forbids that one step, keeps go-to, and plans around it
    world = corridor(6, 0, keys={"k1": 1}, doors={"d1": 2}, opens={"k1": "d1"})
    e = LearningEnvironment(
        name="corridor", vocabulary=VOCABULARY, initial_library=LIBRARY,
        static_predicates=frozenset({"adjacent", "door-between", "opens"}), state_spec=MINECRAFT_STATE,
        make_simulator=lambda task: world, make_planner=lambda b: DistinctParametersPlanner(LiftedPlanner(budget=b)),
        low_level_budget=50, max_arity=4)
    t = Task("t", "walk to c5", world.problem(parse_formula("(agent-at c5)"), name="t"))
    gp, _ = plan(t, t.problem.goal, LIBRARY, e, e.planner(), initial_state(e).policy,
                 CONFIG.updated(operator_retries=6), budget=10)
    first, second = gp.attempts[0], gp.attempts[1]
    assert first.failure == "subgoal-failed" and first.plan == ("(go-to c0 c5)",)
    assert second.excluded == ("(go-to c0 c5)",) and "(go-to c0 c5)" not in second.plan
    assert gp.result.success and execute(t, gp).success and check_replay(t, gp, e).success
    # with no retries the first failure is final, as before
    gp0, _ = plan(t, t.problem.goal, LIBRARY, e, e.planner(), initial_state(e).policy,
                  CONFIG.updated(operator_retries=0), budget=10)
    assert len(gp0.attempts) == 1 and not gp0.result.success
    # the published replays' rule (the authors'): a given operator's failure ends the goal
    from ada.learner.config import PUBLISHED_REPLAY

    gpa, _ = plan(t, t.problem.goal, LIBRARY, e, e.planner(), initial_state(e).policy,
                  CONFIG.updated(operator_retries=6, **PUBLISHED_REPLAY), budget=10)
    assert len(gpa.attempts) == 1 and not gpa.result.success


def test_the_one_run_and_a_replay_agree_on_every_task_and_goal():
    e = env()
    lib = INITIAL.with_operators([parse_operator(PICK).renamed("pick-up_1")])
    for task in TASKS:
        for goal in (task.problem.goal, TASKS[0].problem.goal):  # its own goal, and another task's
            gp, _ = plan(task, goal, lib, e, e.planner(), initial_state(e).policy, CONFIG, budget=1)
            assert check_replay(task, gp, e).success == execute(task, gp).success == gp.result.success


def test_solve_is_best_of_over_the_candidate_goals():
    from ada.steps.decomposition import Sketches
    from ada.steps.goals import CandidateGoals

    e = env()
    lib = INITIAL.with_operators([parse_operator(PICK).renamed("pick-up_0")])
    goals = CandidateGoals((("t0", (parse_formula("(agent-at c1)"), parse_formula("(holding k1)")), ()),))
    out = solve(TASKS[:1], goals, Sketches((("t0", ()),)), lib, e, initial_state(e).policy, CONFIG, 0)
    (rec,) = out.records
    assert rec.solved and [a.success for a in rec.attempts] == [False, True]  # the wrong goal first
    assert out.solved[0].goal.to_pddl() == "(holding k1)" and out.solved[0].plan


# -- 6. score --------------------------------------------------------------------------------------


def test_score_keeps_candidates_by_b_and_s():
    from ada.steps.best_of import Solving

    state = initial_state(env())
    good = Candidate("pick-up_0", "pick-up", 0, parse_operator(PICK).renamed("pick-up_0"), "proposed", "")
    bad = Candidate("pick-up_1", "pick-up", 0, parse_operator(PICK_WRONG).renamed("pick-up_1"), "proposed", "")
    unused = Candidate("unlock_0", "unlock", 0, LIBRARY.get("unlock").renamed("unlock_0"), "proposed", "")
    record = Candidate("unlock#it0", "unlock", 0, None, "rejected", "parse-error: x")
    outcomes = (("pick-up_0", True), ("pick-up_1", False), ("pick-up_1", True), ("pick-up_1", False), ("go-to", True))
    solving = Solving((), (SolvedTask("t0", 0, "get the key", TASKS[0].problem.goal, ()),), outcomes, state.policy)
    new, report = score(state, TASKS, ("pick-up", "unlock"), (good, bad, unused, record), solving, CONFIG, (3, 10, 5))
    verdicts = {c.name: (c.status, c.b, c.s) for c in report.candidates}
    assert verdicts == {"pick-up_0": ("accepted", 1, 1), "pick-up_1": ("rejected", 3, 1),
                        "unlock_0": ("rejected", 0, 0), "unlock#it0": ("rejected", 0, 0)}
    assert set(new.library.names()) == {"go-to", "pick-up_0"} and new.iteration == 1
    s = report.summary
    assert (s.solved_before, s.solved_after, s.n_candidates, s.llm_calls) == (0, 1, 3, 3)
    assert dict(s.rejected_by_reason) == {"failing": 1, "parse-error": 1, "unused": 1}
    assert isinstance(new, LearnerState) and new.solved_ids == {"t0"}
