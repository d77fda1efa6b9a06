"""The split kernel: every active cell cut by its own plane, in one vectorized pass (private).

Algorithm (per cell, all cells at once): classify vertices as +, - or on the
plane with the tolerance of :mod:`mosaic3d._tol`; a cell splits only if it has
vertices strictly on both sides. Edges with ends strictly on opposite sides get
one new vertex, computed from the edge's lower-indexed end so the two faces
sharing the edge get bit-identical points. Each face loop is clipped
(Sutherland–Hodgman), faces left with no strict vertex on a side are dropped
from that side, and the cap face (on-plane vertices and crossings) is sorted by
angle about its mean, reversed between the two children so both stay outward.

Then, only for cells with an on-plane vertex (the only ones that can come out
degenerate), each part is repaired (:func:`mosaic3d._repair.prune`) and checked
(:func:`mosaic3d._repair.closed`); a cell failing it is classified again with the
fine tolerance, and left whole if it still fails. A part thinner on average than
``SLIVER × extent`` (volume / cap area) is merged back: the cell is left whole.
"""

from __future__ import annotations

import numpy as np

from . import _tol
from ._geometry import volumes_centroids
from ._index import next_in_group, offsets_from_counts, ranges
from ._repair import closed, prune
from .cells import Cells, concat_cells


def classify(cells: Cells, normals, offsets, span=None, rel=_tol.PLANE) -> tuple[np.ndarray, np.ndarray]:
    """Signed distances (M,) with on-plane vertices snapped to 0, and sides (M,) in {-1, 0, 1}.

    ``span``: an upper bound of every cell's extent (default: the extent of all vertices);
    ``rel``: the on-plane tolerance relative to each cell's extent.
    """
    verts = cells.vertices
    vcell = cells.vertex_cell
    if normals.ndim == 1:
        s = verts @ normals - offsets
    else:
        s = np.einsum("ij,ij->i", verts, normals[vcell]) - offsets[vcell]
    # per-cell tolerance, needed only where |s| is below the largest possible one
    if span is None:
        span = float((verts.max(axis=0) - verts.min(axis=0)).max())
    tol = np.full(s.shape, rel * float(span))
    near = np.abs(s) <= tol
    if near.any():
        ids = np.unique(vcell[near])
        sub = ranges(cells.offsets[ids], cells.v[ids])
        starts = offsets_from_counts(cells.v[ids])[:-1]
        ext = np.maximum.reduceat(verts[sub], starts, axis=0) - np.minimum.reduceat(verts[sub], starts, axis=0)
        tol[sub] = rel * ext.max(axis=1)[np.repeat(np.arange(ids.size), cells.v[ids])]
    side = (s > tol).astype(np.int8) - (s < -tol).astype(np.int8)
    s = np.where(side == 0, 0.0, s)
    return s, side


def split_kernel(cells: Cells, normals, offsets, plane_ids, active=None, span=None):
    """Split every active cell its plane crosses; returns ``(new_cells, parent, split_index)``.

    ``normals`` (3,) or (K, 3), ``offsets`` scalar or (K,), ``plane_ids`` int or (K,)
    (rows of ``cells.planes`` for the cap faces), ``active`` (K,) bool or None, ``span``
    an upper bound of the cells' extents (splitting never enlarges it; see :func:`classify`).
    New cells: the unsplit ones in order, then the + parts, then the - parts.

    A cell is left whole when one of its parts is a sliver (mean thickness below
    ``SLIVER × extent``) or is not a closed polytope even after the fine retry (see :mod:`._tol`).
    """
    k = cells.n_cells
    normals = np.asarray(normals, dtype=np.float64)
    offsets = np.asarray(offsets, dtype=np.float64)
    if span is None:
        span = float((cells.vertices.max(axis=0) - cells.vertices.min(axis=0)).max()) if cells.n_cells else 1.0
    s, side = classify(cells, normals, offsets, span)
    vcell = cells.vertex_cell
    split = (np.bincount(vcell[side > 0], minlength=k) > 0) & (np.bincount(vcell[side < 0], minlength=k) > 0)
    if active is not None:
        split &= active
    cap_planes = np.broadcast_to(np.asarray(plane_ids, dtype=np.int64), (k,))
    sidx = np.flatnonzero(split)
    if sidx.size == 0:
        return cells, np.arange(k, dtype=np.int64), sidx
    children, valid, big = _parts(cells, s, side, sidx, normals, cap_planes[sidx], span)
    for attempt in range(2):
        if (valid & big).all():
            break
        split[sidx[~big]] = False                         # slivers: merged back, the cell left whole
        if attempt == 0 and (~valid & big).any():
            # a face nearly parallel to the plane was snapped inconsistently: classify those
            # cells again with the fine tolerance (tiny edges, consistent faces)
            redo = np.zeros(k, dtype=bool)
            redo[sidx[~valid & big]] = True
            s2, side2 = classify(cells, normals, offsets, span, _tol.PLANE_FINE)
            fine = redo[vcell]
            s, side = np.where(fine, s2, s), np.where(fine, side2, side)
            both = (np.bincount(vcell[side > 0], minlength=k) > 0) & (np.bincount(vcell[side < 0], minlength=k) > 0)
            split &= both | ~redo
        else:
            split[sidx[~valid]] = False                   # last resort: still invalid, left whole
        sidx = np.flatnonzero(split)
        if sidx.size == 0:
            return cells, np.arange(k, dtype=np.int64), sidx
        children, valid, big = _parts(cells, s, side, sidx, normals, cap_planes[sidx], span)
    keep = np.flatnonzero(~split)
    out = concat_cells([_drop(cells, split)] + children, shared_planes=True)
    return out, np.concatenate([keep, sidx, sidx]), sidx


def _parts(cells: Cells, s, side, sidx, normals, cap_planes, span):
    """The + and - parts of the cells ``sidx``; per cell, whether both are valid polytopes
    (closed, checked only where a vertex is on the plane) and whether both are thicker than slivers."""
    n_s = sidx.size
    # -- gather the split cells: vertices, faces, corners ------------------------
    nv = cells.v[sidx]
    vidx = ranges(cells.offsets[sidx], nv)
    vstart = offsets_from_counts(nv)[:-1]
    vcell_s = np.repeat(np.arange(n_s, dtype=np.int64), nv)
    nf = cells.f[sidx]
    fidx = ranges(cells.cell_face_offsets[sidx], nf)
    fcell_s = np.repeat(np.arange(n_s, dtype=np.int64), nf)
    flen = np.diff(cells.face_offsets)[fidx]
    cidx = ranges(cells.face_offsets[fidx], flen)
    cface = np.repeat(np.arange(fidx.size, dtype=np.int64), flen)
    ca = vstart[fcell_s[cface]] + cells.faces[cidx]       # corner -> candidate (old vertex) id
    cb = ca[next_in_group(offsets_from_counts(flen))]
    sd, sv, v_old = side[vidx], s[vidx], cells.vertices[vidx]
    sa, sb = sd[ca], sd[cb]
    cross = (sa.astype(np.int16) * sb) < 0
    # -- one new vertex per crossing edge, bit-identical from both faces --------
    n_old = vidx.size
    lo, hi = np.minimum(ca, cb)[cross], np.maximum(ca, cb)[cross]
    ukey, inv = np.unique(lo * n_old + hi, return_inverse=True)
    ulo, uhi = ukey // n_old, ukey % n_old
    t = sv[ulo] / (sv[ulo] - sv[uhi])
    p_new = v_old[ulo] + t[:, None] * (v_old[uhi] - v_old[ulo])
    cand_xyz = np.concatenate([v_old, p_new])
    cand_cell = np.concatenate([vcell_s, vcell_s[ulo]])
    cand_side = np.concatenate([sd, np.zeros(ukey.size, dtype=np.int8)])
    xid = np.full(ca.size, -1, dtype=np.int64)
    xid[cross] = n_old + inv.ravel()
    # -- cap polygon: on-plane candidates by angle about their mean -------------
    cap = np.flatnonzero(cand_side == 0)
    cap_cell = cand_cell[cap]
    n_cap = np.bincount(cap_cell, minlength=n_s)
    nrm = np.broadcast_to(normals if normals.ndim == 1 else normals[sidx], (n_s, 3))
    axis = np.eye(3)[np.argmin(np.abs(nrm), axis=1)]
    u = np.cross(nrm, axis)
    u /= np.linalg.norm(u, axis=1)[:, None]
    w = np.cross(nrm, u)                                  # (u, w, n) right-handed
    mean = np.stack([np.bincount(cap_cell, weights=cand_xyz[cap, j], minlength=n_s) for j in range(3)], 1)
    mean /= np.maximum(n_cap, 1)[:, None]
    d = cand_xyz[cap] - mean[cap_cell]
    angle = np.arctan2(np.einsum("ij,ij->i", d, w[cap_cell]), np.einsum("ij,ij->i", d, u[cap_cell]))
    thin = _thin_limit(cand_xyz, cap, cap_cell, angle, mean, n_cap, v_old, vstart)
    children = []
    valid = np.ones(n_s, dtype=bool)
    big = np.ones(n_s, dtype=bool)
    # only a cell with an on-plane vertex can come out degenerate: check those (cheap, rare)
    on = sd == 0
    touched = (np.bincount(vcell_s[on], minlength=n_s) > 0) if on.any() else None
    for sigma in (1, -1):
        # vertices of this side's children, grouped by cell, original order kept
        kept = np.flatnonzero(cand_side * sigma >= 0)
        order = kept[np.argsort(cand_cell[kept], kind="stable")]
        cnt_v = np.bincount(cand_cell[order], minlength=n_s)
        local = np.full(cand_xyz.shape[0], -1, dtype=np.int64)
        local[order] = np.arange(order.size) - offsets_from_counts(cnt_v)[:-1][cand_cell[order]]
        # clipped faces: each corner gives its start vertex (if kept) then its crossing
        ent = np.stack([ca, xid], axis=1).ravel()
        use = np.stack([sa * sigma >= 0, cross], axis=1).ravel()
        ent, ent_face = ent[use], np.repeat(cface, 2)[use]
        cnt = np.bincount(ent_face, minlength=fidx.size)
        strict = np.bincount(cface[sa == sigma], minlength=fidx.size) > 0
        keep_face = (cnt >= 3) & strict
        ent = ent[keep_face[ent_face]]
        kf = np.flatnonzero(keep_face)
        cap_order = cap[np.lexsort((-sigma * angle, cap_cell))]
        face_cell = np.concatenate([fcell_s[kf], np.arange(n_s)])
        face_len = np.concatenate([cnt[kf], n_cap])
        face_plane = np.concatenate([cells.face_plane[fidx[kf]], cap_planes])
        entries = np.concatenate([ent, cap_order])
        forder = np.argsort(face_cell, kind="stable")     # caps last within each cell
        entries = entries[ranges(offsets_from_counts(face_len)[:-1][forder], face_len[forder])]
        fo = offsets_from_counts(face_len[forder])
        cfo = offsets_from_counts(np.bincount(face_cell, minlength=n_s))
        part = (cand_xyz[order], offsets_from_counts(cnt_v), local[entries], fo, cfo, face_plane[forder])
        verts, off, faces, fo, cfo, fplane = part if touched is None else prune(*part)
        vol, _ = volumes_centroids(verts, off, faces, fo, cfo)
        if np.any(vol < 2 * _tol.SLIVER * span ** 3):      # cheap bound first: slivers are rare
            big &= vol >= thin()                          # not a sliver of rounding noise
        if touched is not None:                           # closed, and its cap (last face) kept
            cap_last = fplane[np.maximum(cfo[1:] - 1, 0)] == cap_planes
            valid &= closed(verts.shape[0], off, faces, fo, cfo, touched) & (cap_last | ~touched)
        children.append(Cells(verts, off, faces, fo, cfo, fplane, cells.planes,
                              cells.plane_boundary, vol, cells.realization[sidx]))
    return children, valid, big


def _thin_limit(cand_xyz, cap, cap_cell, angle, mean, n_cap, v_old, vstart):
    """A function giving, per split cell, ``SLIVER × extent × cap area``: parts below it are slivers."""
    def limit():
        n_s = n_cap.size
        order = np.lexsort((angle, cap_cell))
        d = cand_xyz[cap[order]] - mean[cap_cell[order]]
        cr = np.cross(d, d[next_in_group(offsets_from_counts(n_cap))])
        area = 0.5 * np.linalg.norm(np.stack([np.bincount(cap_cell[order], weights=cr[:, j], minlength=n_s)
                                              for j in range(3)], 1), axis=1)
        ext = (np.maximum.reduceat(v_old, vstart) - np.minimum.reduceat(v_old, vstart)).max(axis=1)
        return _tol.SLIVER * ext * area
    return limit


def _drop(cells: Cells, split) -> Cells:
    """The cells not in ``split``, by boolean masks (cheaper than a gather when few are dropped)."""
    keep = ~split
    fkeep = keep[cells.face_cell]
    flen = np.diff(cells.face_offsets)
    ckeep = np.repeat(fkeep, flen)
    return Cells(cells.vertices[keep[cells.vertex_cell]], offsets_from_counts(cells.v[keep]),
                 cells.faces[ckeep], offsets_from_counts(flen[fkeep]), offsets_from_counts(cells.f[keep]),
                 cells.face_plane[fkeep], cells.planes, cells.plane_boundary, cells.volume[keep],
                 cells.realization[keep])
