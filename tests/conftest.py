from __future__ import annotations

import pytest

from ada.paths import data_root


@pytest.fixture(scope="session")
def shared_data():
    root = data_root()
    if not (root / "ada-reference").exists():
        pytest.skip(f"shared benchmark data not found at {root} (set ADA_DATA)")
    return root


@pytest.fixture(scope="session")
def reference_domain_text(shared_data):
    return (shared_data / "ada-reference/data/domains/crafting_world_teleport/domain.pddl").read_text()
