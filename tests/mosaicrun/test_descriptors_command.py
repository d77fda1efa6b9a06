"""``mosaic descriptors`` end to end: meshes, cells files, CSVs, tables, bad input."""

import csv
import json

import numpy as np
import trimesh
import pytest

from mosaic3d import _solids
from mosaicrun.cli import main


@pytest.fixture()
def files(tmp_path):
    import trimesh

    box = trimesh.creation.box((1, 2, 3))
    tet = trimesh.Trimesh(_solids.tetrahedron(), [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    tet.apply_translation((10, 0, 0))
    (box + tet).export(tmp_path / "two.stl")
    trimesh.creation.annulus(1, 2, 1).export(tmp_path / "ring.obj")
    cube = _solids.cube()
    np.savez(tmp_path / "bare.npz", vertices=np.vstack([cube, _solids.prism() + 3]),
             offsets=np.array([0, 8, 14]))
    rows = ["x,y,z,fragment"] + [f"{x},{y},{z},T" for x, y, z in _solids.tetrahedron()]
    (tmp_path / "v.csv").write_text("\n".join(rows) + "\n")
    return tmp_path


def test_meshes_cells_and_csv(files, capsys):
    out = files / "r.json"
    rc = main(["descriptors", str(files / "two.stl"), str(files / "ring.obj"), str(files / "v.csv"),
               "--cells", str(files / "bare.npz"), "--tables", str(files / "tab"), "--json", str(out),
               "--plot", str(files / "d.png")])
    assert rc == 0
    r = json.loads(out.read_text())
    names = [f["name"] for f in r["fragments"]]
    assert names == ["two.stl body 0", "two.stl body 1", "ring.obj", "v.csv fragment T", "bare.npz cell 0",
                     "bare.npz cell 1"]
    fr = {f["name"]: f for f in r["fragments"]}
    assert (fr["two.stl body 0"]["f"], fr["two.stl body 0"]["v"], fr["two.stl body 0"]["S"]) == (6, 8, 6)
    assert fr["two.stl body 0"]["volume"] == pytest.approx(6.0)
    assert (fr["two.stl body 1"]["S"], fr["two.stl body 1"]["U"]) == (4, 4)
    assert (fr["bare.npz cell 1"]["f"], fr["bare.npz cell 1"]["U"]) == (5, 6)
    assert fr["ring.obj"]["hull_excess"] > 0.2  # a ring is far from convex
    assert any("not convex" in w for w in r["warnings"])
    assert r["kind"] == "polyhedral" and r["n_fragments"] == 6
    assert r["f_mean"] == pytest.approx(np.mean([f["f"] for f in r["fragments"]]))
    assert r["poincare_failures"] == 0
    assert "S" in r["histograms"] and "y1" in r["histograms"]
    with open(files / "tab" / "fragments.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [row["name"] for row in rows] == names and int(rows[0]["U"]) == 8
    assert (files / "d.png").stat().st_size > 1000


def test_class_codes_and_class_plot(files):
    out = files / "c.json"
    assert main(["descriptors", str(files / "two.stl"), str(files / "v.csv"), "--cells", str(files / "bare.npz"),
                 "--descriptors", "class", "--class-plot", str(files / "cls.png"), "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    assert [f["class_code"] for f in r["fragments"]] == ["6.8.1", "4.4.1", "4.4.1", "6.8.1", "5.6.1"]
    assert r["class_codes_f_le_8"] == {"4.4.1": 2, "5.6.1": 1, "6.8.1": 2}
    assert (files / "cls.png").stat().st_size > 1000
    assert main(["descriptors", str(files / "two.stl"), "--descriptors", "S",
                 "--class-plot", str(files / "x.png")]) == 2


def test_descriptor_subset_computes_only_those(files):
    out = files / "s.json"
    assert main(["descriptors", str(files / "two.stl"), "--descriptors", "S,y1", "--json", str(out)]) == 0
    frag = json.loads(out.read_text())["fragments"][0]
    assert {"S", "y1", "f", "v"} <= set(frag) and "Y1" not in frag and "class" not in frag


def _bad(tmp_path):
    import trimesh

    m = trimesh.creation.box()
    trimesh.Trimesh(m.vertices, m.faces[:-2], process=False).export(tmp_path / "open.stl")
    (tmp_path / "empty.stl").write_text("solid x\nendsolid x\n")
    box = trimesh.creation.box(extents=(1, 1, 1))
    box.export(tmp_path / "whole.stl")
    (tmp_path / "cut.stl").write_bytes((tmp_path / "whole.stl").read_bytes()[:200])
    trimesh.util.concatenate([box, box.copy().apply_translation([1, 0, 0])]).export(tmp_path / "touching.stl")
    (tmp_path / "nan.csv").write_text("x,y,z\n0,0,0\n1,0,0\n0,1,0\nnan,0,1\n")
    (tmp_path / "neg.csv").write_text("x,y,z\n0,0,0\n1,0,oops\n")
    (tmp_path / "cols.csv").write_text("x,y,w\n0,0,0\n")
    (tmp_path / "flat.csv").write_text("x,y,z\n0,0,0\n1,0,0\n0,1,0\n1,1,0\n")
    (tmp_path / "line.csv").write_text("x,y,z\n0,0,0\n1,1,1\n2,2,2\n3,3,3\n")
    (tmp_path / "point.csv").write_text("x,y,z\n1,1,1\n1,1,1\n1,1,1\n1,1,1\n")
    np.savez(tmp_path / "nooff.npz", vertices=np.zeros((4, 3)))
    np.savez(tmp_path / "badoff.npz", vertices=np.zeros((4, 3)), offsets=np.array([0, 9]))
    cube = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)
    twice = np.vstack([cube, cube + 2])
    twice[9, 1] = np.nan                                       # a NaN in the second cell
    np.savez(tmp_path / "nancell.npz", vertices=twice, offsets=np.array([0, 8, 16]))
    np.savez(tmp_path / "nocells.npz", vertices=np.zeros((0, 3)), offsets=np.array([0]))
    (tmp_path / "notzip.npz").write_text("not a zip archive")
    (tmp_path / "afolder").mkdir()


@pytest.mark.parametrize("name,message", [
    ("open.stl", "open.stl is an open surface"),
    ("empty.stl", "empty.stl: the mesh holds no triangles"),
    ("cut.stl", "cut.stl: the header announces 12 triangles (684 bytes), the file has 200 bytes: truncated"),
    ("touching.stl", "touching.stl is not one closed surface: edges shared by more than two"),
    ("nan.csv", "nan.csv row 5: NaN"),
    ("neg.csv", "neg.csv row 3: x, y, z must be numbers"),
    ("cols.csv", "header must name columns x, y, z"),
    ("flat.csv", "flat.csv is flat"),
    ("line.csv", "line.csv is a line"),
    ("point.csv", "point.csv is a single point"),
    ("nooff.npz", "needs 'vertices' and 'offsets'"),
    ("badoff.npz", "'offsets' must rise from 0"),
    ("nancell.npz", "nancell.npz: cell 1 has NaN or infinite vertex coordinates"),
    ("nocells.npz", "nocells.npz holds no cells"),
    ("notzip.npz", "notzip.npz is not a cells file: not a .npz (zip) archive"),
    ("afolder", "afolder holds no meshes"),
    ("missing.stl", "no such file"),
])
def test_bad_input_one_line_exit_2(tmp_path, capsys, name, message):
    _bad(tmp_path)
    out, tables = tmp_path / "r.json", tmp_path / "tables"
    assert main(["descriptors", str(tmp_path / name), "--json", str(out), "--tables", str(tables)]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not out.exists() and not tables.exists()  # no empty folder left behind either


def test_unknown_descriptor_and_no_input(capsys):
    assert main(["descriptors", "x.stl", "--descriptors", "S,bogus"]) == 2
    assert "unknown descriptor 'bogus'" in capsys.readouterr().err
    assert main(["descriptors"]) == 2


def test_cells_written_by_mosaic_cut(tmp_path):
    from globalchart.report import read_report
    from mosaic3d import load_cells

    cells = tmp_path / "cut.npz"
    assert main(["cut", "--planes", "12", "--seed", "3", "--cells", str(cells), "--json",
                 str(tmp_path / "cut.json")]) == 0
    out = tmp_path / "d.json"
    assert main(["descriptors", "--cells", str(cells), "--json", str(out)]) == 0
    r = read_report(out)
    c = load_cells(cells)
    assert r.n_fragments == c.n_cells
    assert [f["f"] for f in r.extra["fragments"]] == c.f.tolist()
    assert [f["v"] for f in r.extra["fragments"]] == c.v.tolist()
    assert [f["volume"] for f in r.extra["fragments"]] == pytest.approx(c.volume.tolist(), rel=1e-9)
    assert r.f_mean == pytest.approx(read_report(tmp_path / "cut.json").f_mean)
    assert all(f["simple"] and f["poincare"] == 2 for f in r.extra["fragments"])
    assert isinstance(next(iter(r.histograms["y1"])), str)  # real-valued bins keep string keys


def test_sliver_cells_are_skipped_with_a_warning(tmp_path):
    cube = _solids.cube()
    sliver = cube * [1, 1, 1e-13]
    np.savez(tmp_path / "s.npz", vertices=np.vstack([cube, sliver]), offsets=np.array([0, 8, 16]))
    out = tmp_path / "r.json"
    assert main(["descriptors", "--cells", str(tmp_path / "s.npz"), "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    assert r["n_fragments"] == 1 and [f["name"] for f in r["fragments"]] == ["s.npz cell 0"]
    assert any("1 cell(s)" in w and "skipped" in w for w in r["warnings"])


def _rotated_box(shift):
    import trimesh

    R = trimesh.transformations.random_rotation_matrix(np.random.default_rng(1).random(3))
    b = trimesh.creation.box([1.0, 0.7, 0.4])
    b.apply_transform(R)
    b.apply_translation(shift)
    return b


def _write_obj(path, mesh, fmt):
    with open(path, "w") as fh:
        for v in mesh.vertices:
            fh.write("v " + " ".join(fmt % c for c in v) + "\n")
        for t in mesh.faces:
            fh.write("f %d %d %d\n" % tuple(t + 1))


def test_a_convex_mesh_at_map_coordinates_is_convex(tmp_path, capsys):
    # a 1 x 0.7 x 0.4 m box at UTM coordinates, in double: its volume about the origin lost its digits
    _write_obj(tmp_path / "utm.obj", _rotated_box([500000.0, 5200000.0, 300.0]), "%.9f")
    assert main(["descriptors", str(tmp_path / "utm.obj"), "--tables", str(tmp_path / "t")]) == 0
    with open(next((tmp_path / "t").glob("*.csv"))) as fh:
        row = next(csv.DictReader(fh))
    assert (row["f"], row["v"]) == ("6", "8") and float(row["hull_excess"]) < 1e-6
    assert float(row["volume"]) == pytest.approx(0.28, rel=1e-6)
    assert "not convex" not in capsys.readouterr().err


def test_millimetres_of_a_rotated_box_read_as_its_six_faces(tmp_path, capsys):
    # photogrammetry writes metres with three decimals: the box's faces are flat to half a millimetre only
    _write_obj(tmp_path / "mm.obj", _rotated_box([0.0, 0.0, 0.0]), "%.3f")
    assert main(["descriptors", str(tmp_path / "mm.obj"), "--json", "-"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert (rep["f_mean"], rep["v_mean"]) == (6.0, 8.0)


def test_float32_at_map_coordinates_is_refused_naming_the_precision(tmp_path, capsys):
    # a 10 m boulder at UTM in a float32 STL: its corners are stored half a metre apart
    import trimesh

    b = trimesh.creation.box([10.0, 7.0, 4.0])
    b.apply_transform(trimesh.transformations.random_rotation_matrix(np.random.default_rng(1).random(3)))
    b.apply_translation([500000.0, 5200000.0, 300.0])
    b.export(tmp_path / "boulder.stl")
    assert main(["descriptors", str(tmp_path / "boulder.stl")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "float32" in err[0] and "local origin" in err[0]


def test_a_cavitys_inner_shell_is_no_fragment(tmp_path, capsys):
    # a CT scan of a fragment with a void: the void's inward-facing shell is a second body of the mesh
    import trimesh

    outer = trimesh.creation.box([1.0, 1.0, 1.0])
    inner = trimesh.creation.box([0.3, 0.3, 0.3])
    inner.invert()
    trimesh.util.concatenate([outer, inner]).export(tmp_path / "void.stl")
    assert main(["descriptors", str(tmp_path / "void.stl"), "--json", "-"]) == 0
    cap = capsys.readouterr()
    rep = json.loads(cap.out)
    assert rep["n_fragments"] == 1 and (rep["f_mean"], rep["v_mean"]) == (6.0, 8.0)
    assert "lies inside another body" in cap.err


def test_a_bad_vertex_row_is_named_by_its_line_in_the_file(tmp_path, capsys):
    path = tmp_path / "p.csv"
    path.write_text("x,y,z,fragment\n0,0,0,A\n1,0,0,A\n0,1,0,A\n0,0,1,A\n\n5,5,5,B\nfoo,5,6,B\n")
    assert main(["descriptors", str(path)]) == 2
    assert "row 8:" in capsys.readouterr().err          # the blank line counts, as an editor shows it


def test_a_folder_of_exported_meshes_is_read_as_its_meshes(tmp_path, capsys):
    # the step after `mosaic cut --export DIR`: DIR itself, whatever the mesh format
    exp = tmp_path / "exp"
    assert main(["cut", "--planes", "15", "--seed", "2", "--export", str(exp), "--format", "obj",
                 "--limit", "6"]) == 0
    one, many = tmp_path / "one.json", tmp_path / "many.json"
    assert main(["descriptors", str(exp), "--json", str(one)]) == 0
    assert main(["descriptors", *sorted(str(p) for p in exp.glob("*.obj")), "--json", str(many)]) == 0
    import json

    a, b = json.loads(one.read_text()), json.loads(many.read_text())
    assert a["n_fragments"] == b["n_fragments"] == 6 and a["f_mean"] == b["f_mean"]


def test_exported_model_cells_are_not_called_non_convex_for_their_float32_rounding(tmp_path, capsys):
    # exact convex cells written as STL (float32): their hulls exceed the rounded meshes by ~1e-5 of
    # the volume, which is rounding, not a dent
    exp = tmp_path / "exp"
    assert main(["cut", "--planes", "25", "--seed", "2", "--export", str(exp), "--format", "stl",
                 "--limit", "400", "--pick", "first"]) == 0
    capsys.readouterr()
    tables = tmp_path / "t"
    assert main(["descriptors", str(exp), "--tables", str(tables)]) == 0
    assert "not convex" not in capsys.readouterr().err
    with open(next(tables.glob("*.csv"))) as fh:
        excess = [float(r["hull_excess"]) for r in csv.DictReader(fh)]
    assert max(excess) > 1e-6  # the old fixed threshold would have called them non-convex


def test_faces_split_by_rounding_noise_are_pointed_at_with_the_tolerance(tmp_path, capsys):
    # STL (float32) cells turned and rewritten as OBJ with many decimals: their faces' triangles are
    # no longer coplanar to the tolerance the decimals suggest, and f rises; the report says so
    exp = tmp_path / "exp"
    assert main(["cut", "--planes", "25", "--seed", "2", "--export", str(exp), "--format", "stl",
                 "--limit", "60", "--pick", "first"]) == 0
    rot = tmp_path / "rot"
    rot.mkdir()
    rng = np.random.default_rng(3)
    for f in sorted(exp.glob("*.stl")):
        m = trimesh.load(f)
        m.apply_transform(trimesh.transformations.random_rotation_matrix(rng.random(3)))
        m.apply_scale(37.5)
        m.export(rot / (f.stem + ".obj"))
    capsys.readouterr()
    assert main(["descriptors", str(exp)]) == 0
    assert "within 1° of flat" not in capsys.readouterr().err
    assert main(["descriptors", str(rot)]) == 0
    err = capsys.readouterr().err
    assert "within 1° of flat" in err and "--tol" in err
