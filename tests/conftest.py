"""Shared fixtures: the real data beside the project and a temporary output folder."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = ROOT.parent / "shared" / "data"
if not SHARED_DATA.is_dir() and (ROOT.parent.parent / "shared" / "data").is_dir():
    SHARED_DATA = ROOT.parent.parent / "shared" / "data"  # a git worktree one level deeper


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """``../shared/data`` (real mosaics nobody on this project made); skip if absent."""
    if not SHARED_DATA.is_dir():
        pytest.skip("../shared/data is not beside the project")
    return SHARED_DATA


@pytest.fixture(scope="session")
def samples() -> Path:
    return ROOT / "samples"
