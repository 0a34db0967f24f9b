"""The LLM seam of ada: one facade, narrow backends, content-addressed samples.

Typical use::

    from ada.llm import make_llm, RequestTag
    llm = make_llm("published:mining", run_dir="runs/mining-0")
    req = llm.request(prompt_text, tag=RequestTag("goal", "train_5", 1), n=4)
    response = llm.complete(req)         # samples 0..3
    one = llm.sample(req, 2)             # sample 2 alone, identical to response.completions[2]

Batches: ``llm.answer_all(requests)`` answers many requests with up to ``concurrency`` calls in
flight, deterministically (same responses, cache and cassette bytes at any concurrency).

Backends: ``openai`` (live HTTP), ``cassette`` (ada cassettes recorded with ``record=PATH``, or vcrpy
record/replay), ``published`` (the authors' GPT-3.5 outputs), ``simulated`` (a seeded TEST DOUBLE,
never an LLM). See ``docs/llm.md``.
"""

from ada.llm.accounting import (
    DEFAULT_PRICES,
    Accountant,
    Budget,
    CallRecord,
    Price,
    UsageSummary,
    approx_prompt_tokens,
    approx_tokens,
)
from ada.llm.backend import Backend, BaseBackend
from ada.llm.cache import CachedBackend, SqliteCache
from ada.llm.client import DEFAULT_CONCURRENCY, LLM
from ada.llm.errors import ContextLengthExceeded
from ada.llm.prices import load_prices, price_table
from ada.llm.cassettes.record import Recorder
from ada.llm.published import RUNS, PublishedEntry, PublishedRun, PublishedRunBackend
from ada.llm.retry import RetryPolicy
from ada.llm.simulated import (
    DictOracle,
    ErrorRates,
    GroundTruthOracle,
    ServerBehaviour,
    SimulatedBackend,
    SimulatedServer,
)
from ada.llm.cassettes.format import is_ada_cassette, read_cassette
from ada.llm.cassettes.replay import CassetteBackend
from ada.llm.spec import BackendSpec, make_backend, make_llm, measure_concurrency, parse_spec
from ada.llm.types import (
    ChatMessage,
    ChatRequest,
    ChatResponse,
    Completion,
    Provenance,
    RequestTag,
    SampleReply,
    Usage,
    cache_key,
    request_key,
    sample_key,
)

_LAZY = {
    "OpenAIBackend": "ada.llm.openai_backend",
    "OpenAIConfig": "ada.llm.openai_backend",
    "VcrBackend": "ada.llm.cassettes.vcr",
}


def __getattr__(name: str):  # lazy: importing openai / vcrpy costs ~0.7 s
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'ada.llm' has no attribute {name!r}")


__all__ = [
    "DEFAULT_CONCURRENCY",
    "DEFAULT_PRICES",
    "LLM",
    "RUNS",
    "Accountant",
    "Backend",
    "BackendSpec",
    "BaseBackend",
    "Budget",
    "CachedBackend",
    "CallRecord",
    "VcrBackend",
    "ChatMessage",
    "ChatRequest",
    "ChatResponse",
    "Completion",
    "ContextLengthExceeded",
    "DictOracle",
    "ErrorRates",
    "GroundTruthOracle",
    "OpenAIBackend",
    "OpenAIConfig",
    "Price",
    "Provenance",
    "PublishedEntry",
    "PublishedRun",
    "PublishedRunBackend",
    "Recorder",
    "RequestTag",
    "RetryPolicy",
    "SampleReply",
    "ServerBehaviour",
    "SimulatedBackend",
    "SimulatedServer",
    "SqliteCache",
    "CassetteBackend",
    "Usage",
    "UsageSummary",
    "approx_prompt_tokens",
    "approx_tokens",
    "cache_key",
    "is_ada_cassette",
    "load_prices",
    "make_backend",
    "make_llm",
    "measure_concurrency",
    "parse_spec",
    "price_table",
    "read_cassette",
    "request_key",
    "sample_key",
]
