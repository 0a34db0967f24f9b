"""The base of ada's configuration tree: frozen, validated pydantic models with keyed errors.

Every settings class (``ada.learner.config.AdaConfig`` and what it holds — ``ScoringConfig``,
``PlanningBudget``, ``PolicyConfig`` — ``ada.baselines.BaselineConfig``, ``ada.experiments``'
``ExperimentConfig``) derives from :class:`Settings`: immutable and hashable, unknown keys
rejected, each default defined once (on its field), and every invalid value reported as one
``ConfigError`` that names the key, e.g. ``planning.max_evaluations: Input should be greater than or
equal to 1 (got 0)``.
"""

from __future__ import annotations

from typing import Any, Mapping

from pydantic import BaseModel, ConfigDict, ValidationError

from ada.errors import ConfigError


class SettingsError(ConfigError, ValueError):
    """An invalid setting; ``key`` is the dotted path of the offending value (``cell[2].benchmark``).
    (Also a ``ValueError``, so a nested setting's error keeps its path inside its parent's.)"""

    def __init__(self, key: str, message: str, *, source: str = ""):
        self.key = key
        self.message = message
        self.source = source
        where = f"{source}: " if source else ""
        super().__init__(f"{where}{key}: {message}")


def dotted(loc: tuple) -> str:
    """``("cell", 2, "benchmark")`` -> ``cell[2].benchmark``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "<root>"


def settings_error(e: ValidationError, *, prefix: str = "", source: str = "", cls=SettingsError) -> ConfigError:
    """The first error of a pydantic ``ValidationError`` as one keyed ``ConfigError``."""
    err = e.errors(include_url=False)[0]
    key = dotted(tuple(err["loc"]))
    msg = err["msg"].removeprefix("Value error, ")
    inner = (err.get("ctx") or {}).get("error")
    if isinstance(inner, SettingsError):  # a nested setting's own error: join the paths
        if key == "<root>" or not inner.key:
            key = inner.key or key
        else:
            key = f"{key}{inner.key}" if inner.key.startswith("[") else f"{key}.{inner.key}"
        msg = inner.message
        if prefix:
            key = f"{prefix}.{key}"
        return cls(key, msg, source=source)
    if prefix:
        key = prefix if key == "<root>" else f"{prefix}.{key}"
    if err["type"] == "extra_forbidden":
        msg = "unknown key"
    elif "input" in err and err["type"] not in ("missing",) and not isinstance(err["input"], (dict, list)):
        msg += f" (got {err['input']!r})"
    return cls(key, msg, source=source)


class Settings(BaseModel):
    """Frozen, strict-keyed settings. ``updated(**changes)`` returns a validated copy."""

    model_config = ConfigDict(frozen=True, extra="forbid", validate_default=False)

    def __init__(self, **data: Any) -> None:
        try:
            super().__init__(**data)
        except ValidationError as e:
            raise settings_error(e) from None

    @classmethod
    def parse(cls, data: Mapping[str, Any] | None = None, *, prefix: str = "", source: str = "", **extra):
        """Validate ``data`` (and keywords); a mistake is one ``SettingsError`` naming the key."""
        try:
            return cls.model_validate({**(data or {}), **extra})
        except ValidationError as e:
            raise settings_error(e, prefix=prefix, source=source) from None

    def updated(self, **changes: Any):
        """A validated copy with ``changes`` (nested settings may be given as dicts or instances)."""
        data = {k: getattr(self, k) for k in type(self).model_fields}
        data.update(changes)
        try:
            return type(self).model_validate(data)
        except ValidationError as e:
            raise settings_error(e) from None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready values (tuples as lists, nested settings as dicts)."""
        return self.model_dump(mode="json")


__all__ = ["Settings", "SettingsError", "dotted", "settings_error"]
