"""The audit's figure: per iteration, the library's precision and recall, and its errors by kind.

matplotlib is the optional extra ``plots`` (as for ``ada.experiments.plots``): :func:`available`
says whether it is installed; without it nothing is drawn and callers print the tables only. PNGs
carry no version string, so the same audits give the same bytes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from ada.audit.labels import label
from ada.audit.report import LibraryAudit
from ada.audit.taxonomy import KINDS

PNG_METADATA = {"Software": None}
SERIES_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b")
KIND_COLORS = ("#d62728", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf",
               "#1f77b4", "#aec7e8", "#ffbb78", "#c5b0d5", "#98df8a", "#c49c94", "#f7b6d2")


def available() -> bool:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"figure.dpi": 100, "font.size": 9, "path.simplify": False})
    return plt


def plot_audit(series: Sequence[tuple[str, Sequence[LibraryAudit]]], path: str | Path) -> Path | None:
    """Left: micro precision (solid) and recall (dashed) of the learned library's preconditions and
    effects after each iteration, one colour per series (a run); right: learned operators with each
    error kind after each iteration (stacked; one bar group per series). ``series``: (name, the
    run's per-iteration audits, e.g. ``read_iteration_audits(run_dir)``). None if nothing to draw."""
    series = [(n, list(a)) for n, a in series if a]
    if not series:
        return None
    plt = _plt()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12.5, 4.2))
    all_x: set[int] = set()
    for j, (name, audits) in enumerate(series):
        color = SERIES_COLORS[j % len(SERIES_COLORS)]
        xs = [a.iteration for a in audits]
        all_x |= set(xs)
        sums = [a.library_summary.micro for a in audits]
        ax1.plot(xs, [m.pre.precision for m in sums], "-o", color=color, markersize=4, label=f"{name}: pre P")
        ax1.plot(xs, [m.pre.recall for m in sums], "--o", color=color, markersize=4, label=f"{name}: pre R")
        ax1.plot(xs, [m.effects.precision for m in sums], "-s", color=color, markersize=3, alpha=0.6,
                 label=f"{name}: eff P")
        ax1.plot(xs, [m.effects.recall for m in sums], "--s", color=color, markersize=3, alpha=0.6,
                 label=f"{name}: eff R")
    ax1.set_xlabel("iteration")
    ax1.set_ylabel("precision / recall (micro, learned operators)")
    ax1.set_ylim(-0.03, 1.03)
    if all_x:
        ax1.set_xticks(sorted(all_x))
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=6, loc="lower left", ncol=2)

    kinds = [k for k in KINDS if any(a.library_summary.count(k) for _, audits in series for a in audits)]
    fam = series[0][1][0].family
    width = 0.8 / len(series)
    top = 0
    for j, (name, audits) in enumerate(series):
        xs = [a.iteration - 0.4 + width * (j + 0.5) for a in audits]
        bottom = [0] * len(audits)
        for i, kind in enumerate(kinds):
            vals = [a.library_summary.count(kind) for a in audits]
            ax2.bar(xs, vals, width=width * 0.9, bottom=bottom, color=KIND_COLORS[i % len(KIND_COLORS)],
                    label=label(kind, fam) if j == 0 else None, edgecolor="white", linewidth=0.5)
            bottom = [b + v for b, v in zip(bottom, vals)]
        top = max(top, max(bottom, default=0))
        for x, a, b in zip(xs, audits, bottom):
            ax2.text(x, b + 0.05, name[:12], ha="center", va="bottom", fontsize=6, rotation=90)
    ax2.set_ylim(0, top * 1.3 + 1)
    ax2.set_xlabel("iteration")
    ax2.set_ylabel("learned operators with the error")
    if all_x:
        ax2.set_xticks(sorted(all_x))
    ax2.grid(alpha=0.3, axis="y")
    if kinds:
        ax2.legend(fontsize=6, loc="upper left")
    else:
        ax2.text(0.5, 0.5, "no errors", transform=ax2.transAxes, ha="center")
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, format="png", metadata=PNG_METADATA)
    plt.close(fig)
    return out


__all__ = ["available", "plot_audit"]
