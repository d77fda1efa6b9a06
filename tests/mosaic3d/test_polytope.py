"""The polytope engine: exactness at generic and degenerate cuts (hypothesis properties)."""

import itertools

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st

from globalchart.errors import MosaicTypeError, MosaicValueError
from mosaic3d.cut import cut_cube, random_planes
from mosaic3d.polytope import box, euler_characteristic, hull_counts, split, split_each

CUBE = np.array(list(itertools.product([0, 1], repeat=3)), float)


def _check_parts(parent, cells, parents, *, generic=True, hull=True):
    """Every invariant of a split: volumes, Euler, orientation, faces against Qhull."""
    assert np.all(cells.volume > 0)
    for i in np.unique(parents):
        kids = cells.volume[parents == i]
        assert abs(kids.sum() - parent.volume[i]) <= 1e-12 * parent.volume[i]
    assert np.all(euler_characteristic(cells) == 2)
    assert np.all(cells.f >= 4) and np.all(cells.v >= 4)
    # every convex polytope lies between the simple and simplicial bounds (no degree-2 vertices)
    assert np.all(cells.v <= 2 * cells.f - 4) and np.all(cells.f <= 2 * cells.v - 4)
    if generic:
        assert np.all(cells.v == 2 * cells.f - 4)
    if hull:
        for i in range(cells.n_cells):
            if cells.volume[i] < 1e-9 * cells.volume.max():
                continue  # Qhull, the oracle, cannot resolve slivers; the invariants above still hold
            assert hull_counts(cells.polytope(i)[0]) == (cells.f[i], cells.v[i])


def _poly(seed, n):
    return cut_cube(*random_planes(n, rng=seed))


unit = st.floats(-1, 1, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(0, 6),
       normal=st.tuples(unit, unit, unit).filter(lambda t: np.linalg.norm(t) > 1e-3),
       t=st.floats(0, 1))
@example(seed=3, n=3, normal=(0, 0.875, 1e-13), t=0.0)  # a 1e-13 sliver along a face: f = 5, v = 8 once
def test_generic_cut_of_random_polytopes(seed, n, normal, t):
    parent = _poly(seed, n) if n else box()
    offset = np.asarray(normal) @ (np.asarray([t, 1 - t, t * t]))
    cells, parents = split(parent, normal, offset)
    # generic unless the plane passes (nearly) through a vertex: then v = 2f - 4 may fail
    dist = np.abs(parent.vertices @ normal - offset) / np.linalg.norm(normal)
    _check_parts(parent, cells, parents, generic=bool(dist.min() > 1e-9))
    assert cells.n_cells - parent.n_cells == len(parents) - parent.n_cells


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31), pick=st.integers(0, 10**6), kind=st.sampled_from(["vertex3", "edge", "vertex1"]),
       angle=st.floats(0, 2 * np.pi))
def test_planes_through_vertices_and_edges(seed, pick, kind, angle):
    parent = _poly(seed, 4)
    i = pick % parent.n_cells
    verts, loops = parent.polytope(i)
    rng = np.random.default_rng(pick)
    if kind == "vertex3":         # through three vertices of the cell
        p = verts[rng.choice(len(verts), 3, replace=False)]
        normal = np.cross(p[1] - p[0], p[2] - p[0])
    elif kind == "edge":          # containing one edge of the cell, any tilt
        loop = loops[0]
        p = verts[[loop[0], loop[1]]]
        e = (p[1] - p[0]) / np.linalg.norm(p[1] - p[0])
        a = np.cross(e, [1.0, 0, 0] if abs(e[0]) < 0.9 else [0, 1.0, 0])
        a /= np.linalg.norm(a)
        normal = np.cos(angle) * a + np.sin(angle) * np.cross(e, a)
    else:                         # through one vertex
        p = verts[[0]]
        normal = np.array([np.cos(angle), np.sin(angle), 0.3])
    if np.linalg.norm(normal) < 1e-9:
        return
    cells, parents = split(parent.take([i]), normal, float(np.asarray(normal) @ p[0]))
    _check_parts(parent.take([i]), cells, parents, generic=False)


@pytest.mark.parametrize("tilt", [0.0, 1e-15, 1e-12, 1e-9, 1e-6])
def test_nearly_parallel_to_a_face(tilt):
    # a plane at height 0.5 tilted by a tiny angle: always two boxes-ish parts
    cells, parents = split(box(), [tilt, 0, 1], 0.5 + tilt * 0.3)
    _check_parts(box(), cells, parents, generic=tilt == 0 or tilt > 1e-12, hull=True)
    assert cells.n_cells == 2


@pytest.mark.parametrize("gap", [1e-12, 1e-10, 1e-6])
def test_slivers(gap):
    # a slab `gap` thin cut off a face: a sliver of volume `gap`, a face-parallel cut
    cells, parents = split(box(), [0, 0, 1], 1 - gap)
    assert cells.n_cells == 2
    assert np.all(cells.volume > 0)
    assert abs(cells.volume.sum() - 1) < 1e-12
    assert abs(cells.volume.min() - gap) < 1e-3 * gap
    assert cells.f.tolist() == [6, 6] and cells.v.tolist() == [8, 8]
    # a corner chopped off with volume ~gap: a tetrahedron
    h = (6 * gap) ** (1 / 3)
    cells, parents = split(box(), [1, 1, 1], h)
    assert sorted(cells.f.tolist()) == [4, 7] and abs(cells.volume.sum() - 1) < 1e-12
    assert abs(cells.volume.min() - gap) < 1e-6 * gap


@pytest.mark.parametrize("offset", [0.0, 1.0, -0.5, 2.0])
def test_plane_on_a_face_or_missing_leaves_the_cell(offset):
    cells, parents = split(box(), [0, 1, 0], offset)
    assert cells.n_cells == 1 and parents.tolist() == [0]
    np.testing.assert_array_equal(cells.vertices, box().vertices)


def test_diagonal_planes_through_cube_corners():
    cells, _ = split(box(), [1, 1, 1], 1.0)                  # three corners: tetrahedron + rest
    assert sorted(zip(cells.f.tolist(), cells.v.tolist())) == [(4, 4), (7, 7)]
    cells, _ = split(box(), [1, -1, 0], 0.0)                 # two opposite edges: two prisms
    assert cells.f.tolist() == [5, 5] and cells.v.tolist() == [6, 6]
    cells, _ = split(cells, [0, 1, -1], 0.0)                  # then through the main diagonal
    assert abs(cells.volume.sum() - 1) < 1e-15 and np.all(euler_characteristic(cells) == 2)


def test_many_cuts_through_one_point_stay_exact():
    # 12 planes through the centre: every split passes through existing vertices/edges
    rng = np.random.default_rng(3)
    cells = box()
    for n in rng.standard_normal((12, 3)):
        cells, _ = split(cells, n, n @ [0.5, 0.5, 0.5])
    assert abs(cells.volume.sum() - 1) < 1e-12 and np.all(cells.volume > 0)
    assert np.all(euler_characteristic(cells) == 2)
    for i in range(cells.n_cells):
        assert hull_counts(cells.polytope(i)[0]) == (cells.f[i], cells.v[i])


def test_split_each_and_bad_input():
    cells, _ = split(box(), [1, 0, 0], 0.5)
    out, parent = split_each(cells, [[0, 0, 1], [0, 0, 1]], [0.5, 0.5], where=[True, False])
    assert out.n_cells == 3 and sorted(out.volume.tolist()) == [0.25, 0.25, 0.5]
    with pytest.raises(MosaicTypeError, match="normals"):
        split_each(cells, [[0, 0, 1]], [0.5])
    with pytest.raises(MosaicValueError, match="zero"):
        split(box(), [0, 0, 0], 0.5)
    with pytest.raises(MosaicTypeError, match="3 finite"):
        split(box(), [0, 1], 0.5)


def test_orientation_is_outward():
    cells = _poly(7, 8)
    # with outward loops every cell's signed volume is positive and equals the hull volume
    from scipy.spatial import ConvexHull
    for i in range(cells.n_cells):
        assert abs(ConvexHull(cells.polytope(i)[0]).volume - cells.volume[i]) < 1e-12


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31), pick=st.integers(0, 10**6), log_gap=st.floats(-12, -3),
       normal=st.tuples(unit, unit, unit).filter(lambda t: np.linalg.norm(t) > 1e-3))
def test_slivers_off_any_vertex(seed, pick, log_gap, normal):
    # a plane a hair's breadth inside a vertex: the chopped sliver is its own cell or nothing
    parent = _poly(seed, 3)
    i = pick % parent.n_cells
    cell = parent.take([i])
    n = np.asarray(normal) / np.linalg.norm(normal)
    s = cell.vertices @ n
    top = s.max()
    extent = np.ptp(cell.vertices, axis=0).max()
    cells, parents = split(cell, n, top - 10**log_gap * extent)
    assert np.all(cells.volume > 0)
    assert abs(cells.volume.sum() - cell.volume[0]) <= 1e-12 * cell.volume[0]
    assert np.all(euler_characteristic(cells) == 2) and np.all(cells.f >= 4)
    assert cells.n_cells in (1, 2)
