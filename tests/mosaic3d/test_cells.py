"""The cells container and the cells file."""

import numpy as np
import pytest
import trimesh

from globalchart.errors import MosaicInputError, MosaicValueError
from mosaic3d.cells import concat_cells, export_cells, load_cells, save_cells
from mosaic3d.cut import cut_model


@pytest.fixture(scope="module")
def cells():
    return cut_model(12, rng=4, keep="all")


def test_round_trip(cells, tmp_path):
    path = save_cells(cells, tmp_path / "c.npz")
    with np.load(path, allow_pickle=False) as data:
        # the DESIGN.md layout: faces index `vertices` directly
        g = data["faces"]
        assert g.max() < len(data["vertices"]) and data["f"].tolist() == cells.f.tolist()
        assert data["offsets"][-1] == len(data["vertices"])
    back = load_cells(path)
    for name in ("vertices", "offsets", "faces", "face_offsets", "cell_face_offsets", "volume", "face_plane"):
        np.testing.assert_array_equal(getattr(back, name), getattr(cells, name))
    np.testing.assert_array_equal(back.interior, cells.interior)


def test_bad_files(tmp_path):
    bad = tmp_path / "bad.npz"
    np.savez(bad, vertices=np.zeros((3, 3)))
    with pytest.raises(MosaicInputError, match="missing"):
        load_cells(bad)
    (tmp_path / "junk.npz").write_text("not a zip")
    with pytest.raises(MosaicInputError, match="cannot read"):
        load_cells(tmp_path / "junk.npz")
    with pytest.raises(MosaicValueError, match=".npz"):
        save_cells(cut_model(3, rng=0, keep="all"), tmp_path / "c.txt")
    (tmp_path / "no").write_text("a file where the folder should be")
    with pytest.raises(MosaicInputError, match="is a file, not a folder"):
        save_cells(cut_model(3, rng=0, keep="all"), tmp_path / "no" / "c.npz")
    save_cells(cut_model(3, rng=0, keep="all"), tmp_path / "new" / "c.npz")    # a missing folder is made
    assert load_cells(tmp_path / "new" / "c.npz").n_cells > 0


@pytest.mark.parametrize("fmt", ["stl", "ply", "obj"])
def test_export_meshes_are_watertight_with_the_same_volume(cells, tmp_path, fmt):
    paths = export_cells(cells, tmp_path / "meshes", indices=[0, 5], fmt=fmt)   # the folder is made
    assert [p.name for p in paths] == [f"cell_000000.{fmt}", f"cell_000005.{fmt}"]
    for i, p in zip([0, 5], paths):
        mesh = trimesh.load(p, force="mesh", process=True)
        assert mesh.is_watertight
        assert abs(mesh.volume - cells.volume[i]) < 1e-9


@pytest.mark.parametrize("fmt", ["stl", "ply", "obj"])
def test_exported_meshes_measure_their_own_faces_and_vertices(tmp_path, fmt):
    # float32 (STL, PLY) and 8-decimal (OBJ) coordinates: the default tolerance follows the file's
    # precision, so the coplanar triangles of each face merge again (at 1e-9 they did not: f 41 for 14)
    from mosaic3d.fragments_io import FragmentSet, read_fragments

    cells = cut_model(30, rng=7, keep="all")
    pick = np.random.default_rng(0).choice(cells.n_cells, 40, replace=False)
    frags = FragmentSet()
    for p in export_cells(cells, tmp_path, indices=pick, fmt=fmt):
        frags.extend(read_fragments(p))
    polys, _, _, skipped = frags.polyhedra()
    assert skipped == 0
    np.testing.assert_array_equal(polys.n_faces, cells.f[pick])
    np.testing.assert_array_equal(polys.n_vertices, cells.v[pick])


def test_take_and_concat(cells):
    part = cells.take(cells.interior)
    assert part.interior.all() and part.n_cells == int(cells.interior.sum())
    both = concat_cells([part, part])
    assert both.n_cells == 2 * part.n_cells
    np.testing.assert_array_equal(both.interior, np.ones(both.n_cells, bool))
    with pytest.raises(MosaicValueError, match="shape"):
        cells.take(np.ones(3, bool))
    with pytest.raises(MosaicValueError, match="format"):
        export_cells(cells, ".", fmt="step")
