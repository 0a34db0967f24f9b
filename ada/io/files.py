"""The one loading path for the files ada reads: decode, parse, validate — or a one-line
``FileFormatError`` naming the file (and the field or line). Writes are atomic (temporary file +
rename), so a run stopped at any moment leaves complete files only.

- ``read_text(path, what)``: UTF-8 text (a missing file is ``DataNotFound``; undecodable bytes are a
  ``FileFormatError`` naming the byte offset);
- ``read_json(path, what)``: JSON (a truncated or malformed file names line and column);
- ``read_model(path, Model, what)``: JSON validated by a pydantic model (the error names the field);
- ``write_json(path, data)`` / ``write_text(path, text)``: atomic writes, deterministic JSON.
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, TypeAdapter, ValidationError

from ada.errors import ConfigError, DataNotFound, FileFormatError
from ada.core.settings import dotted

M = TypeVar("M", bound=BaseModel)


MAX_TEXT_BYTES_VARIABLE = "ADA_MAX_FILE_MB"
DEFAULT_MAX_TEXT_MB = 256
"""The largest text file ada reads (MB; ``ADA_MAX_FILE_MB`` sets another): far above any domain,
task set, run file or cassette it writes or ships (the largest, an ALFRED scene, is under 1 MB),
and far below what would exhaust memory; ``/dev/zero`` or a mistyped path to a disk image then
gets an error instead of the OOM killer."""


def max_text_bytes() -> int:
    raw = os.environ.get(MAX_TEXT_BYTES_VARIABLE, "").strip()
    try:
        mb = float(raw) if raw else DEFAULT_MAX_TEXT_MB
    except ValueError:
        mb = 0
    if mb <= 0:
        raise ConfigError(f"{MAX_TEXT_BYTES_VARIABLE}={raw!r}: expected a positive number of megabytes")
    return int(mb * 1024 * 1024)


def _read_bounded(p: Path, limit: int, what: str) -> bytes:
    """The file's bytes, at most ``limit`` of them (a regular file is measured first; a device or
    a pipe is read up to one byte past the limit)."""
    with p.open("rb") as f:
        st = os.fstat(f.fileno())
        size = st.st_size if stat.S_ISREG(st.st_mode) else None  # a device or pipe has no size to trust
        if size is not None and size > limit:
            data = b""
        else:
            data = f.read(limit + 1)
    if size is not None and size > limit or len(data) > limit:
        shown = f"{size / 2**20:,.1f} MB" if size is not None else "more than that"
        raise FileFormatError(p, f"larger than ada reads ({limit / 2**20:g} MB; this {what}: {shown}); is this the "
                                 f"file you meant? ({MAX_TEXT_BYTES_VARIABLE}=N raises the limit)")
    return data


def read_bytes(path: str | os.PathLike, what: str = "file") -> bytes:
    """A file's bytes, at most ``max_text_bytes()`` of them; errors as :func:`read_text`'s."""
    p = Path(path)
    try:
        return _read_bounded(p, max_text_bytes(), what)
    except FileNotFoundError:
        raise DataNotFound(f"{what} not found: {p}") from None
    except IsADirectoryError:
        raise FileFormatError(p, f"is a directory, not a {what}") from None
    except OSError as e:
        raise FileFormatError(p, f"cannot read the {what}: {e.strerror or e}") from None


def gunzip_bounded(data: bytes, path: str | os.PathLike, what: str = "file") -> bytes:
    """``data`` decompressed (gzip), at most ``max_text_bytes()`` of it: a small file that would
    inflate past the limit (a gzip bomb) is refused like a large one."""
    import zlib

    limit = max_text_bytes()
    d = zlib.decompressobj(16 + zlib.MAX_WBITS)
    try:
        out = d.decompress(data, limit + 1)
    except zlib.error as e:
        raise FileFormatError(path, f"a damaged gzip {what} ({e})") from None
    if len(out) > limit:
        raise FileFormatError(path, f"inflates past what ada reads ({limit / 2**20:g} MB); is this the file you "
                                    f"meant? ({MAX_TEXT_BYTES_VARIABLE}=N raises the limit)")
    if not d.eof:
        raise FileFormatError(path, f"a damaged gzip {what} (it ends before its data does)")
    return out


def read_text(path: str | os.PathLike, what: str = "file") -> str:
    """A UTF-8 text file, at most ``max_text_bytes()`` long; a missing file is ``DataNotFound``, a
    directory, an unreadable, oversized or non-UTF-8 file a ``FileFormatError`` naming it."""
    p = Path(path)
    data = read_bytes(p, what)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise FileFormatError(p, f"not UTF-8 text (byte {e.start}: {data[e.start:e.start + 1]!r}); "
                                 f"is this a {what}?") from None


def parse_json(text: str, path: str | os.PathLike, what: str = "JSON file") -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        msg, end = e.msg, e.pos >= len(text.rstrip())
        if msg.startswith("Unterminated string"):  # json reports where the string starts; it runs to the end
            msg, end = f"the string opened at line {e.lineno}, column {e.colno} is never closed", True
        where = "at the end (truncated?)" if end else f"at line {e.lineno}, column {e.colno}"
        raise FileFormatError(path, f"not valid JSON {where}: {msg}; is this a complete {what}?") from None


def read_json(path: str | os.PathLike, what: str = "JSON file") -> Any:
    return parse_json(read_text(path, what), path, what)


def validate(data: Any, model: Any, path: str | os.PathLike, what: str = "file") -> Any:
    """``data`` validated by ``model`` (a pydantic model class, or a type such as
    ``list[Record]``); a mismatch names the file and the first offending field."""
    try:
        if isinstance(model, type) and issubclass(model, BaseModel):
            return model.model_validate(data)
        return TypeAdapter(model).validate_python(data)
    except ValidationError as e:
        err = e.errors(include_url=False)[0]
        key = dotted(tuple(err["loc"]))
        msg = err["msg"]
        if err["type"] == "missing":
            msg = "missing"
        elif err["type"] == "extra_forbidden":
            msg = "unknown field"
        raise FileFormatError(path, f"{msg} (not a valid {what})", key=key) from None


def read_model(path: str | os.PathLike, model: Any, what: str = "file") -> Any:
    return validate(read_json(path, what), model, path, what)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``path`` atomically: a temporary file of a name no other writer uses, in the same
    folder, then a rename, so a reader (or a second process writing the same file) never sees half
    a file and two writers never share a temporary file; the temporary file is removed on failure."""
    import tempfile

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _atomic(path: Path, data: str) -> None:
    atomic_write_bytes(path, data.encode("utf-8"))


def dumps(data: Any) -> str:
    """Deterministic, human-readable JSON (sorted keys, one space indent, UTF-8 kept)."""
    return json.dumps(data, indent=1, sort_keys=True, ensure_ascii=False) + "\n"


def write_json(path: str | os.PathLike, data: Any) -> None:
    _atomic(Path(path), dumps(data))


def write_text(path: str | os.PathLike, text: str) -> None:
    _atomic(Path(path), text)


__all__ = ["atomic_write_bytes", "dumps", "gunzip_bounded", "read_bytes", "parse_json", "read_json", "read_model", "read_text", "validate", "write_json", "write_text"]
