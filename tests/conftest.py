"""Shared fixtures: the real data beside the project and a temporary output folder."""

import os
from pathlib import Path

import pytest
from hypothesis import settings

# Same seed, same bytes: hypothesis draws the same examples on every run unless a
# developer asks for fresh ones with --hypothesis-profile=explore.
settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("explore", deadline=None, print_blob=True)
settings.load_profile("ci")

ROOT = Path(__file__).resolve().parents[1]
# MOSAIC_SHARED_DATA points elsewhere; a git worktree one level deeper finds ../../shared
SHARED_DATA = Path(os.environ.get("MOSAIC_SHARED_DATA", ROOT.parent / "shared" / "data"))
if not SHARED_DATA.is_dir() and (ROOT.parent.parent / "shared" / "data").is_dir():
    SHARED_DATA = ROOT.parent.parent / "shared" / "data"


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """``../shared/data`` (real mosaics nobody on this project made); skip if absent."""
    if not SHARED_DATA.is_dir():
        pytest.skip("../shared/data is not beside the project")
    return SHARED_DATA


@pytest.fixture(scope="session")
def samples() -> Path:
    return ROOT / "samples"
