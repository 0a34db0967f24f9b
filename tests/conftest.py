"""Shared fixtures, and the rule for the third-party benchmark data (``../shared/data``).

Locally a test that needs the data skips with a reason when it is absent. In CI (``CI=true``, or
``ADA_REQUIRE_DATA=1``, which ``.ci/run`` sets) the data is required: a missing folder stops the
session at once with a message naming what is missing, and any test that would still skip for want
of the data fails instead — a CI machine without the data can never pass green on skips.
"""

from __future__ import annotations

import os

import pytest

from ada.io.paths import data_root

# what the data-dependent tests read; each must be present when the data is required
REQUIRED = ("ada-reference/data/dataset", "ada-reference/data/domains", "ada-reference/generated",
            "alfred/json_2.1.1", "alfred/metadata")
# words that mark a skip as one for want of the shared data (every such skip names the data)
DATA_SKIP_WORDS = ("shared data", "shared benchmark data", "published runs not found", "ALFRED scenes",
                   "shared ALFRED", "ADA_DATA")


def data_required() -> bool:
    """True in CI: ``CI`` is ``true``/``1`` or ``ADA_REQUIRE_DATA`` is set to a true value."""
    def on(name: str) -> bool:
        return os.environ.get(name, "").strip().lower() in {"1", "true", "yes"}
    return on("CI") or on("ADA_REQUIRE_DATA")


def missing_data() -> list[str]:
    root = data_root()
    return [str(root / p) for p in REQUIRED if not (root / p).exists()]


def pytest_sessionstart(session):
    if data_required():
        missing = missing_data()
        if missing:
            pytest.exit("the shared benchmark data is required here (CI=true or ADA_REQUIRE_DATA=1) but "
                        f"missing: {', '.join(missing)} — put it at ../shared/data beside the project or "
                        "set ADA_DATA", returncode=3)


def is_data_skip(reason: str) -> bool:
    return any(w.lower() in reason.lower() for w in DATA_SKIP_WORDS)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.skipped and data_required() and isinstance(report.longrepr, tuple):
        reason = str(report.longrepr[2])
        if is_data_skip(reason):
            report.outcome = "failed"
            report.longrepr = f"the shared data is required in CI, but this test skipped: {reason}"


@pytest.fixture(scope="session")
def shared_data():
    root = data_root()
    if not (root / "ada-reference").exists():
        pytest.skip(f"shared benchmark data not found at {root} (set ADA_DATA)")
    return root


@pytest.fixture(scope="session")
def reference_domain_text(shared_data):
    return (shared_data / "ada-reference/data/domains/crafting_world_teleport/domain.pddl").read_text()
