"""``write_report(EXP_DIR, out)``: the Table 1 report of an experiment, as Markdown and HTML, with
learning-curve PNGs in a folder next to it (``docs/table1.md`` -> ``docs/table1/*.png``).

Contents: Table 1 (best-of accuracy, mean ± standard deviation over the replications, each entry
labelled with its LLM source, the paper's number next to ours), per-cell details (solved per seed,
per-iteration curves, library sizes, operators accepted/rejected by reason, LLM calls, tokens and
cost, wall time), failure reasons, the learned libraries (inlined, or linked when they are derived
from the third-party published data, which is never copied into the repository), the
experiment's config, and the runs' wall times.
"""

from __future__ import annotations

import os
import statistics
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

from ada.experiments.cells import llm_kind
from ada.experiments.config import BENCHMARKS, SYSTEMS
from ada.experiments.paper import (
    PAPER_BENCHMARKS,
    SHORT_TITLES,
    SYSTEM_TITLES,
    has_paper_numbers,
    paper_number,
    short_title,
)
from ada.experiments.render import Bullets, Details, Document, Heading, Image, Para, Table, to_html, to_markdown
from ada.experiments.results import REFERENCE_MODEL, CellResult
from ada.experiments.store import ExperimentDir
from ada.io.files import read_text
from ada.io.paths import PROJECT_ROOT

SOURCES = {
    # kind: (marker, short label, what it is)
    "published": ("P", "published GPT-3.5",
                  "real LLM outputs: the Ada authors' published gpt-3.5-turbo-16k completions (temperature 1.0), "
                  "replayed offline through this project's code by (iteration, task or operator name, sample)"),
    "simulated": ("S", "simulated test double",
                  "the simulated model: a seeded TEST DOUBLE that answers from the environment's ground truth with "
                  "injected errors — NOT an LLM; its numbers show that the pipeline runs, not how an LLM would do"),
    "cassette": ("C", "project cassette (test double)",
                 "the project's recorded cassette of the simulated model's answers (a TEST DOUBLE, not an LLM)"),
    "live": ("L", "live LLM", "a live OpenAI-compatible endpoint"),
    "other": ("O", "other backend", "another make_llm backend (see the cell's label)"),
}

STATION_BENCHMARKS = ("mining", "crafting", "compositional")
"""Where "station type checked" means something (Mini Minecraft's crafting stations)."""

PDDL_BUILTIN = ("blocksworld", "gripper", "logistics")
PDDL_FOOTNOTE = ("Blocksworld, Gripper, Logistics: the built-in PDDL worlds (`ada.envs.pddl`): "
                 "seeded generated training problems (20 per world, the first N with a limit; the replication's seed draws them), the domain file's "
                 "actions as the primitive actions and the ground truth; Ada is given the operators that move "
                 "things about and learns the rest (docs/user-guide.md, \"Bring your own domain\").")

TEST_DOUBLES = ("simulated", "cassette")
"""LLM sources that are test doubles: their numbers are never an LLM's."""

INLINE_LINES = 400


def _no_common_source(groups, cols) -> list[str]:
    """Per column: the systems none of whose entries shares an LLM source with one of Ada's, e.g.
    'Mining: Subgoal Prediction (S), Code Policy Prediction (S) against Ada (P)'."""
    out = []
    order = list(SYSTEM_TITLES)
    for b in cols:
        kinds: dict[str, set[str]] = {}
        for g in groups:
            if g.benchmark == b and g.ok:
                kinds.setdefault(g.system, set()).add(g.kind)
        ada = kinds.pop("ada", None)
        if not ada:
            continue
        apart = [s for s in sorted(kinds, key=lambda s: order.index(s) if s in order else len(order))
                 if not kinds[s] & ada]

        def marks(ks: set[str]) -> str:
            return ", ".join(SOURCES[k][0] for k in sorted(ks, key=list(SOURCES).index))

        if apart:
            out.append(f"{short_title(b)}: " + ", ".join(f"{SYSTEM_TITLES.get(s, s)} ({marks(kinds[s])})" for s in apart)
                       + f" against Ada ({marks(ada)})")
    return out


@dataclass(frozen=True)
class Group:
    """All replications of one (system, benchmark, LLM source)."""

    system: str
    benchmark: str
    llm: str
    results: tuple[CellResult, ...]
    expected: int
    """Cells of this group in the experiment (with or without a result)."""
    variant: str = "standard"
    """``ada.experiments.cells.VARIANTS``: standard, learn (Ada proposes the goals on this benchmark),
    true-goals (a learned library evaluated with the true goals)."""

    @property
    def kind(self) -> str:
        return llm_kind(self.llm)

    @property
    def derived(self) -> bool:
        return any(r.llm_kind in ("union", "true-goals") for r in self.results)

    @property
    def true_goals(self) -> bool:
        return self.variant == "true-goals"

    @property
    def ok_results(self) -> tuple[CellResult, ...]:
        return tuple(r for r in self.results if r.ok)

    @property
    def ok(self) -> bool:
        return bool(self.ok_results)

    @property
    def marker(self) -> str:
        m = SOURCES[self.kind][0]
        if self.true_goals:
            return f"T·{m}"
        if self.variant == "learn":
            return f"G·{m}"
        return f"U·{m}" if self.derived else m

    @property
    def llm_short(self) -> str:
        s = SOURCES[self.kind][1]
        if self.true_goals:
            return f"{s} library, true goals"
        if self.variant == "learn":
            return f"{s}, Ada proposes the goals"
        return f"union of {s} libraries" if self.derived else s

    @property
    def percents(self) -> list[float]:
        return [r.percent for r in self.ok_results]

    @property
    def mean(self) -> float:
        return statistics.fmean(self.percents)

    @property
    def sd(self) -> float | None:
        p = self.percents
        return statistics.stdev(p) if len(p) > 1 else None

    @property
    def not_run_reason(self) -> str | None:
        rs = [r for r in self.results if r.status == "not-run"]
        return rs[0].reason if rs and not self.ok else None

    @property
    def errors(self) -> tuple[CellResult, ...]:
        return tuple(r for r in self.results if r.status == "error")

    @property
    def paper(self) -> int | None:
        return paper_number(self.system, self.benchmark)

    @property
    def test_double(self) -> bool:
        """The entry comes from a test double (the simulated model or its cassette), never an LLM."""
        return self.kind in TEST_DOUBLES or (self.derived and any(r.simulated for r in self.ok_results))


def aggregate(outcomes: Iterable[tuple[dict, CellResult | None]], benchmarks: Sequence[str] = ()) -> list[Group]:
    """Groups in Table 1 order (system, benchmark, LLM source), replications sorted by seed; the
    benchmarks in ``columns(benchmarks)`` order (the paper's first, then the others as listed)."""
    from ada.experiments.cells import VARIANTS

    buckets: dict[tuple[str, str, str, str], list] = {}
    counts: dict[tuple[str, str, str, str], int] = {}
    for cell, result in outcomes:
        k = (cell["system"], cell["benchmark"], cell["llm"], cell.get("variant", "standard"))
        counts[k] = counts.get(k, 0) + 1
        buckets.setdefault(k, [])
        if result is not None:
            buckets[k].append(result)

    cols = columns([*benchmarks, *(k[1] for k in buckets)])

    def order(k):
        s, b, llm, v = k
        return (SYSTEMS.index(s) if s in SYSTEMS else 99, cols.index(b), VARIANTS.index(v) if v in VARIANTS else 9, llm)

    return [Group(s, b, llm, tuple(sorted(buckets[k], key=lambda r: r.seed)), counts[k], v)
            for k in sorted(buckets, key=order) for s, b, llm, v in [k]]


def columns(benchmarks: Iterable[str]) -> list[str]:
    """Table 1's columns for an experiment over ``benchmarks``: the paper's four (in its order) if
    any of them is in it — so a partial Table 1 still shows the paper's numbers next to the empty
    entries — then every other benchmark (a PDDL world, a user's domain) in the order given. An
    experiment over other benchmarks only has just those columns."""
    seen = list(dict.fromkeys(benchmarks))
    others = [b for b in seen if b not in PAPER_BENCHMARKS]
    paper = list(BENCHMARKS) if any(b in PAPER_BENCHMARKS for b in seen) or not others else []
    return paper + others


# ----------------------------------------------------------------------------- formatting


def fmt_entry(g: Group) -> str:
    if g.ok:
        sd = "" if g.sd is None else f" ± {g.sd:.1f}"
        err = f", {len(g.errors)} failed" if g.errors else ""
        missing = g.expected - len(g.results)
        miss = f", {missing} missing" if missing > 0 else ""
        nonrep = sum(len(r.non_reproducible) for r in g.ok_results)
        nr = f", {nonrep} NON-REPRODUCIBLE²" if nonrep else ""
        audits = [r.audit for r in g.ok_results if r.audit]
        pr = (f" · P {_mean([a['precision'] for a in audits]):.2f} R {_mean([a['recall'] for a in audits]):.2f}"
              if audits else "")
        return f"{g.mean:.1f}{sd} (n={len(g.ok_results)}, {g.marker}{err}{miss}{nr}){pr}"
    if g.not_run_reason:
        return "not run¹"
    if g.errors:
        return f"error ({len(g.errors)} of {g.expected})"
    return "not computed yet"


def _audit_section(doc: Document, groups, store: ExperimentDir, fig_dir: Path, out: Path, plots: bool) -> None:
    """What the LLM got right: each Ada learning cell's library, iteration by iteration, against the
    ground truth (the ``audit.json`` files of its run directory; ``ada.audit``)."""
    from ada.audit import read_iteration_audits
    from ada.audit.section import iteration_rows

    series = []
    doubles = []
    for g in groups:
        if g.system != "ada" or g.derived:
            continue
        doubles.append(g.test_double)
        for r in g.ok_results:
            if not r.library_file:
                continue
            run_dir = store.path / Path(r.library_file).parent
            audits = read_iteration_audits(run_dir) if run_dir.exists() else ()
            if audits:
                series.append((f"{short_title(g.benchmark)} [{g.llm_short}] s{r.seed}", audits))
    if not series:
        return
    who = "the simulated model (a TEST DOUBLE, not an LLM)" if doubles and all(doubles) else "the LLM"
    doc.add(Heading(2, f"Operator audit: what did {who} get right?"))
    doc.add(Para("Each Ada run's learned operators (the ones it started with left out) against the ground truth, "
                 "after each iteration (`ada audit RUN --iterations`; docs/audit.md): exact = equal to the "
                 "ground-truth operator up to renaming; P / R = micro-averaged syntactic precision / recall of "
                 "preconditions, add and delete effects. Table 1's cells show the last iteration's overall P / R."))
    rows = []
    for name, audits in series:
        for line in iteration_rows(name, audits):
            rows.append(tuple(c.strip() for c in line.strip().strip("|").split("|")))
    doc.add(Table(("run", "iteration", "learned", "exact", "pre P / R", "add P / R", "del P / R", "all P / R",
                   "errors (operators)"), tuple(rows)))
    if plots:
        from ada.audit.plots import plot_audit
        from ada.experiments import plots as P

        if P.available():
            path = plot_audit(series, fig_dir / "audit.png")
            if path is not None:
                rel = Path(os.path.relpath(path.resolve(), out.parent.resolve())).as_posix()
                doc.add(Image(rel, "precision / recall per iteration, and learned operators by error kind"))


def _paper_text(g: Group) -> str:
    return "—" if g.paper is None else str(g.paper)


def _budget_text(r: CellResult) -> str:
    c = r.cell
    if "max_evaluations" not in c:
        return "—"
    return (f"{c['max_evaluations']:,} evaluations, {c['max_grounding']:,} grounding steps; "
            f"safety net {c['safety_seconds']:g} s")


def _num(x: float) -> str:
    """At most one decimal, no trailing zeros: 14.3333 -> 14.3, 21.0 -> 21."""
    return f"{x:.1f}".rstrip("0").rstrip(".")


def _counts(d: dict | Sequence) -> str:
    items = d.items() if isinstance(d, dict) else d
    return ", ".join(f"{k} {n}" for k, n in items) or "—"


def _mean(vals: Sequence[float]) -> float:
    return statistics.fmean(vals) if vals else 0.0


def _wall(store: ExperimentDir) -> dict[str, float]:
    """Per cell key: wall seconds of its last successful execution."""
    out = {}
    for e in store.executions():
        if e.get("status") != "error":
            out[e["key"]] = e.get("seconds", 0.0)
    return out


def _status_counts(g: Group) -> dict[str, int]:
    c: dict[str, int] = {}
    for r in g.results:
        c[r.status] = c.get(r.status, 0) + 1
    if g.expected > len(g.results):
        c["missing"] = g.expected - len(g.results)
    return c


def _curve_text(g: Group) -> str:
    length = max(len(r.curve) for r in g.ok_results)
    vals = []
    for i in range(length):
        v = [r.curve[min(i, len(r.curve) - 1)].solved for r in g.ok_results]
        vals.append(_num(_mean(v)))
    return " → ".join(vals)


# ----------------------------------------------------------------------------- the report


def _shown(path: Path) -> str:
    """A path as the user would type it: relative to the project root when inside it."""
    p = Path(path).resolve()
    try:
        return p.relative_to(PROJECT_ROOT).as_posix()
    except ValueError:
        return p.as_posix()


def _run_command(store: ExperimentDir, cfg: dict) -> str | None:
    """``ada experiment run experiments/NAME.toml [--out DIR]`` if the project's experiment file of
    that name is the one this experiment ran (the same text as its stored ``experiment.toml``)."""
    from ada.experiments.runner import DEFAULT_ROOT

    stored = store.path / "experiment.toml"
    mine = PROJECT_ROOT / "experiments" / f"{cfg.get('name', '')}.toml"
    if not (stored.is_file() and mine.is_file()) or read_text(stored, "experiment file") != read_text(mine, "experiment file"):
        return None
    out = "" if store.path.resolve() == (Path(DEFAULT_ROOT) / cfg["name"]).resolve() else f" --out {_shown(store.path)}"
    return f"ada experiment run {_shown(mine)}{out}"


def _published_logs(groups: Sequence[Group]) -> str | None:
    """The published runs' own per-iteration counts next to the replayed ones."""
    from ada.runs.replay import PUBLISHED_COUNTS

    parts = []
    for g in groups:
        if g.system == "ada" and g.kind == "published" and not g.derived and g.ok and g.benchmark in PUBLISHED_COUNTS:
            ours = _curve_text(g)
            theirs = " → ".join(str(n) for n in PUBLISHED_COUNTS[g.benchmark])
            parts.append(f"{SHORT_TITLES[g.benchmark]}: the published run's log {theirs}, replayed here {ours}")
    if not parts:
        return None
    return ("Tasks solved after each iteration, " + "; ".join(parts) + ". The replay answers a request that the "
            "published files lack at the asked iteration from the nearest iteration that has it (the published "
            "runs were resumed from checkpoints; e.g. the Mining run's iteration-0 files hold goal and plan "
            "proposals for 2 tasks only), so the replay can solve tasks an iteration earlier than the log.")


def build_report(exp_dir: str | os.PathLike, out: str | os.PathLike, *, plots: bool = True,
                 inline_libraries: str = "auto") -> tuple[Document, list[Path]]:
    """The report's document for the experiment in ``exp_dir`` (to be written at ``out``), and the
    PNG files it wrote. ``inline_libraries``: ``auto`` (inline unless derived from the published
    data), ``all`` or ``none``."""
    if inline_libraries not in ("auto", "all", "none"):
        raise ValueError(f"inline_libraries must be auto, all or none, got {inline_libraries!r}")
    store = ExperimentDir(exp_dir)
    manifest = store.manifest()
    cfg = manifest["config"]
    groups = aggregate(store.outcomes(), cfg.get("benchmarks") or ())
    cols = columns([*(cfg.get("benchmarks") or ()), *(g.benchmark for g in groups)])
    paper_cols = [b for b in cols if has_paper_numbers(b)]
    other_cols = [b for b in cols if not has_paper_numbers(b)]
    out = Path(out)
    fig_dir = out.with_suffix("")
    shown = _shown(store.path)
    walls = _wall(store)
    doc = Document(f"Table 1 — experiment `{cfg['name']}`" if paper_cols else
                   f"Table 1-style results — experiment `{cfg['name']}`")
    if cfg.get("description"):
        doc.add(Para(cfg["description"]))
    run_cmd = _run_command(store, cfg)
    made = f"`{run_cmd}` (the experiment; cached cells are reused) then " if run_cmd else ""
    doc.add(Para(f"Generated by {made}`ada report {shown} --out {_shown(out)}` from the experiment directory `{shown}` "
                 f"(code version `{manifest['code_version']}`). Accuracy is **best-of**: a task counts as solved if "
                 f"any of the system's candidates (goals, subgoal sequences, programs) reaches the task's hidden goal "
                 f"in the simulator; % of the benchmark's tasks, mean ± standard deviation over the replications "
                 f"(seeds; n = replications with a result)."))

    # ---- Table 1
    doc.add(Heading(2, "Table 1"))
    doubles = [g for g in groups if g.ok and g.test_double]
    if doubles and len(doubles) == sum(g.ok for g in groups):
        doc.add(Para("**Every entry of this table comes from a TEST DOUBLE (the simulated model), not an LLM.** It "
                     "answers from the environment's ground truth with seeded, injected errors: the numbers show "
                     "that the pipeline runs end to end on these benchmarks, never how an LLM (or the method with "
                     "one) would do."))
    elif doubles:
        doc.add(Para("Entries marked **S** or **C** come from a TEST DOUBLE (the simulated model), not an LLM."))
    header = ["System"]
    align = ["l"]
    for b in cols:
        if has_paper_numbers(b):
            header += [f"{short_title(b)}: ours", "paper"]
            align += ["r", "r"]
        else:  # no paper number exists: no paper column (never a made-up one)
            header += [f"{short_title(b)}: ours"]
            align += ["r"]
    rows = []
    systems = [s for s in SYSTEMS if any(g.system == s for g in groups)] or list(SYSTEMS)
    for s in SYSTEMS:
        row = [SYSTEM_TITLES[s]]
        for b in cols:
            gs = [g for g in groups if g.system == s and g.benchmark == b]
            row.append("\n".join(fmt_entry(g) for g in gs) if gs else "—")
            if has_paper_numbers(b):
                n = paper_number(s, b)
                row.append("—" if n is None else str(n))
        rows.append(tuple(row))
    doc.add(Table(tuple(header), tuple(rows), tuple(align)))
    used = sorted({g.kind for g in groups}, key=list(SOURCES).index)
    legend = [f"**{SOURCES[k][0]}** = {SOURCES[k][1]}: {SOURCES[k][2]}." for k in used]
    if any(g.kind == "simulated" and g.system in ("subgoals", "codepolicy") for g in groups):
        legend.append("**S** for Subgoal Prediction and Code Policy Prediction: the test double answers with subgoal "
                      "sequences / programs built from the task's full ground-truth plan (with seeded errors) — a "
                      "stronger test double than the one Ada's cells use, which answers Ada's goal, decomposition "
                      "and operator requests from the ground truth with injected errors (`ada.baselines.simulated`). Their S entries show that the "
                      "baselines run, not how they compare with Ada.")
    unmatched = _no_common_source(groups, cols)
    if unmatched:
        legend.append("No same-source comparison with Ada: " + "; ".join(unmatched) + ". An entry from published "
                      "outputs beside one from the test double is not a comparison of the systems.")
    if any(g.derived and not g.true_goals for g in groups):
        legend.append("**U·X** = no LLM calls: Ada's Compositional entry evaluates the union of the libraries (and "
                      "learned low-level policies) that Ada learned on Mining and Crafting from source X, with the "
                      "tasks' true goals and no further learning, as in the paper.")
    if any(g.variant == "learn" for g in groups):
        legend.append("**G·X** = Ada learns on this benchmark itself and proposes the goals with source X, as the "
                      "baselines must: the like-for-like entry beside U·X.")
    if any(g.true_goals for g in groups):
        legend.append("**T·X** = no LLM calls: the library (and low-level policy) Ada learned on this benchmark from "
                      "source X, evaluated with the tasks' true goals (`ada evaluate BENCH --run RUN`): what the "
                      "learned operators can do, apart from goal proposals.")
    if any(r.audit for g in groups for r in g.ok_results):
        legend.append("P / R = the learned operators' micro-averaged syntactic precision / recall against the "
                      "benchmark's ground-truth operators (preconditions, add and delete effects; the given operators "
                      "left out; mean over the replications; docs/audit.md).")
    if paper_cols:
        legend.append("— = not in this experiment; paper = the paper's Table 1 (Wong et al., ICLR 2024).")
    else:
        legend.append("— = not in this experiment.")
    if other_cols:
        legend.append(f"{', '.join(short_title(b) for b in other_cols)}: not in the paper — there is no paper "
                      f"number to compare with, so the table has no paper column for "
                      f"{'it' if len(other_cols) == 1 else 'them'}.")
    nr = sorted({g.not_run_reason for g in groups if g.not_run_reason})
    if nr:
        legend.append("¹ " + "; ".join(nr) + ". Not faked: these cells are left empty.")
    if any(r.non_reproducible for g in groups for r in g.ok_results):
        legend.append("² tasks whose planner call (or sandboxed program) hit a wall-clock safety net: their outcome "
                      "depends on the machine, so they are counted neither solved nor unsolved here; rerun them on an "
                      "idle machine (see the Cells table).")
    if not any(g.benchmark == "alfred" for g in groups):
        if paper_cols:
            legend.append("ALFRED: not in this experiment.")
    else:
        legend.extend(alfred_footnotes(groups))
    if any(b in other_cols for b in PDDL_BUILTIN):
        legend.append(PDDL_FOOTNOTE)
    doc.add(Bullets(tuple(legend)))
    unused = [s for s in SYSTEMS if s not in systems]
    if unused:
        doc.add(Para("Systems not in this experiment: " + ", ".join(SYSTEM_TITLES[s] for s in unused) + "."))

    # ---- details
    doc.add(Heading(2, "Cells"))
    drows = []
    for g in groups:
        rs = g.ok_results
        if not rs:
            drows.append((SYSTEM_TITLES[g.system], short_title(g.benchmark), "—" if g.not_run_reason else g.llm_short,
                          "—", fmt_entry(g), "", "",
                          "", "", "", "", "", "", _paper_text(g)))
            continue
        seeds = ", ".join(str(r.seed) for r in rs)
        solved = ", ".join(f"{r.solved}/{r.n_tasks}" for r in rs)
        acc = _mean([r.accepted for r in rs])
        rej: dict[str, float] = {}
        for r in rs:
            for k, n in r.rejected_by_reason().items():
                rej[k] = rej.get(k, 0) + n / len(rs)
        tokens = _mean([r.prompt_tokens + r.completion_tokens for r in rs])
        est = "~" if any(r.tokens_estimated for r in rs) else ""
        dollars = _mean([r.dollars() for r in rs])
        wall = sum(walls.get(r.key, 0.0) for r in rs)
        lib = _mean([len(r.library) if r.library else (r.curve[-1].library_size if r.curve else 0) for r in rs])
        evals = _mean([r.work.get("evaluations", 0) for r in rs])
        nodes = _mean([r.work.get("lowlevel_nodes", 0) for r in rs])
        nonrep = sorted({t for r in rs for t in r.non_reproducible})
        drows.append((
            SYSTEM_TITLES[g.system], f"{short_title(g.benchmark)} ({rs[0].dataset})", g.llm_short, seeds, solved,
            fmt_entry(g), _curve_text(g), _num(lib), _num(acc) if not g.derived else "—",
            _counts({k: _num(v) for k, v in rej.items()}) if not g.derived else "—",
            _num(_mean([r.llm_calls for r in rs])), f"{est}{tokens:,.0f}", f"{est}${dollars:.2f}",
            f"{evals:,.0f} / {nodes:,.0f}", _budget_text(rs[0]), ", ".join(nonrep) or "0",
            f"{wall:.0f}", _paper_text(g)))
    doc.add(Table(
        ("system", "benchmark (task set)", "LLM source", "seeds", "solved per seed", "% (mean ± sd)",
         "solved after each iteration (mean)", "library size", "operators / skills accepted",
         "rejected, by reason (mean)", "LLM calls", "tokens (mean)", f"$ at {REFERENCE_MODEL}",
         "work: planner evaluations / low-level nodes (mean)", "work budget per planner call",
         "non-reproducible tasks", "wall s (sum)", "paper %"),
        tuple(drows), ("l", "l", "l", "l", "r", "r", "l", "r", "r", "l", "r", "r", "r", "r", "l", "l", "r", "r")))
    doc.add(Bullets((
        "Per-iteration values carry a replication that stopped early (every task solved) at its last value.",
        "Tokens marked ~ are estimates (len/4 per text, +4 per message): the in-process simulated model reports "
        "no counts. The published replay's are counted by gpt-3.5-turbo's tokenizer (cl100k_base, ada.llm.tokens): "
        "the prompt this code sends and the published completion; the other sources report their own. "
        f"$ = those tokens at the {REFERENCE_MODEL} 2023 list price "
        "($0.003 / $0.004 per 1k prompt / completion tokens) — what the calls would cost, not what this run paid "
        "(a replay or a test double costs nothing).",
        "Library size: Ada — operators in the library (the initial ones included); Code Policy Prediction — "
        "verified skills; the other baselines keep none.",
        "wall s: the cells' own run times (sum over replications) on the machine that ran them — the only "
        "machine-dependent column: every result is decided by counted work (the budgets in the table: planner "
        "state evaluations and grounding steps per call; low-level nodes per step), never by the clock. A "
        "wall-clock safety net guards each planner call; a cell that hit one lists the tasks under "
        "\"non-reproducible tasks\" (docs/planner.md, \"Budgets\").",
    )))
    logs = _published_logs(groups)
    if logs:
        doc.add(Para(logs))

    # ---- labels
    doc.add(Heading(3, "LLM sources, as each cell's backend describes itself"))
    label_rows = []
    for g in groups:
        if not g.results:
            continue
        r = g.results[0]
        status = ", ".join(f"{s} {n}" for s, n in sorted(_status_counts(g).items()))
        label = "— (not run)" if not g.ok and g.not_run_reason else r.llm_label
        label_rows.append((f"{SYSTEM_TITLES[g.system]} — {short_title(g.benchmark)}", status,
                           label + (f" (seed {r.seed}; the other seeds alike)" if len(g.results) > 1 else ""),
                           "yes" if r.simulated else "no",
                           "—" if r.check_station is None or r.benchmark not in STATION_BENCHMARKS
                           else ("yes" if r.check_station else "no"),
                           "; ".join(r.notes) or ""))
    doc.add(Table(("cells", "status", "LLM source (the backend's own label)", "test double?", "station type checked",
                   "notes"), tuple(label_rows)))

    # ---- plots
    images: list[Path] = []
    if plots:
        from ada.experiments import plots as P

        if P.available():
            for name, fn, caption in (
                ("solved", lambda p: P.plot_solved(groups, p), "tasks solved after each iteration"),
                ("library", lambda p: P.plot_library(groups, p), "library size"),
                ("operators", lambda p: P.plot_operators(groups, p), "operators accepted and rejected, by reason"),
                ("llm", lambda p: P.plot_llm(groups, p, REFERENCE_MODEL), "LLM tokens and cost"),
            ):
                path = fn(fig_dir / f"{name}.png")
                if path is not None:
                    images.append(path)
                    rel = Path(os.path.relpath(path.resolve(), out.parent.resolve())).as_posix()
                    doc.add(Heading(3, f"Learning curves: {caption}"), Image(rel, caption))
            if images:
                doc.blocks.insert(len(doc.blocks) - 2 * len(images), Heading(2, "Learning curves"))
        else:
            doc.add(Para("(matplotlib is not installed — `pip install 'ada-operators[plots]'` — so no plots.)"))

    # ---- operator audit
    _audit_section(doc, groups, store, fig_dir, out, plots)

    # ---- failures
    doc.add(Heading(2, "Why tasks stayed unsolved"))
    frows = []
    for g in groups:
        if not g.ok:
            continue
        fails: dict[str, int] = {}
        for r in g.ok_results:
            for k, n in r.failures_by_reason:
                fails[k] = fails.get(k, 0) + n
        frows.append((SYSTEM_TITLES[g.system], short_title(g.benchmark), g.llm_short,
                      _counts(fails) if fails else "none unsolved"))
    doc.add(Para("Summed over replications: the failure of each unsolved task's last attempt."))
    doc.add(Table(("system", "benchmark", "LLM source", "unsolved tasks, by failure"), tuple(frows)))

    # ---- libraries
    doc.add(Heading(2, "Learned libraries"))
    for g in groups:
        for r in g.ok_results[:1]:
            if not r.library_file:
                continue
            path = store.path / r.library_file
            link = Path(os.path.relpath(path.resolve(), out.parent.resolve())).as_posix()
            title = f"{SYSTEM_TITLES[g.system]} — {short_title(g.benchmark)} [{g.llm_short}], seed {r.seed}"
            what = "operators" if g.system == "ada" else "skills"
            names = ", ".join(f"`{n}`" for n in r.library) if r.library else ""
            inline = inline_libraries == "all" or (inline_libraries == "auto" and g.kind != "published")
            if inline and path.exists():
                doc.add(Para(f"**{title}**: {len(r.library)} {what}: {names}. File: [{r.library_file}]({link})."))
                lines = read_text(path, "library file").splitlines()
                text = "\n".join(lines[:INLINE_LINES])
                if len(lines) > INLINE_LINES:
                    text += f"\n... ({len(lines) - INLINE_LINES} more lines in {r.library_file})"
                doc.add(Details(f"{title}: {what}", text, "pddl" if g.system == "ada" else "python"))
            else:
                why = (" Not inlined: it is derived from the third-party published run, which is never copied into "
                       "the repository; the file is in the experiment directory.") if g.kind == "published" else ""
                doc.add(Para(f"**{title}**: {len(r.library)} {what}. File: [{r.library_file}]({link}).{why}"))

    # ---- provenance
    doc.add(Heading(2, "Runs"))
    runs = store.runs()
    if runs:
        doc.add(Table(("started", "engine", "workers", "cells", "computed", "from cache", "errors", "wall s", "cpus"),
                      tuple((r.get("started", ""), r.get("engine", ""), str(r.get("workers", "")), str(r.get("cells", "")),
                             str(r.get("computed", "")), str(r.get("cached", "")), str(r.get("errors", "")),
                             f"{r.get('seconds', 0):.0f}", str(r.get("cpus", ""))) for r in runs),
                      ("l", "l", "r", "r", "r", "r", "r", "r", "r")))
    docs = PROJECT_ROOT / "docs"
    see = [f"[docs/{n}]({Path(os.path.relpath(docs / n, out.parent.resolve())).as_posix()}) — {what}"
           for n, what in (("experiments.md", "how experiments run, cache and report"),
                           ("baselines.md", "the baselines, and why their numbers differ from the paper's"),
                           ("llm.md", "the LLM sources: published replay, simulated test double, cassettes"))
           if (docs / n).exists()]
    if see:
        doc.add(Heading(2, "See also"), Bullets(tuple(see)))
    toml = store.path / "experiment.toml"
    if toml.exists():
        doc.add(Details("the experiment's config (experiment.toml)", read_text(toml, "experiment file"), "toml"))
    return doc, images


def write_report(exp_dir: str | os.PathLike, out: str | os.PathLike | None = None, *, plots: bool = True,
                 inline_libraries: str = "auto") -> tuple[Path, Path, list[Path]]:
    """Write ``out`` (Markdown; default ``EXP_DIR/report.md``), the HTML next to it (``.html``) and
    the PNGs in ``out``'s stem folder. Returns (markdown, html, pngs)."""
    out = Path(out) if out is not None else Path(exp_dir) / "report.md"
    doc, images = build_report(exp_dir, out, plots=plots, inline_libraries=inline_libraries)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(to_markdown(doc))
    html_path = out.with_suffix(".html")
    html_path.write_text(to_html(doc))
    return out, html_path, images


__all__ = ["Group", "SOURCES", "aggregate", "build_report", "fmt_entry", "write_report"]


def alfred_footnotes(groups) -> list[str]:
    """What the ALFRED column's cells are: the task set, the simulator setting, and for published
    cells how much of the benchmark the published outputs cover (taken from the cells' notes)."""
    out = ["ALFRED: the paper's 223 training tasks (alfred-223) on ALFWorld's scenes in ada's symbolic simulator, "
           "ada's work-budgeted lifted planner on relevance-pruned problems, low-level budget 50; see docs/alfred.md, \"Learning on ALFRED\"."]
    notes = sorted({n for g in groups if g.benchmark == "alfred" for r in g.ok_results for n in r.notes})
    for n in notes:
        if n.startswith("simulator with") or n.startswith("primitive actions only"):
            out.append(f"ALFRED simulator: {n}.")
    published = [n for n in notes if " tasks have published " in n or n.startswith("published alfred-dev run")]
    if published:
        out.append("ALFRED published cells: " + "; ".join(published) + ". Missing answers are never filled from "
                   "the simulated model.")
    return out
