"""Shared fixtures: where the shared data is (skipped with a message when absent)."""

import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared" / "data"


@pytest.fixture
def shared_data():
    if not SHARED.is_dir():
        pytest.skip(f"no shared data at {SHARED} (the tests that read it are skipped)")
    return SHARED


@pytest.fixture
def mocapreg_cli():
    path = os.environ.get("PGMREG_MOCAPREG")
    if not path or not os.path.exists(path):
        pytest.skip("the mocapreg tool is not built (PGMREG_MOCAPREG unset)")
    return path
