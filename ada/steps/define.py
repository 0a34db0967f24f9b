"""Step 2 of Algorithm 1, **define operators**: per new action name, up to N distinct PDDL definitions.

``operator_requests`` builds one request per new name (its uses in the sketches as examples, the
initial library and the learned operators as example definitions, the vocabulary P);
``define_operators`` parses the answers, repairs each definition (``ada.learner.repair``: invented or
ill-typed predicates dropped, arguments recomputed, operators without a valid effect or over the
arity limit rejected), keeps the first ``n_definitions`` distinct ones as candidates ``name_k``, and
records every rejected proposal with its reason. All pure.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Mapping, Sequence

from ada.core.domain import Operator
from ada.llm.types import ChatRequest, ChatResponse, RequestTag
from ada.prompts import build_operator_messages, distinct_definitions, parse_operator_completions
from ada.learner.repair import repair_operator
from ada.learner.state import Candidate, LearnerState
from ada.steps.common import CUT_NOTE, STOP

if TYPE_CHECKING:  # annotations only (no import cycle at run time)
    from ada.learner.config import AdaConfig
    from ada.envs.base import LearningEnvironment


def example_operators(state: LearnerState, env: LearningEnvironment) -> tuple[Operator, ...]:
    """The definitions shown as examples: the initial library, then the learned operators."""
    lib = state.library
    return tuple(env.initial_library) + tuple(o for o in lib if o.name not in env.initial_library)


def operator_requests(uses: Mapping[str, Sequence[tuple[str, ...]]], state: LearnerState, env: LearningEnvironment,
                      config: AdaConfig,
                      model: str) -> tuple[ChatRequest, ...]:
    """One request per new action name (in the order the sketches first used them)."""
    examples = example_operators(state, env)
    return tuple(
        ChatRequest(model=model, temperature=config.temperature, n=config.operator_completions,
                    max_tokens=config.completion.max_tokens("operator", config.n_definitions), stop=STOP,
                    tag=RequestTag("operator", name, state.iteration),
                    messages=build_operator_messages(name, list(u), env.vocabulary, examples,
                                                     n_definitions=config.n_definitions, max_usages=config.max_usages))
        for name, u in uses.items())


def next_names(base: str, taken: set[str], k: int) -> list[str]:
    """``k`` fresh names ``base_0``, ``base_1``, ... not in ``taken`` (which is updated)."""
    out, i = [], 0
    while len(out) < k:
        n = f"{base}_{i}"
        if n not in taken:
            out.append(n)
            taken.add(n)
        i += 1
    return out


def define_operators(uses: Mapping[str, Sequence[tuple[str, ...]]], responses: Sequence[ChatResponse],
                     state: LearnerState, env: LearningEnvironment, config: AdaConfig) -> tuple[Candidate, ...]:
    """Every proposal of this iteration: candidates (``status="proposed"``, an operator) and the
    proposals parsing or repair rejected (``operator=None``, with the reason)."""
    taken = {c.name for c in state.candidates} | set(state.library.names())
    out: list[Candidate] = []
    for name, resp in zip(uses, responses, strict=True):
        answered = [c for c in resp.completions if c.finish_reason != "no_proposal"]
        cut = frozenset(i for i, c in enumerate(answered) if c.finish_reason == "length")
        out.extend(define_one(name, [c.text for c in answered], env, config, state.iteration, taken,
                              resp.provenance.source, cut=cut))
    return tuple(out)


def define_one(name: str, texts: list[str], env: LearningEnvironment, config: AdaConfig, it: int, taken: set[str],
               source: str,
               cut: frozenset[int] = frozenset()) -> list[Candidate]:
    """Parse, repair and de-duplicate the definitions of ``name``; rejected ones are kept as records.
    ``cut``: the indices of the texts that ended at their ``max_tokens`` (their unreadable blocks
    say so)."""
    out: list[Candidate] = []
    if not texts:
        return [Candidate(f"{name}#it{it}", name, it, None, "rejected", "no-proposal: the LLM gave no completion",
                          source=source)]
    parsed = parse_operator_completions(texts, name, max_definitions=None)
    for err in parsed.errors:
        out.append(Candidate(f"{name}#it{it}.block{err.index}", name, it, None, "rejected",
                             f"parse-error: {err.error}" + (CUT_NOTE if err.completion in cut else ""), source=source))
    if not parsed.definitions and not parsed.errors:
        out.append(Candidate(f"{name}#it{it}", name, it, None, "rejected",
                             "no-definition: the completion held no (:action ...) block", source=source))
    repaired: list[tuple[Operator, tuple[str, ...]]] = []
    for k, op in enumerate(parsed.definitions):
        r = repair_operator(op, env.vocabulary, static_predicates=env.static_predicates,
                            max_arity=env.max_arity, balance=config.balance)
        notes = tuple(str(d) for d in r.drops) + tuple(str(f) for f in r.fixes)
        if r.operator is None:
            out.append(Candidate(f"{name}#it{it}.def{k}", name, it, None, "rejected",
                                 f"repair: {r.rejected_reason} {r.rejected_detail}".strip(), repairs=notes,
               source=source))
        else:
            repaired.append((r.operator, notes))
    distinct = distinct_definitions([op for op, _ in repaired])[: config.n_definitions]
    keep = {id(op) for op in distinct}
    names = next_names(name, taken, len(distinct))
    for (op, notes), new_name in zip(((o, n) for o, n in repaired if id(o) in keep), names):
        out.append(Candidate(new_name, name, it, op.renamed(new_name), "proposed", "", repairs=notes, source=source))
    return out


__all__ = ["define_one", "define_operators", "example_operators", "next_names", "operator_requests"]
