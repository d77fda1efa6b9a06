"""Every reference row checked against the formulas, so a transcription error cannot hide."""

import math
from fractions import Fraction

import pytest

from globalchart import formulas as fm
from globalchart.reference import (ATTRACTORS_3D, NATURAL_2D, PATTERNS_2D, PV_F, PV_V, TABLE_3D,
                                   row_3d)


def test_table_has_28_honeycombs_their_duals_and_the_random_mosaics():
    ids = [r.id for r in TABLE_3D]
    assert len(ids) == len(set(ids)) == 60
    assert {str(i) for i in range(1, 31)} <= set(ids)
    assert {f"{i}'" for i in range(1, 31)} <= set(ids)


@pytest.mark.parametrize("row", TABLE_3D, ids=lambda r: r.id)
def test_printed_harmonic_degree_matches_n_and_v(row):
    h = fm.harmonic_degree(float(row.n), float(row.v))
    assert abs(h - row.h_printed) <= 0.005 + 1e-9, f"{row.name}: h = {h:.4f}, printed {row.h_printed}"


@pytest.mark.parametrize("row", TABLE_3D, ids=lambda r: r.id)
def test_every_row_within_euler_bounds_and_band(row):
    assert fm.within_euler_bounds(float(row.f), float(row.v)), row.name
    assert fm.in_band_3d(float(row.n), float(row.v)), row.name


def test_exact_values_are_rationals():
    assert row_3d("5").v == Fraction(96, 5) and row_3d("5").f == Fraction(58, 5)
    assert row_3d("7").v == Fraction(14, 3)


def test_dual_swaps_n_and_v_of_the_honeycomb():
    # The dual mosaic exchanges nodes and cells: n' = v, v' = n.
    for i in range(1, 31):
        a, b = row_3d(str(i)), row_3d(f"{i}'")
        assert float(b.n) == pytest.approx(float(a.v)), a.name
        assert float(b.v) == pytest.approx(float(a.n)), a.name


def test_poisson_voronoi_exact_and_printed():
    pv = row_3d("29")
    assert pv.f == pytest.approx(2 + 48 * math.pi**2 / 35) and round(pv.f, 2) == 15.54
    assert round(pv.v, 2) == 27.07 == pv.printed["v"]
    assert fm.is_simple(pv.f, pv.v, tol=1e-12)
    # the printed figure breaks the simple bound: that is why we store the exact value
    assert not fm.within_euler_bounds(pv.printed["f"], pv.printed["v"])
    assert ATTRACTORS_3D["voronoi"]["euler"] == (PV_F, PV_V)


@pytest.mark.parametrize("pat", PATTERNS_2D, ids=lambda p: p.name)
def test_2d_patterns_satisfy_the_planar_formula(pat):
    assert fm.v_planar(float(pat.n), float(pat.p)) == pytest.approx(float(pat.v), rel=1e-12)
    assert fm.admissible_2d(float(pat.n), float(pat.v), float(pat.p))


def test_natural_points_are_in_the_chart():
    for nat in NATURAL_2D:
        if nat.n is not None and nat.surface == "planar":
            assert fm.in_domain_2d(nat.n, nat.v), nat.name
    plates = NATURAL_2D[0]
    assert round(plates.v, 2) == 5.77 and plates.n == 3.0
    assert fm.v_spherical(3, 1, fm.angle_excess(52, 100)) == pytest.approx(plates.v)


def test_unknown_row():
    with pytest.raises(ValueError, match="ids run"):
        row_3d("31")
