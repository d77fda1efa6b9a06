"""``mosaic analyze`` from the command line: outputs, folders, vector dispatch, bad input."""

import json

import numpy as np
import pytest
from PIL import Image

from mosaic2d.synthetic import render, voronoi
from mosaicrun.cli import main


@pytest.fixture(scope="module")
def photo(tmp_path_factory):
    d = tmp_path_factory.mktemp("img")
    img = render(voronoi(60, rng=11), px_per_unit=260, line_width=3, noise=0.02, rng=1)
    path = d / "cracks.png"
    Image.fromarray(img).save(path)
    return path


def test_image_outputs(photo, tmp_path, capsys):
    js, ov, tb = tmp_path / "r.json", tmp_path / "o.png", tmp_path / "tables"
    rc = main(["analyze", str(photo), "--json", str(js), "--overlay", str(ov), "--tables", str(tb),
               "--bootstrap", "100", "--seed", "3"])
    assert rc == 0
    rep = json.loads(js.read_text())
    for key in ("kind", "mode", "n_mean", "v_mean", "v_formula", "p", "h", "n_nodes", "n_cells", "n_regular",
                "n_irregular", "n_cells_total", "n_nodes_total", "histograms", "attractor", "params", "timings",
                "intervals", "image", "v_difference", "node_counts", "cell_areas"):
        assert key in rep, key
    assert rep["params"]["seed"] == 3 and rep["params"]["bootstrap"] == 100
    with Image.open(ov) as im:
        assert im.size[0] >= 260
    assert (tb / "nodes.csv").exists() and (tb / "cells.csv").exists()
    assert "n̄ =" in capsys.readouterr().out


@pytest.mark.parametrize("kind", ["image", "vector"])
def test_outputs_make_their_missing_folders(photo, tmp_path, capsys, kind):
    src = photo
    if kind == "vector":
        src = tmp_path / "cracks.csv"
        src.write_text("x1,y1,x2,y2\n0,2,4,2\n2,0,2,4\n0,0,4,0\n4,0,4,4\n4,4,0,4\n0,4,0,0\n")
    js, ov, tb = tmp_path / "a" / "b" / "r.json", tmp_path / "c" / "d" / "o.png", tmp_path / "e" / "f"
    assert main(["analyze", str(src), "--json", str(js), "--overlay", str(ov), "--tables", str(tb),
                 "--bootstrap", "0"]) == 0
    assert json.loads(js.read_text())["kind"] == "planar" and ov.stat().st_size > 0
    assert (tb / "cells.csv").exists()


@pytest.mark.parametrize("opt, name", [("--json", "r.json"), ("--overlay", "o.png"), ("--tables", "t")])
def test_an_output_under_a_file_is_refused_in_one_line_before_any_work(photo, tmp_path, capsys, opt, name):
    (tmp_path / "notes.txt").write_text("a file")
    assert main(["analyze", str(photo), opt, str(tmp_path / "notes.txt" / "sub" / name)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "notes.txt is a file, not a folder" in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_json_to_stdout(photo, capsys):
    assert main(["analyze", str(photo), "--json", "-", "--preset", "fast"]) == 0
    assert json.loads(capsys.readouterr().out)["params"]["preset"] == "fast"


def test_no_convex_is_recorded(photo, capsys):
    assert main(["analyze", str(photo), "--json", "-", "--preset", "fast", "--bootstrap", "0"]) == 0
    on = json.loads(capsys.readouterr().out)
    assert main(["analyze", str(photo), "--json", "-", "--preset", "fast", "--bootstrap", "0",
                 "--no-convex"]) == 0
    off = json.loads(capsys.readouterr().out)
    assert on["params"]["convex"] is True and off["params"]["convex"] is False
    assert on["params"]["graph_tol"]["convex_len"] > 0 == off["params"]["graph_tol"]["convex_len"]
    assert on["image"]["graph"]["convex_short_edges"] > 0 == off["image"]["graph"]["convex_short_edges"]


def test_folder(photo, tmp_path, capsys):
    folder = tmp_path / "many"
    folder.mkdir()
    (folder / "a.png").write_bytes(photo.read_bytes())
    with Image.open(photo) as im:
        Image.fromarray(255 - np.asarray(im)).save(folder / "b.png")
    (folder / "broken.png").write_bytes(b"not an image")
    out = tmp_path / "reports"
    # one image failed: exit 2 as the ensemble commands do, after every good report and the summary
    assert main(["analyze", str(folder), "--json", str(out), "--overlay", str(tmp_path / "ov")]) == 2
    summary = json.loads((out / "summary.json").read_text())
    assert summary["analyzed"] == 2 and summary["failed"][0]["file"] == "broken.png"
    assert (out / "a.json").exists() and (out / "b.json").exists() and (out / "summary.csv").exists()
    import csv

    lines = list(csv.DictReader((out / "summary.csv").read_text().splitlines()))
    assert len(lines) == 3                                                  # the skipped image has its row
    assert sum(r["reader"] == "graph" and r["error"] == "" for r in lines) == 2
    broken_row = [r for r in lines if r["file"] == "broken.png"][0]
    assert broken_row["n_mean"] == "" and broken_row["error"]
    # each image's warnings travel with its numbers
    assert all(r["warnings"] == " | ".join(json.loads((out / f"{r['file'][0]}.json").read_text())["warnings"])
               for r in lines if r["file"] != "broken.png")
    assert (tmp_path / "ov" / "a_overlay.png").exists()


def test_vector_map_through_the_cli(tmp_path, samples):
    # KB11 clipped to its area: fractopo's node counts, Y split from T by angle, all outputs written
    out = tmp_path / "kb11.json"
    args = ["analyze", str(samples / "kb11" / "KB11_traces.geojson"), "--area",
            str(samples / "kb11" / "KB11_area.geojson"), "--json", str(out), "--tables", str(tmp_path / "t"),
            "--overlay", str(tmp_path / "kb11.png"), "--bootstrap", "200"]
    assert main(args) == 0
    r = json.loads(out.read_text())
    assert r["topology_counts"] == {"I": 476, "K": 0, "Y": 826, "X": 268, "E": 114}
    net = r["network_node_counts"]
    assert net["Y_nodes"] + net["T_nodes"] == 826 and net["T_nodes"] > net["Y_nodes"] > 0
    assert r["intervals"]["n_mean"][0] <= r["n_mean"] <= r["intervals"]["n_mean"][1]
    assert (tmp_path / "t" / "nodes.csv").exists() and (tmp_path / "kb11.png").stat().st_size > 10_000


def test_dangles_option_keeps_the_whole_network(tmp_path, capsys):
    # a cross in a square frame and a crack ending inside a cell: pruned, only the X is a node
    f = tmp_path / "cracks.csv"
    f.write_text("x1,y1,x2,y2\n0,2,4,2\n2,0,2,4\n1,2,1,3\n0,0,4,0\n4,0,4,4\n4,4,0,4\n0,4,0,0\n")
    out = {}
    for how in ("prune", "keep"):
        assert main(["analyze", str(f), "--dangles", how, "--json", str(tmp_path / f"{how}.json")]) == 0
        out[how] = json.loads((tmp_path / f"{how}.json").read_text())
    assert out["prune"]["n_nodes"] == 1 and out["keep"]["n_nodes"] == 2
    assert "--dangles keep" in capsys.readouterr().err


def test_empty_vector_map_is_one_line(tmp_path, capsys):
    f = tmp_path / "traces.geojson"
    f.write_text('{"type": "FeatureCollection", "features": []}')
    assert main(["analyze", str(f), "--json", str(tmp_path / "r.json")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "traces.geojson" in err
    assert not (tmp_path / "r.json").exists()


def test_vector_map_refused_by_the_cap_correction_writes_nothing(tmp_path, capsys):
    # one crack, no cell: the cap correction refuses it, after the mosaic was built and before any output
    f = tmp_path / "one.geojson"
    f.write_text('{"type": "LineString", "coordinates": [[0, 0], [1, 1]]}')
    outs = [tmp_path / "r.json", tmp_path / "o.png", tmp_path / "t"]
    args = ["analyze", str(f), "--sphere-radius", "10", "--json", str(outs[0]), "--overlay", str(outs[1]),
            "--tables", str(outs[2])]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("mosaic: error:") and "\n" not in err
    assert not any(p.exists() for p in outs)


def test_vector_map_warnings_reach_the_terminal(tmp_path, capsys):
    segs = [[[i, 0], [i, 3]] for i in range(4)] + [[[0, i], [3, i]] for i in range(4)]
    feats = [{"type": "Feature", "properties": {}, "geometry": {"type": "LineString", "coordinates": c}}
             for c in segs]
    f = tmp_path / "lonlat.geojson"
    f.write_text(json.dumps({"type": "FeatureCollection", "features": feats,
                             "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:OGC:1.3:CRS84"}}}))
    assert main(["analyze", str(f), "--bootstrap", "0"]) == 0
    assert "lon/lat degrees distort" in capsys.readouterr().err


def _bad_files(tmp_path):
    ok = render(voronoi(30, rng=1), px_per_unit=120, line_width=3)
    Image.fromarray(ok).save(tmp_path / "full.png")
    data = (tmp_path / "full.png").read_bytes()
    files = {
        "unreadable": (b"this is not an image at all", "png"),
        "truncated": (data[: len(data) // 2], "png"),
        "empty": (b"", "png"),
    }
    out = {}
    for name, (raw, ext) in files.items():
        p = tmp_path / f"{name}.{ext}"
        p.write_bytes(raw)
        out[name] = p
    arrays = {"uniform": np.full((80, 80), 128, np.uint8), "tiny": ok[:8, :8],
              "single crack": np.pad(np.full((80, 3), 20, np.uint8), ((0, 0), (40, 37)), constant_values=220)}
    for name, arr in arrays.items():
        p = tmp_path / f"{name.replace(' ', '_')}.png"
        Image.fromarray(arr).save(p)
        out[name] = p
    big = tmp_path / "big.png"
    Image.new("L", (4000, 3000), 200).save(big)
    out["too large"] = big
    allcrack = tmp_path / "allcrack.png"
    Image.fromarray(np.ones((60, 60), np.uint8)).save(allcrack)
    out["all crack"] = allcrack
    return out


@pytest.mark.parametrize("case", ["unreadable", "truncated", "empty", "uniform", "tiny", "single crack",
                                  "too large", "all crack"])
def test_bad_input_one_line_exit_2_no_files(case, tmp_path, capsys):
    path = _bad_files(tmp_path)[case]
    outs = [tmp_path / "out.json", tmp_path / "out.png", tmp_path / "tab"]
    args = ["analyze", str(path), "--json", str(outs[0]), "--overlay", str(outs[1]), "--tables", str(outs[2])]
    if case == "too large":
        args += ["--max-megapixels", "10"]
    if case == "all crack":
        args += ["--mask"]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("mosaic: error:") and "\n" not in err
    if case == "too large":
        assert "limit of 10 megapixels" in err
    assert not any(p.exists() for p in outs)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out")]  # no temp leftovers


def test_options_of_other_inputs_are_not_silently_ignored(photo, tmp_path, capsys):
    area = tmp_path / "a.geojson"
    area.write_text('{"type": "Polygon", "coordinates": [[[0, 0], [9, 0], [9, 9], [0, 0]]]}')
    assert main(["analyze", str(photo), "--area", str(area)]) == 2
    assert "apply to vector maps" in capsys.readouterr().err
    assert main(["analyze", str(photo), "--store", str(tmp_path / "st"), "--bootstrap", "0"]) == 0
    assert "apply to a folder of images" in capsys.readouterr().err and not (tmp_path / "st").exists()


def test_demo_step(tmp_path):
    from mosaicrun.commands import analyze

    reports, pics = analyze.demo(tmp_path)
    rep = json.loads(reports[0].read_text())
    assert rep["p"] > 0.7 and rep["v_mean"] > 5
    assert pics[0].exists() and (tmp_path / "mudcrack_tables" / "cells.csv").exists()


def test_spherical_cap_reported_always_applied_when_it_matters(photo, tmp_path):
    base = tmp_path / "base.json"
    assert main(["analyze", str(photo), "--json", str(base), "--bootstrap", "100"]) == 0
    rep = json.loads(base.read_text())
    covered, whole = sum(rep["cell_areas"]), rep["map_area"]
    out = {}
    # a sphere so large the patch is flat, and one the whole image covers to 95% (a map larger than
    # its sphere is refused: test_a_map_larger_than_its_sphere_is_refused)
    radius_moon = (whole / (4 * np.pi * 0.95)) ** 0.5
    for name, radius in (("flat", 1e4 * covered ** 0.5), ("moon", radius_moon)):
        js = tmp_path / f"{name}.json"
        assert main(["analyze", str(photo), "--json", str(js), "--bootstrap", "100",
                     "--sphere-radius", str(radius)]) == 0
        out[name] = json.loads(js.read_text())
    flat, moon = out["flat"]["sphere_cap"], out["moon"]["sphere_cap"]
    assert moon["fraction_of_sphere"] == pytest.approx(covered / (4 * np.pi * radius_moon ** 2))
    assert not flat["applied"] and abs(flat["correction"]) < 1e-6
    assert out["flat"]["v_formula"] == pytest.approx(flat["v_formula_planar"])
    assert moon["correction"] < -0.1 and moon["applied"] == (abs(moon["correction"]) > moon["error"])
    expected = moon["v_formula_spherical"] if moon["applied"] else moon["v_formula_planar"]
    assert out["moon"]["v_formula"] == pytest.approx(expected)


def test_folder_resumes_from_store(photo, tmp_path, capsys):
    folder = tmp_path / "imgs"
    folder.mkdir()
    for k in range(3):
        (folder / f"c{k}.png").write_bytes(photo.read_bytes())
    store, out = tmp_path / "store", tmp_path / "reports"
    args = ["analyze", str(folder), "--json", str(out), "--store", str(store), "--bootstrap", "50"]
    assert main(args) == 0
    first = (out / "c1.json").read_text()
    assert main(args) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["tasks"] == {"reused": 3, "computed": 0, "failed": 0}
    assert (out / "c1.json").read_text() == first


def _grid_png(path, step):
    a = np.full((240, 240), 255, np.uint8)
    for x in range(step // 2, 240, step):
        a[:, x - 1:x + 2] = 0
        a[x - 1:x + 2, :] = 0
    Image.fromarray(a).save(path)


def test_folder_store_follows_the_files_content_and_rebuilds_removed_outputs(tmp_path, capsys):
    folder, store, out, ov, tb = (tmp_path / k for k in ("imgs", "store", "rep", "ov", "tb"))
    folder.mkdir()
    _grid_png(folder / "v0.png", 40)
    args = ["analyze", str(folder), "--json", str(out), "--overlay", str(ov), "--tables", str(tb),
            "--store", str(store), "--bootstrap", "0"]
    assert main(args) == 0
    first = json.loads((out / "v0.json").read_text())
    for p in [*ov.iterdir(), *(tb / "v0").iterdir()]:       # outputs removed by hand
        p.unlink()
    assert main(args) == 0
    assert json.loads((out / "summary.json").read_text())["tasks"]["reused"] == 1
    assert (ov / "v0_overlay.png").exists() and (tb / "v0" / "cells.csv").exists()
    _grid_png(folder / "v0.png", 60)                         # the same name, another image
    assert main(args) == 0
    again = json.loads((out / "v0.json").read_text())
    assert json.loads((out / "summary.json").read_text())["tasks"]["computed"] == 1
    assert again["n_cells"] < first["n_cells"]


def test_folder_images_sharing_a_stem_keep_their_own_reports(photo, tmp_path, capsys):
    folder, out = tmp_path / "imgs", tmp_path / "rep"
    folder.mkdir()
    (folder / "a.png").write_bytes(photo.read_bytes())
    _grid_png(folder / "a.tif", 40)
    assert main(["analyze", str(folder), "--json", str(out), "--bootstrap", "0"]) == 0
    grid = json.loads((out / "a_tif.json").read_text())
    assert (out / "a_png.json").exists() and (grid["n_mean"], grid["p"]) == (4.0, 1.0)
    # and the printed lines and labels say which file is which
    assert grid["label"] == "a.tif" and json.loads((out / "a_png.json").read_text())["label"] == "a.png"
    printed = capsys.readouterr().out
    assert "a.png: " in printed and "a.tif: " in printed


def test_overlay_in_the_input_folder_is_not_read_back_as_a_photo(photo, tmp_path, capsys):
    folder = tmp_path / "imgs"
    folder.mkdir()
    (folder / "a.png").write_bytes(photo.read_bytes())
    for _ in range(2):
        assert main(["analyze", str(folder), "--overlay", str(folder), "--bootstrap", "0"]) == 0
        assert "1 of 1 image(s) analyzed" in capsys.readouterr().out


@pytest.mark.parametrize("opt", ["--overlay", "--json"])
def test_an_output_that_is_the_input_is_refused(photo, tmp_path, capsys, opt):
    p = tmp_path / "photo.png"
    p.write_bytes(photo.read_bytes())
    assert main(["analyze", str(p), opt, str(p)]) == 2
    assert "is the input itself" in capsys.readouterr().err
    assert p.read_bytes() == photo.read_bytes()


def test_reader_lines(tmp_path, capsys):
    from mosaic2d.synthetic import square_lattice

    path = tmp_path / "grid.png"
    Image.fromarray(render(square_lattice(5, 4), px_per_unit=30, line_width=3)).save(path)
    ov = tmp_path / "o.png"
    assert main(["analyze", str(path), "--json", "-", "--bootstrap", "0", "--reader", "lines",
                 "--overlay", str(ov)]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["params"]["reader"] == "lines" and rep["image"]["graph"]["lines"]["cracks"] == 7
    assert (rep["n_mean"], rep["v_mean"], rep["p"]) == (4.0, 4.0, 1.0) and ov.exists()
    assert main(["analyze", str(path), "--json", "-", "--bootstrap", "0"]) == 0     # auto: crossings only
    assert json.loads(capsys.readouterr().out)["params"]["reader"] == "lines"
    assert main(["analyze", str(path), "--bootstrap", "0"]) == 0
    assert "read as straight cracks (100% of the junctions are crossings)" in capsys.readouterr().err
    assert main(["analyze", str(path), "--reader", "curves"]) == 2
    assert "invalid choice: 'curves'" in capsys.readouterr().err


def test_folder_counts_a_broken_link_as_skipped(photo, tmp_path, capsys):
    folder = tmp_path / "links"
    folder.mkdir()
    (folder / "a.png").write_bytes(photo.read_bytes())
    (folder / "gone.png").symlink_to(tmp_path / "nowhere.png")
    out = tmp_path / "reports"
    assert main(["analyze", str(folder), "--json", str(out), "--preset", "fast", "--bootstrap", "0"]) == 2
    cap = capsys.readouterr()
    assert "1 of 2 image(s) analyzed; 1 skipped" in cap.out
    assert "gone.png: skipped: a broken link" in cap.err
    rows = (out / "summary.csv").read_text().splitlines()[1:]
    assert [r.split(",")[0] for r in rows] == ["a.png", "gone.png"] and "broken link" in rows[1]


@pytest.mark.parametrize("store", [False, True])
def test_folder_with_a_failed_image_exits_non_zero_after_writing_the_rest(photo, tmp_path, capsys, store):
    folder, out = tmp_path / "imgs", tmp_path / "reports"
    folder.mkdir()
    (folder / "good.png").write_bytes(photo.read_bytes())
    (folder / "bad.png").write_bytes(b"x\n")
    args = ["analyze", str(folder), "--json", str(out), "--preset", "fast", "--bootstrap", "0"]
    if store:
        args += ["--store", str(tmp_path / "store")]
    for _ in range(1 + store):            # a rerun from the store fails the same way
        assert main(args) == 2
        cap = capsys.readouterr()
        assert "1 of 2 image(s) analyzed; 1 skipped" in cap.out and "good: n̄ =" in cap.out
        last = cap.err.strip().splitlines()[-1]
        assert last.startswith("mosaic: error: 1 of 2 images failed") and "bad.png" in last
        assert ("--store" in last) == store
        assert (out / "good.json").exists() and not (out / "bad.json").exists()
        summary = json.loads((out / "summary.json").read_text())
        assert summary["analyzed"] == 1 and [f["file"] for f in summary["failed"]] == ["bad.png"]
        assert (out / "summary.csv").read_text().count("\n") == 3
    (folder / "bad.png").unlink()
    assert main(args) == 0                # nothing failed: exit 0


def test_folder_interrupted_without_store_says_nothing_was_written(photo, tmp_path, capsys, monkeypatch):
    import mosaicrun.sweep

    def interrupted(*a, **k):
        raise KeyboardInterrupt  # Ctrl-C while the images are analysed

    monkeypatch.setattr(mosaicrun.sweep, "run_tasks", interrupted)
    folder = tmp_path / "many"
    folder.mkdir()
    (folder / "a.png").write_bytes(photo.read_bytes())
    out = tmp_path / "reports"
    assert main(["analyze", str(folder), "--json", str(out)]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "interrupted" in err[0] and "--store DIR" in err[0]
    assert list(out.iterdir()) == []                  # no report, no summary


@pytest.mark.parametrize("argv, message", [
    (["--scale", "2"], "--scale applies with --sphere-radius"),
    (["--snap", "5"], "merges too much of the map"),
])
def test_vector_options_that_cannot_apply_are_refused(tmp_path, capsys, argv, message):
    import shapely

    lines = [shapely.LineString([(i, 0), (i, 5)]) for i in range(6)] + \
        [shapely.LineString([(0, j), (5, j)]) for j in range(6)]
    path = tmp_path / "grid.wkt"
    path.write_text("\n".join(g.wkt for g in lines) + "\n")
    assert main(["analyze", str(path)] + argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_binary_gis_files_are_named(tmp_path, capsys):
    path = tmp_path / "faults.shp"
    path.write_bytes(b"\x00\x00\x27\x0a" + bytes(96))
    for cmd in (["analyze", str(path)], ["sphere", str(path)]):
        assert main(cmd) == 2
        err = capsys.readouterr().err
        assert ".shp files are not read" in err and "GeoJSON" in err


def test_a_nan_coordinate_is_one_line_without_library_warnings(tmp_path, capsys):
    path = tmp_path / "nan.wkt"
    path.write_text("LINESTRING (0 0, nan 1)\n")
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "NaN" in err[0] and "RuntimeWarning" not in err[0]


def test_a_map_larger_than_its_sphere_is_refused(photo, tmp_path, capsys):
    # its interior alone fit (0.72 of the sphere), the whole map was twice the sphere
    base = tmp_path / "base.json"
    assert main(["analyze", str(photo), "--json", str(base), "--bootstrap", "0"]) == 0
    whole = json.loads(base.read_text())["map_area"]
    r = (whole / (4 * np.pi * 2)) ** 0.5
    capsys.readouterr()
    assert main(["analyze", str(photo), "--sphere-radius", str(r), "--json", str(tmp_path / "x.json")]) == 2
    assert "covers 2 times the sphere" in capsys.readouterr().err and not (tmp_path / "x.json").exists()


def test_a_16_bit_label_image_given_as_a_mask_is_one_line(tmp_path, capsys):
    from skimage.measure import label

    img = render(voronoi(60, rng=11), px_per_unit=260, line_width=3)
    labels = tmp_path / "cells.png"
    Image.fromarray(label(img > 128, connectivity=1).astype(np.uint16)).save(labels)   # cells 1..N
    out = tmp_path / "r.json"
    assert main(["analyze", str(labels), "--mask", "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "looks like a label image" in err[0] and "without --mask" in err[0]
    assert "never meet" not in err[0] and not out.exists()


def test_a_snap_as_large_as_the_cells_of_a_traced_map_with_its_area_is_one_line(tmp_path, capsys):
    # a 5 x 5 grid of unit cells and its area: --snap 3 used to report n̄ = v̄ = 0 and exit 0
    def fc(geoms):
        return json.dumps({"type": "FeatureCollection", "crs": {"type": "name", "properties": {"name": "EPSG:3067"}},
                           "features": [{"type": "Feature", "properties": {}, "geometry": g} for g in geoms]})

    lines = [{"type": "LineString", "coordinates": [[i, 0], [i, 5]]} for i in range(6)] + \
        [{"type": "LineString", "coordinates": [[0, j], [5, j]]} for j in range(6)]
    (tmp_path / "t.geojson").write_text(fc(lines))
    (tmp_path / "a.geojson").write_text(fc([{"type": "Polygon", "coordinates": [[[0, 0], [5, 0], [5, 5], [0, 5],
                                                                                  [0, 0]]]}]))
    base = ["analyze", str(tmp_path / "t.geojson"), "--area", str(tmp_path / "a.geojson"), "--bootstrap", "0"]
    assert main(base + ["--snap", "0.3", "--json", "-"]) == 0
    assert json.loads(capsys.readouterr().out)["n_cells"] == 9
    out = tmp_path / "r.json"
    assert main(base + ["--snap", "3", "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "merges too much of the map" in err[0] and "smaller --snap" in err[0]
    assert not out.exists()


def test_a_gif_is_read_in_a_folder_as_it_is_alone(photo, tmp_path, capsys):
    # a GIF was analysed given alone but silently left out of a folder
    folder = tmp_path / "imgs"
    folder.mkdir()
    with Image.open(photo) as im:
        im.convert("L").save(folder / "cracks.gif")
        im.convert("L").save(folder / "upper.GIF")
    assert main(["analyze", str(folder / "cracks.gif"), "--json", "-", "--bootstrap", "0"]) == 0
    alone = json.loads(capsys.readouterr().out)
    out = tmp_path / "rep"
    assert main(["analyze", str(folder), "--json", str(out), "--bootstrap", "0"]) == 0
    assert "2 of 2 image(s) analyzed" in capsys.readouterr().out
    assert json.loads((out / "cracks.json").read_text())["n_mean"] == alone["n_mean"]
    assert (out / "upper.json").exists()


def test_two_outputs_that_would_overwrite_each_other_are_refused_before_any_work(photo, tmp_path, capsys):
    cases = [
        (["analyze", str(photo), "--json", str(tmp_path / "x"), "--overlay", str(tmp_path / "x")], "both name"),
        (["analyze", str(photo), "--json", str(tmp_path / "t" / "cells.csv"), "--tables", str(tmp_path / "t")],
         "one of the files --tables writes"),
        (["analyze", str(photo), "--json", str(tmp_path / "d"), "--tables", str(tmp_path / "d")],
         "a file and a folder"),
        (["cut", "--planes", "5", "--cells", str(tmp_path / "c.npz"), "--json", str(tmp_path / "c.npz")],
         "both name"),
    ]
    for args, message in cases:
        assert main(args) == 2
        err = capsys.readouterr().err
        assert message in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []  # nothing written, no folder made
    (tmp_path / "afile").write_text("x")
    # a '..' through a missing folder is read as meant, and the file on the way refused before the run
    assert main(["analyze", str(photo), "--json", str(tmp_path / "nd" / ".." / "afile" / "x.json")]) == 2
    assert "is a file, not a folder" in capsys.readouterr().err and not (tmp_path / "nd").exists()


def test_folder_names_never_collide():
    from pathlib import Path

    from mosaicrun.commands._analyze_folder import output_names as _output_names

    names = _output_names([Path("a.png"), Path("a.tif"), Path("a_png.png"), Path("b.png")])
    assert len(set(names.values())) == 4 and names[Path("b.png")] == "b" and names[Path("a.tif")] == "a_tif"


def test_file_and_folder_names_are_not_taken_for_each_other(photo, tmp_path, capsys):
    folder = tmp_path / "imgs"
    folder.mkdir()
    (folder / "a.png").write_bytes(photo.read_bytes())
    assert main(["analyze", str(folder), "--json", str(tmp_path / "out.json")]) == 2
    assert "looks like a file name" in capsys.readouterr().err and not (tmp_path / "out.json").exists()
    assert main(["analyze", str(photo), "--json", str(tmp_path / "d") + "/"]) == 2
    assert "names a folder; give a file name" in capsys.readouterr().err and not (tmp_path / "d").exists()


def test_a_folder_run_with_an_unusable_store_makes_no_output_folder(photo, tmp_path, capsys):
    folder = tmp_path / "imgs"
    folder.mkdir()
    (folder / "a.png").write_bytes(photo.read_bytes())
    (tmp_path / "afile").write_text("x")
    assert main(["analyze", str(folder), "--json", str(tmp_path / "rep"), "--store", str(tmp_path / "afile" / "st")]) == 2
    assert "is a file, not a folder" in capsys.readouterr().err and not (tmp_path / "rep").exists()


def test_a_folder_run_piped_into_head_writes_every_report_first(photo, tmp_path):
    # `mosaic analyze DIR --json out/ | head -1`: the reader leaves after the first line; the reports
    # and the summary were written between the lines, so the run stopped after two of them
    import shutil
    import subprocess
    import sys

    folder = tmp_path / "imgs"
    folder.mkdir()
    for k in range(4):
        shutil.copy(photo, folder / f"p{k}.png")
    out = tmp_path / "reports"
    cmd = (f"'{sys.executable}' -m mosaicrun analyze '{folder}' --json '{out}' --bootstrap 20 "
           "| head -c 1 > /dev/null")
    subprocess.run(["bash", "-c", cmd], check=True, timeout=300)
    assert sorted(p.name for p in out.glob("*.json")) == ["p0.json", "p1.json", "p2.json", "p3.json",
                                                          "summary.json"]
    assert json.loads((out / "summary.json").read_text())["analyzed"] == 4


@pytest.mark.parametrize("opt", [["--mask"], ["--reader", "lines"], ["--crack-width", "3"], ["--preset", "fast"],
                                 ["--cracks", "light"], ["--no-convex"]])
def test_image_options_on_a_vector_map_are_refused(tmp_path, capsys, opt):
    # they were ignored without a word: a user asking for --reader lines on traces believed they got it
    from pathlib import Path

    kb = Path(__file__).resolve().parents[2] / "samples" / "kb11"
    out = tmp_path / "r.json"
    assert main(["analyze", str(kb / "KB11_traces.geojson"), "--json", str(out)] + opt) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and opt[0] in err[0] and "vector maps" in err[0] and not out.exists()


@pytest.mark.parametrize("n, why", [("1", "at least 20"), ("5", "at least 20"), ("99999999999", "at most 1,000,000")])
def test_a_bootstrap_count_that_gives_no_interval_is_refused(photo, tmp_path, capsys, n, why):
    # one resample made a "95 % interval" [6.357, 6.357] that did not contain the estimate 5.571; a huge
    # count ran out of memory with advice about --preset
    out = tmp_path / "r.json"
    assert main(["analyze", str(photo), "--bootstrap", n, "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and why in err[0] and not out.exists()


def test_the_bootstrap_check_is_the_api_s_too():
    from globalchart.errors import MosaicValueError
    from mosaic2d.image import bootstrap_counts
    from mosaic2d.mosaic import bootstrap_intervals

    for f in (bootstrap_counts, bootstrap_intervals):
        with pytest.raises(MosaicValueError, match="at least 20"):
            f([3, 3, 2], [1, 1, 0], [6, 5], n_boot=3)
        assert f([3, 3, 2], [1, 1, 0], [6, 5], n_boot=20, rng=0)["v_mean"][0] >= 5


def test_a_folder_s_subfolders_are_named_not_read(photo, tmp_path, capsys):
    import shutil

    folder = tmp_path / "survey"
    (folder / "day2").mkdir(parents=True)
    shutil.copy(photo, folder / "a.png")
    shutil.copy(photo, folder / "day2" / "b.png")
    assert main(["analyze", str(folder), "--json", str(folder / "reports"), "--bootstrap", "0"]) == 0
    err = capsys.readouterr().err
    assert "1 subfolder(s)" in err and "day2" in err and "reports" not in err.split("subfolder")[1]


def test_a_forced_polarity_that_finds_no_network_says_so(tmp_path, capsys):
    # dark cracks read with --cracks light: "the cracks never meet", and not a word of the option
    img = render(voronoi(60, rng=11), px_per_unit=260, line_width=3, rng=1)
    path = tmp_path / "dark.png"
    Image.fromarray(img).save(path)
    assert main(["analyze", str(path), "--cracks", "light"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--cracks light was given" in err[0] and "--cracks auto" in err[0]


def test_json_to_stdout_keeps_the_summary_line_on_stderr(photo, capsys):
    assert main(["analyze", str(photo), "--json", "-", "--bootstrap", "0"]) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out)["kind"] == "planar" and "n̄ =" in cap.err
