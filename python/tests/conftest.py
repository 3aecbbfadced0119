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


def _tool(variable, name):
    path = os.environ.get(variable)
    if not path or not os.path.exists(path):
        pytest.skip(f"the {name} tool is not built ({variable} unset)")
    return path


@pytest.fixture
def mocapreg_cli():
    return _tool("PGMREG_MOCAPREG", "mocapreg")


@pytest.fixture
def pgm_learn_cli():
    return _tool("PGMREG_PGM_LEARN", "pgm-learn")
