"""Learning-curve figures of an experiment (matplotlib, the optional extra ``plots``).

Each function takes the report's groups — one per (system, benchmark, LLM source), holding the
per-seed results — and writes one PNG. Curves are means over seeds, shaded from the lowest to the
highest seed; a seed that stopped early (every task solved) keeps its last value.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from ada.experiments.paper import SYSTEM_TITLES, short_title
from ada.experiments.results import CellResult

PNG_METADATA = {"Software": None}
"""No version string in the files: the same results give the same bytes."""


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


REASON_COLORS = ("#d62728", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf",
                 "#1f77b4", "#aec7e8", "#ffbb78", "#c5b0d5")
"""Rejection reasons (no green: green is "accepted")."""


def _series(results: Sequence[CellResult], value, start=None) -> tuple[list[int], list[float], list[float], list[float]]:
    """x = iterations 1..n, mean, min, max of ``value(point, result)`` over seeds, carrying a
    stopped seed's last point forward; with ``start(result)``, a point x = 0 before the first iteration."""
    length = max(len(r.curve) for r in results)
    xs, mean, lo, hi = [], [], [], []
    rows = []
    if start is not None:
        rows.append((0, [start(r) for r in results if r.curve]))
    for i in range(length):
        rows.append((i + 1, [value(r.curve[min(i, len(r.curve) - 1)], r) for r in results if r.curve]))
    for x, vals in rows:
        xs.append(x)
        mean.append(sum(vals) / len(vals))
        lo.append(min(vals))
        hi.append(max(vals))
    return xs, mean, lo, hi


def _integer_x(ax, xs: Sequence[int]) -> None:
    ax.set_xticks(list(xs))
    ax.set_xlim(min(xs) - 0.3, max(xs) + 0.3)


SYSTEM_COLORS = {"ada": "#1f77b4", "lowlevel": "#ff7f0e", "subgoals": "#2ca02c", "codepolicy": "#d62728"}
KIND_LINES = {"published": "-", "simulated": "--", "cassette": ":", "live": "-.", "other": ":"}
BENCH_MARKERS = {"mining": "o", "crafting": "s", "compositional": "^", "alfred": "D", "blocksworld": "v",
                 "gripper": "P", "logistics": "X"}


def _style(g, *, marker_by_benchmark: bool = False) -> dict:
    """One colour per system, one line style per LLM source (solid: published, dashed: simulated)."""
    return dict(color=SYSTEM_COLORS.get(g.system, "#7f7f7f"), linestyle=KIND_LINES.get(g.kind, "-"),
                marker=BENCH_MARKERS.get(g.benchmark, "o") if marker_by_benchmark else "o", markersize=4)


def _legend_below(fig, axes) -> None:
    handles, labels = {}, []
    for ax in axes:
        for h, l in zip(*ax.get_legend_handles_labels()):
            if l not in handles:
                handles[l] = h
                labels.append(l)
    fig.legend([handles[l] for l in labels], labels, loc="lower center", ncol=min(3, len(labels)), fontsize=7,
               frameon=False)


def group_label(system: str, llm_short: str) -> str:
    return f"{SYSTEM_TITLES.get(system, system)} [{llm_short}]"


def plot_solved(groups, path: Path) -> Path | None:
    """% of tasks solved after each iteration, one panel per benchmark."""
    benches = list(dict.fromkeys(g.benchmark for g in groups if g.ok))  # the report's column order
    if not benches:
        return None
    plt = _plt()
    fig, axes = plt.subplots(1, len(benches), figsize=(4.2 * len(benches), 4.0), squeeze=False)
    for ax, bench in zip(axes[0], benches):
        bench_groups = [g for g in groups if g.benchmark == bench and g.ok]
        learned = [g for g in bench_groups if not g.derived]
        all_x = [0, 1]
        for g in learned:
            xs, m, lo, hi = _series(g.ok_results, lambda p, r: 100.0 * p.solved / r.n_tasks if r.n_tasks else 0.0,
                                    start=lambda r: 0.0)
            all_x += xs
            line, = ax.plot(xs, m, label=group_label(g.system, g.llm_short), **_style(g))
            if len(g.ok_results) > 1:
                ax.fill_between(xs, lo, hi, alpha=0.15, color=line.get_color())
        for g in bench_groups:
            if g.derived:  # an evaluation, no learning: a level, not a curve
                m = sum(r.percent for r in g.ok_results) / len(g.ok_results)
                ax.axhline(m, linestyle=":", color=SYSTEM_COLORS.get(g.system, "black"), linewidth=1.6,
                           label=f"{group_label(g.system, g.llm_short)} (an evaluation, no learning)")
        ax.set_title(short_title(bench))
        ax.set_xlabel("iteration (0 = before learning)")
        ax.set_ylabel("% of tasks solved")
        ax.set_ylim(-3, 103)
        _integer_x(ax, sorted(set(all_x)))
        ax.grid(alpha=0.3)
    _legend_below(fig, axes[0])
    fig.tight_layout(rect=(0, 0.16, 1, 1))
    return _save(fig, plt, path)


def plot_library(groups, path: Path) -> Path | None:
    """Operators (Ada) or skills (Code Policy) in the library after each iteration."""
    gs = [g for g in groups if g.ok and g.system in ("ada", "codepolicy") and not g.derived]
    if not gs:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    all_x = [0, 1]
    for g in gs:
        first = g.system == "ada"
        xs, m, lo, hi = _series(g.ok_results, lambda p, r: p.library_size,
                                start=lambda r: (r.curve[0].library_size - r.curve[0].accepted) if first else 0)
        all_x += xs
        line, = ax.plot(xs, m, label=f"{group_label(g.system, g.llm_short)} {short_title(g.benchmark)}",
                        **_style(g, marker_by_benchmark=True))
        if len(g.ok_results) > 1:
            ax.fill_between(xs, lo, hi, alpha=0.15, color=line.get_color())
    ax.set_xlabel("iteration (0 = before learning)")
    ax.set_ylabel("library size (operators / skills)")
    _integer_x(ax, sorted(set(all_x)))
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, plt, path)


def plot_operators(groups, path: Path) -> Path | None:
    """Per learning cell and iteration: candidates accepted and rejected, by reason (seed means)."""
    gs = [g for g in groups if g.ok and g.system in ("ada", "codepolicy") and not g.derived
          and any(p.accepted or p.rejected for r in g.ok_results for p in r.curve)]
    if not gs:
        return None
    plt = _plt()
    fig, axes = plt.subplots(1, len(gs), figsize=(3.6 * len(gs), 3.6), squeeze=False)
    reasons = sorted({k for g in gs for r in g.ok_results for p in r.curve for k, _ in p.rejected_by_reason})
    for ax, g in zip(axes[0], gs):
        length = max(len(r.curve) for r in g.ok_results)
        idx = list(range(length))
        xs = [i + 1 for i in idx]

        def mean_at(i, f):
            vals = [f(r.curve[i]) for r in g.ok_results if i < len(r.curve)]
            return sum(vals) / len(g.ok_results) if vals else 0.0

        acc = [mean_at(i, lambda p: p.accepted) for i in idx]
        ax.bar(xs, acc, color="#2a9d46", label="accepted")
        bottom = acc
        for j, reason in enumerate(reasons):
            vals = [mean_at(i, lambda p, reason=reason: dict(p.rejected_by_reason).get(reason, 0)) for i in idx]
            if any(vals):
                ax.bar(xs, vals, bottom=bottom, color=REASON_COLORS[j % len(REASON_COLORS)], label=f"rejected: {reason}")
                bottom = [b + v for b, v in zip(bottom, vals)]
        ax.set_title(f"{group_label(g.system, g.llm_short)}\n{short_title(g.benchmark)}", fontsize=8)
        ax.set_xlabel("iteration")
        ax.set_ylabel("candidates (mean over seeds)")
        _integer_x(ax, xs)
        ax.legend(fontsize=6)
    fig.tight_layout()
    return _save(fig, plt, path)


def plot_llm(groups, path: Path, model: str) -> Path | None:
    """LLM tokens per iteration and the cumulative cost at ``model``'s list price."""
    gs = [g for g in groups if g.ok and not g.derived and any(p.prompt_tokens or p.completion_tokens
                                                             for r in g.ok_results for p in r.curve)]
    if not gs:
        return None
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 3.8))
    all_x: list[int] = [1]
    for g in gs:
        label = f"{group_label(g.system, g.llm_short)} {short_title(g.benchmark)}"
        length = max(len(r.curve) for r in g.ok_results)
        xs = list(range(1, length + 1))
        tok, cost, total = [], [0.0], 0.0
        for i in range(length):
            vals = [r.curve[i].prompt_tokens + r.curve[i].completion_tokens if i < len(r.curve) else 0 for r in g.ok_results]
            tok.append(sum(vals) / len(vals))
            dol = [r.curve[i].dollars(model) if i < len(r.curve) else 0.0 for r in g.ok_results]
            total += sum(dol) / len(dol)
            cost.append(total)
        all_x = sorted(set(all_x) | set(xs))
        a1.plot(xs, tok, label=label, **_style(g, marker_by_benchmark=True))
        a2.plot([0] + xs, cost, label=label, **_style(g, marker_by_benchmark=True))
    a1.set_xlabel("iteration")
    a1.set_ylabel("tokens per iteration (prompt + completion)")
    a1.set_yscale("log")
    a2.set_xlabel("iteration (0 = before learning)")
    a2.set_ylabel(f"cumulative $ at {model} list price")
    _integer_x(a1, [x for x in all_x if x >= 1])
    _integer_x(a2, [0] + all_x)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    a2.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
    fig.tight_layout()
    return _save(fig, plt, path)


def _save(fig, plt, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png", metadata=PNG_METADATA)
    plt.close(fig)
    return path


__all__ = ["available", "plot_library", "plot_llm", "plot_operators", "plot_solved"]
