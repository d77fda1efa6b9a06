"""Every command refuses, before any work, an output that would overwrite one of its inputs or another output.

Each refusal is one line on stderr and exit status 2, and leaves the folder as it was: every input's
bytes unchanged, no file and no folder added.
"""

import os
import shutil

import numpy as np
import pytest

from mosaicrun.cli import main


def _snapshot(folder):
    """Every path under ``folder`` with the bytes of the files (links as their targets' paths)."""
    out = {}
    for p in sorted(folder.rglob("*")):
        if p.is_symlink():
            out[p] = ("link", os.readlink(p))
        elif p.is_file():
            out[p] = p.read_bytes()
        else:
            out[p] = "folder"
    return out


def _refused(argv, folder, match, capsys):
    before = _snapshot(folder)
    assert main([str(a) for a in argv]) == 2
    err = capsys.readouterr().err
    assert match in err, err
    assert len(err.strip().splitlines()) == 1, err
    assert _snapshot(folder) == before   # the inputs' bytes, and nothing left behind


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """Inputs made once: a cells file, a mesh, a field CSV, a DEM sample (copied into each test's folder)."""
    from dem.sample import prepare_sample
    from mosaic3d import cut_model, save_cells

    d = tmp_path_factory.mktemp("inputs")
    cells = cut_model(8, rng=0, keep="all")
    save_cells(cells, d / "c.npz")
    cells.to_trimesh(0).export(str(d / "m.stl"))
    rng = np.random.default_rng(0)
    f = rng.integers(4, 9, 60)
    rows = ["m,f,v"] + [f"{m:.6g},{a},{2 * a - 4}" for m, a in zip(rng.uniform(1e-4, 1e-2, 60), f)]
    (d / "g.csv").write_text("\n".join(rows) + "\n")
    prepare_sample(60, dim=2, rng=0).save(d / "s.npz")
    return d


@pytest.fixture()
def work(made, tmp_path, monkeypatch):
    for p in made.iterdir():
        shutil.copy(p, tmp_path / p.name)
    monkeypatch.chdir(tmp_path)
    return tmp_path


# ---- an output on top of an input ---------------------------------------------------------------

@pytest.mark.parametrize("argv, match", [
    (["dem", "--sample", "s.npz", "--steps", "5", "--json", "s.npz"], "--json s.npz is the --sample input"),
    (["dem", "--sample", "s.npz", "--steps", "5", "--save-sample", "s.npz"], "is the --sample input"),
    (["dem", "--sample", "s.npz", "--steps", "5", "--overlay", "link.png"], "--overlay link.png is the --sample"),
    (["descriptors", "m.stl", "--json", "m.stl"], "--json m.stl is the input itself"),
    (["descriptors", "--cells", "c.npz", "--json", "c.npz"], "--json c.npz is the --cells input"),
    (["descriptors", "m.stl", "--plot", "link.png"], "--plot link.png is the input itself"),
    (["descriptors", "fragments.csv", "--tables", "."], "would write fragments.csv over the input"),
    (["fit", "g.csv", "--json", "g.csv"], "--json g.csv is the input itself"),
    (["fit", "g.csv", "--json", "hard.csv"], "--json hard.csv is the input itself"),
    (["chart", "r.png", "--out", "r.png"], "--out r.png is the input itself"),
])
def test_an_output_on_an_input_is_refused_before_any_work(work, capsys, argv, match):
    (work / "r.png").write_text('{"kind": "planar"}')   # a report whatever its name
    os.link(work / "g.csv", work / "hard.csv")
    target = "s.npz" if argv[0] == "dem" else "m.stl"
    os.symlink(target, work / "link.png")              # through a link, the input itself
    shutil.copy(work / "g.csv", work / "fragments.csv")
    _refused(argv, work, match, capsys)


def test_analyze_and_sphere_refuse_an_output_on_the_area_or_the_map(work, samples, capsys):
    kb = samples / "kb11"
    shutil.copy(kb / "KB11_traces.geojson", work / "t.geojson")
    shutil.copy(kb / "KB11_area.geojson", work / "a.geojson")
    _refused(["analyze", "t.geojson", "--area", "a.geojson", "--json", "a.geojson"], work,
             "--json a.geojson is the --area input", capsys)
    _refused(["sphere", "t.geojson", "--sphere-radius", "1000", "--area", "a.geojson", "--json", "a.geojson"],
             work, "--json a.geojson is the --area input", capsys)
    shutil.copy(samples / "pb2002" / "PB2002_plates.dig.txt", work / "p.dig.txt")
    _refused(["sphere", "p.dig.txt", "--json", "./p.dig.txt"], work, "--json p.dig.txt is the input itself", capsys)


# ---- two outputs on one file --------------------------------------------------------------------

@pytest.mark.parametrize("argv, match", [
    (["dem", "--particles", "30", "--steps", "5", "--save-sample", "x.npz", "--json", "x.npz"], "both name x.npz"),
    (["dem", "--particles", "30", "--steps", "5", "--json", "lmp/in.bpm", "--lammps", "lmp"],
     "one of the files --lammps writes into lmp"),
    (["dem", "--particles", "30", "--steps", "5", "--tables", "t", "--json", "t/nodes.csv"],
     "one of the files --tables writes into t"),
    (["descriptors", "--cells", "c.npz", "--plot", "p.png", "--class-plot", "p.png"], "both name p.png"),
    (["descriptors", "--cells", "c.npz", "--json", "tb/fragments.csv", "--tables", "tb"],
     "one of the files --tables writes into tb"),
    (["fit", "g.csv", "--plot", "q.png", "--chart", "q.png"], "both name q.png"),
    (["generator", "--dim", "2", "--limit", "1", "--out", "x.png", "--json", "x.png"], "both name x.png"),
    (["generator", "--dim", "2", "--limit", "1", "--store", "st", "--json", "st"], "a file and a folder"),
    (["cut", "--planes", "5", "--store", "st", "--json", "st"], "--json and --store both name st"),
    (["cut", "--planes", "5", "--export", "ex", "--json", "ex/fragment_000003.stl"],
     "one of the files --export writes into ex"),
    (["break", "--planes", "5", "--store", "st", "--json", "st/store.json"], "one of the files --store writes"),
    (["tessellate", "--kind", "columnar", "--n", "20", "--store", "st.npz", "--cells", "st.npz"],
     "a file and a folder"),
])
def test_two_outputs_on_one_file_are_refused_before_any_work(work, capsys, argv, match):
    _refused(argv, work, match, capsys)


def test_sweep_status_json_never_replaces_the_store_marker(work, capsys):
    assert main(["cut", "--planes", "4", "--store", "st"]) == 0
    capsys.readouterr()
    _refused(["sweep", "status", "st", "--json", "st/store.json"], work, "is the input itself", capsys)


# ---- a picture's format, from its suffix, checked before the work ------------------------------

@pytest.mark.parametrize("argv, match", [
    (["generator", "--dim", "2", "--limit", "1", "--out", "x.json", "--json", "gen.json"],
     "--out must end in .png, .jpg, .jpeg, .svg or .pdf; got 'x.json'"),
    (["fit", "g.csv", "--plot", "h.json"], "--plot must end in"),
    (["fit", "g.csv", "--chart", "e.pdf"], "--chart must end in .png or .svg; got 'e.pdf'"),
    (["descriptors", "m.stl", "--plot", "d.txt"], "--plot must end in"),
    (["descriptors", "m.stl", "--class-plot", "c"], "--class-plot must end in"),
])
def test_a_picture_with_a_suffix_matplotlib_cannot_write_is_refused_before_any_work(work, capsys, argv, match):
    _refused(argv, work, match, capsys)


def test_dem_lammps_on_a_file_is_refused_before_the_sample_is_made_or_saved(work, capsys):
    (work / "lmp").write_text("not a folder\n")
    # 3000 particles: seconds of sample preparation the refusal must not wait for
    _refused(["dem", "--particles", "3000", "--steps", "10", "--save-sample", "newdir/s.npz", "--lammps", "lmp"],
             work, "cannot write --lammps lmp: it is a file, not a folder", capsys)


def test_write_lammps_names_a_file_in_the_way_in_one_line(tmp_path):
    from dem.lammps import write_lammps
    from dem.sample import lattice_sample
    from globalchart.errors import MosaicInputError

    (tmp_path / "f").write_text("x")
    with pytest.raises(MosaicInputError, match="it is a file, not a folder"):
        write_lammps(lattice_sample("fcc", (2, 2, 2)), tmp_path / "f", strain=[0.01] * 3, steps=10)
    assert [p.name for p in write_lammps(lattice_sample("fcc", (2, 2, 2)), tmp_path / "new" / "d",
                                         strain=[0.01] * 3, steps=10)] == ["data.bpm", "in.bpm"]


def test_a_folder_runs_report_never_replaces_the_store_beside_it(tmp_path, capsys):
    # store.png's report is store.json: in the store's own folder it would replace the store's marker
    from PIL import Image

    from mosaic2d.synthetic import render, voronoi

    imgs = tmp_path / "imgs"
    imgs.mkdir()
    Image.fromarray(render(voronoi(30, rng=1), px_per_unit=150, line_width=3, rng=1)).save(imgs / "store.png")
    out = tmp_path / "out"
    _refused(["analyze", imgs, "--json", out, "--store", out, "--bootstrap", "0"], tmp_path,
             "--json " + str(out / "store.json") + " is one of the files --store writes into", capsys)
    assert main(["analyze", str(imgs), "--json", str(tmp_path / "rep"), "--store", str(out), "--bootstrap", "0"]) == 0
