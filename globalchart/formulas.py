"""Formulas of convex mosaics (Domokos et al. 2020; Domokos & Lángi 2019).

Plain vectorized functions: scalars in, floats out; arrays in, arrays out.
Where a formula has no value (a vanishing or negative denominator, negative
or non-finite input) they raise :class:`~globalchart.errors.MosaicValueError`
naming the reason; they never return ``inf`` or ``nan``.

Notation: ``n`` mean nodal degree n̄, ``v`` mean cell degree v̄, ``p``
regularity, ``mu`` harmonic angle excess μ̄, ``f`` mean number of faces f̄.
"""

from __future__ import annotations

import numpy as np

from ._checks import as_float_array, scalar_or_array
from .errors import MosaicValueError

__all__ = [
    "v_planar",
    "n_planar",
    "p_planar",
    "angle_excess",
    "angle_excess_from_areas",
    "v_spherical",
    "harmonic_degree",
    "admissible_2d",
    "in_domain_2d",
    "in_band_3d",
    "within_euler_bounds",
    "is_simple",
    "is_simplicial",
    "TOL",
]

#: Absolute tolerance of the predicates: reference values are exact rationals
#: or printed to two decimals, so 1e-9 separates "on the bound" from "across it".
TOL = 1e-9


def _check_p(p) -> np.ndarray:
    p = as_float_array(p, "p")
    if np.any(p > 1):
        raise MosaicValueError(f"p must lie in [0, 1], got {float(np.max(p)):g}")
    return p


def _positive_denominator(den: np.ndarray, what: str) -> None:
    # Exactly zero (n = p + 1) has no value; below zero the mosaic cannot exist.
    if np.any(den <= 0):
        raise MosaicValueError(f"{what} (got {float(np.min(den)):.4g}); the formula has no value there")


def v_planar(n, p):
    """Mean cell degree of a planar mosaic, v̄ = 2n̄ / (n̄ − p − 1).

    Parameters
    ----------
    n : float or ndarray of float
        Mean nodal degree n̄.
    p : float or ndarray of float
        Regularity, in [0, 1].

    Returns
    -------
    float or ndarray of float

    Examples
    --------
    >>> v_planar(3, 1)          # hexagonal / Voronoi
    6.0
    >>> v_planar(2, 0)          # irregular primitive (bricks)
    4.0
    """
    n = as_float_array(n, "n")
    p = _check_p(p)
    den = n - p - 1
    _positive_denominator(den, "n - p - 1 must be positive")
    return scalar_or_array(2 * n / den)


def n_planar(v, p):
    """Mean nodal degree from mean cell degree, the inverse of :func:`v_planar`.

    n̄ = v̄ (p + 1) / (v̄ − 2).

    Examples
    --------
    >>> n_planar(6, 1)
    3.0
    >>> round(n_planar(v_planar(2.76, 0.4), 0.4), 12)
    2.76
    """
    v = as_float_array(v, "v")
    p = _check_p(p)
    den = v - 2
    _positive_denominator(den, "v - 2 must be positive")
    return scalar_or_array(v * (p + 1) / den)


def p_planar(n, v):
    """Regularity implied by n̄ and v̄ through the planar formula: p = n̄ − 1 − 2n̄/v̄.

    Not clipped: a value outside [0, 1] says the pair is not a planar mosaic.

    Examples
    --------
    >>> p_planar(4, 4)
    1.0
    """
    n = as_float_array(n, "n")
    v = as_float_array(v, "v")
    _positive_denominator(v, "v must be positive")
    return scalar_or_array(n - 1 - 2 * n / v)


def angle_excess(n_cells, n_nodes):
    """Harmonic angle excess μ̄ of a mosaic covering the whole sphere.

    With Ω_C = 4π/N_cells and Ω_N = 4π/N_nodes, μ̄ = Ω_C Ω_N / (π (Ω_C + Ω_N))
    = 4 / (N_cells + N_nodes).

    Examples
    --------
    >>> round(angle_excess(52, 100), 4)     # Earth's tectonic plates
    0.0263
    >>> angle_excess(6, 8)                  # the cube on the sphere
    0.2857142857142857
    """
    c = as_float_array(n_cells, "n_cells")
    k = as_float_array(n_nodes, "n_nodes")
    if np.any(c < 1) or np.any(k < 1):
        raise MosaicValueError("a spherical mosaic needs at least one cell and one node")
    return scalar_or_array(4.0 / (c + k))


def angle_excess_from_areas(cell_areas, node_areas):
    """Harmonic angle excess of a partial spherical mosaic from solid angles.

    Parameters
    ----------
    cell_areas : (N,) array_like of float
        Solid angles (areas on the unit sphere, steradians) of the cells.
    node_areas : (M,) array_like of float
        Solid angles attributed to the nodes (the cells of the dual mosaic);
        a scalar is read as the mean.

    Returns
    -------
    float
        μ̄ = Ω_C Ω_N / (π (Ω_C + Ω_N)) with Ω_C, Ω_N the mean cell and node areas.

    Examples
    --------
    >>> import numpy as np
    >>> round(angle_excess_from_areas(np.full(52, 4*np.pi/52), 4*np.pi/100), 4)
    0.0263
    """
    oc = as_float_array(cell_areas, "cell_areas")
    on = as_float_array(node_areas, "node_areas")
    if oc.size == 0 or on.size == 0:
        raise MosaicValueError("angle excess needs at least one cell area and one node area")
    oc, on = float(np.mean(oc)), float(np.mean(on))
    if oc <= 0 or on <= 0:
        raise MosaicValueError("mean cell and node areas must be positive")
    if oc > 4 * np.pi + TOL or on > 4 * np.pi + TOL:
        raise MosaicValueError("areas are solid angles on the unit sphere: none may exceed 4π")
    return oc * on / (np.pi * (oc + on))


def v_spherical(n, p, mu):
    """Mean cell degree of a spherical mosaic: v̄ = (2 − μ̄) n̄ / (n̄ + μ̄ − 1 − p).

    Examples
    --------
    >>> round(v_spherical(3, 1, angle_excess(52, 100)), 3)   # plates: 300/52
    5.769
    >>> round(v_spherical(3, 1, angle_excess(6, 8)), 12)     # the cube
    4.0
    """
    n = as_float_array(n, "n")
    p = _check_p(p)
    mu = as_float_array(mu, "mu")
    if np.any(mu >= 2):
        raise MosaicValueError(f"mu must be below 2, got {float(np.max(mu)):g}")
    den = n + mu - 1 - p
    _positive_denominator(den, "n + mu - 1 - p must be positive")
    return scalar_or_array((2 - mu) * n / den)


def harmonic_degree(n, v):
    """Harmonic degree h̄ = n̄ v̄ / (n̄ + v̄): 2 for planar regular mosaics, (3, 4] in 3D.

    Examples
    --------
    >>> harmonic_degree(3, 6)
    2.0
    >>> harmonic_degree(8, 8)
    4.0
    """
    n = as_float_array(n, "n")
    v = as_float_array(v, "v")
    s = n + v
    _positive_denominator(s, "n + v must be positive")
    return scalar_or_array(n * v / s)


def admissible_2d(n, v, p, *, tol: float = TOL):
    """True where (n̄, v̄, p) can describe a planar convex mosaic.

    The paper's bounds: 0 ≤ p ≤ 1; cells have at least 3 corners (v̄ ≥ 3);
    regular nodes at least 3, irregular ones at least 2 (n̄ ≥ 2 + p). The
    triple must also satisfy the planar formula (within ``tol`` relative).

    Examples
    --------
    >>> admissible_2d(3, 6, 1), admissible_2d(2, 4, 0), admissible_2d(2, 4, 1)
    (True, True, False)
    """
    n, v, p = (np.asarray(a, dtype=float) for a in (n, v, p))
    ok = (p >= -tol) & (p <= 1 + tol) & (v >= 3 - tol) & (n >= 2 + p - tol)
    with np.errstate(divide="ignore", invalid="ignore"):
        formula = np.where(n - p - 1 > 0, 2 * n / np.where(n - p - 1 > 0, n - p - 1, 1), np.inf)
    ok &= np.abs(formula - v) <= tol * np.maximum(1.0, np.abs(v)) + tol
    return _bool(ok)


def in_domain_2d(n, v, *, tol: float = TOL):
    """True where the point [n̄, v̄] lies in the 2D global chart (some p in [0, 1] fits).

    The domain is bounded by the p = 0 and p = 1 curves, the line v̄ = 3 and
    the line v̄ = 2n̄ (from n̄ ≥ 2 + p).

    Examples
    --------
    >>> in_domain_2d(3, 6), in_domain_2d(2.76, 4.19), in_domain_2d(3, 7)
    (True, True, False)
    """
    n, v = np.asarray(n, dtype=float), np.asarray(v, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        p = n - 1 - 2 * n / v
    ok = (v >= 3 - tol) & (p >= -tol) & (p <= 1 + tol) & (v <= 2 * n + tol)
    return _bool(ok)


def in_band_3d(n, v, *, tol: float = TOL):
    """True where [n̄, v̄] lies in the conjectured band 3 < h̄ ≤ 4 of regular 3D mosaics.

    Examples
    --------
    >>> in_band_3d(8, 8), in_band_3d(4, 27.07), in_band_3d(3, 3)
    (True, True, False)
    """
    n, v = np.asarray(n, dtype=float), np.asarray(v, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        h = np.where(n + v > 0, n * v / np.where(n + v > 0, n + v, 1), 0.0)
    return _bool((h > 3 + tol) & (h <= 4 + tol))


def within_euler_bounds(f, v, *, tol: float = TOL):
    """True where [f̄, v̄] lies between the simple (v = 2f − 4) and simplicial (f = 2v − 4) bounds.

    Every convex polyhedron, hence every average of them, satisfies
    f/2 + 2 ≤ v ≤ 2f − 4.

    Examples
    --------
    >>> within_euler_bounds(6, 8), within_euler_bounds(4, 4), within_euler_bounds(15.51, 27.07)
    (True, True, False)
    """
    f, v = np.asarray(f, dtype=float), np.asarray(v, dtype=float)
    return _bool((v <= 2 * f - 4 + tol) & (f <= 2 * v - 4 + tol))


def is_simple(f, v, *, tol: float = TOL):
    """True where v = 2f − 4 (every vertex has three edges).

    >>> is_simple(6, 8), is_simple(8, 6)
    (True, False)
    """
    f, v = np.asarray(f, dtype=float), np.asarray(v, dtype=float)
    return _bool(np.abs(v - (2 * f - 4)) <= tol)


def is_simplicial(f, v, *, tol: float = TOL):
    """True where f = 2v − 4 (every face is a triangle).

    >>> is_simplicial(8, 6), is_simplicial(6, 8)
    (True, False)
    """
    f, v = np.asarray(f, dtype=float), np.asarray(v, dtype=float)
    return _bool(np.abs(f - (2 * v - 4)) <= tol)


def _bool(mask: np.ndarray):
    return bool(mask) if np.ndim(mask) == 0 else mask
