"""Poisson–Voronoi and columnar mosaics, and planar sections of 3D mosaics."""

import numpy as np
import pytest
import shapely
from scipy.spatial import ConvexHull, Voronoi

from globalchart.errors import MosaicValueError
from mosaic3d.columnar import columnar_cells, voronoi_polygons_2d
from mosaic3d.cut import cut_model
from mosaic3d.polytope import box, euler_characteristic, hull_counts, split
from mosaic3d.sections import periodic_section, section, section_report
from mosaic3d.voronoi import F_MEAN, V_MEAN, voronoi_cells


@pytest.fixture(scope="module")
def vor():
    return voronoi_cells(400, rng=11)


def test_voronoi_cells_are_exact(vor):
    assert abs(vor.volume.sum() - 1) < 1e-9 and np.all(vor.volume > 0)
    assert np.all(euler_characteristic(vor) == 2) and np.all(vor.v == 2 * vor.f - 4)
    assert vor.interior.all()
    for i in range(0, vor.n_cells, 7):
        verts = vor.polytope(i)[0]
        assert hull_counts(verts) == (vor.f[i], vor.v[i])
        assert abs(ConvexHull(verts).volume - vor.volume[i]) < 1e-12
    # every vertex of cell 0 is farther from no other seed (or its image) than from seed 0
    seeds = np.random.default_rng(11).random((400, 3))
    imgs = np.concatenate([seeds + s for s in np.array(np.meshgrid(*[[-1, 0, 1]] * 3)).T.reshape(-1, 3)])
    verts = vor.vertices[vor.vertex_cell == 0]
    d_all = np.linalg.norm(verts[:, None, :] - imgs[None], axis=2).min(axis=1)
    np.testing.assert_allclose(np.linalg.norm(verts - seeds[0], axis=1), d_all, rtol=1e-9)


def test_voronoi_means_approach_the_theory():
    # 2 × 1000 seeds: standard error of f̄ ≈ 0.07 (v̄: twice that; v = 2f − 4)
    cells = [voronoi_cells(1000, rng=s) for s in range(2)]
    f = np.concatenate([c.f for c in cells])
    v = np.concatenate([c.v for c in cells])
    assert abs(f.mean() - F_MEAN) < 0.25 and abs(v.mean() - V_MEAN) < 0.5


def test_voronoi_neighbours_agree_with_scipy_on_the_full_torus():
    rng = np.random.default_rng(5)
    seeds = rng.random((60, 3))
    cells = voronoi_cells(0, points=seeds)
    shifts = np.array([[i, j, k] for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)], float)
    shifts = shifts[np.argsort(np.abs(shifts).sum(1), kind="stable")]
    allp = np.concatenate([seeds + s for s in shifts])        # all 27 copies: no margin shortcut
    vr = Voronoi(allp)
    faces = np.bincount(vr.ridge_points.ravel(), minlength=len(allp))[:60]
    verts = np.array([len(vr.regions[vr.point_region[i]]) for i in range(60)])
    np.testing.assert_array_equal(cells.f, faces)
    np.testing.assert_array_equal(cells.v, verts)


def test_columnar_prisms():
    cells = columnar_cells(80, layers=3, rng=2)
    assert cells.n_cells == 240 and abs(cells.volume.sum() - 1) < 1e-12
    assert cells.f.mean() == pytest.approx(8.0) and cells.v.mean() == pytest.approx(12.0)
    assert np.all(cells.v == 2 * (cells.f - 2))
    for i in range(0, 240, 11):
        verts = cells.polytope(i)[0]
        assert hull_counts(verts) == (cells.f[i], cells.v[i])
        assert abs(ConvexHull(verts).volume - cells.volume[i]) < 1e-12
    polys = voronoi_polygons_2d(np.random.default_rng(0).random((30, 2)))
    assert sum(shapely.Polygon(p).area for p in polys) == pytest.approx(1.0)
    with pytest.raises(MosaicValueError, match="at least 4"):
        columnar_cells(3)


def test_section_of_boxes():
    cells, _ = split(box(), [1, 0, 0], 0.25)
    s = section(cells, [0, 0, 1], 0.5)
    areas = sorted(shapely.area(s.polygons()).tolist())
    assert areas == pytest.approx([0.25, 0.75]) and s.frame.all()
    assert section(box(), [0, 0, 1], 2.0).n_polygons == 0


def test_section_of_cut_model_is_primitive():
    cells = cut_model(40, rng=3, keep="all")
    s = section(cells, [0.2, -0.1, 1.0], 0.5)
    # the section tiles the cube's section: areas add up
    cube = section(box(), [0.2, -0.1, 1.0], 0.5)
    assert shapely.area(s.polygons()).sum() == pytest.approx(shapely.area(cube.polygons()).sum(), rel=1e-12)
    rep = section_report(s, label="cut section")
    assert abs(rep.v_mean - 4) < 0.3 and abs(rep.n_mean - 4) < 0.2
    assert abs(rep.extra["v_mean_corners"] - 4) < 0.3


def test_periodic_section_of_voronoi(vor):
    s = periodic_section(vor, 0.4)
    assert shapely.area(s.polygons()).sum() == pytest.approx(1.0, rel=1e-9)
    inner = ~s.frame
    assert abs(s.v[inner].mean() - 6) < 0.5
    rep = section_report(s, label="voronoi section")
    assert rep.n_cells > 20 and abs(rep.n_mean - 3) < 0.15
    with pytest.raises(MosaicValueError, match="z must be"):
        periodic_section(vor, 1.5)


def test_columnar_cells_tile_the_box_even_on_a_rare_draw():
    # this draw's periodic base once left out an image nearer than a corner's seed: two base polygons
    # overlapped by 3.9e-7, the volumes summed to 1 + 3.9e-7 and f̄ read 7.997
    import numpy as np

    from mosaic3d.columnar import columnar_cells

    c = columnar_cells(300, layers=1, rng=np.random.default_rng(8902582105092354522))
    assert abs(c.volume.sum() - 1) < 1e-12 and c.f.mean() == 8.0 and c.v.mean() == 12.0
