"""Schemas of the files in a run directory (pydantic), so a truncated, corrupt or foreign file is one
``FileFormatError`` naming the file and the field — never whatever exception a reader happens to hit.

``RUN_FORMAT`` is the run directory's format version (written to ``config.json`` as ``format``; a run
without it is format 1, the layout before versioning). A run of another format is refused with a
clear message rather than misread.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field

RUN_FORMAT = 1
"""The version of the run-directory layout this code writes and reads."""


class Record(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class WorkRecord(Record):
    expansions: int = Field(0, ge=0)
    evaluations: int = Field(0, ge=0)
    generated: int = Field(0, ge=0)
    grounding: int = Field(0, ge=0)
    lowlevel_nodes: int = Field(0, ge=0)
    planner_calls: int = Field(0, ge=0)


class CandidateRecord(Record):
    name: str
    base: str
    iteration: int = Field(ge=0)
    status: str
    reason: str
    b: int = Field(ge=0)
    s: int = Field(ge=0)
    repairs: list[str]
    source: str
    pddl: str | None


class SolvedRecord(Record):
    task_id: str
    iteration: int = Field(ge=0)
    language: str
    goal: str
    plan: list[list[str]]


class SummaryRecord(Record):
    iteration: int = Field(ge=0)
    n_tasks: int = Field(ge=0)
    solved_before: int = Field(ge=0)
    solved_after: int = Field(ge=0)
    names_proposed: list[str]
    n_candidates: int = Field(ge=0)
    accepted: list[str]
    rejected_by_reason: dict[str, int]
    goals_rejected_by_reason: dict[str, int]
    llm_calls: int = Field(ge=0)
    prompt_tokens: int = Field(ge=0)
    completion_tokens: int = Field(ge=0)
    library_size: int = Field(ge=0)
    non_reproducible: list[str] = []
    work: WorkRecord = WorkRecord()


class StateRecord(Record):
    iteration: int = Field(ge=0)
    library: list[str]
    candidates: list[CandidateRecord]
    policy: dict[str, Any]
    solved: list[SolvedRecord]
    history: list[SummaryRecord]


class AttemptRecord(Record):
    goal: str
    success: bool
    failure: str
    message: str
    plan: list[str]
    failed_step: int | None
    nodes_expanded: int = Field(ge=0)
    excluded: list[str]
    work: WorkRecord = WorkRecord()


class TaskRecordFile(Record):
    task_id: str
    iteration: int = Field(ge=0)
    solved: bool
    goals: list[str]
    goal_rejections: list[str]
    sketches: list[list[str]]
    attempts: list[AttemptRecord]
    non_reproducible: bool = False
    work: WorkRecord = WorkRecord()


class SetupRecord(Record):
    """The options a run was started with (``ada learn``'s, as given): the known ones typed, so a
    hand-edited ``"limit": "ten"`` is an error naming the field, not a traceback mid-resume."""

    model_config = ConfigDict(extra="allow", frozen=True)  # later versions may add options

    llm: str | None = None
    iterations: int | None = Field(None, ge=1)
    seed: int | None = Field(None, ge=0)
    source: str | None = None
    check_station: bool | None = None
    planner: str | None = None
    limit: int | None = Field(None, ge=1)
    strict_replay: bool | None = None
    max_tokens: str | None = None
    """The LLM steps' completion limits (``ada.learner.config.CompletionLimits.from_spec``; None: the defaults;
    absent: a run started before completions were bounded, resumed unbounded)."""
    data_root: str | None = None
    learning_budget: int | None = Field(None, ge=1)
    learning_execution: str | None = None
    max_evaluations: int | None = Field(None, ge=1)
    max_grounding: int | None = Field(None, ge=1)
    safety_seconds: float | None = Field(None, gt=0)
    domain: str | None = None
    problems: str | None = None
    given: list[str] | None = None
    language: str | None = None
    distinct_parameters: bool | None = None


class RunConfigRecord(Record):
    model_config = ConfigDict(extra="allow", frozen=True)  # later versions may add keys

    format: int = 1
    benchmark_asked: str
    benchmark: str
    source: str
    llm: str
    simulated: bool
    check_station: bool | None
    n_tasks: int = Field(ge=0)
    ada: dict[str, Any]
    setup: SetupRecord
    ada_version: str


class RunSummaryRecord(Record):
    llm: dict[str, Any]
    iterations: list[SummaryRecord]
    solved: int = Field(ge=0)
    library: list[str]
    non_reproducible: list[str] = []


__all__ = [
    "AttemptRecord", "CandidateRecord", "RUN_FORMAT", "RunConfigRecord", "RunSummaryRecord", "SolvedRecord",
    "StateRecord", "SummaryRecord", "TaskRecordFile", "WorkRecord",
]
