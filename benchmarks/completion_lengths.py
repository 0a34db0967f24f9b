"""How long the authors' published GPT-3.5 completions are, per LLM step: what ``max_tokens`` must allow.

    .venv/bin/python benchmarks/completion_lengths.py            # every published run under ../shared/data

For every published run (``ada.llm.published.RUNS``) and step kind (goal, decompose, operator) it
prints the number of completions and their length in characters: median, 99th percentile, max. Then,
per step, the ``max_tokens`` those lengths call for: the longest completion's characters divided by
``CHARS_PER_TOKEN`` (2: a cautious figure; GPT tokenizers give about 3-4 characters per token on
PDDL, the SmolLM2 tokenizer about 1.9 on ada's prompts, docs/llm.md), times ``MARGIN`` (1.5), rounded
up to a multiple of 128, and the value ada uses per item (``ada.learner.config.CompletionLimits``) beside it. The
default must be at least the called-for value, so that no published completion would have been cut.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

CHARS_PER_TOKEN = 2.0
MARGIN = 1.5


def called_for(longest_chars: int) -> int:
    """``max_tokens`` for a completion of ``longest_chars`` characters (module docstring)."""
    return 128 * math.ceil(longest_chars / CHARS_PER_TOKEN * MARGIN / 128)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data-root", default=None)
    args = ap.parse_args(argv)
    from ada.learner.config import CompletionLimits
    from ada.errors import DataNotFound
    from ada.llm.published import RUNS, STEP_KINDS, PublishedRun

    lengths: dict[str, list[int]] = {k: [] for k in STEP_KINDS}
    print("| run | step | completions | median chars | p99 chars | max chars |")
    print("|---|---|---|---|---|---|")
    for name in RUNS:
        try:
            run = PublishedRun(name, args.data_root)
            iterations = run.iterations()
        except (DataNotFound, OSError) as e:
            print(f"skip {name}: {e}")
            continue
        for kind in STEP_KINDS:
            xs = sorted(len(o) for i in iterations for e in run.entries(kind, i).values() for o in e.outputs)
            if not xs:
                continue
            lengths[kind] += xs
            p99 = xs[min(len(xs) - 1, math.ceil(0.99 * len(xs)) - 1)]
            print(f"| {name} | {kind} | {len(xs)} | {statistics.median(xs):.0f} | {p99} | {xs[-1]} |")
    if not any(lengths.values()):
        print("no published run found (../shared/data, or --data-root)")
        return 2
    limits = CompletionLimits()
    print()
    print(f"max_tokens per step: longest completion / {CHARS_PER_TOKEN:g} chars per token x {MARGIN:g}, "
          f"rounded up to 128; ada's default beside it")
    print("| step | longest (chars) | called for | ada's default |")
    print("|---|---|---|---|")
    bad = 0
    for kind, xs in lengths.items():
        if not xs:
            continue
        need, have = called_for(max(xs)), limits.max_tokens(kind)
        bad += have < need
        print(f"| {kind} | {max(xs)} | {need} | {have} |")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
