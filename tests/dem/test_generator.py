"""The pattern generator: grid, stress → strain, run_point, the resumable driver and its picture."""

import json

import numpy as np
import pytest

from dem.generator import flinn_coordinates, grid, run_point, strain_for_stress, stress_coordinates


def test_grid_covers_both_leaves_with_mu1_at_least_mu2():
    pts = grid(3, 0.25)
    assert len(pts) == 2 * 49
    assert all(abs(p["mu2"]) <= abs(p["mu1"]) + 1e-12 for p in pts)
    assert {p["leaf"] for p in pts} == {1, -1}
    assert len(grid(3, 0.5)) == 2 * (2 * (5 + 3) + 1)  # per leaf, μ2 choices: μ1 = ±1: 5, ±0.5: 3, 0: 1


@pytest.mark.parametrize("mu1, mu2, leaf", [(1, 1, 1), (0.5, -0.25, 1), (-0.5, -0.25, -1), (1, 0, -1)])
def test_strains_give_the_stress_state(mu1, mu2, leaf):
    nu = 0.3
    e = strain_for_stress(mu1, mu2, leaf, poisson=nu, magnitude=0.01)
    # isotropic elasticity back: σ ∝ (1 − 2ν) ε + ν tr ε (up to the modulus)
    sig = (1 - 2 * nu) * e + nu * e.sum()
    sig = sig / np.max(np.abs(sig))
    s = leaf * np.array([1, mu1, mu2], float)
    np.testing.assert_allclose(sig, s / np.max(np.abs(s)), atol=1e-12)
    assert np.max(np.abs(e)) == pytest.approx(0.01)


def test_stress_and_flinn_coordinates():
    assert stress_coordinates(1, 1, 1) == (1.0, 0.0)
    sv, sd = stress_coordinates(-0.5, -0.25, 1)
    assert sv == pytest.approx(0.25 / 3) and sd == pytest.approx(1 - 0.25 / 3)
    fx, fy = flinn_coordinates([0.02, 0.01, 0.01])
    assert fx > 0 and fy == pytest.approx(0.0)


def test_generator_command_resumes_from_store(tmp_path, monkeypatch):
    from mosaicrun.cli import main

    store, out, pic = tmp_path / "store", tmp_path / "g.json", tmp_path / "g.png"
    argv = ["generator", "--dim", "2", "--particles", "150", "--steps", "600", "--limit", "2",
            "--store", str(store), "--json", str(out), "--out", str(pic), "--magnitude", "0.006"]
    assert main(argv) == 0
    first = json.loads(out.read_text())
    assert len(first["points"]) == 2 and pic.stat().st_size > 1000
    assert first["tasks"] == {"reused": 0, "computed": 2, "failed": 0}
    assert main(argv) == 0
    again = json.loads(out.read_text())
    assert again["tasks"] == {"reused": 2, "computed": 0, "failed": 0}   # nothing recomputed
    assert again["points"] == first["points"]


def test_run_point_is_picklable_and_reports_pattern():
    import pickle

    assert pickle.loads(pickle.dumps(run_point)) is run_point
    res = run_point({"dim": 2, "mu1": 1.0, "mu2": 0.0, "leaf": 1, "particles": 150, "steps": 600,
                     "magnitude": 0.006}, 1)
    assert res["pattern"] in ("primitive", "voronoi", "undecided")
    json.dumps(res)


def test_undecided_points_are_kept_counted_and_drawn(tmp_path, capsys):
    # weak strains: the runs leave no pattern; the sweep records them as undecided and still finishes
    from mosaicrun.cli import main

    out, pic = tmp_path / "g.json", tmp_path / "g.png"
    assert main(["generator", "--dim", "2", "--step", "1", "--particles", "200", "--magnitude", "0.002",
                 "--steps", "800", "--limit", "2", "--json", str(out), "--out", str(pic)]) == 0
    rec = json.loads(out.read_text())
    assert rec["patterns"] == {"undecided": 2} and all(p["undecided"] for p in rec["points"])
    assert pic.stat().st_size > 10_000 and "undecided 2" in capsys.readouterr().out
    assert main(["generator", "--dim", "2", "--particles", "1", "--limit", "1"]) == 2


def test_too_few_particles_are_refused_before_any_point_runs(tmp_path, capsys):
    # --particles 3 ran every point, each failing to compact, and printed "2 runs: unfractured 2"
    from mosaicrun.cli import main

    store = tmp_path / "store"
    assert main(["generator", "--dim", "2", "--step", "1", "--particles", "3", "--store", str(store)]) == 2
    err = capsys.readouterr().err
    assert "a 2D run needs at least 10 particles; got 3" in err and err.count("\n") == 1
    assert not store.exists()          # refused before the sweep started


def test_points_whose_run_failed_count_as_failed(tmp_path, capsys):
    # a strong compression of a small sample shrinks the box below the interaction range: those runs
    # fail (as `mosaic dem` fails them), so the sweep is no success and a rerun retries only them
    from mosaicrun.cli import main

    store = tmp_path / "store"
    argv = ["generator", "--dim", "2", "--step", "1", "--particles", "10", "--magnitude", "0.3", "--steps", "50",
            "--store", str(store), "--json", str(tmp_path / "g.json")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "5 of 6 DEM runs failed, the first with: the compressive strain has shrunk the box" in err
    assert not (tmp_path / "g.json").exists()
    assert len(list((store / "tasks").glob("*.failed.json"))) == 5   # retried by a rerun, not reused


def test_run_point_raises_where_the_run_fails():
    from globalchart.errors import MosaicError

    with pytest.raises(MosaicError, match="compressive strain has shrunk the box"):
        run_point({"dim": 2, "mu1": 1.0, "mu2": 0.0, "leaf": -1, "particles": 10, "steps": 50,
                   "magnitude": 0.3}, 1)
