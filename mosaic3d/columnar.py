"""Columnar mosaics: prisms over a periodic 2D Poisson–Voronoi base, stacked in layers.

The base is the Voronoi tessellation of uniform seeds in a periodic square
(scipy.spatial); every column is cut by ``layers`` horizontal planes at
uniform heights of a periodic slab, so each cell is a prism with f = k + 2 faces
and v = 2k vertices over a k-gon. With the planar Voronoi mean k̄ = 6 the
cells average [f̄, v̄] = [8, 12] (Domokos et al. 2020, "columnar mosaic").
"""

from __future__ import annotations

import numpy as np

from globalchart.errors import MosaicValueError

from ._geometry import face_planes, volumes_centroids
from ._index import offsets_from_counts, ranges
from .cells import Cells
from .cut import _count

__all__ = ["voronoi_polygons_2d", "columnar_cells", "MIN_COLUMNS"]

#: Fewest seeds of the periodic 2D Voronoi base (fewer cannot enclose every cell on the torus).
MIN_COLUMNS = 4


def voronoi_polygons_2d(points, size: float = 1.0) -> list[np.ndarray]:
    """Counter-clockwise Voronoi polygons (k, 2) of seeds on the periodic square ``[0, size)²``."""
    from scipy.spatial import Voronoi

    pts = np.asarray(points, dtype=np.float64)
    n = len(pts)
    shifts = np.array([[i, j] for i in (-1, 0, 1) for j in (-1, 0, 1)], float)
    shifts = shifts[np.argsort(np.abs(shifts).sum(1), kind="stable")]
    allp = (pts[None] + size * shifts[:, None]).reshape(-1, 2)
    margin = min(size, 3.0 * size / np.sqrt(n))
    for _ in range(4):
        keep = np.all((allp > -margin) & (allp < size + margin), axis=1)
        keep[:n] = True
        vor = Voronoi(allp[keep])
        regions = [vor.regions[vor.point_region[i]] for i in range(n)]
        if all(len(r) and -1 not in r for r in regions):
            polys = [vor.vertices[r] for r in regions]
            # a corner is right only if no image left out beyond the margin is nearer than its seed:
            # else the cell is too large and overlaps its neighbour (a rare draw did, by 4e-7)
            ok = True
            for i, p in enumerate(polys):
                r = np.hypot(*(p - pts[i]).T)
                room = np.minimum(p + margin, size + margin - p).min(axis=1)
                if not np.all(r < room):
                    ok = False
                    break
            if ok:
                break
        margin = min(2 * margin, size)
    else:
        raise MosaicValueError("could not enclose every 2D Voronoi cell; use more seeds")
    out = []
    for p in polys:
        x, y = p[:, 0], p[:, 1]
        area2 = np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))
        out.append(p if area2 > 0 else p[::-1])
    return out


def columnar_cells(n_columns: int, *, layers: int = 1, rng=None, size: float = 1.0,
                   height: float = 1.0) -> Cells:
    """Prisms over a periodic 2D Voronoi base of ``n_columns`` seeds, ``layers`` per column.

    Examples
    --------
    >>> cells = columnar_cells(50, layers=2, rng=0)
    >>> cells.n_cells, float(cells.f.mean()), float(cells.v.mean()), bool(abs(cells.volume.sum() - 1) < 1e-12)
    (100, 8.0, 12.0, True)
    """
    n_columns = _count(n_columns, "n_columns")
    layers = _count(layers, "layers")
    if n_columns < MIN_COLUMNS:
        raise MosaicValueError(f"a periodic Voronoi base needs at least {MIN_COLUMNS} seeds; got {n_columns}")
    rng = np.random.default_rng(rng)
    seeds = rng.random((n_columns, 2)) * size
    polys = voronoi_polygons_2d(seeds, size)
    z = np.sort(rng.random(layers)) * height if layers > 1 else np.array([0.0])
    z_top = np.append(z[1:], z[0] + height)
    k = np.array([len(p) for p in polys])
    ring = np.concatenate(polys)                               # all polygon corners, (Σk, 2)
    ring_off = offsets_from_counts(k)
    # cells: column c, layer l → 2k vertices (bottom ring then top ring)
    col = np.repeat(np.arange(n_columns), layers)
    lay = np.tile(np.arange(layers), n_columns)
    kc = k[col]
    corner = ranges(ring_off[col], kc)                         # index into ring per bottom vertex
    cell_of_corner = np.repeat(np.arange(col.size), kc)
    bottom = np.column_stack([ring[corner], z[lay][cell_of_corner]])
    top = np.column_stack([ring[corner], z_top[lay][cell_of_corner]])
    vstart = offsets_from_counts(2 * kc)
    rows = ranges(vstart[:-1], kc)
    verts = np.empty((vstart[-1], 3))
    verts[rows], verts[rows + np.repeat(kc, kc)] = bottom, top
    # faces per cell: bottom (reversed), top, k side quads (b_i, b_i+1, t_i+1, t_i)
    i = np.arange(kc.sum()) - np.repeat(offsets_from_counts(kc)[:-1], kc)     # local corner index
    kk = np.repeat(kc, kc)
    nxt = (i + 1) % kk
    side = np.stack([i, nxt, nxt + kk, i + kk], axis=1)
    bot_loop = (kk - 1 - i)                                    # reversed bottom ring
    face_len = np.concatenate([kc, kc, np.full(kc.sum(), 4)])
    face_cell = np.concatenate([np.arange(col.size), np.arange(col.size), cell_of_corner])
    face_key = np.concatenate([np.zeros(col.size), np.ones(col.size), 2 + i])
    entries = np.concatenate([bot_loop, i + kk, side.ravel()])
    order = np.lexsort((face_key, face_cell))
    start = offsets_from_counts(face_len)[:-1]
    faces = entries[ranges(start[order], face_len[order])]
    fo = offsets_from_counts(face_len[order])
    cfo = offsets_from_counts(kc + 2)
    off = vstart
    vol, _ = volumes_centroids(verts, off, faces, fo, cfo)
    planes = face_planes(verts, off, faces, fo, cfo)
    return Cells(verts, off, faces, fo, cfo, np.arange(fo.size - 1), planes,
                 np.zeros(fo.size - 1, dtype=bool), vol)
