"""Combinatorial repair and validation of freshly split cells (private; used by :mod:`._split`).

Snapping near-plane vertices onto the plane (:mod:`._tol`) is what keeps cuts
through vertices and edges exact, but where a face is nearly parallel to the
plane it can leave a face and the cap sharing a chain of several edges: the
inner vertices of the chain then lie on two faces only. In exact arithmetic each
of them would sit a hair (≤ ``PLANE × scale``) above its own cap vertex; the
snapped part has collapsed that hair, so the vertex is removed from both loops
(the two faces then share one edge, as two planes must), faces left with fewer
than three vertices are dropped, and so on until every vertex is on three faces
or more. This moves at most ``PLANE × scale × area`` of volume.

:func:`closed` then checks what every convex polytope satisfies, per cell: each
directed edge appears once and its reverse once (a closed, consistently oriented
surface), V − E + F = 2, at least four faces. Split cells failing it are left
unsplit by the kernel.
"""

from __future__ import annotations

import numpy as np

from ._index import next_in_group, offsets_from_counts, owner


def prune(verts, off, faces, fo, cfo, face_plane):
    """Drop vertices on fewer than 3 faces and faces with fewer than 3 vertices, until none.

    Arguments are a cell set's arrays (faces cell-local, as in :class:`~mosaic3d.cells.Cells`);
    returns them repaired (the same objects when nothing had to change), order kept.

    >>> from mosaic3d.polytope import box
    >>> b = box()
    >>> out = prune(b.vertices, b.offsets, b.faces, b.face_offsets, b.cell_face_offsets, b.face_plane)
    >>> out[2] is b.faces
    True
    """
    n_cells = off.size - 1
    n_faces = fo.size - 1
    corner_face = owner(fo)
    face_cell = owner(cfo)
    g = faces + off[:-1][face_cell[corner_face]]       # corners as indices into verts
    deg = np.bincount(g, minlength=verts.shape[0])     # faces on each vertex (once per loop)
    if deg.min(initial=3) >= 3:
        return verts, off, faces, fo, cfo, face_plane
    fkeep = np.ones(n_faces, dtype=bool)
    while True:
        ok = deg[g] >= 3
        flen = np.bincount(corner_face[ok], minlength=n_faces)
        fkeep &= flen >= 3
        ok &= fkeep[corner_face]
        if ok.all():
            break
        g, corner_face = g[ok], corner_face[ok]
        deg = np.bincount(g, minlength=verts.shape[0])
    # compact: unused vertices out, faces renumbered, loops back to cell-local indices
    vkeep = deg > 0
    vcell = owner(off)
    new_off = offsets_from_counts(np.bincount(vcell[vkeep], minlength=n_cells))
    new_id = np.cumsum(vkeep) - 1
    face_len = np.bincount(corner_face, minlength=n_faces)[fkeep]
    new_cfo = offsets_from_counts(np.bincount(face_cell[fkeep], minlength=n_cells))
    local = new_id[g] - new_off[:-1][vcell[g]]
    return verts[vkeep], new_off, local, offsets_from_counts(face_len), new_cfo, face_plane[fkeep]


def closed(n_verts, off, faces, fo, cfo, where=None) -> np.ndarray:
    """(K,) bool: every cell is a closed oriented surface of sphere type with at least 4 faces.

    Only the cells ``where`` (K,) bool are checked (the others count as closed).

    >>> from mosaic3d.polytope import box
    >>> b = box()
    >>> closed(8, b.offsets, b.faces, b.face_offsets, b.cell_face_offsets).tolist()
    [True]
    """
    n_cells = off.size - 1
    where = np.ones(n_cells, dtype=bool) if where is None else where
    if not where.any():
        return np.ones(n_cells, dtype=bool)
    corner_face = owner(fo)
    corner_cell = owner(cfo)[corner_face]
    g = faces + off[:-1][corner_cell]
    h = g[next_in_group(fo)]
    sel = where[corner_cell]
    g, h, cc = g[sel], h[sel], corner_cell[sel]
    key = g * n_verts + h
    order = np.argsort(key, kind="stable")
    sk = key[order]
    same = sk[1:] == sk[:-1]
    dup = np.zeros(key.size, dtype=bool)
    dup[order[1:]] = same
    dup[order[:-1]] |= same
    rev = h * n_verts + g
    pos = np.minimum(np.searchsorted(sk, rev), max(sk.size - 1, 0))
    paired = sk[pos] == rev if sk.size else np.zeros(0, dtype=bool)
    bad = np.bincount(cc[dup | ~paired | (g == h)], minlength=n_cells) > 0
    f, v = np.diff(cfo), np.diff(off)
    e2 = np.bincount(cc, minlength=n_cells)               # corners = twice the edges
    return ~where | (~bad & (f >= 4) & (2 * (v + f) - e2 == 4))
