"""Semantic ("predictive power") checks of a learned library on benchmark tasks.

Syntax says how a definition differs; these checks say what the difference does on real tasks.
For each task (the first ``N``; these checks cost planner calls, the rest of the audit does not):

1. **ground-truth plans admitted step by step** — a true high-level plan (Mini Minecraft: the
   rule-based solver; elsewhere: planned with the ground-truth library) is executed under the
   ground truth; each step is *admitted* if some learned operator aligned with the step's operator
   has an instance — its aligned parameters bound to the step's arguments, the others to any objects
   — whose precondition holds in the current state and whose effects give exactly the true
   successor state (under injective parameter semantics when the planner uses them). A plan is
   admitted when every step is;
2. **learned plans valid under the ground truth** — the task is planned with the learned library
   (Mini Minecraft: the lifted planner with injective parameters, as ``ada learn`` plans); each
   learned step is translated into the ground-truth operator it is aligned with (the instance whose
   successor equals the learned step's, else any applicable instance) and the translated plan is
   validated by ``ada.planning.validate``;
3. **solvable tasks** — solvable under each library (ground truth: a true plan exists; learned:
   the planner found a plan), and the tasks where the two differ. A planner call that ends neither
   solved nor unsolvable (a budget or the safety net) counts as *unknown*, in neither set.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterator, Mapping, Sequence

from ada.core import Atom, Domain, Library, Operator, Param, Plan, PlanStep, Problem, Vocabulary
from ada.core.evaluate import holds
from ada.core.formula import conjuncts, is_variable
from ada.planning.validate import apply_step, ground_step, typed_objects, validate_plan

MAX_BINDINGS = 20_000
"""Bindings tried per step instance search (a count, not a clock)."""


@dataclass(frozen=True, slots=True)
class TaskCheck:
    """The semantic checks of one task (``None``: could not be decided — no plan, or unknown)."""

    task_id: str
    truth_solvable: bool | None
    learned_solvable: bool | None
    truth_steps: int = 0
    admitted_steps: int = 0
    rejected_step: int | None = None
    rejected_reason: str = ""
    learned_steps: int = 0
    learned_valid: bool | None = None
    learned_reason: str = ""
    learned_status: str = ""

    @property
    def truth_plan_admitted(self) -> bool | None:
        return None if not self.truth_solvable else self.admitted_steps == self.truth_steps

    def to_json(self) -> dict:
        return {"task_id": self.task_id, "truth_solvable": self.truth_solvable,
                "learned_solvable": self.learned_solvable, "truth_steps": self.truth_steps,
                "admitted_steps": self.admitted_steps, "truth_plan_admitted": self.truth_plan_admitted,
                "rejected_step": self.rejected_step, "rejected_reason": self.rejected_reason,
                "learned_steps": self.learned_steps, "learned_valid": self.learned_valid,
                "learned_reason": self.learned_reason, "learned_status": self.learned_status}

    @staticmethod
    def from_json(d: Mapping) -> "TaskCheck":
        return TaskCheck(d["task_id"], d["truth_solvable"], d["learned_solvable"], d["truth_steps"],
                         d["admitted_steps"], d["rejected_step"], d["rejected_reason"], d["learned_steps"],
                         d["learned_valid"], d["learned_reason"], d["learned_status"])


@dataclass(frozen=True, slots=True)
class SemanticAudit:
    """The semantic checks over ``tasks``, with the planner used."""

    planner: str
    tasks: tuple[TaskCheck, ...]

    @property
    def n(self) -> int:
        return len(self.tasks)

    @property
    def with_truth_plan(self) -> int:
        return sum(t.truth_solvable is True for t in self.tasks)

    @property
    def admitted(self) -> int:
        return sum(t.truth_plan_admitted is True for t in self.tasks)

    @property
    def with_learned_plan(self) -> int:
        return sum(t.learned_solvable is True for t in self.tasks)

    @property
    def valid(self) -> int:
        return sum(t.learned_valid is True for t in self.tasks)

    @property
    def only_truth(self) -> tuple[str, ...]:
        """Solvable with the ground truth, unsolvable with the learned library."""
        return tuple(t.task_id for t in self.tasks if t.truth_solvable is True and t.learned_solvable is False)

    @property
    def only_learned(self) -> tuple[str, ...]:
        """Solvable with the learned library, unsolvable with the ground truth."""
        return tuple(t.task_id for t in self.tasks if t.learned_solvable is True and t.truth_solvable is False)

    @property
    def unknown(self) -> tuple[str, ...]:
        return tuple(t.task_id for t in self.tasks if t.learned_solvable is None or t.truth_solvable is None)

    @property
    def same_solvable(self) -> bool:
        """The two libraries solve the same tasks (among those decided for both)."""
        return not self.only_truth and not self.only_learned

    def to_json(self) -> dict:
        return {"planner": self.planner, "n": self.n, "with_truth_plan": self.with_truth_plan,
                "admitted": self.admitted, "with_learned_plan": self.with_learned_plan, "valid": self.valid,
                "same_solvable": self.same_solvable, "only_truth": list(self.only_truth),
                "only_learned": list(self.only_learned), "unknown": list(self.unknown),
                "tasks": [t.to_json() for t in self.tasks]}

    @staticmethod
    def from_json(d: Mapping) -> "SemanticAudit":
        return SemanticAudit(d["planner"], tuple(TaskCheck.from_json(t) for t in d["tasks"]))


# --------------------------------------------------------------------------- instances of an operator


def _types_ok(op: Operator, binding: Mapping[str, str], objects: Mapping[str, str], vocab: Vocabulary) -> bool:
    for p in op.parameters:
        v = binding.get(p.name)
        if v is None:
            continue
        t = objects.get(v)
        if t is None or (p.type and t != p.type and not vocab.is_subtype(t, p.type)):
            return False
    return True


def _injective_ok(op: Operator, binding: Mapping[str, str], vocab: Vocabulary) -> bool:
    ps = op.parameters
    for i, p in enumerate(ps):
        for q in ps[i + 1:]:
            compatible = p.type == q.type or vocab.is_subtype(p.type, q.type) or vocab.is_subtype(q.type, p.type)
            if compatible and binding.get(p.name) == binding.get(q.name):
                return False
    return True


def instances(op: Operator, state: frozenset[Atom], objects: Mapping[str, str], partial: Mapping[str, str],
              vocab: Vocabulary, *, injective: bool, limit: int = MAX_BINDINGS) -> Iterator[dict[str, str]]:
    """Full bindings of ``op``'s parameters extending ``partial`` whose precondition holds in
    ``state`` (positive top-level literals joined against the state, the rest enumerated by type)."""
    by_pred: dict[str, list[Atom]] = {}
    for a in state:
        by_pred.setdefault(a.predicate, []).append(a)
    for v in by_pred.values():
        v.sort()
    positives = [c for c in conjuncts(op.precondition) if isinstance(c, Atom) and c.predicate != "="]
    params = [p.name for p in op.parameters]
    budget = [limit]

    def join(lits: list[Atom], binding: dict[str, str]) -> Iterator[dict[str, str]]:
        if budget[0] <= 0:
            return
        if not lits:
            yield from fill(binding)
            return
        # the literal with most bound arguments next
        k = max(range(len(lits)), key=lambda i: sum(1 for a in lits[i].args if not is_variable(a) or a in binding))
        lit, rest = lits[k], lits[:k] + lits[k + 1:]
        for atom in by_pred.get(lit.predicate, ()):
            if len(atom.args) != len(lit.args):
                continue
            b = dict(binding)
            ok = True
            for x, y in zip(lit.args, atom.args):
                if is_variable(x):
                    if b.setdefault(x, y) != y:
                        ok = False
                        break
                elif x != y:
                    ok = False
                    break
            if ok:
                yield from join(rest, b)

    def fill(binding: dict[str, str]) -> Iterator[dict[str, str]]:
        free = [p for p in op.parameters if p.name not in binding]
        if not free:
            budget[0] -= 1
            if budget[0] < 0:
                return
            if not _types_ok(op, binding, objects, vocab):
                return
            if injective and not _injective_ok(op, binding, vocab):
                return
            if holds(op.precondition.substitute(binding), state, objects, vocab.is_subtype):
                yield {n: binding[n] for n in params}
            return
        p = free[0]
        for o in sorted(objects):
            t = objects[o]
            if p.type and t != p.type and not vocab.is_subtype(t, p.type):
                continue
            yield from fill({**binding, p.name: o})
            if budget[0] <= 0:
                return

    yield from join(positives, dict(partial))


def successor(op: Operator, binding: Mapping[str, str], state: frozenset[Atom]) -> frozenset[Atom]:
    adds = {e.atom.substitute(binding) for e in op.effects if e.positive}
    dels = {e.atom.substitute(binding) for e in op.effects if not e.positive}
    return frozenset((state - dels) | adds)


def _diff(mine: frozenset[Atom], truth: frozenset[Atom]) -> str:
    extra = sorted(mine - truth)
    missing = sorted(truth - mine)
    parts = []
    if missing:
        parts.append("misses " + " ".join(a.to_pddl() for a in missing[:3]))
    if extra:
        parts.append("also makes " + " ".join(a.to_pddl() for a in extra[:3]))
    return "; ".join(parts) or "same state"


def _failing_conjunct(op: Operator, binding: Mapping[str, str], state, objects, vocab) -> str:
    """The first precondition conjunct that no extension of ``binding`` satisfies (as PDDL)."""
    from ada.core import Exists, free_variables

    types = {p.name: p.type for p in op.parameters}
    for c in conjuncts(op.precondition):
        g = c.substitute(binding)
        free = sorted(v for v in free_variables(g) if v in types)
        test = Exists(tuple(Param(v, types[v]) for v in free), g) if free else g
        if not holds(test, state, objects, vocab.is_subtype):
            return g.to_pddl() + (f" for any {' '.join(free)}" if free else "")
    return ""


# --------------------------------------------------------------------------- the checks


@dataclass(frozen=True)
class Aligned:
    """Per learned operator name: (ground-truth name, learned->true parameter mapping)."""

    pairs: Mapping[str, tuple[str | None, tuple[tuple[str, str], ...]]]

    def learned_for(self, truth_name: str) -> list[tuple[str, tuple[tuple[str, str], ...]]]:
        return [(l, m) for l, (t, m) in self.pairs.items() if t == truth_name]


def aligned_from(audits) -> Aligned:
    """From operator audits (``OperatorAudit``): learned name -> (truth, mapping)."""
    return Aligned({a.name: (a.truth, a.mapping) for a in audits})


def check_truth_plan(steps: Sequence[PlanStep], problem: Problem, truth: Domain, learned: Library, aligned: Aligned,
                     *, injective: bool) -> tuple[int, int | None, str]:
    """(steps admitted, first rejected step, why) for a true plan (module docstring, check 1)."""
    vocab = truth.vocabulary
    objects = typed_objects(truth, problem)
    state = frozenset(problem.init)
    admitted = 0
    first: int | None = None
    why = ""
    for i, step in enumerate(steps):
        nxt, reason = apply_step(truth, objects, state, step)
        if nxt is None:
            return admitted, i if first is None else first, why or f"the ground-truth plan does not apply: {reason}"
        g = truth.library.get(step.action)
        assert g is not None
        gb = ground_step(g, step)
        ok = False
        reasons = []
        candidates = aligned.learned_for(g.name)
        for lname, mapping in candidates:
            op = learned.get(lname)
            if op is None:
                continue
            partial = {l: gb[t] for l, t in mapping if t in gb}
            applied = False
            for b in instances(op, state, objects, partial, vocab, injective=injective):
                applied = True
                succ = successor(op, b, state)
                if succ == nxt:
                    ok = True
                    break
                reasons.append(f"{lname}: {_diff(succ, nxt)}")
                break
            if ok:
                break
            if not applied:
                failing = _failing_conjunct(op, partial, state, objects, vocab)
                reasons.append(f"{lname}: precondition fails" + (f" at {failing}" if failing else ""))
        if ok:
            admitted += 1
        elif first is None:
            first = i
            why = (f"step {i + 1} {step.to_pddl()}: "
                   + ("; ".join(reasons) if reasons else f"no learned operator stands for {g.name}"))
        state = nxt
    return admitted, first, why


def check_learned_plan(plan: Plan, problem: Problem, truth: Domain, learned: Domain, aligned: Aligned,
                       *, injective: bool) -> tuple[bool, str]:
    """(valid under the ground truth?, why not) for a plan found with the learned library (check 2)."""
    vocab = truth.vocabulary
    objects = typed_objects(truth, problem)
    state = frozenset(problem.init)
    translated: list[PlanStep] = []
    divergence = ""
    for i, step in enumerate(plan.steps):
        op = learned.library.get(step.action)
        if op is None:
            return False, f"step {i + 1}: unknown learned operator {step.action}"
        lb = ground_step(op, step)
        mine = successor(op, lb, state)
        tname, mapping = aligned.pairs.get(op.name, (None, ()))
        g = truth.library.get(tname) if tname else None
        if g is None:
            return False, f"step {i + 1} {step.to_pddl()}: {op.name} stands for no ground-truth operator"
        partial = {t: lb[l] for l, t in mapping if l in lb}
        chosen = None
        fallback = None
        for b in instances(g, state, objects, partial, vocab, injective=injective):
            succ = successor(g, b, state)
            if succ == mine:
                chosen = (b, succ)
                break
            if fallback is None:
                fallback = (b, succ)
        if chosen is None:
            if fallback is None:
                failing = _failing_conjunct(g, partial, state, objects, vocab)
                return False, (f"step {i + 1} {step.to_pddl()}: no instance of {g.name} applies"
                               + (f" ({failing} does not hold)" if failing else ""))
            chosen = fallback
            if not divergence:
                divergence = f"step {i + 1} {step.to_pddl()}: the learned effects differ from {g.name}'s: " \
                             f"{_diff(mine, chosen[1])}"
        b, state = chosen
        translated.append(PlanStep(g.name, tuple(b[p.name] for p in g.parameters)))
    report = validate_plan(truth, problem, Plan(tuple(translated)))
    if report.valid:
        return True, ""
    where = "" if report.failing_step is None else f"step {report.failing_step + 1}: "
    return False, (divergence + "; " if divergence else "") + where + report.reason


def semantic_audit(
    learned: Library, truth: Library, vocabulary: Vocabulary, tasks: Sequence, aligned: Aligned, *,
    planner, truth_plan: Callable[[object], Sequence[PlanStep] | None] | None = None, injective: bool = True,
    timeout: float | None = 30.0, on_task: Callable[[int, int, str], None] = lambda *a: None,
) -> SemanticAudit:
    """The three checks (module docstring) on ``tasks`` (``ada.core.env.Task``).

    ``truth_plan(task)``: a true plan, ``None`` when the task is unsolvable under the truth, or
    raises ``LookupError`` when it cannot be decided; default: plan with ``truth`` by ``planner``."""
    truth_domain = Domain(vocabulary, truth)
    learned_domain = Domain(vocabulary, learned)
    out = []
    for n, task in enumerate(tasks):
        problem = task.problem
        # ground truth
        t_status: bool | None
        steps: Sequence[PlanStep] = ()
        try:
            if truth_plan is not None:
                got = truth_plan(task)
            else:
                got = _plan_steps(planner, truth_domain, problem, timeout)
            t_status = got is not None
            steps = tuple(got or ())
        except LookupError:
            t_status = None
        admitted, rejected, why = (0, None, "")
        if t_status:
            admitted, rejected, why = check_truth_plan(steps, problem, truth_domain, learned, aligned, injective=injective)
        # learned
        res = planner.plan(learned_domain, problem, timeout)
        status = getattr(res.status, "value", str(res.status))
        l_status = True if status == "solved" else False if status == "unsolvable" else None
        valid: bool | None = None
        l_reason = "" if l_status is not None else (res.message or status)
        n_learned = 0
        if l_status and res.plan is not None:
            n_learned = len(res.plan)
            valid, l_reason = check_learned_plan(res.plan, problem, truth_domain, learned_domain, aligned,
                                                 injective=injective)
        out.append(TaskCheck(task.id, t_status, l_status, len(steps), admitted, rejected, why, n_learned, valid,
                             l_reason, status))
        on_task(n + 1, len(tasks), task.id)
    return SemanticAudit(getattr(planner, "name", type(planner).__name__), tuple(out))


def _plan_steps(planner, domain: Domain, problem: Problem, timeout) -> tuple[PlanStep, ...] | None:
    res = planner.plan(domain, problem, timeout)
    status = getattr(res.status, "value", str(res.status))
    if status == "solved" and res.plan is not None:
        return tuple(res.plan.steps)
    if status == "unsolvable":
        return None
    raise LookupError(f"ground-truth planning ended {status}: {res.message}")


# --------------------------------------------------------------------------- per environment


def default_planner(family: str):
    """Mini Minecraft: the lifted planner with injective parameters (as ``ada learn``); ALFRED: the
    lifted planner on the relevance-pruned problem (as its ground-truth plans are made); else lifted."""
    from ada.planning.lifted import LiftedPlanner

    if family == "minecraft":
        from ada.planning.distinct import DistinctParametersPlanner

        return DistinctParametersPlanner(LiftedPlanner())
    if family == "alfred":
        from ada.envs.alfred.pruning import PrunedPlanner

        return PrunedPlanner(LiftedPlanner())
    return LiftedPlanner()


def default_truth_plan(family: str):
    """Mini Minecraft: the rule-based solver's plan (exact, no planner call); else None (plan)."""
    if family != "minecraft":
        return None
    from ada.envs.minecraft import ground_truth
    from ada.envs.minecraft.rule_solver import UnsolvableTask

    gt = ground_truth(True)

    def plan(task):
        try:
            return gt.plan(task)
        except UnsolvableTask:
            return None

    return plan


def semantic_audit_for(audit, learned: Library, truth, tasks: Sequence, *, planner=None, timeout: float | None = 30.0,
                       on_task: Callable[[int, int, str], None] = lambda *a: None) -> SemanticAudit:
    """The checks for a :class:`~ada.audit.report.LibraryAudit` (its alignment) and its ``Truth``."""
    pairs = dict(aligned_from(audit.library).pairs)  # given operators included
    return semantic_audit(learned, truth.library, truth.vocabulary, tasks, Aligned(pairs),
                          planner=planner if planner is not None else default_planner(truth.family),
                          truth_plan=default_truth_plan(truth.family), injective=truth.injective,
                          timeout=timeout, on_task=on_task)


__all__ = ["Aligned", "SemanticAudit", "TaskCheck", "aligned_from", "check_learned_plan", "check_truth_plan",
           "default_planner", "default_truth_plan", "instances", "semantic_audit", "semantic_audit_for", "successor"]
