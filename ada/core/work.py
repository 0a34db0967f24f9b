"""Work counts and the wall-clock safety net.

Every limit that can change a result counts *work* — states the lifted planner evaluates, steps of
its grounding, nodes of the low-level search, lines the code-policy sandbox executes — so the same
inputs and settings give the same outcome on an idle or a loaded machine, fast or slow.

A wall-clock limit remains only as a **safety net**: a call that hits one has no reproducible
outcome. It is never counted as "unsolved"; it is recorded as :data:`NON_REPRODUCIBLE` (in run
directories, iteration summaries, evaluation output, experiment cells and reports), counted
separately, and ``ada`` says so at the end of the run. The defaults are chosen so that an idle run
of every shipped benchmark never reaches a safety net (``docs/planner.md``, "Budgets").
"""

from __future__ import annotations

from dataclasses import dataclass, fields

NON_REPRODUCIBLE = "non-reproducible"
"""The failure label of a call that hit a wall-clock safety net (its outcome depends on the machine)."""


@dataclass(frozen=True, slots=True)
class Work:
    """Work spent by one call or summed over many (all counts are deterministic for fixed inputs).

    ``expansions`` / ``evaluations`` / ``generated``: states the high-level planner expanded,
    evaluated with its heuristic, and generated; ``grounding``: steps of its grounding (component
    joins and effect instances); ``lowlevel_nodes``: nodes the low-level search expanded;
    ``planner_calls``: high-level planner calls (cache hits included).
    """

    expansions: int = 0
    evaluations: int = 0
    generated: int = 0
    grounding: int = 0
    lowlevel_nodes: int = 0
    planner_calls: int = 0

    def __add__(self, other: "Work") -> "Work":
        return Work(*(getattr(self, f.name) + getattr(other, f.name) for f in fields(Work)))

    def to_dict(self) -> dict[str, int]:
        return {f.name: getattr(self, f.name) for f in fields(Work)}

    @staticmethod
    def from_dict(d: dict) -> "Work":
        return Work(**{f.name: int(d.get(f.name, 0)) for f in fields(Work)})


def total_work(items) -> Work:
    """The sum of an iterable of :class:`Work`."""
    out = Work()
    for w in items:
        out = out + w
    return out


__all__ = ["NON_REPRODUCIBLE", "Work", "total_work"]
