"""Content-addressed sqlite cache: a resumed run re-asks nothing."""

from __future__ import annotations


from ada.llm import LLM, CachedBackend, ChatRequest, RequestTag, SimulatedBackend, SqliteCache, make_llm
from ada.llm.simulated.toy import toy_oracle
from ada.llm.types import SampleReply


class CountingBackend:
    """Wraps a backend and counts what reaches it."""

    def __init__(self, inner):
        self.inner = inner
        self.calls: list[tuple[str, int]] = []
        self.name, self.keyed_by_tag, self.simulated = inner.name, inner.keyed_by_tag, inner.simulated
        self.cache_namespace = inner.cache_namespace
        self.default_model = "gpt-3.5-turbo-16k"

    def sample(self, request, k) -> SampleReply:
        self.calls.append((request.tag.key, k))
        return self.inner.sample(request, k)

    def samples(self, request, ks):
        return [self.sample(request, k) for k in ks]

    def describe(self):
        return "counting"

    def probe_request(self, model=None):
        return self.inner.probe_request(model)


def _reqs():
    return [
        ChatRequest.from_prompt("gpt-3.5-turbo-16k", "same prompt text", tag=RequestTag(kind, key, 0), n=3)
        for kind, key in [("goal", "t-stick"), ("goal", "t-wood"), ("operator", "craft-stick")]
    ]


def test_second_run_asks_the_backend_nothing(tmp_path):
    run_dir = tmp_path / "run"
    first = CountingBackend(SimulatedBackend(toy_oracle(), seed=9))
    llm1 = LLM(first, cache=SqliteCache.for_run_dir(run_dir))
    out1 = [llm1.complete(r) for r in _reqs()]
    assert len(first.calls) == 9
    llm1.close()

    second = CountingBackend(SimulatedBackend(toy_oracle(), seed=9))
    llm2 = LLM(second, cache=SqliteCache.for_run_dir(run_dir))
    out2 = [llm2.complete(r) for r in _reqs()]
    assert second.calls == []
    assert [o.completions for o in out1] == [o.completions for o in out2]
    assert all(o.provenance.cached for o in out2)
    assert all(o.provenance.simulated for o in out2)  # the label survives the cache
    s = llm2.usage()
    assert s.calls == 9 and s.cached_calls == 9 and s.prompt_tokens == 0 and s.dollars == 0
    assert (run_dir / "llm-cache.sqlite").exists()


def test_partial_resume_asks_only_missing_samples(tmp_path):
    cache = SqliteCache(tmp_path / "c.sqlite")
    be = CountingBackend(SimulatedBackend(toy_oracle(), seed=1))
    llm = LLM(be, cache=cache)
    req = _reqs()[0]
    llm.sample(req, 1)
    be.calls.clear()
    llm.complete(req)
    assert be.calls == [("t-stick", 0), ("t-stick", 2)]


def test_tag_keyed_backends_do_not_share_answers_for_equal_prompts(tmp_path):
    llm = LLM(SimulatedBackend(toy_oracle(), seed=0), cache=SqliteCache(tmp_path / "c.sqlite"))
    a, b = _reqs()[:2]  # same prompt text, different task
    assert llm.complete(a).texts != llm.complete(b).texts
    assert len(llm.cache) == 6


def test_namespaces_keep_backends_apart(tmp_path):
    path = tmp_path / "c.sqlite"
    req = _reqs()[0]
    t1 = LLM(SimulatedBackend(toy_oracle(), seed=1), cache=SqliteCache(path)).complete(req).texts
    t2 = LLM(SimulatedBackend(toy_oracle(), seed=2), cache=SqliteCache(path)).complete(req).texts
    assert t1 == LLM(SimulatedBackend(toy_oracle(), seed=1)).complete(req).texts
    assert t2 == LLM(SimulatedBackend(toy_oracle(), seed=2)).complete(req).texts


def test_cached_backend_wrapper(tmp_path):
    inner = CountingBackend(SimulatedBackend(toy_oracle(), seed=3))
    be = CachedBackend(inner, SqliteCache(tmp_path / "c.sqlite"))
    req = _reqs()[2]
    first = be.samples(req, [0, 1])
    again = be.samples(req, [0, 1])
    assert [r.completion for r in first] == [r.completion for r in again]
    assert len(inner.calls) == 2 and be.hits == 2 and all(r.provenance.cached for r in again)


def test_make_llm_run_dir_cache(tmp_path):
    llm = make_llm("simulated:5", run_dir=tmp_path, oracle=toy_oracle())
    llm.complete(_reqs()[0])
    assert len(llm.cache) == 3
    llm.close()
    assert len(SqliteCache.for_run_dir(tmp_path)) == 3


def test_first_answer_is_kept(tmp_path):
    cache = SqliteCache(tmp_path / "c.sqlite")
    req = _reqs()[0]
    r0 = SimulatedBackend(toy_oracle(), seed=1).sample(req, 0)
    r1 = SimulatedBackend(toy_oracle(), seed=2).sample(req, 1)
    cache.put("k", req, r0)
    cache.put("k", req, r1)
    assert cache.get("k").completion == r0.completion
    assert cache.get("missing") is None
