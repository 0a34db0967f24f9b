"""A semantic audit of learned operator libraries against ground truth (issue #15).

What did the LLM get right? Each learned operator — accepted and rejected candidates alike — is
aligned with the ground-truth operator it stands for (``align``), scored by syntactic precision and
recall of preconditions, add and delete effects (``metrics``), and its literal diff read as errors
of domain-independent kinds (``taxonomy``; environment names are labels, ``labels``). Optional
semantic checks plan on benchmark tasks (``predictive``). See docs/audit.md.

Quick use::

    from ada.audit import audit_run, format_audit
    print(format_audit(audit_run("runs/mining-published")))
"""

from ada.audit.align import OperatorMatch, ParameterAlignment, align_parameters, match_operator
from ada.audit.api import (
    AUDIT_FILE,
    AuditConfig,
    audit_library,
    audit_operator,
    audit_run,
    audit_run_iterations,
    audit_state,
    read_iteration_audits,
    write_iteration_audit,
    write_run_audits,
)
from ada.audit.labels import label, labels
from ada.audit.metrics import MacroScores, OperatorScores, Score
from ada.audit.normal import Item, NormalOperator, normalize
from ada.audit.predictive import SemanticAudit, TaskCheck, semantic_audit, semantic_audit_for
from ada.audit.published import audit_published
from ada.audit.render import format_audit, format_published
from ada.audit.report import KindCount, LibraryAudit, OperatorAudit, Summary, TruthComparison, summarize
from ada.audit.taxonomy import KINDS, OperatorError
from ada.audit.section import cell_figures, cell_text, report_section
from ada.audit.truth import GROUND_TRUTH, REFERENCE_DOMAIN, Truth, ground_truth, reference_domain, truth_for_environment

__all__ = [
    "AUDIT_FILE", "AuditConfig", "GROUND_TRUTH", "Item", "KINDS", "KindCount", "LibraryAudit", "MacroScores",
    "NormalOperator", "OperatorAudit", "OperatorError", "OperatorMatch", "OperatorScores", "ParameterAlignment",
    "REFERENCE_DOMAIN", "Score", "SemanticAudit", "Summary", "TaskCheck", "Truth", "TruthComparison",
    "align_parameters", "audit_library", "audit_operator", "audit_published", "audit_run", "audit_run_iterations",
    "audit_state", "cell_figures", "cell_text", "format_audit", "format_published", "ground_truth", "label", "labels",
    "match_operator", "normalize", "read_iteration_audits", "reference_domain", "report_section", "semantic_audit",
    "semantic_audit_for", "summarize", "truth_for_environment", "write_iteration_audit", "write_run_audits",
]
