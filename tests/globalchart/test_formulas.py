"""Formulas against the paper's numbers, exact identities and their singularities."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from globalchart import formulas as fm
from globalchart.errors import MosaicError, MosaicValueError


def test_tectonic_plates_spherical_formula():
    # SI Sec. 2.3: 52 plates, 100 triple junctions, all of degree 3
    mu = fm.angle_excess(52, 100)
    assert round(mu, 4) == 0.0263
    assert fm.v_spherical(3, 1, mu) == pytest.approx(300 / 52, abs=1e-12)
    assert round(fm.v_spherical(3, 1, mu), 3) == 5.769
    assert fm.v_planar(3, 1) == 6.0  # the flat formula misses by 0.231
    assert fm.harmonic_degree(3, 300 / 52) == pytest.approx(2 - mu)  # h = 2 - mu


@pytest.mark.parametrize("name,faces,vertices,edges", [
    ("tetrahedron", 4, 4, 6), ("cube", 6, 8, 12), ("octahedron", 8, 6, 12),
    ("dodecahedron", 12, 20, 30), ("icosahedron", 20, 12, 30),
])
def test_platonic_solids_on_the_sphere(name, faces, vertices, edges):
    # a solid projected to the sphere: cells = faces, nodes = vertices
    n = 2 * edges / vertices
    v = 2 * edges / faces
    mu = fm.angle_excess(faces, vertices)
    assert fm.v_spherical(n, 1, mu) == pytest.approx(v, rel=1e-12)
    assert fm.harmonic_degree(n, v) == pytest.approx(2 - mu, rel=1e-12)


def test_angle_excess_from_areas_matches_counts_on_whole_sphere():
    cells = np.random.default_rng(3).dirichlet(np.ones(52)) * 4 * np.pi
    assert fm.angle_excess_from_areas(cells, np.full(100, 4 * np.pi / 100)) == pytest.approx(
        fm.angle_excess(52, 100), rel=1e-12)


@given(n=st.floats(2.0, 12.0), p=st.floats(0.0, 1.0))
def test_n_planar_inverts_v_planar(n, p):
    if n - p - 1 < 1e-6:
        return
    v = fm.v_planar(n, p)
    assert fm.n_planar(v, p) == pytest.approx(n, rel=1e-9)
    assert fm.p_planar(n, v) == pytest.approx(p, abs=1e-8)


@given(n=st.floats(3.0, 12.0))
def test_regular_planar_mosaics_have_harmonic_degree_two(n):
    assert fm.harmonic_degree(n, fm.v_planar(n, 1.0)) == pytest.approx(2.0, rel=1e-12)


def test_vectorized():
    n = np.array([3.0, 4.0, 2.0])
    p = np.array([1.0, 1.0, 0.0])
    assert fm.v_planar(n, p).tolist() == [6.0, 4.0, 4.0]
    assert isinstance(fm.v_planar(3, 1), float)


@pytest.mark.parametrize("call,match", [
    (lambda: fm.v_planar(2, 1), "n - p - 1 must be positive"),          # n = p + 1
    (lambda: fm.v_planar(1.0, 0.0), "n - p - 1 must be positive"),      # n = p + 1 at p = 0
    (lambda: fm.v_planar(1.5, 1.0), "n - p - 1 must be positive"),      # below the singularity
    (lambda: fm.v_planar([3, 2], [1, 1]), "n - p - 1 must be positive"),  # one bad element
    (lambda: fm.v_planar(-3, 1), "non-negative"),
    (lambda: fm.v_planar(float("nan"), 1), "finite"),
    (lambda: fm.v_planar(float("inf"), 1), "finite"),
    (lambda: fm.v_planar(3, 1.5), r"\[0, 1\]"),
    (lambda: fm.n_planar(2, 0.5), "v - 2 must be positive"),
    (lambda: fm.v_spherical(3, 1, 1 - 3 + 1), "non-negative"),
    (lambda: fm.v_spherical(1.5, 1, 0.5), "n \\+ mu - 1 - p must be positive"),  # n + mu = 1 + p
    (lambda: fm.v_spherical(3, 1, 2.5), "below 2"),
    (lambda: fm.angle_excess(0, 4), "at least one cell"),
    (lambda: fm.angle_excess_from_areas([], [1.0]), "at least one"),
    (lambda: fm.angle_excess_from_areas([20.0], [1.0]), "4π"),
    (lambda: fm.harmonic_degree(0, 0), "n \\+ v must be positive"),
    (lambda: fm.v_planar("three", 1), "numeric"),
])
def test_no_value_raises_with_reason(call, match):
    with pytest.raises(MosaicError, match=match):
        call()


def test_errors_are_value_errors():
    with pytest.raises(ValueError):
        fm.v_planar(2, 1)
    assert issubclass(MosaicValueError, MosaicError)


def test_near_singularity_is_finite_and_large():
    v = fm.v_planar(2 + 1e-12, 1)
    assert math.isfinite(v) and v > 1e12


def test_p_extremes_exactly():
    assert fm.v_planar(2, 0) == 4.0 and fm.v_planar(4, 1) == 4.0
    assert fm.admissible_2d(2, 4, 0) and fm.admissible_2d(4, 4, 1)


def test_2d_domain_predicates():
    assert fm.in_domain_2d(3, 6) and fm.in_domain_2d(6, 3) and fm.in_domain_2d(2, 4)
    assert fm.in_domain_2d(2.76, 4.19)                  # dolomite outcrop
    assert not fm.in_domain_2d(3, 6.1)                   # above p = 1
    assert not fm.in_domain_2d(7, 2.9)                   # cells below 3 corners
    assert not fm.in_domain_2d(2.5, 5.5)                 # beyond v = 2n (n < 2 + p)
    assert not fm.admissible_2d(2.5, 10 / 3 * 1.5, 1)    # regular nodes need n >= 3
    assert not fm.admissible_2d(3, 5, 1)                 # off the formula


def test_3d_band_and_euler_bounds():
    assert fm.in_band_3d(8, 8) and not fm.in_band_3d(3, 6)  # h = 2 is a planar value
    assert not fm.in_band_3d(20, 20)                       # h = 10
    assert fm.within_euler_bounds(6, 8) and fm.is_simple(6, 8)
    assert fm.within_euler_bounds(4, 4) and fm.is_simple(4, 4) and fm.is_simplicial(4, 4)
    assert not fm.within_euler_bounds(6, 9)               # above the simple bound
    assert not fm.within_euler_bounds(9, 6)               # below the simplicial bound
