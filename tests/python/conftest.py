"""Shared fixtures: the reference data folder and an OpenSim oracle run in a subprocess."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def shared_data() -> Path:
    return Path(os.environ.get("NEUROMECH_SHARED_DATA", ROOT.parent / "shared" / "data"))


@pytest.fixture(scope="session")
def opensim_data() -> Path:
    """``$NEUROMECH_SHARED_DATA/opensim``; fails (in CI) or skips (elsewhere) when absent."""
    d = shared_data() / "opensim"
    if not d.is_dir():
        msg = f"reference data not found at {d} (set NEUROMECH_SHARED_DATA)"
        if os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)
    return d
