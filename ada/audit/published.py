"""The audit of every operator definition GPT-3.5 wrote in the authors' published runs.

Each completion of a published ``*_codex_operators.json`` (per iteration, per proposed name, per
sample) is read as ada's loop reads it (``parse_operator_completions``), repaired with the loop's
settings for that benchmark (vocabulary, static predicates, arity limit, ``balance``), and audited:
the repaired operator when repair keeps it (the errors repair removed are reported as repaired), the
definition as written when repair rejects it (with the rejection as its ``reason``). Completions
with no readable definition are listed as unaudited. Definitions are named ``NAME@ITERATION#SAMPLE``
(the published run made the k-th output of a name its operator ``NAME_k``).

Nothing is written; the published files are read-only data (``ada.llm.published``).
"""

from __future__ import annotations

import os
from dataclasses import replace

from ada.audit.api import AuditConfig, audit_operator
from ada.audit.report import LibraryAudit
from ada.audit.truth import Truth, truth_for_environment
from ada.errors import ConfigError

PUBLISHED_RUNS = ("mining", "crafting", "alfred-dev")


def published_benchmark(run: str) -> str:
    """The benchmark (dataset) a published run was learned on (``ada.runs.replay.PUBLISHED_DATASET``)."""
    from ada.runs.replay import PUBLISHED_DATASET

    if run not in PUBLISHED_DATASET:
        raise ConfigError(f"no published run {run!r} (published: {', '.join(PUBLISHED_RUNS)})")
    return PUBLISHED_DATASET[run]


def _balance(benchmark: str) -> str:
    from ada.audit.truth import family_of
    from ada.learner.config import AdaConfig

    return "off" if family_of(benchmark) == "alfred" else AdaConfig().balance  # as ada.runs.learning.resolve_setup


def audit_published(run: str, data_root: str | os.PathLike | None = None, *, against: Truth | None = None,
                    config: AuditConfig | None = None) -> LibraryAudit:
    """Every published definition of ``run`` (``mining``, ``crafting``, ``alfred-dev``), audited
    candidate by candidate (module docstring). ``against``: default the benchmark's ground truth."""
    from ada.envs.registry import environment_for
    from ada.llm.published import PublishedRun
    from ada.prompts import parse_operator_completions
    from ada.learner.repair import repair_operator

    bench = published_benchmark(run)
    env_kwargs = {"data_root": data_root} if data_root is not None and bench.startswith("alfred") else {}
    env = environment_for(bench, **env_kwargs)
    truth = against if against is not None else truth_for_environment(env)
    cfg = config if config is not None else AuditConfig(injective=truth.injective)
    balance = _balance(bench)
    published = PublishedRun(run, data_root)
    audits = []
    unaudited = []
    n_completions = 0
    for it in published.iterations():
        for name in published.keys("operator", it):
            entry = published.entry("operator", it, name)
            for k, text in enumerate(published.outputs("operator", it, name)):
                n_completions += 1
                label = f"{name}@{it}#{k}"
                where = f"{run} iteration {it} {entry.file if entry else ''} {name!r} sample {k}".strip()
                parsed = parse_operator_completions([text], name, max_definitions=None)
                if not parsed.definitions:
                    why = "; ".join(str(e.error) for e in parsed.errors) or "no (:action ...) block"
                    unaudited.append((label, f"parse: {why}"))
                    continue
                for j, op in enumerate(parsed.definitions):
                    dname = label if len(parsed.definitions) == 1 else f"{label}.{j}"
                    r = repair_operator(op, env.vocabulary, static_predicates=env.static_predicates,
                                        max_arity=env.max_arity, balance=balance)
                    notes = tuple(str(d) for d in r.drops) + tuple(str(f) for f in r.fixes)
                    if r.operator is not None:
                        audited, reason, repairs = r.operator, "", notes
                    else:
                        audited = op
                        reason = f"repair: {r.rejected_reason} {r.rejected_detail}".strip()
                        repairs = ()  # audited as written: its errors are all unrepaired
                    audits.append(audit_operator(audited, truth.library, truth.vocabulary, status="definition",
                                                 name=dname, base=name, iteration=it, reason=reason,
                                                 repairs=repairs, source=where, config=cfg))
    return LibraryAudit(
        subject=f"published {run} run ({published.path.name})", against=truth.label, family=truth.family,
        truth_operators=truth.library.names(), candidates=tuple(audits), unaudited=tuple(unaudited),
        benchmark=bench, notes=(f"{n_completions} published completions; repaired as ada's loop does "
                                f"(max arity {env.max_arity}, balance {balance})",),
    )


def with_status(audit: LibraryAudit, status: str) -> LibraryAudit:
    """A copy with every candidate's status replaced (for tables that group by status)."""
    return replace(audit, candidates=tuple(replace(c, status=status) for c in audit.candidates))
