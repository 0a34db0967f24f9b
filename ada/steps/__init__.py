"""Algorithm 1's six steps, one module each, in the paper's order.

=================  =====================================================================
``decompose``      plan sketches per pending task (LLM)            :mod:`ada.steps.decomposition`
``define``         up to N repaired definitions per new name (LLM) :mod:`ada.steps.define`
``propose_goals``  up to K repaired candidate goals per task (LLM) :mod:`ada.steps.goals`
``plan``           bi-level planning for one goal                  :mod:`ada.steps.goal_planning`
``execute``        the actions' one run; the hidden goal decides   :mod:`ada.steps.execution`
``score``          keep a candidate if b > tau_b and s/b > tau_r   :mod:`ada.steps.scoring`
=================  =====================================================================

An LLM step is three parts: build its requests (pure), answer them as one batch through the LLM
seam (``LLM.answer_all``, the only effect), parse and repair the answers (pure). ``solve``
composes plan and execute per task (best-of over the candidate goals). The simulator is stepped in
one place, bi-level planning (``ada.steps.bilevel.solve_task``: refine, execute, judge);
``check_replay`` is the invariant that a replay agrees, checked by the tests. No function here
shadows its module.
"""

from ada.steps.common import rng_for, supervised_tasks, unsolved
from ada.steps.decomposition import Sketches, decompose, decompose_requests, known_names, new_operator_uses
from ada.steps.define import define_operators, operator_requests
from ada.steps.execution import Execution, check_replay, execute
from ada.steps.goals import CandidateGoals, goal_requests, propose_goals, repaired_goals
from ada.steps.goal_planning import GoalPlan, attempt_goal, plan
from ada.steps.scoring import score, scored_candidates
from ada.steps.best_of import Solving, solve

__all__ = [
    "CandidateGoals", "Execution", "GoalPlan", "Sketches", "Solving", "attempt_goal", "check_replay", "decompose",
    "decompose_requests", "define_operators", "execute", "goal_requests", "known_names", "new_operator_uses",
    "operator_requests", "plan", "propose_goals", "repaired_goals", "rng_for", "score", "scored_candidates", "solve",
    "supervised_tasks", "unsolved",
]
