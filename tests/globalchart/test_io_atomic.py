"""Atomic output of globalchart._io: the result gets the user's file mode, a failure leaves nothing."""

import os
import stat

import pytest

from globalchart._io import atomic_path, atomic_write_text


@pytest.fixture
def umask022():
    old = os.umask(0o022)
    yield
    os.umask(old)


def _mode(p):
    return stat.S_IMODE(os.stat(p).st_mode)


def test_new_file_gets_the_umask_mode_not_mkstemps_private_one(tmp_path, umask022):
    p = tmp_path / "report.json"
    atomic_write_text(p, "{}")
    assert _mode(p) == 0o644


def test_replaced_file_keeps_its_mode(tmp_path, umask022):
    p = tmp_path / "nodes.csv"
    p.write_text("old")
    os.chmod(p, 0o640)
    atomic_write_text(p, "new")
    assert p.read_text() == "new" and _mode(p) == 0o640


def test_failed_write_leaves_neither_target_nor_temporary(tmp_path):
    p = tmp_path / "chart.png"
    with pytest.raises(RuntimeError):
        with atomic_path(p) as tmp:
            tmp.write_bytes(b"half")
            raise RuntimeError("the writer failed")
    assert list(tmp_path.iterdir()) == []
