"""Shared fixtures: the real data beside the project and a temporary output folder."""

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# MOSAIC_SHARED_DATA points elsewhere (a git worktree is not beside ../shared)
SHARED_DATA = Path(os.environ.get("MOSAIC_SHARED_DATA", ROOT.parent / "shared" / "data"))


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """``../shared/data`` (real mosaics nobody on this project made); skip if absent."""
    if not SHARED_DATA.is_dir():
        pytest.skip("../shared/data is not beside the project")
    return SHARED_DATA


@pytest.fixture(scope="session")
def samples() -> Path:
    return ROOT / "samples"
