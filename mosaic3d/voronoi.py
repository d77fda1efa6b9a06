"""Poisson–Voronoi mosaics in a periodic box, as exact polytopes.

Seeds are uniform in the box (a fixed number: the binomial version of the
Poisson process). scipy's Voronoi of the seeds and their periodic images near
the box gives each seed's neighbours; each cell is then built exactly by the
polytope engine, cutting a box around the seed by the bisector of every
neighbour (all cells at once, one neighbour per pass). Cells tile the torus:
they are not clipped, none is on a boundary, and their volumes sum to the
box's (checked). Large-box means approach f̄ = 2 + 48π²/35 ≈ 15.54 and
v̄ = 96π²/35 ≈ 27.07.
"""

from __future__ import annotations

import numpy as np

from globalchart.errors import MosaicValueError

from ._index import offsets_from_counts
from ._split import split_kernel
from .cells import Cells
from .cut import _count
from .polytope import _BOX_FACES, add_planes

__all__ = ["voronoi_cells", "periodic_neighbours", "F_MEAN", "V_MEAN"]

F_MEAN = 2 + 48 * np.pi ** 2 / 35
V_MEAN = 96 * np.pi ** 2 / 35


def _images(points, size, margin):
    """Seeds and their periodic images within ``margin`` of the box; returns (pts, seed index)."""
    shifts = np.array([[i, j, k] for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)], float)
    shifts = shifts[np.argsort(np.abs(shifts).sum(1), kind="stable")]   # (0, 0, 0) first
    pts = (points[None, :, :] + size * shifts[:, None, :]).reshape(-1, 3)
    seed = np.tile(np.arange(len(points)), len(shifts))
    keep = np.all((pts > -margin) & (pts < size + margin), axis=1)
    return pts[keep], seed[keep]


def periodic_neighbours(points, size: float = 1.0):
    """Voronoi neighbours of every seed on the torus, via scipy on seeds plus images.

    Returns ``(ridges (E, 2) of seed / image-point indices, pts, lo, hi)``: rows of
    ``pts`` (seeds first, in order, then images), and each seed's cell bounding box
    from scipy's Voronoi vertices.
    """
    from scipy.spatial import Voronoi

    n = len(points)
    margin = min(size, 3.0 * size / n ** (1 / 3))
    for _ in range(4):
        pts, _seed = _images(points, size, margin)
        vor = Voronoi(pts)
        regions = [vor.regions[vor.point_region[i]] for i in range(n)]
        ok = all(len(r) and -1 not in r for r in regions)
        verts = [vor.vertices[r] for r in regions] if ok else None
        if ok and all(np.all((v > -margin) & (v < size + margin)) for v in verts):
            break
        margin = min(2 * margin, size)      # a cell reached the images' edge: more images
    else:
        raise MosaicValueError("could not enclose every Voronoi cell; use more seeds")
    lo = np.array([v.min(0) for v in verts])
    hi = np.array([v.max(0) for v in verts])
    rp = vor.ridge_points
    rp = rp[(rp[:, 0] < n) | (rp[:, 1] < n)]
    return rp, pts, lo, hi


def _boxes(lo, hi) -> Cells:
    k = len(lo)
    idx = np.arange(8)
    bits = np.stack([idx & 1, idx >> 1 & 1, idx >> 2 & 1], 1).astype(bool)
    corners = np.where(bits[None], hi[:, None, :], lo[:, None, :]).reshape(-1, 3)
    planes = np.zeros((k, 6, 4))
    for a in range(3):
        planes[:, 2 * a, a], planes[:, 2 * a, 3] = -1.0, -lo[:, a]
        planes[:, 2 * a + 1, a], planes[:, 2 * a + 1, 3] = 1.0, hi[:, a]
    return Cells(corners, np.arange(0, 8 * k + 1, 8), np.tile(_BOX_FACES.ravel(), k),
                 np.arange(0, 24 * k + 1, 4), np.arange(0, 6 * k + 1, 6), np.arange(6 * k),
                 planes.reshape(-1, 4), np.zeros(6 * k, dtype=bool), np.prod(hi - lo, axis=1))


def voronoi_cells(n_points: int, *, rng=None, size: float = 1.0, points=None) -> Cells:
    """The Poisson–Voronoi mosaic of ``n_points`` uniform seeds in a periodic cube.

    Parameters
    ----------
    n_points : int
        Number of seeds (≥ 8); ignored when ``points`` is given.
    rng : int, numpy.random.Generator or None
    size : float
        Edge of the periodic cube.
    points : (K, 3) array_like, optional
        Seeds to use instead of random ones (inside the cube).

    Returns
    -------
    Cells
        Cell ``i`` is the Voronoi cell of seed ``i`` (not wrapped into the box).

    Examples
    --------
    >>> cells = voronoi_cells(60, rng=2)
    >>> bool(abs(cells.volume.sum() - 1) < 1e-9), bool(np.all(cells.v == 2 * cells.f - 4))
    (True, True)
    """
    if points is None:
        n_points = _count(n_points, "n_points")
        if n_points < 8:
            raise MosaicValueError(f"a periodic Voronoi mosaic needs at least 8 seeds; got {n_points}")
        points = np.random.default_rng(rng).random((n_points, 3)) * size
    points = np.asarray(points, dtype=np.float64)
    n = len(points)
    ridges, pts, lo, hi = periodic_neighbours(points, size)
    pad = 0.01 * (hi - lo).max(axis=1, keepdims=True)
    cells = _boxes(lo - pad, hi + pad)
    # neighbour lists per seed: (seed, other) rows, grouped by seed
    a, b = ridges[:, 0], ridges[:, 1]
    pairs = np.concatenate([np.column_stack([a, b])[a < n], np.column_stack([b, a])[b < n]])
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    deg = np.bincount(pairs[:, 0], minlength=n)
    start = offsets_from_counts(deg)[:-1]
    rank = np.arange(len(pairs)) - start[pairs[:, 0]]
    seed_of = np.arange(n)                             # which seed each current cell belongs to
    for j in range(int(deg.max())):
        sel = pairs[rank == j]
        other = np.full(n, -1)
        other[sel[:, 0]] = sel[:, 1]
        o = other[seed_of]
        active = o >= 0
        p, q = points[seed_of], pts[np.where(active, o, 0)]
        normal = np.where(active[:, None], q - p, [1.0, 0, 0])
        offset = np.einsum("ij,ij->i", normal, (p + q) / 2)
        cells, ids = add_planes(cells, normal, offset)
        out, parent, sidx = split_kernel(cells, normal, offset, ids, active)
        n_keep = cells.n_cells - sidx.size
        rows = np.concatenate([np.arange(n_keep), np.arange(n_keep + sidx.size, n_keep + 2 * sidx.size)])
        cells, seed_of = out.take(rows), seed_of[parent[rows]]
    cells = cells.take(np.argsort(seed_of, kind="stable"))
    if np.any(cells.face_plane < 6 * n) or abs(cells.volume.sum() - size ** 3) > 1e-9 * size ** 3:
        raise MosaicValueError("Voronoi construction did not close every cell (degenerate seeds?)")
    return cells
