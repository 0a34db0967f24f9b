"""In CI the shared benchmark data is required (tests/conftest.py): a missing folder stops the test
run naming what is missing, and a test that would skip for want of the data fails instead."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _pytest(env_extra: dict, *args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("CI", "ADA_REQUIRE_DATA", "ADA_DATA")}
    env.update(env_extra)
    return subprocess.run([sys.executable, "-m", "pytest", "-p", "no:xdist", "-o", "addopts=", "-q", *args],
                          capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)


def test_missing_data_stops_a_ci_run_naming_what_is_missing(tmp_path):
    r = _pytest({"ADA_DATA": str(tmp_path / "absent"), "CI": "true"}, "tests/test_ci_data.py::test_nothing")
    assert r.returncode != 0
    assert "shared benchmark data is required" in r.stdout + r.stderr
    assert str(tmp_path / "absent" / "ada-reference") in r.stdout + r.stderr


def test_a_data_skip_becomes_a_failure_in_ci():
    # a test that skips for want of the data, as the data-dependent tests do (only when asked to)
    target = "tests/test_ci_data.py::test_skips_for_want_of_data_when_asked"
    r = _pytest({"ADA_TEST_FAKE_DATA_SKIP": "1", "ADA_REQUIRE_DATA": "1"}, target)
    assert r.returncode == 1, r.stdout[-2000:]
    assert "the shared data is required in CI, but this test skipped" in r.stdout
    # locally (neither CI variable set) the same test skips with its reason
    r = _pytest({"ADA_TEST_FAKE_DATA_SKIP": "1"}, target, "-rs")
    assert r.returncode == 0, r.stdout[-2000:]
    assert "1 skipped" in r.stdout and "shared data not found" in r.stdout


def test_skips_for_want_of_data_when_asked():
    import pytest

    if os.environ.get("ADA_TEST_FAKE_DATA_SKIP"):
        pytest.skip("shared data not found at /nowhere (set ADA_DATA)")


def test_nothing():
    pass
