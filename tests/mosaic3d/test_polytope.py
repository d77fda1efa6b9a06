"""The polytope engine: exactness at generic and degenerate cuts (hypothesis properties)."""

import itertools

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st

from globalchart.errors import MosaicTypeError, MosaicValueError
from mosaic3d import _tol
from mosaic3d.cut import cut_cube, random_planes
from mosaic3d.polytope import box, euler_characteristic, hull_counts, split, split_each

CUBE = np.array(list(itertools.product([0, 1], repeat=3)), float)


def _check_combinatorics(cells):
    """Each cell a closed oriented polytope surface, checked loop by loop (independent of the engine):
    faces of >= 3 vertices, every vertex used and on >= 3 edges, each directed edge once and its
    reverse once."""
    for i in range(cells.n_cells):
        verts, loops = cells.polytope(i)
        assert all(len(loop) >= 3 for loop in loops), f"cell {i}: a face with < 3 vertices"
        edges = [(int(a), int(b)) for loop in loops for a, b in zip(loop, np.roll(loop, -1))]
        assert len(set(edges)) == len(edges), f"cell {i}: a directed edge twice"
        assert all((b, a) in set(edges) for a, b in edges), f"cell {i}: an edge on one face only"
        nbrs = [set() for _ in range(len(verts))]
        for a, b in edges:
            nbrs[a].add(b)
        assert min(len(x) for x in nbrs) >= 3, f"cell {i}: a vertex with < 3 edges"


def _check_parts(parent, cells, parents, *, generic=True, hull=True):
    """Every invariant of a split: volumes, Euler, orientation, faces against Qhull."""
    assert np.all(cells.volume > 0)
    for i in np.unique(parents):
        kids = cells.volume[parents == i]
        assert abs(kids.sum() - parent.volume[i]) <= 1e-12 * parent.volume[i]
    assert np.all(euler_characteristic(cells) == 2)
    assert np.all(cells.f >= 4) and np.all(cells.v >= 4)
    _check_combinatorics(cells)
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


# -- near-degenerate cuts: planes a hair off vertices, nearly parallel to faces, at the tolerance --

def _part_volumes(verts, loops, n, d):
    """Exact volumes (+, -) of a convex cell cut by ``n · x = d`` (an independent oracle).

    The cell is coned from its vertex 0 into tetrahedra, each clipped analytically: the side
    with one vertex i is a corner tetrahedron, V · s_i³ / prod(s_i - s_j); a 2–2 split is a
    wedge, summed as three tetrahedra. Small parts are computed directly, never as differences.
    """
    s_all = verts @ n - d

    def tet(a, b, c, e):
        return abs(np.dot(b - a, np.cross(c - a, e - a))) / 6

    out = np.zeros(2)
    for loop in loops:
        for k in range(1, len(loop) - 1):
            idx = [0, loop[0], loop[k], loop[k + 1]]
            p, s = verts[idx], s_all[idx]
            vol = tet(*p)
            pos = s > 0
            if pos.all() or not pos.any():
                out[0 if pos.all() else 1] += vol
                continue
            if pos.sum() != 2:
                lone = pos if pos.sum() == 1 else ~pos
                i, o = np.flatnonzero(lone)[0], np.flatnonzero(~lone)
                small = vol * abs(s[i] ** 3 / np.prod(s[i] - s[o]))
                out[0], out[1] = (out[0] + small, out[1] + vol - small) if pos.sum() == 1 else \
                    (out[0] + vol - small, out[1] + small)
                continue
            for side, mask in ((0, pos), (1, ~pos)):
                i, j = np.flatnonzero(mask)
                a, b = np.flatnonzero(~mask)

                def x(u, w):
                    return p[u] + s[u] / (s[u] - s[w]) * (p[w] - p[u])
                ia, ib, ja, jb = x(i, a), x(i, b), x(j, a), x(j, b)
                out[side] += tet(p[i], ia, ib, jb) + tet(p[i], ia, jb, ja) + tet(p[i], p[j], ja, jb)
    return out


def _check_against_oracle(cell, cells, n, d):
    """A cell with a vertex strictly beyond the tolerance on each side, both true parts thicker
    than a sliver (with margin), is split in two, and the parts' volumes are the exact ones."""
    verts, loops = cell.polytope(0)
    n = np.asarray(n, float) / np.linalg.norm(n)
    true = _part_volumes(verts, loops, n, d)
    ext = np.ptp(verts, axis=0).max()
    s = (verts @ n - d) / ext
    # a section of a convex body has at most half its surface area
    area = sum(np.linalg.norm(np.cross(verts[lp[1:-1]] - verts[lp[0]], verts[lp[2:]] - verts[lp[0]]),
                              axis=1).sum() / 2 for lp in loops)
    resolved = s.max() > 1.01 * _tol.PLANE and s.min() < -1.01 * _tol.PLANE and \
        true.min() > 10 * _tol.SLIVER * ext * area / 2
    if resolved:
        assert cells.n_cells == 2, f"lost part of volume {true.min() / cell.volume[0]:.1e} of the parent"
    if cells.n_cells == 2:
        # snapping moves at most PLANE x extent x area between the parts (_tol.py): 1e-13 of a
        # compact cell, more of a flat one
        tol = max(1e-12 * cell.volume[0], _tol.PLANE * ext * area / 2)
        assert np.allclose(np.sort(cells.volume), np.sort(true), rtol=0, atol=tol)
    return resolved


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _hull_safe(cells):
    """Qhull resolves neither slivers nor vertices closer than ~1e-9 of the cell, and hull_counts merges
    faces whose normals agree within COPLANAR (a cut tilted 1e-9 off a face): check the others."""
    ok = np.zeros(cells.n_cells, dtype=bool)
    for i in range(cells.n_cells):
        verts, loops = cells.polytope(i)
        ext = np.ptp(verts, axis=0).max()
        short = min(np.linalg.norm(verts[loop] - verts[np.roll(loop, -1)], axis=1).min() for loop in loops)
        # Newell normals: two faces of a convex polytope never share one, so the closest pair is
        # the merge the check would make
        nrm = np.array([np.cross(verts[lp], verts[np.roll(lp, -1)]).sum(0) for lp in loops])
        size = np.linalg.norm(nrm, axis=1, keepdims=True)    # twice the face's area
        if size.min() <= 1e-18 * ext ** 2:
            continue
        nrm /= size
        gap = np.abs(nrm[:, None] - nrm[None]).max(-1) + np.eye(len(nrm))
        ok[i] = (cells.volume[i] >= 1e-9 * cells.volume.max() and short > 1e-9 * ext
                 and gap.min() > 10 * _tol.COPLANAR)
    return ok


def _check_near_degenerate(cell, n, d, *, hull=True):
    cells, parents = split(cell, n, d)
    _check_parts(cell, cells, parents, generic=False, hull=False)
    _check_against_oracle(cell, cells, n, d)
    assert cells.n_cells in (1, 2)
    for i in np.flatnonzero(_hull_safe(cells) if hull else []):
        assert hull_counts(cells.polytope(i)[0]) == (cells.f[i], cells.v[i])
    return cells


cell_pick = st.tuples(st.integers(0, 2**31), st.integers(0, 6), st.integers(0, 10**6))
direction = st.tuples(unit, unit, unit).filter(lambda t: np.linalg.norm(t) > 1e-3)
sign = st.sampled_from([-1.0, 1.0])


def _cell(pick):
    seed, n, k = pick
    parent = _poly(seed, n) if n else box()
    return parent.take([k % parent.n_cells])


@settings(max_examples=60, deadline=None)
@given(pick=cell_pick, normal=direction, vertex=st.integers(0, 100), log_gap=st.floats(-15, -11), sgn=sign)
# a cut 1e-9 off the unit box's face: a 7-face part whose two near-coplanar faces the check merges
@example(pick=(0, 0, 0), normal=(0.0, 1.0, -1e-9), vertex=0, log_gap=-11.0, sgn=-1.0)
def test_planes_a_hair_off_a_vertex(pick, normal, vertex, log_gap, sgn):
    # within 1e-15..1e-11 (of the cell's size) of one of its vertices
    cell = _cell(pick)
    verts, _ = cell.polytope(0)
    n = _unit(normal)
    d = n @ verts[vertex % len(verts)] + sgn * 10 ** log_gap * np.ptp(verts, axis=0).max()
    _check_near_degenerate(cell, n, d)


@settings(max_examples=80, deadline=None)
@given(pick=cell_pick, face=st.integers(0, 100), log_tilt=st.floats(-15, -9), axis=direction,
       where=st.tuples(st.floats(0.01, 1), st.floats(0.01, 1), st.floats(0.01, 1)),
       shift=st.sampled_from([0.0, 1e-15, -1e-15, 1e-13, -1e-13, 1e-11, -1e-11]))
@example(pick=(3, 3, 2), face=0, log_tilt=-13, axis=(0, 0, 1), where=(1, 1, 1), shift=0.0)
@example(pick=(0, 0, 0), face=4, log_tilt=-11, axis=(1, 0, 0), where=(1, 1, 1), shift=0.0)
def test_planes_nearly_parallel_to_a_face(pick, face, log_tilt, axis, where, shift):
    # a face's plane tilted by 1e-15..1e-9 about a line through a point of the face (weights
    # `where` on its first three vertices), moved by `shift` of the cell's size. No Qhull check:
    # it merges facets within 1e-9, so it cannot see the cap at these tilts; the oracle's exact
    # volumes and the combinatorial checks stand in for it
    cell = _cell(pick)
    verts, loops = cell.polytope(0)
    q = verts[loops[face % len(loops)]]
    nf = _unit(np.cross(q[1] - q[0], q[2] - q[0]))
    perp = np.cross(nf, axis)
    if np.linalg.norm(perp) < 1e-3:
        perp = np.cross(nf, [1.0, 0, 0]) if abs(nf[0]) < 0.9 else np.cross(nf, [0, 1.0, 0])
    n = _unit(nf + 10 ** log_tilt * _unit(perp))
    p = np.asarray(where) @ q[:3] / np.sum(where)
    _check_near_degenerate(cell, n, n @ p + shift * np.ptp(verts, axis=0).max(), hull=False)


@settings(max_examples=60, deadline=None)
@given(pick=cell_pick, normal=direction, vertex=st.integers(0, 100), sgn=sign,
       k=st.sampled_from([0.5, 0.9, 0.99, 1.0, 1.01, 1.1, 2.0, 10.0]), parallel=st.booleans())
def test_offsets_right_at_the_tolerance(pick, normal, vertex, sgn, k, parallel):
    # k times the on-plane tolerance off a vertex; `parallel`: along the plane of a face through it
    cell = _cell(pick)
    verts, loops = cell.polytope(0)
    j = vertex % len(verts)
    n = _unit(normal)
    if parallel:
        loop = next(loop for loop in loops if j in loop)
        q = verts[loop]
        n = _unit(np.cross(q[1] - q[0], q[2] - q[0]))
    d = n @ verts[j] + sgn * k * _tol.PLANE * np.ptp(verts, axis=0).max()
    _check_near_degenerate(cell, n, d)


def test_the_issue_sliver_is_merged_back_and_valid_when_kept(monkeypatch):
    # y + 1.14e-13 z = 1: exactly through two cube vertices at y = 1, z = 0, within 1.1e-13 of
    # those at y = 1, z = 1. Parts of 7.4e-14 and 8.6e-15 of their parents, thinner than
    # SLIVER x extent, so both cells are left whole; with SLIVER = 0 they are kept, repaired to
    # valid polytopes
    parent = cut_cube(*random_planes(3, rng=3))
    normal = np.array((0, 0.875, 1e-13))
    offset = normal @ np.array([0.0, 1.0, 0.0])
    cells, parents = split(parent, normal, offset)
    assert cells.n_cells == parent.n_cells and parents.tolist() == list(range(parent.n_cells))
    np.testing.assert_array_equal(cells.vertices, parent.vertices)
    sliver = _tol.SLIVER
    monkeypatch.setattr(_tol, "SLIVER", 0.0)
    cells, parents = split(parent, normal, offset)
    assert cells.n_cells == parent.n_cells + 2
    _check_parts(parent, cells, parents, generic=False)
    small = np.sort(cells.volume / parent.volume[parents])[:2]
    assert 1e-15 < small[0] < small[1] < 1e-13 and sliver > 0


def test_a_degree_two_vertex_is_pruned_and_the_sliver_kept():
    # the unit box with its (x=0, y=1) edge chopped: the top face is a pentagon whose vertex
    # (0.005, 1, 1) is 0.005 from the hinge x = 0 of the plane z + 1e-11 x = 1. With the 1e-13
    # tolerance it, (0, 0.99, 1) and (0, 0, 1) are on the plane, so the top face and the cap of the
    # wedge share two edges and (0, 0.99, 1) is on two faces only; pruned, the wedge is a valid
    # triangular prism of volume ~ 1e-11 / 2 (mean thickness 5e-12, above SLIVER), its own cell
    chopped, _ = split(box(), [-0.01, 0.005, 0], 0.005 * 0.99)
    cell = chopped.take([int(np.argmax(chopped.volume))])
    assert (cell.f[0], cell.v[0]) == (7, 10)
    cells, parents = split(cell, [1e-11, 0, 1], 1.0)
    _check_parts(cell, cells, parents, generic=False)
    wedge = int(np.argmin(cells.volume))
    assert (cells.f[wedge], cells.v[wedge]) == (5, 6)
    # snapping moves at most PLANE x size x area of volume (here 1.7e-14 of the 5e-12)
    assert abs(cells.volume[wedge] - 0.5e-11) < _tol.PLANE * 1.0 * 1.0
    assert _check_against_oracle(cell, cells, [1e-11, 0, 1], 1.0)


def test_a_deep_corner_tetrahedron_is_kept_however_small():
    # a corner cut 1e-5 deep: volume 8.7e-16, far thicker than a sliver, its own cell
    cells, parents = split(box(), [1, 1, 1], 1e-5 * np.sqrt(3) * 1)
    _check_parts(box(), cells, parents, generic=False, hull=False)
    assert cells.n_cells == 2 and sorted(cells.f.tolist()) == [4, 7]
    assert abs(cells.volume.min() - (np.sqrt(3) * 1e-5) ** 3 / 6) < 1e-6 * cells.volume.min()
