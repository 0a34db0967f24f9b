"""The ground-truth operator library, generated from the rules, and per-task ground truth.

``ground_truth_library()`` builds the reference domain's 29 operators (move-to, pick-up,
place-down, 11 mine-*, 15 craft-*) with the reference's parameter names and order.
``GroundTruth`` exposes, per task, the true goal, a true high-level plan (from
``solve_with_rules``) and per operator name its true definition — the material a simulated LLM
draws on.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from itertools import permutations, product as cartesian

from ada.core import (
    And,
    Atom,
    Domain,
    Formula,
    Library,
    Literal,
    Operator,
    Param,
    PlanStep,
    Vocabulary,
    as_literals,
)
from ada.core.env import Task
from ada.envs.minecraft.rules import CRAFTING_RULES, HYPOTHETICAL, MINING_RULES, CraftingRule, MiningRule
from ada.envs.minecraft.vocabulary import vocabulary

MOVEMENT_OPERATORS = ("move-to", "pick-up", "place-down")


def _A(pred: str, *args: str) -> Atom:
    return Atom(pred, args)


def _basic_operators() -> tuple[Operator, ...]:
    move = Operator(
        "move-to",
        (Param("?t1", "tile"), Param("?t2", "tile")),
        And((_A("agent-at", "?t1"),)),
        (Literal(_A("agent-at", "?t2")), Literal(_A("agent-at", "?t1"), False)),
    )
    pick = Operator(
        "pick-up",
        (Param("?i", "inventory"), Param("?x", "object"), Param("?t", "tile")),
        And((_A("agent-at", "?t"), _A("object-at", "?x", "?t"), _A("inventory-empty", "?i"))),
        (
            Literal(_A("inventory-holding", "?i", "?x")),
            Literal(_A("object-at", "?x", "?t"), False),
            Literal(_A("inventory-empty", "?i"), False),
        ),
    )
    place = Operator(
        "place-down",
        (Param("?i", "inventory"), Param("?x", "object"), Param("?t", "tile")),
        And((_A("agent-at", "?t"), _A("inventory-holding", "?i", "?x"))),
        (
            Literal(_A("object-at", "?x", "?t")),
            Literal(_A("inventory-holding", "?i", "?x"), False),
            Literal(_A("inventory-empty", "?i")),
        ),
    )
    return move, pick, place


def _product_effects(product: str) -> tuple[Literal, ...]:
    return (
        Literal(_A("inventory-empty", "?targetinv"), False),
        Literal(_A("inventory-holding", "?targetinv", "?target")),
        Literal(_A("object-of-type", "?target", HYPOTHETICAL), False),
        Literal(_A("object-of-type", "?target", product)),
    )


def mining_operator(rule: MiningRule) -> Operator:
    if rule.tool is None:
        params = (Param("?targetinv", "inventory"), Param("?x", "object"), Param("?target", "object"), Param("?t", "tile"))
        tool_pre: tuple[Atom, ...] = ()
    else:
        params = (
            Param("?toolinv", "inventory"), Param("?targetinv", "inventory"), Param("?x", "object"),
            Param("?tool", "object"), Param("?target", "object"), Param("?t", "tile"),
        )
        tool_pre = (_A("inventory-holding", "?toolinv", "?tool"), _A("object-of-type", "?tool", rule.tool))
    pre = (
        _A("agent-at", "?t"),
        _A("object-at", "?x", "?t"),
        _A("object-of-type", "?x", rule.location),
        *tool_pre,
        _A("inventory-empty", "?targetinv"),
        _A("object-of-type", "?target", HYPOTHETICAL),
    )
    return Operator(rule.name, params, And(pre), _product_effects(rule.product))


def crafting_operator(rule: CraftingRule, check_station: bool = True) -> Operator:
    n = len(rule.ingredients)
    invs = tuple(Param(f"?ingredientinv{k}", "inventory") for k in range(1, n + 1))
    ings = tuple(Param(f"?ingredient{k}", "object") for k in range(1, n + 1))
    params = invs + (Param("?targetinv", "inventory"), Param("?station", "object")) + ings + (
        Param("?target", "object"), Param("?t", "tile"))
    pre: list[Atom] = [_A("agent-at", "?t"), _A("object-at", "?station", "?t")]
    if check_station:
        pre.append(_A("object-of-type", "?station", rule.station))
    for k, ing in enumerate(rule.ingredients, start=1):
        pre.append(_A("inventory-holding", f"?ingredientinv{k}", f"?ingredient{k}"))
        pre.append(_A("object-of-type", f"?ingredient{k}", ing))
    pre += [_A("inventory-empty", "?targetinv"), _A("object-of-type", "?target", HYPOTHETICAL)]
    eff = list(_product_effects(rule.product))
    for k, ing in enumerate(rule.ingredients, start=1):
        eff += [
            Literal(_A("inventory-holding", f"?ingredientinv{k}", f"?ingredient{k}"), False),
            Literal(_A("inventory-empty", f"?ingredientinv{k}")),
            Literal(_A("object-of-type", f"?ingredient{k}", ing), False),
            Literal(_A("object-of-type", f"?ingredient{k}", HYPOTHETICAL)),
        ]
    return Operator(rule.name, params, And(tuple(pre)), tuple(eff))


@lru_cache(maxsize=2)
def ground_truth_library(check_station: bool = True) -> Library:
    """The 29 reference operators in the reference order.

    ``check_station=False`` drops the ``(object-of-type ?station <Station>)`` precondition of the
    crafting operators (the setting of the authors' published crafting run).
    """
    return Library(
        _basic_operators()
        + tuple(mining_operator(r) for r in MINING_RULES)
        + tuple(crafting_operator(r, check_station) for r in CRAFTING_RULES)
    )


def ground_truth_domain(check_station: bool = True) -> Domain:
    return Domain(vocabulary(), ground_truth_library(check_station))


# --------------------------------------------------------------------------- operator equivalence


def _literal_set(formula: Formula) -> frozenset[Literal] | None:
    lits = as_literals(formula)
    return None if lits is None else frozenset(lits)


def operators_equivalent(a: Operator, b: Operator) -> bool:
    """Same parameters up to renaming and order (types kept), same precondition and effect literal sets."""
    if len(a.parameters) != len(b.parameters):
        return False
    if sorted(p.type for p in a.parameters) != sorted(p.type for p in b.parameters):
        return False
    pre_a, pre_b = _literal_set(a.precondition), _literal_set(b.precondition)
    if pre_a is None or pre_b is None:
        return False
    eff_a, eff_b = frozenset(a.effects), frozenset(b.effects)
    if len(pre_a) != len(pre_b) or len(eff_a) != len(eff_b):
        return False
    groups: dict[str, tuple[list[str], list[str]]] = {}
    for p in a.parameters:
        groups.setdefault(p.type, ([], []))[0].append(p.name)
    for p in b.parameters:
        groups[p.type][1].append(p.name)
    type_names = sorted(groups)
    options = [list(permutations(groups[t][1])) for t in type_names]
    for choice in cartesian(*options):
        binding: dict[str, str] = {}
        for t, perm in zip(type_names, choice):
            binding.update(zip(groups[t][0], perm))
        if frozenset(l.substitute(binding) for l in pre_a) == pre_b and \
                frozenset(l.substitute(binding) for l in eff_a) == eff_b:
            return True
    return False


# --------------------------------------------------------------------------- per-task ground truth


@dataclass(frozen=True, slots=True)
class GroundTruth:
    """What is true about the domain and each task (never shown to the learner directly)."""

    library: Library
    vocabulary: Vocabulary
    check_station: bool = True

    @property
    def domain(self) -> Domain:
        return Domain(self.vocabulary, self.library)

    def goal(self, task: Task) -> Formula:
        return task.problem.goal

    def goal_pddl(self, task: Task) -> str:
        return task.problem.goal.to_pddl()

    def plan(self, task: Task) -> tuple[PlanStep, ...]:
        """A ground-truth high-level plan over the 29 operators that reaches the task's hidden goal."""
        from ada.envs.minecraft.rule_solver import solve_with_rules

        return tuple(solve_with_rules(task, check_station=self.check_station))

    def plan_sketch(self, task: Task, include_movement: bool = False) -> tuple[PlanStep, ...]:
        """The plan's steps; without ``include_movement`` only the mine-*/craft-* steps."""
        steps = self.plan(task)
        if include_movement:
            return steps
        return tuple(s for s in steps if s.action not in MOVEMENT_OPERATORS)

    def skill_names(self, task: Task) -> tuple[str, ...]:
        """The distinct non-movement operator names the true plan uses, in order of first use."""
        return tuple(dict.fromkeys(s.action for s in self.plan_sketch(task)))

    def operator(self, name: str) -> Operator | None:
        return self.library.get(name)

    def definition(self, name: str) -> str | None:
        """The true PDDL definition of operator ``name`` (None for a name the domain lacks)."""
        op = self.library.get(name)
        return None if op is None else op.to_pddl(indent="")

    def operator_names(self) -> tuple[str, ...]:
        return self.library.names()


def ground_truth(check_station: bool = True) -> GroundTruth:
    return GroundTruth(ground_truth_library(check_station), vocabulary(), check_station)
