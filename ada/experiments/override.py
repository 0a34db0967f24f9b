"""``ada experiment run FILE --llm SPEC``: every cell of the experiment asks the LLM ``SPEC``.

The rule: ``--llm`` replaces the experiment's LLM sources (``[experiment] llm``) by the one spec,
for every cell — the derived cells (Ada Compositional's union, ``true-goals``) then use the
libraries learned with it. A file whose ``[[cell]]`` tables name their own LLM source (such as
``table1-offline.toml``: its published cells can only be the published runs) is refused: those
cells must keep their source, and a silent partial override would mix two models in one table.
A file with ``llm = "command-line"`` (``experiments/table1-live.toml``) runs only with ``--llm``.

The spec is checked here, before anything runs or is written (``ada.llm.spec.parse_spec``): a bad
one is a single :class:`ExperimentConfigError` keyed ``--llm``.
"""

from __future__ import annotations

from ada.errors import ConfigError
from ada.experiments.config import LLM_FROM_COMMAND_LINE, ExperimentConfig, ExperimentConfigError

OPTION = "--llm"


def check_llm_spec(spec: str) -> str:
    """The spec, stripped, if ``make_llm`` can read it; else an :class:`ExperimentConfigError`.
    Builds no backend (no network, no key needed)."""
    from ada.llm.spec import parse_spec

    text = spec.strip() if isinstance(spec, str) else ""
    if not text:
        raise ExperimentConfigError(OPTION, "an LLM spec must not be empty (e.g. --llm openai:gpt-4o-mini)")
    if text == LLM_FROM_COMMAND_LINE:
        raise ExperimentConfigError(OPTION, f"{text!r} is the experiment file's placeholder for this option; give "
                                            f"an LLM spec (e.g. --llm openai:gpt-4o-mini)")
    try:
        parse_spec(text)
    except ConfigError as e:
        raise ExperimentConfigError(OPTION, f"{e} (specs: openai:MODEL, openai:MODEL@http://HOST:PORT/v1, "
                                            f"cassette:PATH, published:RUN, simulated[:SEED]; docs/llm.md)") from None
    return text


def with_llm(config: ExperimentConfig, spec: str) -> ExperimentConfig:
    """``config`` with every cell asking ``spec`` (see the module docstring for the rule)."""
    spec = check_llm_spec(spec)
    own = [f"cell[{i}] ({c.system} × {c.benchmark}{'' if c.variant in (None, 'standard') else ', ' + c.variant}): "
           f"llm = {', '.join(map(repr, c.llm))}" for i, c in enumerate(config.cells) if c.llm is not None]
    if own:
        raise ExperimentConfigError(
            OPTION, f"experiment {config.name!r} gives cells their own LLM source, which --llm would replace: "
                    f"{'; '.join(own)}. --llm overrides only files whose [[cell]] tables name no llm "
                    f"(e.g. experiments/table1-live.toml); run this one without --llm")
    # (validated above: the spec by parse_spec, the cells by the rule; the other fields are unchanged)
    return config.model_copy(update={"llm": (spec,)})


def require_llm(config: ExperimentConfig) -> None:
    """An :class:`ExperimentConfigError` if the file asks for ``--llm`` and none was given."""
    if config.llm_from_command_line:
        raise ExperimentConfigError(
            "experiment.llm", f"experiment {config.name!r} asks the LLM given on the command line "
                              f"(llm = {LLM_FROM_COMMAND_LINE!r}): pass --llm SPEC, e.g. --llm openai:gpt-4o-mini "
                              f"(add --dry-run first to see what it would cost)")


def out_for(config: ExperimentConfig, spec: str | None):
    """The default experiment directory: ``runs/experiments/NAME``, and with ``--llm SPEC``
    ``runs/experiments/NAME-<spec slug>`` (two models never share a directory, whose manifest and
    report are its last run's)."""
    from ada.experiments.cells import llm_slug
    from ada.experiments.runner import DEFAULT_ROOT

    return DEFAULT_ROOT / (config.name if spec is None else f"{config.name}-{llm_slug(check_llm_spec(spec))}")


def apply_llm(config: ExperimentConfig, spec: str | None) -> ExperimentConfig:
    """What the CLI runs: ``with_llm`` if ``spec`` is given, else ``config`` (checked by ``require_llm``)."""
    if spec is not None:
        return with_llm(config, spec)
    require_llm(config)
    return config


__all__ = ["OPTION", "apply_llm", "check_llm_spec", "out_for", "require_llm", "with_llm"]
