"""Numerical stability at the extremes (issue 8, item 5): tiny mosaics, huge and tiny spherical cells."""

import numpy as np
import pytest
from scipy.spatial import SphericalVoronoi
from shapely.geometry import box

from globalchart import angle_excess, v_spherical
from mosaic2d import analyze_polygons, spherical_mosaic


def test_one_cell_mosaic_reports_zeros():
    r = analyze_polygons([box(0, 0, 1, 1)], frame=box(0, 0, 1, 1)).report()
    assert (r.n_nodes, r.n_cells, r.n_mean, r.v_mean, r.v_formula) == (0, 0, 0.0, 0.0, 0.0)
    assert r.n_cells_total == 1 and any("no interior" in w for w in r.warnings)


def test_two_cells_all_on_the_frame():
    r = analyze_polygons([box(0, 0, 1, 2), box(1, 0, 2, 2)], frame=box(0, 0, 2, 2)).report()
    assert r.n_nodes == 0 and r.n_cells == 0 and r.n_cells_total == 2


def test_three_cells_one_interior_t_node():
    cells = [box(0, 0, 1, 2), box(1, 0, 2, 1), box(1, 1, 2, 2)]
    r = analyze_polygons(cells, frame=box(0, 0, 2, 2)).report()
    assert (r.n_nodes, r.n_irregular, r.n_mean, r.p) == (1, 1, 2.0, 0.0)
    assert r.v_formula == pytest.approx(4.0) and r.n_cells == 0   # every cell touches the frame


def _hemisphere_mosaic():
    e = np.eye(3)
    north = [np.array([e[0], e[1], -e[0], -e[1]])]                         # the whole northern hemisphere
    south_a = [np.array([e[0], -e[2], -e[0], -e[1]])]                      # equator to the south pole, twice
    south_b = [np.array([-e[0], -e[2], e[0], e[1]])]
    return spherical_mosaic([north, south_a, south_b], snap_km=0)


def test_cell_spanning_a_hemisphere():
    r = _hemisphere_mosaic().report()
    # 3 cells, 2 nodes of degree 3, 3 edges: each cell is a digon (two corners)
    assert (r.n_cells, r.n_nodes, r.n_edges, r.euler) == (3, 2, 3, 2)
    assert r.n_mean == 3.0 and r.v_mean == 2.0
    assert r.mu == pytest.approx(angle_excess(3, 2))
    assert r.v_formula == pytest.approx(v_spherical(3, 1, angle_excess(3, 2))) == pytest.approx(2.0)


def test_cells_of_one_square_kilometre():
    # a spherical Voronoi mosaic with a cluster of generators 1 km apart (Earth radius) near 40°N 20°E
    rng = np.random.default_rng(5)
    far = rng.normal(size=(40, 3))
    lat, lon = np.radians(40), np.radians(20)
    centre = np.array([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)])
    t1 = np.cross(centre, [0, 0, 1.0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(centre, t1)
    step = 1.0 / 6371.0                                   # 1 km in radians
    grid = [centre + step * (i * t1 + j * t2 + 0.3 * rng.normal(size=3)) for i in range(5) for j in range(5)]
    pts = np.vstack([far, grid])
    pts /= np.linalg.norm(pts, axis=1, keepdims=True)
    sv = SphericalVoronoi(pts)
    sv.sort_vertices_of_regions()
    areas = sv.calculate_areas() * 6371.0**2
    assert np.sum((areas > 0.1) & (areas < 3)) >= 5        # the test really has km² cells
    r = spherical_mosaic([[sv.vertices[reg]] for reg in sv.regions], snap_km=0).report()
    n = len(pts)
    assert (r.n_cells, r.n_nodes, r.euler) == (n, 2 * n - 4, 2)
    assert r.v_mean == pytest.approx(6 - 12 / n, abs=1e-12)
    assert r.v_formula == pytest.approx(r.v_mean, abs=1e-9)
