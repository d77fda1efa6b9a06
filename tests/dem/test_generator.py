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
    assert res["pattern"] in ("primitive", "voronoi", "unfractured")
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
