"""Published-run replay returns exactly the authors' stored completions."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from ada.errors import DataNotFound, PublishedRunMiss
from ada.llm import LLM, RUNS, ChatRequest, PublishedRun, PublishedRunBackend, RequestTag, make_llm


def _data_root() -> Path:
    env = os.environ.get("ADA_DATA")
    return Path(env) if env else Path(__file__).resolve().parents[1].parent / "shared" / "data"


@pytest.fixture(scope="module")
def data_root() -> Path:
    root = _data_root()
    if not (root / "ada-reference" / "generated").is_dir():
        pytest.skip(f"published runs not found under {root} (set ADA_DATA to the shared data folder)")
    return root


def _load(folder: Path, suffix: str) -> dict:
    (path,) = sorted(folder.glob(f"*{suffix}"))
    return json.loads(path.read_text(encoding="utf-8"))


CASES = [("mining", 1), ("crafting", 0)]
KIND_FILES = {"goal": "_codex_goals_.json", "decompose": "_codex_plans.json", "operator": "_codex_operators.json"}


@pytest.mark.shared_data
@pytest.mark.parametrize("run,iteration", CASES)
@pytest.mark.parametrize("kind", list(KIND_FILES))
def test_every_record_replays_exactly(data_root, run, iteration, kind):
    folder = data_root / "ada-reference" / "generated" / RUNS[run] / str(iteration)
    stored = _load(folder, KIND_FILES[kind])
    assert stored, "expected a non-empty published file"
    llm = LLM(PublishedRunBackend(run, data_root=data_root))
    checked = 0
    for key, record in stored.items():
        outputs = record["codex_output"]
        req = ChatRequest.from_prompt("gpt-3.5-turbo-16k", "prompt text is ignored", tag=RequestTag(kind, key, iteration), n=len(outputs))
        resp = llm.complete(req)
        assert list(resp.texts) == outputs, (run, iteration, kind, key)
        assert [c.sample_index for c in resp.completions] == list(range(len(outputs)))
        for k in range(len(outputs)):
            assert llm.sample(req, k).text == outputs[k]
        assert not resp.provenance.simulated and resp.provenance.backend == "published"
        with pytest.raises(PublishedRunMiss, match=f"sample={len(outputs)}"):
            llm.sample(req, len(outputs))
        checked += 1
    assert checked == len(stored)


@pytest.mark.shared_data
def test_misses_are_typed_and_named(data_root):
    be = PublishedRunBackend("mining", data_root=data_root)
    cases = [
        (RequestTag("goal", "no-such-task", 1), "no record for 'no-such-task'"),
        (RequestTag("goal", "train_5", 7), "no iteration 7"),
        (RequestTag("other", "x", 0), "kind 'other'"),
    ]
    for tag, why in cases:
        with pytest.raises(PublishedRunMiss, match=why) as info:
            be.sample(ChatRequest.from_prompt("m", "p", tag=tag), 0)
        assert "mining" in str(info.value)
    with pytest.raises(PublishedRunMiss, match="untagged"):
        be.sample(ChatRequest.from_prompt("m", "p"), 0)
    # crafting iteration 2 has an (empty) operators file; linearized ALFRED has only goals
    craft = PublishedRunBackend("crafting", data_root=data_root)
    with pytest.raises(PublishedRunMiss, match="no record"):
        craft.sample(ChatRequest.from_prompt("m", "p", tag=RequestTag("operator", "craft-bed", 2)), 0)
    lin = PublishedRunBackend("alfred-linearized", data_root=data_root)
    with pytest.raises(PublishedRunMiss, match="no decompose file"):
        lin.sample(ChatRequest.from_prompt("m", "p", tag=RequestTag("decompose", "x", 0)), 0)


@pytest.mark.shared_data
def test_on_miss_empty_records_no_proposal(data_root):
    llm = make_llm("published:mining?on_miss=empty", data_root=data_root)
    c = llm.sample_reply(ChatRequest.from_prompt("m", "p", tag=RequestTag("operator", "nope", 1)), 0)
    assert c.completion.text == "" and c.completion.finish_reason == "no_proposal"
    assert "MISS" in c.provenance.source and "no proposal" in c.provenance.source


@pytest.mark.shared_data
def test_raw_prompts_and_registry(data_root):
    run = PublishedRun("crafting", data_root)
    assert run.iterations() == (0, 1, 2)
    key = run.keys("goal", 0)[0]
    raw = run.raw_prompt("goal", 0, key)
    assert isinstance(raw, str) and run.prompt("goal", 0, key)[0].content == raw
    op = run.keys("operator", 0)[0]
    msgs = run.prompt("operator", 0, op)
    assert [m.as_dict() for m in msgs] == run.raw_prompt("operator", 0, op)
    for name in RUNS:
        r = PublishedRun(name, data_root)
        assert r.iterations() and r.keys("goal", 0)
    alfred = PublishedRun("alfred-dev", data_root)
    assert len(alfred.keys("operator", 0)) == 9 and len(alfred.keys("goal", 0)) == 51


@pytest.mark.shared_data
def test_usage_is_counted_by_the_models_tokenizer(data_root):
    from ada.llm.accounting import approx_usage
    from ada.llm.tokens import count_usage

    be = PublishedRunBackend("alfred-dev", data_root=data_root)
    req, k = be.probe_request()
    llm = LLM(be)
    reply = llm.sample_reply(req, k)
    assert req.model == "gpt-3.5-turbo-16k"
    assert not reply.usage.estimated and reply.usage.prompt_tokens > 100  # cl100k_base, ada.llm.tokens
    assert reply.usage == count_usage(req, reply.completion.text)
    assert reply.usage != approx_usage(req, reply.completion.text)
    assert not llm.usage().simulated


def test_unknown_run_is_data_not_found(tmp_path):
    with pytest.raises(DataNotFound, match="known runs"):
        PublishedRun("mining", data_root=tmp_path)


def test_nearest_iteration_policy_answers_from_the_closest_iteration(shared_data):
    from ada.llm import RequestTag, make_llm

    tag = RequestTag("goal", "train_50", 0)  # the Mining run's iteration 0 holds goals for 2 tasks only
    strict = make_llm("published:mining?on_miss=empty")
    miss = strict.complete(strict.request("x", tag=tag, n=1))
    assert miss.completions[0].finish_reason == "no_proposal"
    near = make_llm("published:mining?iterations=nearest")
    got = near.complete(near.request("x", tag=tag, n=4))
    from ada.llm.published import PublishedRun

    assert tuple(c.text for c in got.completions) == PublishedRun("mining").outputs("goal", 1, "train_50")
    assert "asked for iteration 0" in got.provenance.source
