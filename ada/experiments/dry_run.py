"""``ada experiment run FILE --dry-run``: the cells, what each will ask of its LLM, the dollars and
the wall time — before the first request. Builds no backend, opens no connection, writes nothing.

- requests and tokens per cell: :mod:`ada.experiments.estimate` (measured in an earlier run of the
  same cell; "unknown" where none exists);
- dollars: those tokens at the model's price (``ada.llm.accounting.DEFAULT_PRICES``, or a price file:
  ``--prices FILE`` / the spec's ``prices=``; ``ada.llm.prices``); a model without a price is said so;
  a backend that is not billed (a replay, the simulated test double) costs nothing;
- wall time: per cell, the source cell's measured compute seconds plus ``requests × latency /
  concurrency`` — ``latency`` an *assumption* (``--assume-latency``), ``concurrency`` the requests in
  flight per batch (``--llm-concurrency``, else the spec's ``concurrency=``, else the LLM client's
  default); cells run ``workers`` at a time.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Sequence

from ada.errors import ConfigError
from ada.llm.accounting import Price, price_for
from ada.llm.types import Usage

if TYPE_CHECKING:  # annotations only: `ada experiment --help` reads this module's defaults
    from ada.experiments.cells import CellSpec
    from ada.experiments.estimate import CellEstimate, RecordedRun

DEFAULT_LATENCY_SECONDS = 3.0
"""The assumed wall seconds per LLM request when none is given: a hosted chat model answering a
prompt of a few thousand tokens with a few hundred (an assumption, not a measurement)."""

PRICE_ADVICE = "pass --prices FILE (JSON/TOML, USD per 1k or 1M tokens; ada.llm.prices)"


@dataclass(frozen=True, slots=True)
class Pricing:
    """The model the spec asks, whether it is billed, and its price (None: unknown)."""

    model: str | None
    billed: bool
    price: Price | None
    note: str

    def dollars(self, prompt_tokens: int, completion_tokens: int) -> float | None:
        if not self.billed or prompt_tokens == completion_tokens == 0:
            return 0.0
        return None if self.price is None else self.price.cost(Usage(prompt_tokens, completion_tokens))


def pricing_for(spec: str, prices: str | os.PathLike | None = None) -> Pricing:
    """How ``spec``'s requests are priced (reads the price file, if any; nothing else)."""
    from ada.llm.prices import price_table
    from ada.llm.spec import parse_spec

    if not is_network(spec):
        return Pricing(None, False, None, f"{spec}: not billed (a replay or the simulated test double): $0")
    s = parse_spec(spec)
    model = s.target or s.option("model") or _env_model()
    table_from = prices if prices is not None else s.option("prices")
    price = price_for(price_table(table_from), model)
    where = f"the price file {table_from}" if table_from else "ada.llm.accounting.DEFAULT_PRICES"
    if price is None:
        return Pricing(model, True, None, f"price unknown for model {model!r} (not in {where}); {PRICE_ADVICE}")
    return Pricing(model, True, price, f"{model}: ${price.input_per_1k * 1000:g} / ${price.output_per_1k * 1000:g} "
                                       f"per 1M prompt / completion tokens ({where})")


def is_network(spec: str) -> bool:
    """Whether ``spec``'s requests go to a server (billed, with a latency): an OpenAI-compatible
    endpoint, or a cassette that records through one. A cell's bare ``published`` / ``cassette``
    (the project cassette) / ``simulated`` are in-process."""
    from ada.experiments.cells import llm_kind
    from ada.llm.spec import parse_spec

    if llm_kind(spec) in ("published", "simulated", "cassette"):
        return False
    s = parse_spec(spec)
    return s.kind == "openai" or (s.kind == "cassette" and (s.option("mode") or "replay") != "replay")


def _env_model() -> str:
    from ada.llm.openai_backend import DEFAULT_MODEL

    return os.environ.get("ADA_OPENAI_MODEL") or os.environ.get("OPENAI_MODEL") or DEFAULT_MODEL


def concurrency_for(spec: str, given: int | None) -> tuple[int, str]:
    """Requests in flight per batch, and where that figure comes from."""
    from ada.llm.client import DEFAULT_CONCURRENCY
    from ada.llm.spec import parse_spec

    if given is not None:
        return given, "--llm-concurrency"
    raw = parse_spec(spec).option("concurrency")
    if raw:
        try:
            n = int(raw)
        except ValueError:
            n = 0
        if n < 1:
            raise ConfigError(f"spec option concurrency={raw!r} must be an integer >= 1")
        return n, "the spec's concurrency="
    return DEFAULT_CONCURRENCY, "the LLM client's default; --llm-concurrency N to change"


@dataclass(frozen=True)
class DryRun:
    name: str
    spec: str
    out: Path
    estimates: tuple[CellEstimate, ...]
    pricing: Mapping[str, Pricing]
    """By cell LLM (``CellSpec.llm``): one entry with ``--llm``, one per source otherwise."""
    concurrency: int
    concurrency_from: str
    latency: float
    workers: int
    sources: tuple[str, ...]

    @property
    def network(self) -> bool:
        """Some cell's requests go over the network (the latency assumption applies)."""
        return any(p.billed for p in self.pricing.values())

    def dollars(self, e: CellEstimate) -> float | None:
        f = e.figures
        return None if f is None else self.pricing[e.cell.llm].dollars(f.prompt_tokens, f.completion_tokens)

    def total_dollars(self) -> float | None:
        ds = [self.dollars(e) for e in self.estimates if e.figures is not None]
        return None if any(d is None for d in ds) else sum(ds)

    def llm_seconds(self, e: CellEstimate) -> float | None:
        if e.figures is None:
            return None
        return e.figures.requests * self.latency / self.concurrency if self.pricing[e.cell.llm].billed else 0.0

    def cell_seconds(self, e: CellEstimate) -> float | None:
        llm = self.llm_seconds(e)
        if llm is None or e.figures.compute_seconds is None:
            return None
        return e.figures.compute_seconds + llm

    def render(self) -> str:
        return "\n".join(_render(self))


def plan_dry_run(name: str, spec: str, cells: Sequence[CellSpec], out: Path, recorded: Sequence[RecordedRun], *,
                 prices: str | os.PathLike | None = None, concurrency: int | None = None,
                 latency: float = DEFAULT_LATENCY_SECONDS, workers: int = 2) -> DryRun:
    """``spec``: what the cells ask, as shown (the ``--llm`` spec, or the file's sources)."""
    pricing = {c.llm: pricing_for(c.llm, prices) for c in cells}
    live = [llm for llm, p in pricing.items() if p.billed]
    conc, conc_from = concurrency_for(live[0] if len(live) == 1 else "simulated", concurrency)
    from ada.experiments.estimate import estimate_cells

    return DryRun(name, spec, out, estimate_cells(cells, recorded), pricing, conc, conc_from, latency, workers,
                  tuple(r.describe() for r in recorded))


def _distinct(pricings) -> list[Pricing]:
    out: list[Pricing] = []
    for p in pricings:
        if p.note not in {q.note for q in out}:
            out.append(p)
    return out


def _shown(path: Path) -> str:
    p = Path(path).absolute()
    return p.relative_to(Path.cwd()).as_posix() if p.is_relative_to(Path.cwd()) else str(p)


def _n(x: int, estimated: bool) -> str:
    return ("~" if estimated else "") + f"{x:,}"


def _money(x: float | None) -> str:
    return "unknown" if x is None else f"${x:,.2f}"


def _time(s: float | None) -> str:
    if s is None:
        return "unknown"
    if s < 120:
        return f"{s:.0f} s"
    return f"{s / 60:.0f} min" if s < 7200 else f"{s / 3600:.1f} h"


def _render(d: DryRun) -> list[str]:
    lines = [f"{d.name}: {len(d.estimates)} cells asking {d.spec} — DRY RUN: no request is sent, no backend is "
             f"built, nothing is written (a run would write {_shown(d.out)})",
             f"estimates from: {'; '.join(d.sources) or 'no recorded experiment (every LLM cell is unknown)'}",
             *(f"price: {p.note}" for p in _distinct(d.pricing.values())),
             ""]
    several = len(d.pricing) > 1
    w = max([34] + [len(e.label) + (len(e.cell.llm) + 3 if several else 0) for e in d.estimates])
    head = f"{'cell':{w}s} {'requests':>9s} {'prompt tokens':>14s} {'completion tokens':>18s} {'dollars':>9s} {'wall':>8s}"
    lines += [head, "-" * len(head)]
    tot_r = tot_p = tot_c = 0
    est = False
    unknown: list[str] = []
    seconds: list[float] = []
    missing_time = 0
    for e in d.estimates:
        f = e.figures
        label = f"{e.label} [{e.cell.llm}]" if several else e.label
        if f is None:
            unknown.append(label)
            lines.append(f"{label:{w}s} {'unknown':>9s} {'unknown':>14s} {'unknown':>18s} {'unknown':>9s} {'unknown':>8s}")
            lines.append(f"    {e.why_unknown}")
            continue
        tot_r, tot_p, tot_c = tot_r + f.requests, tot_p + f.prompt_tokens, tot_c + f.completion_tokens
        est = est or f.tokens_estimated
        s = d.cell_seconds(e)
        if s is None:
            missing_time += 1
        else:
            seconds.append(s)
        mark = "≥" if f.lower_bound else ""
        lines.append(f"{label:{w}s} {mark + format(f.requests, ','):>9s} {_n(f.prompt_tokens, f.tokens_estimated):>14s} "
                     f"{_n(f.completion_tokens, f.tokens_estimated):>18s} "
                     f"{_money(d.dollars(e)):>9s} {_time(s):>8s}")
        lines.append(f"    {f.source}")
    lines.append("-" * len(head))
    known = len(d.estimates) - len(unknown)
    total_label = f"total ({known} of {len(d.estimates)} cells)"
    at_least = "≥" if any(e.figures is not None and e.figures.lower_bound for e in d.estimates) else ""
    lines.append(f"{total_label:{w}s} {at_least + format(tot_r, ','):>9s} {_n(tot_p, est):>14s} {_n(tot_c, est):>18s} "
                 f"{_money(d.total_dollars()):>9s}")
    if unknown:
        lines.append(f"  + {len(unknown)} cell(s) unknown, not in the total: {', '.join(unknown)}")
    lines.append("")
    if est:
        lines.append("~ = the source's len/4 token estimates (the in-process test double reports no counts); the "
                     "others are the source model's counts (the published replay: gpt-3.5-turbo's tokenizer). "
                     "The model's own tokenizer and answers will differ.")
    if d.network:
        total_s = sum(seconds)
        longest = max(seconds, default=0.0)
        wall = max(total_s / d.workers, longest)
        lines.append(f"wall time: about {_time(wall)} with {d.workers} cells at a time (sum over cells {_time(total_s)}"
                     f"{f', {missing_time} cell(s) without a logged time left out' if missing_time else ''}), "
                     f"assuming {d.latency:g} s per request (--assume-latency) at {d.concurrency} requests in flight "
                     f"({d.concurrency_from}), plus the source cells' measured wall time (with their in-process "
                     f"LLM's own work); at concurrency 1 the LLM alone takes {_time(tot_r * d.latency)}.")
    else:
        lines.append(f"wall time: about {_time(max(sum(seconds) / d.workers, max(seconds, default=0.0)))} with "
                     f"{d.workers} cells at a time (the source cells' measured time; {d.spec} answers in-process"
                     f"{f'; {missing_time} cell(s) without a logged time left out' if missing_time else ''}).")
    lines.append("A model that solves fewer tasks in the first iteration asks more in the second: the figures are "
                 "those of the source run's model.")
    return lines


__all__ = ["DEFAULT_LATENCY_SECONDS", "PRICE_ADVICE", "DryRun", "Pricing", "concurrency_for", "is_network",
           "plan_dry_run", "pricing_for"]
