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


def test_missing_parent_folders_are_made_when_the_file_is_written(tmp_path):
    from globalchart._io import check_writable

    p = tmp_path / "a" / "b" / "r.json"
    check_writable(p)                               # checked, nothing made yet
    assert not (tmp_path / "a").exists()
    atomic_write_text(p, "{}")
    assert p.read_text() == "{}"


def test_a_failed_write_removes_the_folders_it_made(tmp_path):
    p = tmp_path / "a" / "b" / "chart.png"
    with pytest.raises(RuntimeError):
        with atomic_path(p) as tmp:
            tmp.write_bytes(b"half")
            raise RuntimeError("the writer failed")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("where", ["parent", "grandparent"])
def test_a_file_where_a_folder_should_be_is_one_line(tmp_path, where):
    from globalchart._io import check_folder, check_writable
    from globalchart.errors import MosaicInputError

    (tmp_path / "x.txt").write_text("a file")
    p = tmp_path / "x.txt" / ("r.json" if where == "parent" else "b/r.json")
    with pytest.raises(MosaicInputError, match=r"x\.txt is a file, not a folder"):
        check_writable(p)
    with pytest.raises(MosaicInputError, match=r"x\.txt is a file, not a folder"):
        atomic_write_text(p, "{}")
    with pytest.raises(MosaicInputError, match=r"x\.txt is a file, not a folder"):
        check_folder(p, "--tables")
    assert (tmp_path / "x.txt").read_text() == "a file"


def test_an_output_reaching_an_input_is_refused_through_links(tmp_path, monkeypatch):
    from globalchart._io import check_distinct
    from globalchart.errors import MosaicInputError

    monkeypatch.chdir(tmp_path)
    (tmp_path / "field.csv").write_text("m\n1\n")
    os.symlink("field.csv", "soft.csv")
    os.link("field.csv", "hard.csv")
    (tmp_path / "d").mkdir()
    os.symlink("d", "dlink")
    for out in ("field.csv", "./field.csv", "soft.csv", "hard.csv", "d/../field.csv"):
        with pytest.raises(MosaicInputError, match="is the input itself: it would be overwritten"):
            check_distinct(files=[("--json", out)], inputs=[(None, "field.csv")])
    with pytest.raises(MosaicInputError, match="is the --sample input: it would be overwritten"):
        check_distinct(files=[("--json", "dlink/s.npz")], inputs=[("--sample", "d/s.npz")])
    check_distinct(files=[("--json", "other.json")], inputs=[(None, "field.csv"), ("--area", None)])


def test_a_folder_output_that_would_write_over_an_input_or_another_output_is_refused(tmp_path):
    from globalchart._io import check_distinct
    from globalchart.errors import MosaicInputError

    tb = tmp_path / "tb"
    with pytest.raises(MosaicInputError, match="would write fragments.csv over the input"):
        check_distinct(folders=[("--tables", tb, ("fragments.csv",))], inputs=[(None, tb / "fragments.csv")])
    with pytest.raises(MosaicInputError, match="one of the files --export writes"):
        check_distinct(files=[("--json", tb / "fragment_000003.stl")], folders=[("--export", tb, ("fragment_*.stl",))])
    # a folder's own names only: a report beside the tables is no collision
    check_distinct(files=[("--json", tb / "report.json")], folders=[("--tables", tb, ("fragments.csv",))],
                   inputs=[(None, tb / "nodes.csv")])
