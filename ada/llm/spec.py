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
``sample_mode=batch``, ``seed_base=N``, ``attempts=N``; cassette: ``mode``, ``model``, ``url``;
published: ``on_miss``, ``data_root``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping
from urllib.parse import parse_qsl

from ada.errors import ConfigError
from ada.llm.accounting import Accountant, Budget, Price
from ada.llm.backend import Backend
from ada.llm.cache import SqliteCache
from ada.llm.client import LLM
from ada.llm.retry import RetryPolicy, Sleep
from ada.llm.simulated.oracle import GroundTruthOracle
from ada.llm.simulated.rates import MODES, ErrorRates

KINDS = ("openai", "cassette", "published", "simulated")
_TRUE = {"1", "true", "yes", "on"}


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
    if kind not in KINDS:
        raise ConfigError(f"unknown LLM backend {kind!r} in spec {spec!r}; expected one of {', '.join(KINDS)}")
    query = ""
    if "?" in rest:
        rest, _, query = rest.rpartition("?")
    try:
        options = tuple(parse_qsl(query, keep_blank_values=True, strict_parsing=bool(query)))
    except ValueError as err:
        raise ConfigError(f"bad options {query!r} in spec {spec!r}: {err}") from None
    url = None
    if kind == "openai" and "@" in rest:
        rest, _, url = rest.partition("@")
        if not url.startswith(("http://", "https://")):
            raise ConfigError(f"endpoint in spec {spec!r} must start with http:// or https://")
    if kind in ("cassette", "published") and not rest:
        raise ConfigError(f"spec {spec!r} needs a {'path' if kind == 'cassette' else 'run name'} after ':'")
    if kind == "simulated" and rest:
        try:
            int(rest)
        except ValueError:
            raise ConfigError(f"simulated seed must be an integer, got {rest!r}") from None
    return BackendSpec(kind, rest, url, options)


def _bool(value: str | None) -> bool | None:
    return None if value is None else value.strip().lower() in _TRUE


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
) -> Backend:
    """Build the backend a spec names. Keyword arguments fill what a spec string cannot carry."""
    s = parse_spec(spec) if isinstance(spec, str) else spec
    attempts = s.option("attempts")
    retry = RetryPolicy(max_attempts=int(attempts)) if attempts else None
    tag_opt = _bool(s.option("send_tag"))
    if s.kind == "openai":
        from ada.llm.openai_backend import OpenAIBackend, OpenAIConfig

        cfg = OpenAIConfig.from_env(
            model=s.target or None,
            base_url=s.url,
            api_key=api_key,
            send_tag=send_tag if send_tag is not None else tag_opt,
            sample_mode=s.option("sample_mode"),
            seed_base=int(s.option("seed_base")) if s.option("seed_base") else None,
            retry=retry,
        )
        return OpenAIBackend(cfg, sleep=sleep)
    if s.kind == "cassette":
        from ada.llm.cassette import CassetteBackend

        return CassetteBackend(
            Path(s.target),
            cassette_mode or s.option("mode", "replay") or "replay",
            model=s.option("model"),
            base_url=s.option("url"),
            api_key=api_key,
            send_tag=send_tag if send_tag is not None else tag_opt,
            retry=retry,
            sleep=sleep,
        )
    if s.kind == "published":
        from ada.llm.published import PublishedRunBackend

        return PublishedRunBackend(
            s.target,
            data_root=data_root if data_root is not None else s.option("data_root"),
            on_miss=s.option("on_miss", "raise") or "raise",
            iterations=s.option("iterations", "exact") or "exact",
        )
    from ada.llm.simulated.model import SimulatedBackend

    return SimulatedBackend(oracle, seed=int(s.target or 0), rates=_rates(s, rates))


def make_llm(
    spec: str | BackendSpec,
    *,
    cache: SqliteCache | str | os.PathLike[str] | None = None,
    run_dir: str | os.PathLike[str] | None = None,
    budget: Budget | None = None,
    prices: Mapping[str, Price] | None = None,
    accountant: Accountant | None = None,
    **backend_options: Any,
) -> LLM:
    """``make_llm("published:mining", run_dir="runs/x")`` -> an :class:`LLM` over that backend.

    ``cache`` is a :class:`SqliteCache` or a file path; ``run_dir`` puts the cache at
    ``<run_dir>/llm_cache.sqlite``. Other keywords go to :func:`make_backend`
    (``oracle``, ``rates``, ``data_root``, ``api_key``, ``sleep``, ``cassette_mode``, ``send_tag``).
    """
    backend = make_backend(spec, **backend_options)
    if cache is None and run_dir is not None:
        cache = SqliteCache.for_run_dir(run_dir)
    elif cache is not None and not isinstance(cache, SqliteCache):
        cache = SqliteCache(cache)
    acct = accountant if accountant is not None else Accountant(prices)
    return LLM(backend, cache=cache, budget=budget, accountant=acct)
