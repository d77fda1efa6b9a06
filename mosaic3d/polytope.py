"""Convex-polytope engine: boxes, splitting cells by planes, independent checks.

Cells live in a :class:`mosaic3d.cells.Cells` (vertices + face loops + planes).
:func:`split` cuts every cell a plane crosses in one vectorized pass;
:func:`split_each` cuts each chosen cell by its own plane (the break model).
Both are exact up to the on-plane tolerance of :mod:`mosaic3d._tol`, relative
to each cell's size: planes through vertices, along edges or nearly parallel to
faces make neither duplicate vertices nor degenerate faces, and the parts'
volumes sum to the parent's.
"""

from __future__ import annotations

import numpy as np

from globalchart.errors import MosaicTypeError, MosaicValueError

from . import _tol
from ._split import split_kernel
from .cells import Cells

__all__ = ["box", "split", "split_each", "add_planes", "hull_counts", "euler_characteristic"]

# cube corner i = x + 2y + 4z; loops counter-clockwise seen from outside
_BOX_FACES = np.array([[0, 4, 6, 2], [1, 3, 7, 5], [0, 1, 5, 4],
                       [2, 6, 7, 3], [0, 2, 3, 1], [4, 5, 7, 6]], dtype=np.int64)


def box(lo=(0.0, 0.0, 0.0), hi=(1.0, 1.0, 1.0)) -> Cells:
    """One axis-aligned box as a :class:`Cells`; its six planes are boundary planes 0–5.

    Plane order: x = lo, x = hi, y = lo, y = hi, z = lo, z = hi.

    Examples
    --------
    >>> b = box(hi=(2, 1, 1))
    >>> b.volume.tolist(), b.planes[:2].tolist()
    ([2.0], [[-1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 2.0]])
    """
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    if lo.shape != (3,) or hi.shape != (3,) or not np.all(hi > lo):
        raise MosaicValueError(f"box needs lo < hi in every coordinate; got lo={lo}, hi={hi}")
    idx = np.arange(8)
    corners = np.where(np.stack([idx & 1, idx >> 1 & 1, idx >> 2 & 1], 1).astype(bool), hi, lo)
    planes = np.zeros((6, 4))
    for axis in range(3):
        planes[2 * axis, axis], planes[2 * axis, 3] = -1.0, 0.0 - lo[axis]
        planes[2 * axis + 1, axis], planes[2 * axis + 1, 3] = 1.0, hi[axis]
    return Cells(corners, np.array([0, 8]), _BOX_FACES.ravel(), np.arange(0, 25, 4),
                 np.array([0, 6]), np.arange(6), planes, np.ones(6, dtype=bool),
                 np.array([float(np.prod(hi - lo))]))


def add_planes(cells: Cells, normals, offsets, *, boundary: bool = False) -> tuple[Cells, np.ndarray]:
    """Append planes ``n · x = d`` to the plane table; returns the cells and the new rows' ids."""
    n = np.atleast_2d(np.asarray(normals, dtype=np.float64))
    d = np.atleast_1d(np.asarray(offsets, dtype=np.float64))
    rows = np.column_stack([n, d])
    ids = np.arange(cells.planes.shape[0], cells.planes.shape[0] + rows.shape[0])
    new = Cells(cells.vertices, cells.offsets, cells.faces, cells.face_offsets, cells.cell_face_offsets,
                cells.face_plane, np.concatenate([cells.planes, rows]),
                np.concatenate([cells.plane_boundary, np.full(rows.shape[0], bool(boundary))]),
                cells.volume, cells.realization)
    return new, ids


def _plane(normal, offset):
    n = np.asarray(normal, dtype=np.float64)
    if n.shape != (3,) or not np.all(np.isfinite(n)):
        raise MosaicTypeError(f"normal must be 3 finite numbers; got {normal!r}")
    norm = float(np.linalg.norm(n))
    if norm == 0:
        raise MosaicValueError("normal must not be the zero vector")
    if not np.isfinite(offset):
        raise MosaicValueError(f"offset must be finite; got {offset!r}")
    return n / norm, float(offset) / norm


def split(cells: Cells, normal, offset, *, boundary: bool = False, plane_id=None):
    """Cut every cell that the plane ``normal · x = offset`` crosses into two.

    Parameters
    ----------
    cells : Cells
    normal : (3,) array_like of float
        Need not be unit length.
    offset : float
    boundary : bool
        Mark the plane as a domain boundary (its faces make cells non-interior).
    plane_id : int, optional
        Use this existing row of ``cells.planes`` instead of appending one.

    Returns
    -------
    cells : Cells
        The unsplit cells in their order, then the parts on the ``+`` side
        (``normal · x > offset``), then those on the ``-`` side.
    parent : (K',) ndarray of int
        The input cell each output cell came from.

    Examples
    --------
    >>> c, parent = split(box(), [1, 1, 1], 1.5)       # a hexagonal section
    >>> c.f.tolist(), c.v.tolist(), round(float(c.volume.sum()), 15)
    ([7, 7], [10, 10], 1.0)
    >>> c, _ = split(box(), [1, 1, 0], 1.0)             # along two edges of the cube
    >>> c.f.tolist(), c.v.tolist(), c.volume.tolist()
    ([5, 5], [6, 6], [0.5, 0.5])
    """
    n, d = _plane(normal, offset)
    if plane_id is None:
        cells, ids = add_planes(cells, n, d, boundary=boundary)
        plane_id = int(ids[0])
    out, parent, _ = split_kernel(cells, n, d, plane_id)
    return out, parent


def split_each(cells: Cells, normals, offsets, *, where=None):
    """Cut cell ``i`` by its own plane ``normals[i] · x = offsets[i]`` (where ``where[i]``).

    A plane that misses its cell leaves it whole. Returns ``(cells, parent)`` as :func:`split`.

    Examples
    --------
    >>> c, parent = split(box(), [1, 0, 0], 0.5)
    >>> c2, p2 = split_each(c, [[0, 1, 0], [0, 0, 1]], [0.5, 0.25])
    >>> sorted(c2.volume.tolist())
    [0.125, 0.25, 0.25, 0.375]
    """
    n = np.asarray(normals, dtype=np.float64)
    d = np.asarray(offsets, dtype=np.float64)
    k = cells.n_cells
    if n.shape != (k, 3) or d.shape != (k,):
        raise MosaicTypeError(f"need normals ({k}, 3) and offsets ({k},); got {n.shape} and {d.shape}")
    norm = np.linalg.norm(n, axis=1)
    active = np.ones(k, dtype=bool) if where is None else np.asarray(where, dtype=bool)
    active = active & (norm > 0) & np.isfinite(d)
    safe = np.where(norm > 0, norm, 1.0)
    n, d = n / safe[:, None], d / safe
    cells, ids = add_planes(cells, n, d)
    out, parent, _ = split_kernel(cells, n, d, ids, active)
    return out, parent


def hull_counts(points, *, tol: float = _tol.COPLANAR) -> tuple[int, int]:
    """(f, v) of the convex hull of ``points``, coplanar facets merged (an independent check).

    Uses scipy's Qhull; facets whose planes agree within ``tol`` (relative to the
    points' extent) count as one face; v counts hull vertices.

    >>> import itertools
    >>> hull_counts(np.array(list(itertools.product([0, 1], repeat=3)), float))
    (6, 8)
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import ConvexHull

    pts = np.asarray(points, dtype=np.float64)
    hull = ConvexHull(pts)
    scale = float(np.ptp(pts, axis=0).max())
    eq = hull.equations                                  # unit outward normals, offsets
    same = (np.abs(eq[:, None, :3] - eq[None, :, :3]).max(-1) <= tol) & \
           (np.abs(eq[:, None, 3] - eq[None, :, 3]) <= tol * scale)
    i, j = np.nonzero(same)
    n_faces, _ = connected_components(coo_matrix((np.ones(i.size), (i, j)), shape=same.shape))
    return int(n_faces), int(len(hull.vertices))


def euler_characteristic(cells: Cells) -> np.ndarray:
    """V − E + F of every cell (2 for a closed polytope), E from the face loops (each edge twice)."""
    corners = np.bincount(cells.face_cell, weights=np.diff(cells.face_offsets), minlength=cells.n_cells)
    return cells.v - (corners // 2).astype(np.int64) + cells.f
