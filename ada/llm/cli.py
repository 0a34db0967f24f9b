"""``ada llm ...`` commands. The main CLI mounts this with ``app.add_typer(llm_app, name="llm")``."""

from __future__ import annotations

import time
from typing import Optional

import typer

from ada.errors import AdaError

llm_app = typer.Typer(name="llm", help="Inspect and check LLM backends.", no_args_is_help=True, add_completion=False)


@llm_app.callback()
def _llm() -> None:
    """LLM backends: openai, cassette, published, simulated (see docs/llm.md)."""


@llm_app.command("check")
def check(
    backend: str = typer.Option(..., "--backend", "-b", help="Backend spec, e.g. openai:gpt-3.5-turbo-16k, cassette:PATH, published:mining, simulated:0."),
    model: Optional[str] = typer.Option(None, "--model", help="Model name for the probe request."),
) -> None:
    """Send one small probe request; report latency and token counts (exit 1 on failure)."""
    from rich.console import Console
    from rich.table import Table

    from ada.llm.spec import make_llm

    console = Console(markup=False, emoji=False, highlight=False)  # answers and errors printed verbatim
    t0 = time.perf_counter()
    try:
        llm = make_llm(backend)
        request, k = llm.backend.probe_request(model)
        reply = llm.sample_reply(request, k)
    except AdaError as err:
        from rich.text import Text

        console.print(Text.assemble(("FAIL", "red"), f" backend {backend!r}: {type(err).__name__}: {err}"))
        raise typer.Exit(code=1)
    wall = time.perf_counter() - t0
    table = Table(title=f"ada llm check: {backend}")
    table.add_column("field")
    table.add_column("value", overflow="fold")
    table.add_row("status", "OK")
    table.add_row("backend", llm.describe())
    table.add_row("provenance", reply.provenance.label())
    table.add_row("simulated", "YES - test double, not an LLM" if reply.provenance.simulated else "no")
    table.add_row("probe", f"{request.tag.describe() if request.tag else 'untagged'} sample {k}")
    table.add_row("latency_s", f"{reply.latency_s:.3f} (wall {wall:.3f})")
    est = " (estimated, len/4)" if reply.usage.estimated else ""
    table.add_row("prompt_tokens", f"{reply.usage.prompt_tokens}{est}")
    table.add_row("completion_tokens", f"{reply.usage.completion_tokens}{est}")
    text = reply.completion.text
    table.add_row("completion", (text[:200] + "...") if len(text) > 200 else text)
    console.print(table)
