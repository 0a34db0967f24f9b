"""Where a request differs from the closest recorded one (for strict-replay error messages)."""

from __future__ import annotations

from typing import Any


def describe_body(body: dict[str, Any]) -> str:
    meta = body.get("metadata") or {}
    sample = meta.get("ada_sample", body.get("seed"))
    if meta.get("ada_kind"):
        what = f"kind={meta.get('ada_kind')} key={meta.get('ada_key')} iteration={meta.get('ada_iteration')}"
    else:
        what = "untagged"
    return f"{what} sample={sample} model={body.get('model')}"


def first_difference(a: dict[str, Any], b: dict[str, Any]) -> str:
    """The first differing message line between two request bodies (for error messages)."""
    ma, mb = a.get("messages") or [], b.get("messages") or []
    for i in range(max(len(ma), len(mb))):
        ca = ma[i].get("content", "") if i < len(ma) else "<missing>"
        cb = mb[i].get("content", "") if i < len(mb) else "<missing>"
        if ca != cb:
            la, lb = ca.splitlines(), cb.splitlines()
            for j in range(max(len(la), len(lb))):
                xa = la[j] if j < len(la) else "<end>"
                xb = lb[j] if j < len(lb) else "<end>"
                if xa != xb:
                    return f"messages[{i}] line {j + 1}: asked {xa[:120]!r}, recorded {xb[:120]!r}"
            return f"messages[{i}] differs in whitespace"
    for key in sorted(set(a) | set(b)):
        if key != "messages" and a.get(key) != b.get(key):
            return f"field {key!r}: asked {a.get(key)!r}, recorded {b.get(key)!r}"
    return "bodies differ only in formatting"
