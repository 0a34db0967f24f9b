"""A PDDL world: a ground-truth domain, its problems and the operators the learner is given, turned
into everything the learning loop needs (``ada.envs.base.LearningEnvironment``).

From the ground-truth domain the learner sees only the **vocabulary** — types, constants and
predicates; its actions are the world's **primitive actions** (``PDDLSimulator``) and its
**ground truth** (for the simulated model, the audit and reports), never shown. The ``given``
actions are the learner's initial library; the others are to be learned. Per problem, a **task**:
its id, its goal in language (``Verbaliser``: the domain's templates or the readable fallback),
the problem with its goal as the hidden goal.

Learning-environment settings and why:

- the high-level planner is ada's lifted planner with its work budget (``make_planner("lifted",
  budget)``), with injective parameters (``ada.planning.distinct``: an operator's parameters name
  different objects, so an LLM-written ``stack ?x ?y`` cannot stack a block on itself) — none of the
  built-in ground-truth operators needs two parameters to coincide (checked by the tests: every
  generated problem is solved with ``distinct_parameters=True``); a user's world decides from its
  domain's own plans (``ada.envs.pddl.learning.parameter_semantics``: plain semantics when some
  problem is solved by the ground-truth actions only with coinciding parameters), or is told
  (``distinct_parameters=``, ``--distinct-parameters/--plain-parameters``);
- each high-level operator stands for one primitive action, so while learning a step is executed
  directly (``learning_budget=1``: its subgoal counts as achieved only if one primitive action
  achieves it — a definition missing a precondition is not rescued by search, as for Mini
  Minecraft); evaluation and the baselines search with ``low_level_budget=1000`` nodes per step;
- the arity limit is the largest ground-truth arity plus two (room for a definition with a spare
  parameter, none for a runaway one);
- the prompt shows the initial state's objects by type and all its facts (``StateSpec.facts``);
- static predicates (no action changes them) are the repair's static predicates.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Callable, Sequence

from ada.core.domain import Domain, Library, Vocabulary
from ada.core.env import Task
from ada.core.formula import And
from ada.core.problem import PlanStep, Problem
from ada.envs.base import LearningEnvironment
from ada.envs.pddl.simulator import PDDLSimulator, static_predicates
from ada.envs.pddl.verbalise import Language, Verbaliser
from ada.errors import ConfigError
from ada.lowlevel.search import DEFAULT_BUDGET
from ada.planning.base import Planner
from ada.planning.budget import PlanningBudget
from ada.prompts.render import StateSpec

LOW_LEVEL_BUDGET = DEFAULT_BUDGET
"""Low-level search nodes per step in evaluation and the baselines (Mini Minecraft's)."""

LEARNING_BUDGET = 1
"""Low-level nodes per step while learning: direct execution (see the module docstring)."""

ARITY_SLACK = 2

_UNSET: Any = object()


@dataclass(frozen=True, slots=True)
class WorldProblem:
    """One problem of a world: its task id, split, the problem and where it came from."""

    id: str
    split: str
    problem: Problem
    source: str
    size: str = ""


@dataclass(frozen=True)
class PDDLWorld:
    """A ground-truth domain + problems + given operator names (module docstring).

    ``problems(seed)`` gives the world's problems (a generator's depend on the seed; files' do
    not); ``examples(seed)`` the problems decomposition examples are constructed from (never a
    task's goal)."""

    name: str
    domain: Domain
    given: tuple[str, ...]
    problems: Callable[[int], tuple[WorldProblem, ...]]
    language: Language = field(default_factory=Language)
    examples: Callable[[int], tuple[Problem, ...]] = lambda seed: ()
    description: str = ""
    sources: tuple[str, ...] = ("generated",)
    low_level_budget: int = LOW_LEVEL_BUDGET
    learning_budget: int | None = LEARNING_BUDGET
    distinct_parameters: bool = True
    """Plan with injective parameters (module docstring); ``environment(distinct_parameters=)`` overrides."""
    notes: tuple[str, ...] = ()
    """What the world's construction decided that a user should know (its environment's notes)."""
    card: tuple[tuple[str, object], ...] = ()
    """How to rebuild the world in another process (``ada.envs.pddl.learning.register_from_card``)."""

    def __post_init__(self) -> None:
        check_domain(self.domain, self.given)

    # -- what the learner may see
    @property
    def vocabulary(self) -> Vocabulary:
        """Types, constants and predicates of the ground-truth domain (no actions)."""
        return self.domain.vocabulary

    @property
    def ground_truth(self) -> Library:
        return self.domain.library

    @property
    def initial_library(self) -> Library:
        return Library(tuple(self.domain.library.get(n) for n in self.given))  # type: ignore[misc]

    @property
    def to_learn(self) -> tuple[str, ...]:
        return tuple(n for n in self.domain.library.names() if n not in self.given)

    @cached_property
    def verbaliser(self) -> Verbaliser:
        return Verbaliser(self.vocabulary, self.language)

    @cached_property
    def static(self) -> frozenset[str]:
        return static_predicates(self.domain)

    @property
    def state_spec(self) -> StateSpec:
        return StateSpec(facts=tuple(p.name for p in self.vocabulary.predicates))

    @property
    def max_arity(self) -> int:
        return max((o.arity for o in self.domain.library), default=0) + ARITY_SLACK

    # -- tasks
    def tasks(self, *, seed: int = 0, splits: Sequence[str] | None = ("train",)) -> tuple[Task, ...]:
        """One task per problem of the asked splits (None: all), in the world's order."""
        out = []
        for wp in self.problems(seed):
            if splits is not None and wp.split not in splits:
                continue
            check_problem(self.domain, wp.problem, wp.source)
            meta = (("world", self.name), ("source", wp.source)) + ((("size", wp.size),) if wp.size else ())
            out.append(Task(wp.id, self.verbaliser.verbalise(wp.problem.goal), wp.problem, wp.split, self.name, meta))
        return tuple(out)

    def simulator(self, problem: Problem) -> PDDLSimulator:
        return PDDLSimulator(self.domain, problem)

    # -- the learning environment
    def environment(
        self, *, planner: str | None = None, budget: int | None = None, learning_budget: int | None = _UNSET,
        max_arity: int | None = None, distinct_parameters: bool | None = None, seed: int = 0,
        check_station: bool | None = None, data_root=None, plan_cache_dir=None, macros: bool | None = None,
    ) -> LearningEnvironment:
        """The ``LearningEnvironment``. ``check_station``, ``data_root``, ``plan_cache_dir`` and ``macros``
        are other environments' options, accepted and ignored so callers can pass the same keywords
        for every benchmark. ``learning_budget``: default the world's (direct execution); None: the
        evaluation budget."""
        name = planner or "lifted"
        distinct = self.distinct_parameters if distinct_parameters is None else distinct_parameters
        domain = self.domain
        notes = [f"PDDL world {self.name}: {len(self.given)} given, {len(self.to_learn)} to learn "
                 f"({', '.join(self.to_learn) or 'none'}); high-level planner {name}"
                 + (" with injective parameters" if distinct else " (plain PDDL parameter semantics)")]
        return LearningEnvironment(
            name=f"pddl:{self.name}" if not self.name.startswith("pddl:") else self.name,
            vocabulary=self.vocabulary,
            initial_library=self.initial_library,
            static_predicates=self.static,
            state_spec=self.state_spec,
            make_simulator=lambda task: PDDLSimulator(domain, task.problem),
            make_planner=lambda b: make_world_planner(name, distinct, b),
            low_level_budget=self.low_level_budget if budget is None else budget,
            max_arity=self.max_arity if max_arity is None else max_arity,
            ground_truth_library=self.ground_truth,
            example_problems=self.examples(seed),
            notes=tuple(notes) + self.notes,
            learning_budget=self.learning_budget if learning_budget is _UNSET else learning_budget,
            direct_action=self.direct_action,
            learning_execution="direct",
        )

    def direct_action(self, operator, args: tuple[str, ...]) -> PlanStep:
        """The primitive action a step of ``operator`` names: the ground-truth action of its base name
        (``stack_1`` -> ``stack``), its arguments taken by parameter name (positionally when the
        names differ but the arity agrees). ``SimulatorError`` when the step names no action."""
        from ada.errors import SimulatorError
        from ada.learner.state import base_name

        gt = self.ground_truth.get(base_name(operator.name))
        if gt is None:
            raise SimulatorError(f"{operator.name}: {self.name} has no primitive action {base_name(operator.name)!r}")
        binding = {p.name: a for p, a in zip(operator.parameters, args)}
        if all(p.name in binding for p in gt.parameters):
            return PlanStep(gt.name, tuple(binding[p.name] for p in gt.parameters))
        if len(gt.parameters) == len(args):
            return PlanStep(gt.name, tuple(args))
        raise SimulatorError(f"{operator.name}: its parameters do not name {gt.name}'s arguments "
                             f"({', '.join(p.name for p in gt.parameters)})")

    # -- decomposition examples (not wired yet: see describe_example)
    def describe_example(self, plan: Sequence[PlanStep], problem: Problem) -> str:
        """A goal sentence for a constructed decomposition example: what the plan's last step made
        true, verbalised (a describer for ``ada.prompts.constructed_examples(describe=...)``)."""
        sim = self.simulator(problem)
        state = sim.initial_state()
        before = state
        for step in plan:
            out = sim.step(state, step)
            if not out.ok:
                break
            before, state = state, out.state
        added = tuple(sorted(state - before))
        return self.verbaliser.verbalise(And(added) if added else And(()))


def make_world_planner(name: str, distinct: bool, budget: PlanningBudget) -> Planner:
    from ada.planning import make_planner
    from ada.planning.distinct import DistinctParametersPlanner

    p = make_planner(name, budget)
    return DistinctParametersPlanner(p) if distinct else p


# ----------------------------------------------------------------------------- checks

_SUFFIX = re.compile(r"_\d+$")


def check_domain(domain: Domain, given: Sequence[str]) -> None:
    """A ``ConfigError`` for given names the domain lacks, or action names the learner's candidate
    naming would confuse (``NAME_k`` is how candidates of NAME are called); a
    ``DomainInconsistent`` for actions that do not fit the domain's own declarations (the check
    every planner path makes, ``ada.pddl.check``)."""
    from ada.pddl.check import require_valid_domain

    require_valid_domain(domain, domain.name)
    names = domain.library.names()
    if not names:
        raise ConfigError(f"domain {domain.name!r} has no actions: a PDDL world's actions are its primitive actions")
    unknown = [g for g in given if g not in names]
    if unknown:
        raise ConfigError(f"given operator(s) {', '.join(unknown)} are not actions of {domain.name!r} "
                          f"(its actions: {', '.join(names)})")
    bad = [n for n in names if _SUFFIX.search(n)]
    if bad:
        raise ConfigError(f"action name(s) {', '.join(bad)} end in _<digits>, which ada uses for candidate "
                          f"definitions (NAME_0, NAME_1, ...): rename them in the domain")


def check_problem(domain: Domain, problem: Problem, source: str = "") -> None:
    """A ``ProblemMismatch`` naming the problem and everything in it that does not fit the domain
    (``ada.pddl.check.check_problem``, the check every planner path makes): object types, the
    predicates, arities, objects and types of every initial fact and goal atom. Another domain name
    is no error (planners ignore it, as ``ada plan`` does)."""
    from ada.pddl.check import ProblemMismatch, check_problem as issues_of

    errors = tuple(i for i in issues_of(domain, problem) if not i.warning)
    if errors:
        raise ProblemMismatch(errors, source or problem.name)


__all__ = ["ARITY_SLACK", "LEARNING_BUDGET", "LOW_LEVEL_BUDGET", "PDDLWorld", "WorldProblem", "check_domain",
           "check_problem", "make_world_planner"]
