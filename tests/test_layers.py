"""The package's layers (docs/architecture.md, "Layers"): a package imports only from its own layer or
the layers below it. The few upward imports that exist are listed here, each with its reason, so a
new one fails this test instead of going unnoticed."""

from __future__ import annotations

import ast
from pathlib import Path

import ada

ROOT = Path(ada.__file__).resolve().parent

LAYERS: tuple[tuple[str, ...], ...] = (
    ("errors",),
    ("core",),
    ("io", "pddl"),
    ("planning", "lowlevel", "llm", "prompts"),
    ("envs",),
    ("learner", "steps"),
    ("baselines", "audit"),
    ("runs",),
    ("experiments",),
    ("cli", "api", "__main__", "__init__"),
)
"""Bottom to top (docs/architecture.md draws the same)."""

UPWARD = {
    ("envs/pddl/world.py", "ada.learner.state"):
        "base_name (a candidate's name without its _k suffix), read lazily when a world lists operators",
    ("envs/alfred/bilevel.py", "ada.steps.bilevel"):
        "ALFRED's ground-truth solver runs the same bi-level planning the learner does (lazy import)",
    ("baselines/cli.py", "ada.runs.replay"): "the published task sets and settings (lazy import)",
    ("baselines/measure.py", "ada.runs.replay"): "the published task sets and settings (lazy import)",
    ("audit/published.py", "ada.runs.replay"): "which dataset a published run used (lazy import)",
    ("audit/api.py", "ada.runs.directory"): "ada.audit_run(RUN) reads a run directory (lazy import)",
    ("audit/cli.py", "ada.runs.directory"): "ada audit RUN reads a run directory (lazy import)",
}
"""(importing file, imported module) -> why it may import upward."""


def _layer(top: str) -> int:
    for i, names in enumerate(LAYERS):
        if top in names:
            return i
    raise AssertionError(f"ada/{top} is in no layer: add it to LAYERS and to docs/architecture.md")


def _imports(path: Path):
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names)


def _sources():
    return sorted(p for p in ROOT.rglob("*.py") if "__pycache__" not in p.parts)


def test_every_package_is_in_a_layer():
    tops = {p.relative_to(ROOT).parts[0].removesuffix(".py") for p in _sources()}
    for top in tops:
        _layer(top)


def test_no_package_imports_from_a_layer_above_it_except_the_listed():
    found, upward = [], set()
    for path in _sources():
        rel = path.relative_to(ROOT).as_posix()
        here = _layer(rel.split("/")[0].removesuffix(".py"))
        for mod in _imports(path):
            parts = mod.split(".")
            if parts[0] != "ada" or len(parts) < 2:
                continue
            there = _layer(parts[1])
            if there > here:
                key = (rel, ".".join(parts[:3]))
                upward.add(key)
                if key not in UPWARD:
                    found.append(f"ada/{rel} imports {mod} (layer {there} > {here})")
    assert not found, "upward imports:\n" + "\n".join(found)
    assert not (set(UPWARD) - upward), f"listed but gone (drop them from UPWARD): {sorted(set(UPWARD) - upward)}"


def test_the_top_level_holds_only_the_entry_points_and_the_error_tree():
    loose = sorted(p.name for p in ROOT.glob("*.py"))
    assert loose == ["__init__.py", "__main__.py", "api.py", "errors.py"], loose
