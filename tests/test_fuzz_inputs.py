"""Fuzzed inputs never print a traceback (issue: nothing a user types loses work or prints a traceback).

Random and mutated inputs (hypothesis drives the mutations of ``benchmarks/fuzz_campaign.py``, whose
entry points and contract are used as they are) through the parsers, the completion steps of the
learning loop, the experiment, cassette and run-directory loaders, and the ``ada`` commands that read
them. Every input is accepted, or rejected by a typed error with a one-line reason (exit 2 for a
command, nothing it was given changed). The long campaign: ``benchmarks/fuzz_campaign.py``.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

ROOT = Path(__file__).resolve().parents[1]


def _campaign():
    name = "fuzz_campaign"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / "fuzz_campaign.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


fc = _campaign()
TARGETS = {t.name: t for t in fc.TARGETS}


@pytest.fixture(scope="module")
def ctx(tmp_path_factory):
    return fc.build_context(tmp_path_factory.mktemp("fuzz") / "work")


def fuzz(name: str, examples: int):
    """A test running entry point ``name`` on ``examples`` hypothesis-chosen inputs."""

    @settings(max_examples=examples, deadline=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
    @given(rng=st.randoms(use_true_random=False))
    def test(ctx, rng):
        kind, message = TARGETS[name].run(ctx, rng)  # a broken contract raises fc.Finding
        assert kind in ("accepted", "rejected")
        if kind == "rejected":
            assert message.strip() and "\n" not in message.strip()

    test.__name__ = f"test_fuzz_{name}"
    return test


test_pddl_domains = fuzz("parse_domain", 150)
test_pddl_problems_against_their_domain = fuzz("parse_problem + check_problem", 120)
test_plans = fuzz("parse_plan", 80)
test_operator_completions_through_define = fuzz("operator completions (define_one)", 120)
test_goal_completions_through_repair = fuzz("goal completions (repaired_goals)", 120)
test_plan_sketches = fuzz("plan sketches (parse_decomposition)", 100)
test_baseline_completions = fuzz("baseline completions (subgoals, code)", 60)
test_experiment_toml = fuzz("experiment TOML (parse_config_text)", 120)
test_cassettes = fuzz("cassette (read_cassette)", 50)
test_run_directory_files = fuzz("run directory (RunDirectory, cache, journal)", 50)
test_cli_plan = fuzz("ada plan", 20)
test_cli_experiment_cells = fuzz("ada experiment cells", 20)
test_cli_audit_library = fuzz("ada audit LIBRARY", 4)
test_cli_learn_resume = fuzz("ada learn --resume RUN", 4)


@settings(max_examples=150, deadline=None)
@given(st.text(max_size=400))
def test_any_text_through_every_text_parser(text):
    from ada.experiments.config import parse_config_text
    from ada.pddl import parse_domain, parse_plan, parse_problem
    from ada.prompts import parse_goal_completion, parse_operator_completions
    from ada.prompts.decompose import parse_decomposition

    for fn in (parse_domain, parse_problem, parse_plan, lambda t: parse_config_text(t, source="x.toml")):
        fc.typed(lambda: fn(text))
    fc.never_raises(lambda: (parse_decomposition(text), parse_goal_completion(text),
                             parse_operator_completions([text], "x", max_definitions=None)))


# regression tests of what the campaign found (each was a traceback)


def test_a_journal_line_that_is_not_utf8_is_ignored(tmp_path):
    from ada.llm.journal import ReceiptJournal

    f = tmp_path / "llm-cache.sqlite.pending.jsonl"
    f.write_bytes(b'{"key": "a", "row": [1]}\n\xb2\xff not text\n')
    assert ReceiptJournal(f).keys() == ["a"]


@pytest.mark.parametrize("doc, key", [
    ('{"format": "ada-cassette/1", "requests": 1.5, "answers": []}', "requests"),
    ('{"format": "ada-cassette/1", "requests": {"k": "text"}, "answers": []}', "requests"),
    ('{"format": "ada-cassette/1", "requests": {}, "answers": true}', "answers"),
    ('{"format": "ada-cassette/1", "requests": {}, "answers": [2.5]}', "answers"),
    ('{"format": "ada-cassette/1", "requests": {}, "answers": [{"request_key": "k", "sample": Infinity, '
     '"text": "", "usage": {"prompt_tokens": 1, "completion_tokens": 1}, "provenance": {"backend": "b", '
     '"source": "s"}}]}', "answers"),
])
def test_a_malformed_cassette_is_a_file_format_error(tmp_path, doc, key):
    from ada.errors import FileFormatError
    from ada.llm.cassettes.format import read_cassette

    f = tmp_path / "tape.json"
    f.write_text(doc)
    with pytest.raises(FileFormatError) as e:
        read_cassette(f)
    assert e.value.key == key and str(f) in str(e.value)


def _cache_with_a_row(path):
    from ada.llm.cache import SqliteCache
    from ada.llm.types import ChatMessage, ChatRequest, Completion, Provenance, SampleReply, Usage

    req = ChatRequest(model="m", messages=(ChatMessage("user", "hi"),))
    with SqliteCache(path) as c:
        c.put("k", req, SampleReply(Completion("text", 0, "stop"), Usage(1, 2), Provenance("b", "s", True), 0.0))


@pytest.mark.parametrize("sql", ["UPDATE completions SET prompt_tokens = 'length'",
                                 "UPDATE completions SET text = x'00ff'",
                                 "DROP TABLE completions"])
def test_a_damaged_cache_is_named_and_left_alone(tmp_path, sql):
    import sqlite3

    from ada.errors import FileFormatError
    from ada.llm.cache import SqliteCache

    f = tmp_path / "llm-cache.sqlite"
    _cache_with_a_row(f)
    conn = sqlite3.connect(f)
    conn.execute(sql)
    conn.commit()
    conn.close()
    before = f.read_bytes()
    with pytest.raises(FileFormatError) as e:
        SqliteCache(f)
    assert str(f) in str(e.value) and "\n" not in str(e.value)
    assert f.read_bytes() == before  # not even the table is added back


def test_a_state_with_two_operators_of_one_name_is_a_file_format_error(tmp_path):
    import json

    from ada.errors import FileFormatError
    from ada.runs.directory import state_from_json, state_to_json
    from ada.learner.state import LearnerState
    from ada.envs.registry import environment_for

    env = environment_for("mining")
    d = state_to_json(LearnerState(iteration=1, library=env.initial_library))
    d["library"] = d["library"] + d["library"][:1]
    with pytest.raises(FileFormatError) as e:
        state_from_json(json.loads(json.dumps(d)), "state.json")
    assert "duplicate operator names" in str(e.value) and e.value.key == "library"


def test_audit_of_a_library_with_two_operators_of_one_name(tmp_path):
    from typer.testing import CliRunner

    from ada.cli import app

    f = tmp_path / "lib.pddl"
    op = "(:action x :parameters (?t - tile) :precondition (agent-at ?t) :effect (not (agent-at ?t)))\n"
    f.write_text(op + op)
    r = CliRunner().invoke(app, ["audit", str(f), "--benchmark", "mining"])
    assert r.exit_code == 2 and "duplicate operator names" in r.output, r.output
    assert r.exception is None or isinstance(r.exception, SystemExit)
    f.write_bytes(b"\xff\xfe(:action")
    r = CliRunner().invoke(app, ["audit", str(f), "--benchmark", "mining"])
    assert r.exit_code == 2 and "not UTF-8" in r.output
