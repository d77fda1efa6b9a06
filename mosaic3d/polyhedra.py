"""Many convex polyhedra in flat arrays: vertices, faces as corner cycles, planes.

:class:`Polyhedra` holds K convex polyhedra the way the cells file of DESIGN.md
does: polyhedron i owns ``vertices[vertex_offsets[i]:vertex_offsets[i+1]]`` and
faces ``cell_face_offsets[i]:cell_face_offsets[i+1]``; face j is the cycle of
global vertex indices ``corners[face_offsets[j]:face_offsets[j+1]]``, ordered
counter-clockwise seen from outside (so its outward normal points at the viewer).
Every corner is also a *dart* (directed edge) from its vertex to the next one of
its face; :attr:`Polyhedra.rev` pairs each dart with the reverse dart of the
neighbouring face. All descriptors are numpy expressions over these arrays.

:func:`from_points` builds them from any point sets (a mesh's vertices, a
cell's vertices): the convex hull is recomputed with Qhull, coplanar triangles
are merged into faces with a tolerance relative to the size (``_desc_tol``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Sequence

import numpy as np

from globalchart.errors import MosaicInputError, MosaicValueError

from . import _desc_tol

__all__ = ["Polyhedra", "from_points", "from_cells"]


@dataclass(frozen=True, eq=False)
class Polyhedra:
    """K convex polyhedra (see the module docstring for the layout).

    Attributes
    ----------
    vertices : (M, 3) ndarray of float
    vertex_offsets : (K + 1,) ndarray of int
    corners : (C,) ndarray of int
        Global vertex index of every face corner, faces one after another.
    face_offsets : (F + 1,) ndarray of int
    cell_face_offsets : (K + 1,) ndarray of int
    normals : (F, 3) ndarray of float
        Outward unit normal of every face; the face plane is ``normals @ x == plane_d``.
    plane_d : (F,) ndarray of float
    """

    vertices: np.ndarray
    vertex_offsets: np.ndarray
    corners: np.ndarray
    face_offsets: np.ndarray
    cell_face_offsets: np.ndarray
    normals: np.ndarray
    plane_d: np.ndarray

    def __len__(self) -> int:
        return len(self.vertex_offsets) - 1

    # -- counts ---------------------------------------------------------
    @cached_property
    def n_faces(self) -> np.ndarray:
        """(K,) number of faces f."""
        return np.diff(self.cell_face_offsets)

    @cached_property
    def n_vertices(self) -> np.ndarray:
        """(K,) number of vertices v."""
        return np.diff(self.vertex_offsets)

    @cached_property
    def n_edges(self) -> np.ndarray:
        """(K,) number of edges (half the corners)."""
        return np.add.reduceat(np.diff(self.face_offsets), self.cell_face_offsets[:-1]) // 2 \
            if len(self) else np.zeros(0, np.int64)

    @cached_property
    def face_size(self) -> np.ndarray:
        return np.diff(self.face_offsets)

    @cached_property
    def vertex_degree(self) -> np.ndarray:
        """(M,) number of faces (= edges) at every vertex."""
        return np.bincount(self.corners, minlength=len(self.vertices))

    # -- incidence ------------------------------------------------------
    @cached_property
    def face_cell(self) -> np.ndarray:
        return np.repeat(np.arange(len(self)), self.n_faces)

    @cached_property
    def vertex_cell(self) -> np.ndarray:
        return np.repeat(np.arange(len(self)), self.n_vertices)

    @cached_property
    def corner_face(self) -> np.ndarray:
        return np.repeat(np.arange(len(self.face_size)), self.face_size)

    @cached_property
    def corner_cell(self) -> np.ndarray:
        return self.face_cell[self.corner_face]

    @cached_property
    def next(self) -> np.ndarray:
        """(C,) index of the next corner of the same face (cyclically)."""
        idx = np.arange(len(self.corners)) + 1
        last = self.face_offsets[1:] - 1
        idx[last] = self.face_offsets[:-1]
        return idx

    @cached_property
    def prev(self) -> np.ndarray:
        """(C,) index of the previous corner of the same face (cyclically)."""
        idx = np.arange(len(self.corners)) - 1
        idx[self.face_offsets[:-1]] = self.face_offsets[1:] - 1
        return idx

    @cached_property
    def head(self) -> np.ndarray:
        """(C,) vertex at the head of every dart (the next corner's vertex)."""
        return self.corners[self.next]

    @cached_property
    def rev(self) -> np.ndarray:
        """(C,) the reverse dart of every dart (same edge, the other face)."""
        tail, head = self.corners, self.head
        n = max(len(self.vertices), 1)
        key = tail.astype(np.int64) * n + head
        rkey = head.astype(np.int64) * n + tail
        order = np.argsort(key, kind="stable")
        pos = np.searchsorted(key[order], rkey)
        pos = np.minimum(pos, len(key) - 1)
        rev = order[pos]
        if len(key) and not np.array_equal(key[rev], rkey):
            raise MosaicInputError("faces do not close up: some edge has no face on its other side")
        return rev

    @cached_property
    def edge_darts(self) -> np.ndarray:
        """(E,) one dart per undirected edge (the one whose tail index is smaller)."""
        return np.flatnonzero(self.corners < self.head)

    @cached_property
    def edge_cell(self) -> np.ndarray:
        return self.corner_cell[self.edge_darts]

    @cached_property
    def scale(self) -> np.ndarray:
        """(K,) diagonal of each polyhedron's bounding box (the size tolerances refer to)."""
        if not len(self):
            return np.zeros(0)
        lo = np.minimum.reduceat(self.vertices, self.vertex_offsets[:-1], axis=0)
        hi = np.maximum.reduceat(self.vertices, self.vertex_offsets[:-1], axis=0)
        return np.linalg.norm(hi - lo, axis=1)

    def subset(self, index) -> "Polyhedra":
        """The polyhedra ``index`` (bool mask or integer indices), in that order."""
        idx = np.arange(len(self))[index]
        v0, v1 = self.vertex_offsets[idx], self.vertex_offsets[idx + 1]
        vsel = _ranges(v0, v1)
        vmap = np.full(len(self.vertices), -1, np.int64)
        vmap[vsel] = np.arange(len(vsel))
        fsel = _ranges(self.cell_face_offsets[idx], self.cell_face_offsets[idx + 1])
        csel = _ranges(self.face_offsets[fsel], self.face_offsets[fsel + 1])
        return Polyhedra(self.vertices[vsel], _offsets(v1 - v0), vmap[self.corners[csel]],
                         _offsets(self.face_size[fsel]),
                         _offsets(self.cell_face_offsets[idx + 1] - self.cell_face_offsets[idx]),
                         self.normals[fsel], self.plane_d[fsel])

    def cell_vertices(self, i: int) -> np.ndarray:
        return self.vertices[self.vertex_offsets[i]:self.vertex_offsets[i + 1]]


def _offsets(sizes) -> np.ndarray:
    return np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)


def _ranges(starts, stops) -> np.ndarray:
    """Concatenation of ``arange(s, e)`` for all pairs, vectorized."""
    starts = np.asarray(starts, np.int64)
    lens = np.asarray(stops, np.int64) - starts
    if lens.sum() == 0:
        return np.zeros(0, np.int64)
    offs = np.repeat(starts - np.concatenate([[0], np.cumsum(lens)[:-1]]), lens)
    return np.arange(lens.sum()) + offs


def from_points(points, offsets=None, *, tol: float = _desc_tol.COPLANAR,
                names: Sequence[str] | None = None, on_degenerate: str = "raise",
                progress=None):
    """Convex polyhedra as the hulls of point sets.

    Parameters
    ----------
    points : (N, 3) array_like of float, or a sequence of such arrays
        One array per polyhedron, or all points with ``offsets``.
    offsets : (K + 1,) array_like of int, optional
        Polyhedron i owns ``points[offsets[i]:offsets[i+1]]``.
    tol : float or (K,) array_like of float
        Coplanarity tolerance relative to each polyhedron's size (see ``_desc_tol``), one for all or
        one per polyhedron.
    names : sequence of str, optional
        Names used in error messages (``"cell 3"`` by default).
    on_degenerate : {"raise", "skip"}
        What to do with a flat, linear or point-like body: raise
        :class:`~globalchart.errors.MosaicInputError` naming it, or leave it out.
    progress : callable, optional
        Wraps the loop over polyhedra (a tqdm-like ``progress(iterable, total=K)``).

    Returns
    -------
    Polyhedra, (K,) ndarray of bool
        The polyhedra and which inputs they come from (all True unless skipped).

    Examples
    --------
    >>> import numpy as np
    >>> cube = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)
    >>> square = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]
    >>> p, kept = from_points([cube, square], on_degenerate="skip")
    >>> p.n_faces.tolist(), p.n_vertices.tolist(), kept.tolist()
    ([6], [8], [True, False])
    """
    from scipy.spatial import ConvexHull, QhullError

    if on_degenerate not in ("raise", "skip"):
        raise ValueError(f"on_degenerate must be 'raise' or 'skip'; got {on_degenerate!r}")
    if offsets is None:
        arrays = [np.asarray(p, dtype=float) for p in points]
        bad = next((i for i, a in enumerate(arrays) if a.ndim != 2 or a.shape[1] != 3), None)
        if bad is not None:
            raise MosaicValueError(f"points of {names[bad] if names is not None else f'polyhedron {bad}'} must be "
                                   f"an (M, 3) array of x, y, z; got shape {arrays[bad].shape}")
        sizes = [len(a) for a in arrays]
        pts = np.concatenate([a.reshape(-1, 3) for a in arrays]) if arrays else np.zeros((0, 3))
        offsets = _offsets(sizes)
    else:
        pts = np.asarray(points, dtype=float)
        offsets = np.asarray(offsets, dtype=np.int64)
    k = len(offsets) - 1
    tols = np.broadcast_to(np.asarray(tol, dtype=float), (k,))  # one tolerance, or one per polyhedron
    label = (lambda i: names[i]) if names is not None else (lambda i: f"cell {i}")
    kept = np.zeros(k, bool)
    tris, eqs, tcell = [], [], []
    it = range(k) if progress is None else progress(range(k), total=k)
    for i in it:
        s, e = offsets[i], offsets[i + 1]
        p = pts[s:e]
        why = _degenerate(p, tols[i])
        h = None
        if why is None:
            size = float(np.linalg.norm(np.ptp(p, axis=0)))
            try:
                h = ConvexHull(p.copy(), qhull_options=f"Qc C-{tols[i] * size:.6e}")
            except QhullError:
                why = "is flat (all its points lie in one plane)"
            else:
                if h.volume <= _desc_tol.FLAT * size ** 3:
                    why = "is flat (zero volume)"
        if why is not None:
            if on_degenerate == "raise":
                raise MosaicInputError(f"{label(i)} {why}; a fragment needs a 3D convex hull")
            continue
        kept[i] = True
        tris.append(h.simplices + s)
        eqs.append(h.equations)
        tcell.append(np.full(len(h.simplices), kept.sum() - 1))
    return _assemble(pts, tris, eqs, tcell, int(kept.sum())), kept


def _degenerate(p, tol) -> str | None:
    if len(p) == 0:
        return "has no points"
    if not np.isfinite(p).all():
        return "has NaN or infinite coordinates"
    if len(p) < 4:
        return f"has only {len(p)} points"
    ext = np.ptp(p, axis=0)
    size = float(np.linalg.norm(ext))
    if size == 0:
        return "is a single point"
    sv = np.linalg.svd(p - p.mean(axis=0), compute_uv=False)
    if sv[1] <= tol * size * np.sqrt(len(p)):
        return "is a line (all its points are collinear)"
    if sv[2] <= tol * size * np.sqrt(len(p)):
        return "is flat (all its points lie in one plane)"
    return None


def _assemble(pts, tris, eqs, tcell, k) -> Polyhedra:
    """Merge triangles of one plane into faces and order every face's corners."""
    if not tris:
        z = np.zeros(0, np.int64)
        return Polyhedra(np.zeros((0, 3)), np.zeros(1, np.int64), z, np.zeros(1, np.int64),
                         np.zeros(k + 1, np.int64), np.zeros((0, 3)), np.zeros(0))
    tri = np.concatenate(tris)
    eq = np.concatenate(eqs)
    tc = np.concatenate(tcell)
    # Qhull gives every triangle of a merged facet the facet's plane: equal rows = one face.
    order = np.lexsort((eq[:, 3], eq[:, 2], eq[:, 1], eq[:, 0], tc))
    tri, eq, tc = tri[order], eq[order], tc[order]
    new = np.ones(len(tri), bool)
    new[1:] = (tc[1:] != tc[:-1]) | (eq[1:] != eq[:-1]).any(axis=1)
    tface = np.cumsum(new) - 1
    fv = np.unique(np.column_stack([np.repeat(tface, 3), tri.ravel()]), axis=0)
    # A point on fewer than three faces lies inside a face or an edge: not a vertex.
    nfaces_at = np.bincount(fv[:, 1], minlength=len(pts))
    fv = fv[nfaces_at[fv[:, 1]] >= 3]
    used = np.unique(fv[:, 1])
    vmap = np.full(len(pts), -1, np.int64)
    vmap[used] = np.arange(len(used))
    face_eq = eq[new]
    face_cell = tc[new]
    # order corners counter-clockwise around the outward normal
    face, vert = fv[:, 0], vmap[fv[:, 1]]
    verts = pts[used]
    n = face_eq[:, :3]
    cnt = np.bincount(face, minlength=len(n))
    cen = np.stack([np.bincount(face, verts[vert, d], minlength=len(n)) for d in range(3)], 1)
    cen /= np.maximum(cnt, 1)[:, None]
    ref = np.where(np.abs(n[:, :1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
    u = np.cross(n, ref)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    w = np.cross(n, u)
    rel = verts[vert] - cen[face]
    ang = np.arctan2(np.einsum("ij,ij->i", rel, w[face]), np.einsum("ij,ij->i", rel, u[face]))
    o = np.lexsort((ang, face))
    face, vert = face[o], vert[o]
    # faces reduced below three corners (cannot happen for a proper hull) are dropped
    good = cnt >= 3
    keep_c = good[face]
    face_ids = np.cumsum(good) - 1
    face, vert = face_ids[face[keep_c]], vert[keep_c]
    face_eq, face_cell = face_eq[good], face_cell[good]
    vert_cell = np.zeros(len(used), np.int64)
    vert_cell[vert] = face_cell[face]
    return Polyhedra(
        vertices=verts, vertex_offsets=_offsets(np.bincount(vert_cell, minlength=k)),
        corners=vert.astype(np.int64), face_offsets=_offsets(np.bincount(face, minlength=len(face_eq))),
        cell_face_offsets=_offsets(np.bincount(face_cell, minlength=k)),
        normals=face_eq[:, :3].copy(), plane_d=-face_eq[:, 3].copy())


def from_cells(cells) -> Polyhedra:
    """The exact polytopes of a :class:`mosaic3d.cells.Cells` (no hull recomputed).

    Face loops are taken as they are (counter-clockwise seen from outside); the
    outward normals come from Newell's formula. Use :func:`from_points` on the
    cells' vertices when the faces are not trusted.

    Examples
    --------
    >>> from mosaic3d.polytope import box
    >>> p = from_cells(box())
    >>> p.n_faces.tolist(), p.n_vertices.tolist(), p.n_edges.tolist()
    ([6], [8], [12])
    """
    corners = np.asarray(cells.global_faces, dtype=np.int64)
    fo = np.asarray(cells.face_offsets, dtype=np.int64)
    x = np.asarray(cells.vertices, dtype=float)
    sizes = np.diff(fo)
    face = np.repeat(np.arange(len(sizes)), sizes)
    nxt = np.arange(len(corners)) + 1
    nxt[fo[1:] - 1] = fo[:-1]
    a, b = x[corners], x[corners[nxt]]
    newell = np.stack([np.bincount(face, (a[:, i] - b[:, i]) * (a[:, j] + b[:, j]), minlength=len(sizes))
                       for i, j in ((1, 2), (2, 0), (0, 1))], axis=1)
    n = newell / np.maximum(np.linalg.norm(newell, axis=1, keepdims=True), 1e-300)
    cen = np.stack([np.bincount(face, a[:, d], minlength=len(sizes)) for d in range(3)], 1) / sizes[:, None]
    return Polyhedra(x, np.asarray(cells.offsets, np.int64), corners, fo,
                     np.asarray(cells.cell_face_offsets, np.int64), n, np.einsum("ij,ij->i", n, cen))
