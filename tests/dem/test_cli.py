"""The `mosaic dem` command: a small run, and one line + exit 2 on bad input."""

import json

import pytest

from mosaicrun.cli import main


def test_dem_command_writes_report_and_overlay(tmp_path, capsys):
    out, pic = tmp_path / "d.json", tmp_path / "d.png"
    rc = main(["dem", "--particles", "300", "--strain", "0.005", "0.005", "--loading", "fast", "--steps", "2000",
               "--seed", "1",
               "--json", str(out), "--overlay", str(pic)])
    assert rc == 0
    rep = json.loads(out.read_text())
    assert rep["kind"] == "planar" and rep["pattern"] in ("primitive", "voronoi")
    assert rep["params"]["particles"] == 300 and rep["params"]["seed"] == 1
    assert rep["params"]["drag"] == 30.0 and rep["params"]["steps"] == 2000
    assert pic.stat().st_size > 1000


@pytest.mark.parametrize("argv, msg", [
    (["--kn", "-5"], "stiffness kn must be a positive"),
    (["--young", "-1"], "young must be a positive"),
    (["--dt", "0.5"], "stability limit"),
    (["--strain", "-1.5", "0.0"], "invert the box"),
    (["--strain", "0.01"], "needs 2 values"),
    (["--particles", "0"], "positive integer"),
    (["--straight-tol", "200"], "--straight-tol must be in [0, 90)"),
    (["--seed=-1"], "argument --seed: expected a whole number ≥ 0"),
    (["--lammps", "lmp", "--softening", "0.5"], "no softening bonds"),
    (["--particles", "100000000"], "what one machine holds"),
    (["--max-work", "100"], "particle-steps, ~"),
    (["--dim", "3", "--slab", "0.3"], "thinner than a particle's radius"),
])
def test_dem_bad_input_one_line_exit_2(argv, msg, capsys, tmp_path):
    rc = main(["dem", "--particles", "30", "--steps", "5"] + argv)
    err = capsys.readouterr().err
    assert rc == 2
    assert msg in err and err.count("\n") == 1


@pytest.mark.parametrize("dim, argv, why", [
    # glue far weaker than the load: every bond breaks, the pieces are single particles
    (2, ["--strain", "0.005", "0.005", "--tresca", "1e-6"], "crushed to debris"),
    (3, ["--strain", "0.005", "0.005", "0.005", "--tresca", "1e-6"], "crushed to debris"),
    # a strain far below the glue's failure strain: one intact piece
    (2, ["--strain", "1e-5", "1e-5"], "not fractured into pieces"),
])
def test_a_run_without_a_mosaic_still_reports_it(tmp_path, capsys, dim, argv, why):
    out, pic = tmp_path / "d.json", tmp_path / "d.png"
    rc = main(["dem", "--dim", str(dim), "--particles", "200", "--steps", "200", "--seed", "2",
               "--json", str(out), "--overlay", str(pic)] + argv)
    assert rc == 0
    rep = json.loads(out.read_text())
    assert rep.get("pattern") is None and rep["no_mosaic"].startswith(why)
    assert any(w.startswith(why) for w in rep["warnings"])
    broken = rep["broken_fraction"]
    assert (broken == 1.0) if why.startswith("crushed") else (broken == 0.0)
    assert len(rep["history"]) > 0 and pic.stat().st_size > 1000


@pytest.mark.parametrize("argv, why", [
    # tension along x alone: parallel cracks, pieces that are strips, cracks that never meet
    (["--particles", "400", "--strain", "0.006", "0", "--seed", "1"], "no crack mosaic to measure"),
    # a light hydrostatic strain: one or two cells of a mosaic, no evidence for a pattern
    (["--particles", "400", "--strain", "0.0018", "0.0018", "--seed", "2"], "too few cells"),
])
def test_a_2d_run_that_broke_without_a_readable_mosaic_still_reports_it(tmp_path, capsys, argv, why):
    out = tmp_path / "d.json"
    assert main(["dem", "--dim", "2", "--json", str(out)] + argv) == 0
    rep = json.loads(out.read_text())
    assert rep.get("pattern") is None and rep["no_mosaic"].startswith(why)
    assert 0 < rep["broken_fraction"] < 1 and rep["fragments"] >= 2 and len(rep["history"]) > 0


@pytest.mark.parametrize("edit, msg", [
    (lambda z: z["bonds"].__setitem__((0, 0), 10**6), "'bonds' must pair two different particles"),
    (lambda z: z.__setitem__("radius", z["radius"][:-1]), "one radius per particle"),
    (lambda z: z["x"].__setitem__((0, 0), float("nan")), "'x' must hold finite numbers"),
    (lambda z: z.__setitem__("box", -z["box"]), "must be positive"),
])
def test_a_damaged_sample_file_is_one_line(tmp_path, capsys, edit, msg):
    import numpy as np

    good = tmp_path / "s.npz"
    assert main(["dem", "--particles", "60", "--steps", "5", "--save-sample", str(good)]) == 0
    z = {k: v.copy() for k, v in np.load(good).items()}
    edit(z)
    np.savez(tmp_path / "bad.npz", **z)
    capsys.readouterr()
    assert main(["dem", "--sample", str(tmp_path / "bad.npz"), "--steps", "5"]) == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1


def test_no_mosaic_names_the_tables_left_from_an_earlier_run(tmp_path, capsys):
    tables = tmp_path / "tables"
    tables.mkdir()
    (tables / "nodes.csv").write_text("x,y\n")          # an earlier run's table, not this one's
    rc = main(["dem", "--dim", "2", "--particles", "200", "--steps", "200", "--seed", "2",
               "--strain", "1e-5", "1e-5", "--json", str(tmp_path / "d.json"), "--tables", str(tables)])
    assert rc == 0
    err = capsys.readouterr().err
    assert f"no tables written to {tables} (nodes.csv there is from an earlier run)" in err
    assert sorted(p.name for p in tables.iterdir()) == ["nodes.csv"]


def test_strains_in_scientific_notation_are_numbers(tmp_path):
    # '-5e-3' once read as an unknown option: pure shear written the way papers write it
    out = tmp_path / "d.json"
    assert main(["dem", "--particles", "150", "--steps", "50", "--strain", "5e-3", "-5e-3", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["params"]["strain"] == [0.005, -0.005]


def test_damaged_samples_and_3d_tables_are_one_line(tmp_path, capsys):
    good = tmp_path / "s.npz"
    assert main(["dem", "--particles", "150", "--steps", "10", "--save-sample", str(good),
                 "--json", str(tmp_path / "d.json")]) == 0
    cut = tmp_path / "cut.npz"
    cut.write_bytes(good.read_bytes()[:2000])
    for argv, msg in ((["--sample", str(cut)], "not a .npz archive"),
                      (["--dim", "3", "--tables", str(tmp_path / "t")], "--tables writes a 2D run's")):
        capsys.readouterr()
        assert main(["dem"] + argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and msg in err[0]
    assert not (tmp_path / "t").exists()


def test_a_smaller_dt_keeps_the_protocols_rate_in_time(tmp_path):
    # --dt alone used to keep the step count, so a smaller step loaded the sample faster in time
    import json

    from mosaicrun.cli import main

    outs = []
    for dt in ("1e-3", "5e-4"):
        out = tmp_path / f"d{dt}.json"
        assert main(["dem", "--dim", "2", "--particles", "200", "--strain", "0.004", "0.004", "--seed", "1",
                     "--dt", dt, "--json", str(out)]) == 0
        outs.append(json.loads(out.read_text())["params"])
    assert outs[1]["steps"] == 2 * outs[0]["steps"]
    assert outs[0]["steps"] * outs[0]["dt"] == outs[1]["steps"] * outs[1]["dt"]


@pytest.mark.parametrize("dim, n, least", [(2, 3, 10), (2, 5, 10), (2, 9, 10), (3, 20, 30)])
def test_too_few_particles_are_refused_up_front_with_the_number(capsys, dim, n, least):
    # 3 once gave "compaction stopped at 2.00 contacts per particle", 5 (in tension) "use smaller
    # compressive strains": neither said that the sample was too small, nor how large it must be
    rc = main(["dem", "--dim", str(dim), "--particles", str(n)])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1
    assert f"a {dim}D run needs at least {least} particles; got {n}" in err and f"--particles {least}" in err
    assert "compressive" not in err and "compaction" not in err


def test_the_minimum_is_what_a_run_needs():
    # the box of a prepared sample must be twice the interaction range (2 x (largest diameter + skin))
    from dem.sample import MIN_PARTICLES, prepare_sample
    from dem.simulation import DEMConfig

    skin = DEMConfig().skin
    for dim in (2, 3):
        for seed in range(4):
            s = prepare_sample(MIN_PARTICLES[dim], dim=dim, rng=seed)
            assert s.box.min() >= 2 * (2 * s.radius.max() + skin)


def test_a_saved_sample_of_too_few_particles_is_named_as_such(tmp_path, capsys):
    from dem.sample import prepare_sample

    small = tmp_path / "small.npz"
    prepare_sample(8, dim=2, rng=2).save(small)      # 2.62 across, under the 2.69 its radii need
    assert main(["dem", "--sample", str(small), "--steps", "10"]) == 2
    err = capsys.readouterr().err
    assert "8 particles are too few for a periodic 2D run; use a sample of at least 10" in err
    assert "compressive" not in err and err.count("\n") == 1


def test_a_compressed_box_below_the_interaction_range_blames_the_compression(capsys):
    assert main(["dem", "--particles", "10", "--strain", "-0.2", "-0.2", "--steps", "20"]) == 2
    err = capsys.readouterr().err
    assert "the compressive strain has shrunk the box" in err and err.count("\n") == 1


def test_a_missing_sample_file_is_said_not_to_exist(tmp_path, capsys):
    gone = tmp_path / "gone.npz"
    assert main(["dem", "--sample", str(gone)]) == 2
    err = capsys.readouterr().err
    assert f"cannot read sample {gone}: it does not exist" in err and "truncated" not in err


@pytest.mark.parametrize("argv, msg", [
    (["--strain", "0", "0", "--until-strain", "0.01"], "but every --strain is zero"),
    (["--until-strain", "-0.01"], "--until-strain must be a positive finite strain; got -0.01"),
    (["--until-strain", "inf"], "--until-strain must be a positive finite strain; got inf"),
])
def test_until_strain_says_which_value_is_wrong(capsys, argv, msg):
    assert main(["dem", "--particles", "30"] + argv) == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1


def test_a_run_broken_throughout_is_not_told_to_strain_further(tmp_path):
    # 1 % in 300 steps (53x the default rate) breaks 80 % of the bonds and leaves one 8-particle piece
    # in debris: it was "not fractured into pieces ... strain it further"
    out = tmp_path / "d.json"
    assert main(["dem", "--dim", "3", "--particles", "400", "--strain", "0.01", "0.01", "0.01", "--steps", "300",
                 "--json", str(out)]) == 0
    rep = json.loads(out.read_text())
    assert rep["broken_fraction"] > 0.7
    why = rep["no_mosaic"]
    assert why.startswith("crushed") and "strain it further" not in why and "not fractured" not in why
    assert "53x the default loading rate" in why and "load it more slowly" in why


def test_the_advice_fits_the_damage():
    import numpy as np

    from dem.run import _no_mosaic, fracture_advice

    light = fracture_advice(0.1, [0.005, 0.005], 8000, 1e-3)
    assert "strain it further" in light
    fast = fracture_advice(0.9, [0.01, 0.01], 300, 1e-3)
    assert "strain it further" not in fast and "load it more slowly" in fast
    slow = fracture_advice(0.9, [0.05, 0.05], 80000, 1e-3)
    assert "strain it less" in slow and "more slowly" not in slow
    sizes = np.array([8] + [1] * 392)
    assert _no_mosaic(sizes, 8, fast).startswith("crushed: one fragment of 8 particles (2 %)")
    assert _no_mosaic(np.array([390, 2, 1]), 8, light).startswith("not fractured into pieces")


def test_the_sample_preparation_shows_a_progress_bar_on_a_terminal(capsys, monkeypatch):
    import sys

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert main(["dem", "--particles", "200", "--steps", "10"]) == 0
    err = capsys.readouterr().err
    assert "\rsample: " in err and "/100 [" in err and "\rdem: " in err   # the sample's bar, then the steps'


def test_no_progress_bar_off_a_terminal(capsys):
    assert main(["dem", "--particles", "200", "--steps", "10"]) == 0
    assert "sample:" not in capsys.readouterr().err
