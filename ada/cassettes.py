"""The project's own cassettes: answers of the simulated model (a test double), recorded through
its local OpenAI-compatible HTTP endpoint with the real ``openai`` client and vcrpy.

They make the default ``ada learn`` run offline with no key; the completions are the simulated
model's, never an LLM's, and every run that uses them says so. Re-record with
``ada cassettes record BENCHMARK`` after a prompt change (strict replay names the changed call).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from ada.learning import default_cassette, learn_benchmark, resolve_setup
from ada.environments import oracle_for


def record_cassette(benchmark: str = "mining", source: str = "generated", *, seed: int = 0,
                    iterations: int = 2, path: Path | None = None) -> Path:
    """Run the default ``ada learn`` against the simulated model's HTTP endpoint, recording every call."""
    from ada.llm import SimulatedBackend, SimulatedServer

    path = path or default_cassette(benchmark, source)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists():
        path.unlink()
    setup = resolve_setup(benchmark, llm="simulated", source=source, seed=seed, iterations=iterations)
    backend = SimulatedBackend(oracle_for(setup.benchmark, setup.tasks, setup.check_station), seed=seed)
    with SimulatedServer(backend) as srv, tempfile.TemporaryDirectory() as tmp:
        spec = f"cassette:{path}?mode=record&url={srv.base_url}&send_tag=1"
        learn_benchmark(benchmark, Path(tmp) / "run", llm=spec, source=source, seed=seed, iterations=iterations)
    return path
