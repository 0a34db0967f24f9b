"""``import ada``: the public API, and docs/api.md's examples run as written."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

import ada
from ada.io.paths import PROJECT_ROOT


def test_every_exported_name_resolves():
    for name in ada.__all__:
        assert getattr(ada, name) is not None, name
    with pytest.raises(AttributeError):
        ada.no_such_name  # noqa: B018


def test_import_ada_imports_nothing_heavy():
    code = "import sys, ada; print(sorted(m for m in sys.modules if m.startswith('ada')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "['ada']", out


def test_the_api_page_examples_run(shared_data, tmp_path, monkeypatch):
    text = (PROJECT_ROOT / "docs" / "api.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 5
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "docs/api.md", "exec"), namespace)
    assert namespace["result"].n_tasks == 10
    assert "TEST DOUBLE" in namespace["model"].describe()
