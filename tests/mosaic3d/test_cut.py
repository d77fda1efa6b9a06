"""The cut model against an independent slow reference built on scipy's HalfspaceIntersection."""

import numpy as np
import pytest
from scipy.spatial import HalfspaceIntersection

from globalchart.errors import MosaicTypeError, MosaicValueError
from mosaic3d.cut import cut_cube, cut_model, random_planes

EPS = 1e-10


def _cube():
    a = np.vstack([-np.eye(3), np.eye(3)])
    b = np.concatenate([np.zeros(3), np.ones(3)])
    return a, b


def _reference_cells(normals, offsets):
    """Cells of the cube cut by the planes, each as (A, b, vertices), without our engine.

    Halfspaces ``A x <= b``; each split cell's two parts are recomputed from
    their halfspaces by Qhull's halfspace intersection around an interior point.
    """
    a0, b0 = _cube()
    v0 = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    cells = [(a0, b0, v0)]
    for n, d in zip(normals, offsets):
        out = []
        for a, b, v in cells:
            s = v @ n - d
            if s.max() <= EPS or s.min() >= -EPS:
                out.append((a, b, v))
                continue
            centre = v.mean(axis=0)
            for sign in (1, -1):
                side = sign * s > EPS
                q = v[side].mean(axis=0)
                sq, sc = sign * (q @ n - d), sign * (centre @ n - d)
                lam = 0.5 if sc >= 0 else 0.5 * min(1.0, sq / (sq - sc))
                x = q + lam * (centre - q)
                a2, b2 = np.vstack([a, -sign * n]), np.append(b, -sign * d)
                hs = HalfspaceIntersection(np.column_stack([a2, -b2]), x)
                pts = np.unique(np.round(hs.intersections, 11), axis=0)
                on = np.abs(pts @ a2.T - b2) < 1e-9                # (v, h)
                keep = on.sum(axis=0) >= 3                        # drop redundant halfspaces
                out.append((a2[keep], b2[keep], pts))
        cells = out
    return cells


def _reference_fv(normals, offsets):
    rows = []
    for a, b, v in _reference_cells(normals, offsets):
        # kept halfspaces are faces; the cube's are exactly ±e_i (random normals never are)
        on_box = bool(((np.abs(a) == 1).sum(1) == 1).any())
        rows.append((len(a), len(v), not on_box))
    return np.array(rows, dtype=np.int64).reshape(-1, 3)


@pytest.mark.parametrize("n_planes", [10, 16, 25])
def test_same_planes_same_cells_as_reference(n_planes):
    normals, offsets = random_planes(n_planes, rng=100 + n_planes)
    ref = _reference_fv(normals, offsets)
    cells = cut_cube(normals, offsets)
    ours = np.column_stack([cells.f, cells.v, cells.interior]).astype(np.int64)
    assert cells.n_cells == len(ref)
    assert sorted(map(tuple, ours)) == sorted(map(tuple, ref))


@pytest.mark.parametrize("n", [10, 16, 25])
def test_interior_means_agree_with_reference_statistically(n):
    # independent seeds: the means must agree within their combined statistical error
    r_ours, r_ref = 40, {10: 20, 16: 8, 25: 3}[n]
    ours = [cut_model(n, rng=s) for s in range(r_ours)]
    f1 = np.concatenate([c.f for c in ours])
    v1 = np.concatenate([c.v for c in ours])
    ref = np.concatenate([_reference_fv(*random_planes(n, rng=10_000 + s)) for s in range(r_ref)])
    ref = ref[ref[:, 2] == 1]
    for a, b in ((f1, ref[:, 0]), (v1, ref[:, 1])):
        se = np.hypot(a.std() / np.sqrt(a.size), b.std() / np.sqrt(b.size))
        assert abs(a.mean() - b.mean()) < 4 * se


@pytest.mark.parametrize("n_planes", [1, 3, 30])
def test_cut_model_invariants(n_planes):
    cells = cut_model(n_planes, rng=n_planes, keep="all")
    assert abs(cells.volume.sum() - 1.0) < 1e-12
    assert np.all(cells.volume > 0)
    assert np.all(cells.v == 2 * cells.f - 4)            # simple polyhedra
    assert cells.n_cells <= 1 + n_planes + n_planes * (n_planes - 1) // 2 + \
        n_planes * (n_planes - 1) * (n_planes - 2) // 6
    inner = cut_model(n_planes, rng=n_planes)
    assert inner.n_cells == int(cells.interior.sum())
    np.testing.assert_array_equal(np.sort(inner.volume), np.sort(cells.volume[cells.interior]))


def test_same_seed_same_bytes():
    a, b = cut_model(12, rng=5, keep="all"), cut_model(12, rng=5, keep="all")
    assert a.vertices.tobytes() == b.vertices.tobytes() and a.faces.tobytes() == b.faces.tobytes()
    assert cut_model(12, rng=6).vertices.tobytes() != a.vertices.tobytes()


def test_few_planes_leave_no_interior_cell():
    assert cut_model(1, rng=0).n_cells == 0
    assert cut_model(2, rng=0).n_cells == 0


@pytest.mark.parametrize("bad, err, match", [(0, MosaicValueError, "at least 1"),
                                             (2.5, MosaicTypeError, "integer"),
                                             (True, MosaicTypeError, "integer")])
def test_bad_plane_counts(bad, err, match):
    with pytest.raises(err, match=match):
        cut_model(bad)


def test_bad_keep():
    with pytest.raises(MosaicValueError, match="interior"):
        cut_model(5, keep="inside")
