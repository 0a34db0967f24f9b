"""Backend spec strings (``--llm SPEC``) and the :func:`make_llm` factory.

=========================================  =====================================================
spec                                        backend
=========================================  =====================================================
``openai`` / ``openai:MODEL``               OpenAI API (key/base URL from the environment)
``openai:MODEL@http://host:port/v1``        any OpenAI-compatible endpoint
``cassette:PATH``                           strict replay of a vcrpy cassette
``cassette:PATH?mode=record&model=M&url=U`` record (or ``mode=new_episodes``) through the OpenAI
                                            backend at ``U``
``published:RUN``                           the authors' published run (``mining``, ``crafting``,
                                            ``alfred-dev``, ``alfred-linearized`` or a folder)
``published:RUN?on_miss=empty``             misses become empty "no proposal" completions
``published:RUN?iterations=nearest``        a key absent at the asked iteration is answered from
                                            the closest iteration that has it (provenance says so)
``simulated`` / ``simulated:SEED``          the simulated TEST DOUBLE (needs ``oracle=`` for
                                            goal/decompose/operator requests)
``simulated:SEED?truncated=0.3&...``        override single error rates (``rates=none``: all 0)
=========================================  =====================================================

Options after ``?`` (``&``-separated ``key=value``): openai/cassette: ``send_tag=1``,
``sample_mode=batch``, ``seed_base=N``, ``attempts=N``, ``timeout=SECONDS``; cassette: ``mode``,
``model``, ``url``; published: ``on_miss``, ``data_root``; any backend: ``concurrency=N`` (calls in
flight per batch), ``record=PATH`` and ``record_mode=fresh|append|replace`` (write an ada cassette; ``fresh`` refuses an existing file),
``prices=PATH`` (a JSON/TOML price table).

``cassette:PATH`` replays an *ada cassette* (written by ``record=``; :mod:`ada.llm.cassettes.format`) or a
vcrpy cassette, whichever the file is.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable
from urllib.parse import parse_qsl, urlsplit

from ada.errors import ConfigError
from ada.llm.accounting import Accountant, Budget
from ada.llm.backend import Backend
from ada.llm.cache import SqliteCache
from ada.llm.client import DEFAULT_CONCURRENCY, LLM
from ada.llm.prices import PricesArg, price_table
from ada.llm.cassettes.record import Recorder
from ada.llm.retry import RetryPolicy, Sleep
from ada.llm.simulated.oracle import GroundTruthOracle
from ada.llm.simulated.rates import MODES, ErrorRates

KINDS = ("openai", "cassette", "published", "simulated")
_TRUE = {"1", "true", "yes", "on"}

_COMMON_OPTIONS = ("concurrency", "record", "record_mode", "prices", "timeout", "attempts", "send_tag")
KNOWN_OPTIONS: dict[str, tuple[str, ...]] = {
    "openai": _COMMON_OPTIONS + ("sample_mode", "seed_base"),
    "cassette": _COMMON_OPTIONS + ("mode", "model", "url", "sample_mode", "seed_base"),
    "published": _COMMON_OPTIONS + ("on_miss", "data_root", "iterations"),
    "simulated": _COMMON_OPTIONS + ("rates",) + tuple(MODES),
}
"""The options each built-in kind reads; any other is refused (a misspelt ``concurency=4`` would
otherwise be ignored without a word). Kinds added by :func:`register_backend` are not checked."""
_SECRET_OPTION = re.compile(r"(?i)(^|_)(api_?key|key|token|password|passwd|secret|auth|authorization)$")
_SECRETS_ADVICE = ("a run stores its --llm spec in config.json and prints it: put the key in OPENAI_API_KEY "
                   "(never written anywhere) and give the endpoint without credentials")


@dataclass(frozen=True, slots=True)
class BackendSpec:
    """A parsed spec: ``kind``, ``target`` (model / path / run / seed), ``url``, ``options``."""

    kind: str
    target: str = ""
    url: str | None = None
    options: tuple[tuple[str, str], ...] = field(default=())

    def option(self, name: str, default: str | None = None) -> str | None:
        return dict(self.options).get(name, default)


def parse_spec(spec: str) -> BackendSpec:
    """Parse a spec string (see the module table); :class:`ConfigError` on anything else."""
    text = spec.strip()
    if not text:
        raise ConfigError("empty LLM backend spec")
    kind, _, rest = text.partition(":")
    kind = kind.strip().lower()
    if kind not in _BACKENDS:
        raise ConfigError(f"unknown LLM backend {kind!r} in spec {spec!r}; expected one of {', '.join(_BACKENDS)}")
    query = ""
    if "?" in rest:
        rest, _, query = rest.rpartition("?")
    try:
        options = tuple(parse_qsl(query, keep_blank_values=True, strict_parsing=bool(query)))
    except ValueError as err:
        raise ConfigError(f"bad options {query!r} in spec {spec!r}: {err}") from None
    for name, _ in options:
        if _SECRET_OPTION.search(name):
            raise ConfigError(f"the LLM spec carries a credential in option {name!r}: {_SECRETS_ADVICE}")
    known = KNOWN_OPTIONS.get(kind)
    unknown = sorted({name for name, _ in options} - set(known)) if known is not None else []
    if unknown:
        raise ConfigError(f"unknown option{'s' if len(unknown) > 1 else ''} {', '.join(map(repr, unknown))} in an "
                          f"LLM spec of kind {kind!r} (known: {', '.join(sorted(known))})")
    url = None
    if kind == "openai" and "@" in rest:
        rest, _, url = rest.partition("@")
        if not url.startswith(("http://", "https://")):
            raise ConfigError(f"endpoint in spec {spec!r} must start with http:// or https://")
        parts = urlsplit(url)
        if parts.username is not None or parts.password is not None:
            raise ConfigError(f"the LLM endpoint carries credentials (user:password@host): {_SECRETS_ADVICE}")
    if kind in ("cassette", "published") and not rest:
        raise ConfigError(f"spec {spec!r} needs a {'path' if kind == 'cassette' else 'run name'} after ':'")
    if kind == "simulated" and rest:
        try:
            int(rest)
        except ValueError:
            raise ConfigError(f"simulated seed must be an integer, got {rest!r}") from None
    return BackendSpec(kind, rest, url, options)


TRANSPORT_OPTIONS = ("concurrency", "timeout", "attempts")
"""Spec options that say how a server is reached, not what answers: they may change on a resume."""


def same_model_elsewhere(stored: str, given: str) -> bool:
    """Whether ``given`` asks the same OpenAI-compatible model as ``stored`` at another endpoint (a
    local server restarted on another port): same kind, model and answer-shaping options; only the
    URL and the transport options differ. A resumed run may then continue at ``given``: its cache
    keys hold the model and the requests, never the URL."""
    try:
        a, b = parse_spec(stored), parse_spec(given)
    except ConfigError:
        return False
    if a.kind != "openai" or b.kind != "openai" or a.target != b.target or a == b:
        return False

    def shaping(s: BackendSpec) -> dict[str, str]:
        return {k: v for k, v in s.options if k not in TRANSPORT_OPTIONS}

    return shaping(a) == shaping(b)


def _bool(value: str | None) -> bool | None:
    return None if value is None else value.strip().lower() in _TRUE


def _number(spec: BackendSpec, name: str, kind: type, given: Any = None) -> Any:
    """``given`` if not None, else the spec option ``name`` as ``kind`` (None if absent)."""
    if given is not None:
        return given
    raw = spec.option(name)
    if raw is None or raw == "":
        return None
    try:
        return kind(raw)
    except ValueError:
        raise ConfigError(f"spec option {name}={raw!r} is not a{'n integer' if kind is int else ' number'}") from None


def _rates(spec: BackendSpec, rates: ErrorRates | None) -> ErrorRates:
    base = rates if rates is not None else ErrorRates()
    if spec.option("rates") == "none":
        base = ErrorRates.none()
    overrides: dict[str, float] = {}
    for key, value in spec.options:
        if key in MODES:
            try:
                overrides[key] = float(value)
            except ValueError:
                raise ConfigError(f"error rate {key}={value!r} is not a number") from None
    return replace(base, **overrides) if overrides else base


@dataclass(frozen=True)
class BuildContext:
    """What a backend factory gets besides its spec: the keyword arguments of :func:`make_backend`,
    and the spec's common options already read (``retry``, ``timeout_s``, ``send_tag``)."""

    oracle: GroundTruthOracle | None = None
    rates: ErrorRates | None = None
    data_root: str | os.PathLike[str] | None = None
    api_key: str | None = None
    sleep: Sleep | None = None
    cassette_mode: str | None = None
    send_tag: bool | None = None
    retry: RetryPolicy | None = None
    timeout_s: float | None = None


BackendFactory = Callable[[BackendSpec, BuildContext], Backend]
_BACKENDS: dict[str, BackendFactory] = {}


def register_backend(kind: str, factory: BackendFactory) -> None:
    """Make ``kind:...`` specs build their backend with ``factory(spec, context)``."""
    _BACKENDS[kind] = factory


def make_backend(
    spec: str | BackendSpec,
    *,
    oracle: GroundTruthOracle | None = None,
    rates: ErrorRates | None = None,
    data_root: str | os.PathLike[str] | None = None,
    api_key: str | None = None,
    sleep: Sleep | None = None,
    cassette_mode: str | None = None,
    send_tag: bool | None = None,
    timeout: float | None = None,
) -> Backend:
    """Build the backend a spec names (by its registered kind). Keyword arguments fill what a spec
    string cannot carry. ``timeout`` (``--llm-timeout``): seconds per HTTP request (openai and
    recording cassettes)."""
    s = parse_spec(spec) if isinstance(spec, str) else spec
    attempts = _number(s, "attempts", int)
    tag_opt = _bool(s.option("send_tag"))
    ctx = BuildContext(oracle, rates, data_root, api_key, sleep, cassette_mode,
                       send_tag if send_tag is not None else tag_opt,
                       RetryPolicy(max_attempts=attempts) if attempts else None,
                       _number(s, "timeout", float, timeout))
    return _BACKENDS[s.kind](s, ctx)


def _openai(s: BackendSpec, ctx: BuildContext) -> Backend:
    from ada.llm.openai_backend import OpenAIBackend, OpenAIConfig

    cfg = OpenAIConfig.from_env(
        model=s.target or None, base_url=s.url, api_key=ctx.api_key, send_tag=ctx.send_tag,
        sample_mode=s.option("sample_mode"), seed_base=_number(s, "seed_base", int), retry=ctx.retry,
        timeout_s=ctx.timeout_s,
    )
    return OpenAIBackend(cfg, sleep=ctx.sleep)


def _cassette(s: BackendSpec, ctx: BuildContext) -> Backend:
    mode = ctx.cassette_mode or s.option("mode", "replay") or "replay"
    from ada.llm.cassettes.format import is_ada_cassette

    if mode == "replay" and is_ada_cassette(s.target):
        from ada.llm.cassettes.replay import CassetteBackend

        return CassetteBackend(Path(s.target))
    from ada.llm.cassettes.vcr import VcrBackend

    return VcrBackend(
        Path(s.target), mode, model=s.option("model"), base_url=s.option("url"), api_key=ctx.api_key,
        send_tag=ctx.send_tag, retry=ctx.retry, sleep=ctx.sleep, timeout_s=ctx.timeout_s,
    )


def _published(s: BackendSpec, ctx: BuildContext) -> Backend:
    from ada.llm.published import PublishedRunBackend

    return PublishedRunBackend(
        s.target,
        data_root=ctx.data_root if ctx.data_root is not None else s.option("data_root"),
        on_miss=s.option("on_miss", "raise") or "raise",
        iterations=s.option("iterations", "exact") or "exact",
    )


def _simulated(s: BackendSpec, ctx: BuildContext) -> Backend:
    from ada.llm.simulated.model import SimulatedBackend

    return SimulatedBackend(ctx.oracle, seed=int(s.target or 0), rates=_rates(s, ctx.rates))


for _kind, _factory in zip(KINDS, (_openai, _cassette, _published, _simulated)):
    register_backend(_kind, _factory)


def make_llm(
    spec: str | BackendSpec,
    *,
    cache: SqliteCache | str | os.PathLike[str] | None = None,
    run_dir: str | os.PathLike[str] | None = None,
    budget: Budget | None = None,
    prices: PricesArg = None,
    accountant: Accountant | None = None,
    concurrency: int | None = None,
    record: str | os.PathLike[str] | None = None,
    record_mode: str | None = None,
    **backend_options: Any,
) -> LLM:
    """``make_llm("published:mining", run_dir="runs/x")`` -> an :class:`LLM` over that backend.

    ``cache`` is a :class:`SqliteCache` or a file path; ``run_dir`` puts the cache at
    ``<run_dir>/llm-cache.sqlite``. ``prices`` is a price mapping (replaces the defaults) or a
    JSON/TOML file (merged over them; :mod:`ada.llm.prices`). ``concurrency``: backend calls in
    flight per batch (default :data:`~ada.llm.client.DEFAULT_CONCURRENCY`; network backends only).
    ``record``: write every answer to this ada cassette (``record_mode`` ``"append"``, the default,
    keeps what the file holds — for a resumed run; ``"fresh"`` starts it empty — for a new run).
    Spec options ``concurrency``, ``record``, ``record_mode``, ``prices``, ``timeout`` do the same.
    Other keywords go to :func:`make_backend` (``oracle``, ``rates``, ``data_root``, ``api_key``,
    ``sleep``, ``cassette_mode``, ``send_tag``, ``timeout``).
    """
    s = parse_spec(spec) if isinstance(spec, str) else spec
    backend = make_backend(s, **backend_options)
    if cache is None and run_dir is not None:
        cache = SqliteCache.for_run_dir(run_dir)
    elif cache is not None and not isinstance(cache, SqliteCache):
        cache = SqliteCache(cache)
    if prices is None and s.option("prices"):
        prices = s.option("prices")
    acct = accountant if accountant is not None else Accountant(price_table(prices))
    record = record if record is not None else s.option("record")
    recorder = None
    if record:
        recorder = Recorder(
            record,
            namespace=getattr(backend, "cache_namespace", "llm"),
            keyed_by_tag=bool(getattr(backend, "keyed_by_tag", False)),
            secrets=[getattr(backend, "api_key", None) or ""],
            mode=record_mode or s.option("record_mode", "append") or "append",
        )
    conc = _number(s, "concurrency", int, concurrency)
    return LLM(backend, cache=cache, budget=budget, accountant=acct,
               concurrency=conc if conc is not None else DEFAULT_CONCURRENCY, recorder=recorder)


def measure_concurrency(llm: LLM, spec: str | BackendSpec) -> str | None:
    """For a run whose user chose no concurrency (neither ``--llm-concurrency`` nor ``?concurrency=``):
    when ``llm`` talks to an OpenAI-compatible server worth measuring
    (:func:`~ada.llm.openai_backend.probes_concurrency`: not OpenAI's API, not the simulated endpoint),
    set ``llm.concurrency`` to what the server answers at once
    (:func:`~ada.llm.openai_backend.pick_concurrency`) and return the line that says so; else None.
    A server that answers one request at a time (llama.cpp's default) then gets one, so no request's
    timeout counts a queue; results never depend on it (``ada.llm.client``)."""
    from ada.llm.openai_backend import OpenAIBackend, pick_concurrency, probes_concurrency

    s = parse_spec(spec) if isinstance(spec, str) else spec
    backend = llm.backend
    if (s.kind != "openai" or s.option("concurrency") is not None or not isinstance(backend, OpenAIBackend)
            or not probes_concurrency(backend)):
        return None
    n, note = pick_concurrency(backend, llm.concurrency)
    llm.concurrency = n
    return note

