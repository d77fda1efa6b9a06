"""Sampling biases and the fit: field CSVs, histograms, A0 collapse, recovery of known biases."""

import numpy as np
import pytest

from globalchart.errors import MosaicInputError
from mosaic3d.biases import collapse_small_faces, mass_filter
from mosaic3d.fit import (BINS, density_histogram, fit_model, model_polyhedra, prepare_model, r_squared,
                          read_field_csv, synthetic_field)
from mosaic3d.polyhedra import from_cells


def test_read_field_csv_any_subset(tmp_path):
    path = tmp_path / "field.csv"
    path.write_text("m,y1,S,U\n12.5,0.5,3,4\n3.25,0.25,2,2\n")
    d = read_field_csv(path)
    assert sorted(d) == ["S", "U", "m", "y1"]
    assert d["m"].tolist() == [12.5, 3.25] and d["S"].dtype.kind == "i"


@pytest.mark.parametrize("text,message", [
    ("m,q\n1,2\n", "unknown column 'q'"),
    ("m,f\n1,6\n2,\n", "row 3: missing value in column f"),
    ("m,f\n-1,6\n", "row 2: column m must be positive"),
    ("f,v\n6.5,8\n", "row 2: column f must be an integer ≥ 4"),
    ("f,v\n6,8\n4,10\n", "row 3: f = 4, v = 10 is no polyhedron"),
    ("v,f\n4,6\n", "row 2: f = 6, v = 4 is no polyhedron"),
    ("y1\n1.5\n", "row 2: column y1 must be in \\(0, 1\\]"),
    ("S\nabc\n", "row 2: column S must be a number"),
    ("m,f\n1\n", "row 2: expected 2 values, got 1"),
    ("", "empty"),
    ("m,f\n", "no data rows"),
])
def test_read_field_csv_bad(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(MosaicInputError, match=message):
        read_field_csv(path)


def test_histograms_and_r2():
    rng = np.random.default_rng(0)
    for name in BINS:
        vals = {"m": rng.lognormal(0, 1, 300), "y1": rng.random(300), "y2": rng.random(300)}.get(
            name, rng.integers(4, 12, 300))
        h = density_histogram(name, vals)
        assert h.sum() == pytest.approx(1.0) and len(h) == len(BINS[name]) - 1
    h = density_histogram("S", [2, 3, 3, 4])
    assert r_squared(h, h) == 1.0 and r_squared(h, np.roll(h, 1)) < 0.5
    assert mass_filter([0.1, 0.01], 0.05).tolist() == [True, False]


@pytest.fixture(scope="module")
def cut_cells():
    from mosaic3d import cut_model

    return from_cells(cut_model(30, rng=7))


def test_collapse_keeps_euler_and_makes_non_simple(cut_cells):
    p = cut_cells
    exact = collapse_small_faces(p, 0.0)
    assert np.array_equal(exact["f"], p.n_faces) and np.array_equal(exact["v"], p.n_vertices)
    assert exact["simple"].all()
    changed = []
    for a0 in (0.05, 0.2, 0.5):
        seen = collapse_small_faces(p, a0)
        assert np.array_equal(seen["v"] - seen["edges"] + seen["f"], np.full(len(p), 2))
        assert (seen["f"] <= p.n_faces).all() and (seen["v"] <= p.n_vertices).all()
        assert (seen["f"] >= 4).all() and (seen["v"] >= 4).all()
        changed.append((seen["f"] < p.n_faces).mean())
    assert changed[0] > 0.1 and changed == sorted(changed)  # more fragments change as A0 grows
    assert (seen["v"] % 2 == 1).any() and not seen["simple"].all()


def test_fit_recovers_known_biases():
    # model and "field" from independent realizations; field drawn with known biases
    model = prepare_model(model_polyhedra("cut", n_planes=30, realizations=2, rng=1), name="cut",
                          sigma0_grid=(0.0, 0.05, 0.15), A0_grid=(0.0, 0.1, 0.3), trials=40, rng=3)
    truth_src = prepare_model(model_polyhedra("cut", n_planes=30, realizations=2, rng=2), name="cut",
                              sigma0_grid=(0.0, 0.05, 0.15), A0_grid=(0.0, 0.1, 0.3), trials=40, rng=4)
    m0_grid = np.geomspace(1e-5, 1e-2, 7)
    for m0, sigma0, a0 in ((m0_grid[3], 0.05, 0.1), (m0_grid[2], 0.15, 0.3), (m0_grid[4], 0.0, 0.3)):
        field = synthetic_field(truth_src, m0=m0, sigma0=sigma0, A0=a0, n=400, rng=5)
        fit = fit_model(field, model, m0_grid=m0_grid)
        assert fit.params == {"m0": pytest.approx(m0), "sigma0": sigma0, "A0": a0}
        assert fit.r2_min > 0.75 and set(fit.r2) == {"m", "f", "v", "y1", "y2", "S", "U"}
        assert fit.r2_min == pytest.approx(min(fit.r2.values()))
        assert fit.r2_min == pytest.approx(max(g[3] for g in fit.grid))


@pytest.mark.parametrize("a0", [-0.1, 1.0, 2.0])
def test_collapse_refuses_an_A0_outside_0_1(cut_cells, a0):
    from globalchart.errors import MosaicValueError

    with pytest.raises(MosaicValueError, match=r"A0 must lie in \[0, 1\)"):
        collapse_small_faces(cut_cells, a0)
