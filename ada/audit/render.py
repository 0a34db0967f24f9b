"""Text and Markdown renderings of an audit (what ``ada audit`` prints and docs tables show)."""

from __future__ import annotations

from typing import Iterable, Sequence

from ada.audit.labels import label
from ada.audit.report import LibraryAudit, OperatorAudit, Summary, summarize
from ada.audit.taxonomy import kind_order


def _pr(p: float, r: float) -> str:
    return f"{p:.2f}/{r:.2f}"


def operator_line(a: OperatorAudit, family: str = "generic", *, width: int = 28) -> str:
    """``name -> truth  pre P/R  add P/R  del P/R  verdict  errors``."""
    s = a.scores
    target = a.truth if a.truth is not None else "(none)"
    head = f"{a.name:<{width}} -> {target:<22}"
    nums = (f"pre {_pr(s.pre.precision, s.pre.recall)}  add {_pr(s.add.precision, s.add.recall)}  "
            f"del {_pr(s.delete.precision, s.delete.recall)}")
    status = "" if a.status in ("library", "definition") else f" [{a.verdict}]"
    if a.exact:
        what = "exact" + (" (after repair: " + "; ".join(label(e.kind, family) for e in a.errors) + ")" if a.errors else "")
    else:
        parts = [f"{label(e.kind, family)}: {e.detail}" for e in a.errors if not e.repaired]
        parts += [f"{label(e.kind, family)} (repaired)" for e in a.errors if e.repaired]
        what = "; ".join(dict.fromkeys(parts))
    return f"  {head} {nums}{status}  {what}"


def summary_lines(s: Summary, family: str, title: str) -> list[str]:
    m = s.micro
    lines = [
        f"{title}: {s.n} operators, {s.n_aligned} aligned, {s.n_exact} exact ({s.n_as_written} as written)",
        f"  micro  pre {_pr(m.pre.precision, m.pre.recall)}  add {_pr(m.add.precision, m.add.recall)}  "
        f"del {_pr(m.delete.precision, m.delete.recall)}  all {_pr(m.overall.precision, m.overall.recall)}",
        f"  macro  pre {_pr(s.macro.p('pre'), s.macro.r('pre'))}  add {_pr(s.macro.p('add'), s.macro.r('add'))}  "
        f"del {_pr(s.macro.p('del'), s.macro.r('del'))}  all {_pr(s.macro.p('all'), s.macro.r('all'))}",
    ]
    if s.errors:
        lines.append("  errors by kind (operators; occurrences; operators where repair removed it):")
        for c in s.errors:
            lines.append(f"    {label(c.kind, family):<58} {c.operators:>3}  {c.occurrences:>3}  {c.repaired:>3}")
    else:
        lines.append("  no errors")
    return lines


def format_audit(audit: LibraryAudit, *, candidates: bool = True) -> str:
    """The plain-text report of ``ada audit``."""
    fam = audit.family
    it = "" if audit.iteration is None else f" after iteration {audit.iteration}"
    out = [f"audit of {audit.subject or 'a learner state'}{it}", f"against {audit.against}"]
    out.extend(f"note: {n}" for n in audit.notes)
    if audit.library:
        learned = audit.learned
        given = [a for a in audit.library if a.status == "given"]
        out.append("")
        out.append(f"library: {len(learned)} learned operators" + (f", {len(given)} given" if given else ""))
        out.extend(operator_line(a, fam) for a in learned)
        if given:
            out.append("  given (not scored as learned):")
            out.extend(operator_line(a, fam) for a in given)
        out.append("")
        out.extend(summary_lines(audit.library_summary, fam, "library figures (learned operators)"))
        if audit.missed:
            out.append(f"  ground-truth operators a candidate stands for but no library operator: {', '.join(audit.missed)}")
    if candidates and audit.candidates:
        out.append("")
        out.append(f"candidates: {len(audit.candidates)} definitions with an operator"
                   + (f", {len(audit.unaudited)} without (parse or repair rejected them)" if audit.unaudited else ""))
        out.extend(operator_line(a, fam) for a in audit.candidates)
        out.append("")
        out.extend(summary_lines(audit.candidate_summary, fam, "candidate figures"))
        verdicts = audit.by_verdict()
        if len(verdicts) > 1 or (verdicts and verdicts[0][0] != "other"):
            out.append("")
            out.append("by verdict:           n  exact   pre P/R    add P/R    del P/R")
            for v, s in verdicts:
                m = s.micro
                out.append(f"  {v:<16} {s.n:>5}  {s.n_exact:>5}   {_pr(m.pre.precision, m.pre.recall)}  "
                           f"{_pr(m.add.precision, m.add.recall)}  {_pr(m.delete.precision, m.delete.recall)}")
            out.extend(names_lines(audit))
    if audit.unaudited and not candidates:
        out.append(f"{len(audit.unaudited)} proposals without an operator (parse or repair rejected them)")
    if audit.semantic is not None:
        out.append("")
        out.extend(semantic_lines(audit.semantic))
    return "\n".join(out) + "\n"


def names_lines(audit: LibraryAudit) -> list[str]:
    """Did scoring keep the better definitions? (per ground-truth operator)"""
    rows = audit.by_truth()
    both = [n for n in rows if n.kept_better is not None]
    lines = []
    if both:
        kept = sum(bool(n.kept_better) for n in both)
        lines.append(f"ground-truth operators with accepted and failing candidates: {len(both)}; the accepted one "
                     f"is at least as good (F1 of all items) in {kept}")
        for n in both:
            if not n.kept_better:
                lines.append(f"  {n.truth}: accepted {', '.join(n.accepted)} (F1 {n.best_accepted_f1:.2f}) < "
                             f"best failing (F1 {n.best_failing_f1:.2f})")
    given = set(audit.given)
    lost = [n.truth for n in rows if n.exact_failing and not n.exact_accepted and n.truth not in given]
    untried = [n.truth for n in rows
               if n.exact_unused and not n.exact_accepted and not n.exact_failing and n.truth not in given]
    if lost:
        lines.append(f"exact candidate rejected as failing, no exact one accepted: {', '.join(lost)}")
    if untried:
        lines.append(f"exact candidate never tried (unused), no exact one accepted: {', '.join(untried)}")
    return lines


def semantic_lines(sem) -> list[str]:
    lines = [
        f"semantic checks on {sem.n} tasks (planner {sem.planner}):",
        f"  ground-truth plans admitted step by step: {sem.admitted}/{sem.with_truth_plan}",
        f"  learned plans valid under the ground truth: {sem.valid}/{sem.with_learned_plan}",
        f"  solvable: ground truth {sem.with_truth_plan}, learned {sem.with_learned_plan}; same set: "
        f"{'yes' if sem.same_solvable else 'no'}",
    ]
    if sem.only_truth:
        lines.append(f"  solvable only with the ground truth: {', '.join(sem.only_truth)}")
    if sem.only_learned:
        lines.append(f"  solvable only with the learned library: {', '.join(sem.only_learned)}")
    if sem.unknown:
        lines.append(f"  undecided (budget or safety net): {', '.join(sem.unknown)}")
    for t in sem.tasks:
        if t.truth_plan_admitted is False:
            lines.append(f"  {t.task_id}: ground-truth plan not admitted: {t.rejected_reason}")
        if t.learned_valid is False:
            lines.append(f"  {t.task_id}: learned plan invalid: {t.learned_reason}")
    return lines


# --------------------------------------------------------------------------- Markdown tables


def _md_pr(p: float, r: float) -> str:
    return f"{p:.2f} / {r:.2f}"


def md_overview(rows: Sequence[tuple[str, Summary]]) -> str:
    """One row per (name, summary): counts and micro precision / recall per section."""
    out = ["| | definitions | aligned | exact after repair | exact as written | pre P / R | add P / R | del P / R |",
           "|---|---|---|---|---|---|---|---|"]
    for name, s in rows:
        m = s.micro
        out.append(f"| {name} | {s.n} | {s.n_aligned} | {s.n_exact} | {s.n_as_written} | "
                   f"{_md_pr(m.pre.precision, m.pre.recall)} | {_md_pr(m.add.precision, m.add.recall)} | "
                   f"{_md_pr(m.delete.precision, m.delete.recall)} |")
    return "\n".join(out)


def md_errors(audits: Sequence[OperatorAudit], family: str) -> str:
    """Errors by kind: definitions with it, occurrences, definitions where repair removed it, an example."""
    s = summarize(audits)
    out = ["| error (kind) | definitions | occurrences | repaired in | example |", "|---|---|---|---|---|"]
    for c in s.errors:
        ex = _example(audits, c.kind)
        out.append(f"| {label(c.kind, family)} (`{c.kind}`) | {c.operators} | {c.occurrences} | {c.repaired} | {ex} |")
    if not s.errors:
        out.append("| none | 0 | 0 | 0 | |")
    return "\n".join(out)


def _example(audits: Iterable[OperatorAudit], kind: str) -> str:
    """An occurrence of ``kind``, from the definition with the fewest other errors (the clearest)."""
    ranked = sorted(audits, key=lambda a: sum(not e.repaired for e in a.errors))
    for want_repaired in (False, True):
        for a in ranked:
            for e in a.errors:
                if e.kind == kind and e.repaired == want_repaired:
                    return f"`{a.name}`: {e.detail}".replace("|", "\\|")
    return ""


def md_errors_by_run(runs: Sequence[tuple[str, LibraryAudit]]) -> str:
    """Error kinds (rows) by run (columns): definitions with the error as written, ``+r`` more where
    repair removed it."""
    sums = [(name, summarize(a.candidates), a.family) for name, a in runs]
    kinds = sorted({c.kind for _, s, _ in sums for c in s.errors}, key=kind_order)
    head = "| error (kind) | " + " | ".join(f"{name} ({s.n})" for name, s, _ in sums) + " |"
    out = [head, "|---|" + "---|" * len(sums)]
    for k in kinds:
        cells = []
        for _, s, _ in sums:
            c = next((c for c in s.errors if c.kind == k), None)
            cells.append("0" if c is None else f"{c.operators}" + (f" +{c.repaired}r" if c.repaired else ""))
        labels = sorted({label(k, fam) for _, _, fam in sums})
        out.append(f"| {' / '.join(labels)} (`{k}`) | " + " | ".join(cells) + " |")
    out.append("| **no error at all (exact as written)** | " + " | ".join(str(s.n_as_written) for _, s, _ in sums) + " |")
    return "\n".join(out)


def md_by_truth(audits: Sequence[OperatorAudit], truth_order: Sequence[str]) -> str:
    """Per ground-truth operator: definitions aligned with it, exact ones, and the errors seen."""
    by: dict[str, list[OperatorAudit]] = {}
    for a in audits:
        by.setdefault(a.truth or "(no counterpart)", []).append(a)
    keys = [t for t in truth_order if t in by] + (["(no counterpart)"] if "(no counterpart)" in by else [])
    out = ["| ground-truth operator | definitions | exact | proposed as | errors (definitions) |", "|---|---|---|---|---|"]
    for t in keys:
        group = by[t]
        kinds: dict[str, int] = {}
        for a in group:
            for k in a.kinds(repaired=False):
                kinds[k] = kinds.get(k, 0) + 1
        ks = ", ".join(f"{k} {n}" for k, n in sorted(kinds.items(), key=lambda kv: kind_order(kv[0])))
        names = ", ".join(dict.fromkeys(a.base for a in group))
        out.append(f"| {t} | {len(group)} | {sum(a.exact for a in group)} | {names} | {ks or '—'} |")
    return "\n".join(out)


def md_verdicts(audit: LibraryAudit) -> str:
    """Candidates of a run by the loop's verdict, with the library."""
    out = ["| | n | exact | pre P / R | add P / R | del P / R | all P / R |", "|---|---|---|---|---|---|---|"]
    rows = [("library (learned)", audit.library_summary)] + [(f"candidates: {v}", s) for v, s in audit.by_verdict()]
    rows.append(("candidates: all", audit.candidate_summary))
    for name, s in rows:
        m = s.micro
        out.append(f"| {name} | {s.n} | {s.n_exact} | {_md_pr(m.pre.precision, m.pre.recall)} | "
                   f"{_md_pr(m.add.precision, m.add.recall)} | {_md_pr(m.delete.precision, m.delete.recall)} | "
                   f"{_md_pr(m.overall.precision, m.overall.recall)} |")
    return "\n".join(out)


def format_published(audit: LibraryAudit, *, lines: bool = True) -> str:
    """``ada audit --published RUN``: every definition's line, then the Markdown tables for the docs."""
    fam = audit.family
    out = [f"audit of every definition of the {audit.subject}", f"against {audit.against}"]
    out.extend(f"note: {n}" for n in audit.notes)
    if lines:
        out.append("")
        out.extend(operator_line(a, fam, width=24) + (f"  [{a.reason}]" if a.reason else "") for a in audit.candidates)
        for name, why in audit.unaudited:
            out.append(f"  {name:<24} -> (not read)  {why}")
    out += ["", "### Overview", "", md_overview([(audit.benchmark or "definitions", audit.candidate_summary)])]
    out += ["", "### Errors by kind", "", md_errors(audit.candidates, fam)]
    out += ["", "### By ground-truth operator", "", md_by_truth(audit.candidates, audit.truth_operators)]
    return "\n".join(out) + "\n"


__all__ = ["format_audit", "format_published", "md_by_truth", "md_errors", "md_errors_by_run", "md_overview", "md_verdicts",
           "operator_line", "semantic_lines", "summary_lines"]
