"""Axis lengths of convex polyhedra: geologists' axes, the smallest box, the smallest shadow.

- :func:`geological_axes`: the field protocol of the paper (SI 5.1): a = the
  largest diameter, b = the largest diameter orthogonal to a (the diameter of the
  projection along a), c = the extent orthogonal to both; y1 = c/a, y2 = b/a.
- :func:`min_volume_box`: the smallest-volume enclosing box, a ≥ b ≥ c, and
  Y1 = c/a, Y2 = b/a (Table S1). Method: *axis enumeration with 2D rotating
  calipers, then local descent*. By O'Rourke's theorem the optimal box has a face
  flush with a hull face, or two adjacent faces each containing a hull edge (its
  normals then lie in those edges' normal cones). First axes tried: every face
  normal and ``_ARC`` points inside every edge's normal cone.
  For each first axis the smallest rectangle around the projection has a side
  along an edge of the projected hull (Freeman–Shapira), and those are projections
  of the polyhedron's edges, so every projected edge direction is tried as the
  second axis: this solves the face-flush case exactly. The ``_STARTS`` best boxes
  are refined: those from an edge's normal cone by a golden-section search along
  that cone (the edge-flush family), then the best ``_DESCEND`` by a descent over rotations (±δ about
  the box's axes and their diagonals, δ halved when nothing helps). The answer is
  always a valid enclosing box, exact in the face-flush case. On cut-model cells,
  against a far costlier search (10 starts, 6 cone samples, 30 steps), 2% of the
  boxes come out more than 1% larger (at most 6%) and 2.5% have Y1 or Y2 off by
  more than 0.05: the smallest box is ill-conditioned where several orientations
  have almost the same volume. The tests check the box is never worse than the
  best of 4000 random orientations on random hulls.
- :func:`min_projected_area`: P, the smallest area of the orthogonal projection.
  The projected area along u is ½ Σ A_j |n_j · u|, linear on each cell of the
  arrangement of the great circles n_j · u = 0 and positive, so its minimum over
  the sphere is at a vertex u ∝ n_i × n_j of the arrangement: exact.

All three run over padded arrays of many polyhedra at once (grouped by size).
"""

from __future__ import annotations

import numpy as np

from .polyhedra import Polyhedra

__all__ = ["geological_axes", "min_volume_box", "min_projected_area"]

_BUDGET = 3_000_000  # floats in the largest temporary array of a chunk
_STARTS = 5  # best enumerated frames refined (golden section along their edge cone)
_ARC = 4     # first axes sampled inside each edge's normal cone
_STEPS = 12  # descent steps (δ from 0.03 rad down to 7e-6)
_ARC_ITERS = 12  # golden-section steps along an edge cone
_EDGE_AXES = False
_DESCEND = 2  # of the starts, how many the rotation descent refines  # also try every edge direction as a box axis


def _pad_index(starts, counts, width):
    """(K, width) indices starts + min(j, count − 1): padding repeats the last item."""
    j = np.arange(width)[None, :]
    return starts[:, None] + np.minimum(j, np.maximum(counts[:, None] - 1, 0))


def _groups(counts, per_cell_cost, budget=_BUDGET):
    """Cells sorted by size, cut into chunks whose *padded* cost stays within budget.

    A chunk is padded to its largest cell, so its cost is (cells) × cost(largest).
    """
    order = np.argsort(counts, kind="stable")
    cost = np.maximum(np.array([per_cell_cost(c) for c in np.asarray(counts)[order]], float), 1.0)
    i = 0
    while i < len(order):
        # largest j with (j − i) · cost[j − 1] ≤ budget (increasing in j since cost is sorted)
        span = (np.arange(i + 1, len(order) + 1) - i) * cost[i:]
        j = i + max(int(np.searchsorted(span, budget, side="right")), 1)
        yield order[i:j]
        i = j


def geological_axes(p: Polyhedra) -> dict:
    """The geologists' axes a ≥ b ≥ c and y1 = c/a, y2 = b/a of every polyhedron.

    Returns
    -------
    dict
        ``lengths`` (K, 3), ``axes`` (K, 3, 3) unit vectors as rows (a, b, c),
        ``y1`` and ``y2`` (K,).

    Examples
    --------
    >>> import numpy as np
    >>> from mosaic3d.polyhedra import from_points
    >>> box = np.array([[i, j, k] for i in (0, 4) for j in (0, 2) for k in (0, 1)], float)
    >>> g = geological_axes(from_points([box])[0])
    >>> np.round(g["lengths"][0], 4).tolist()
    [4.5826, 3.9036, 1.7889]
    """
    k = len(p)
    lengths = np.zeros((k, 3))
    axes = np.zeros((k, 3, 3))
    nv = p.n_vertices
    for idx in _groups(nv, lambda v: 3 * v * v):
        vmax = int(nv[idx].max())
        x = p.vertices[_pad_index(p.vertex_offsets[idx], nv[idx], vmax)]  # (n, V, 3)
        d = x[:, :, None, :] - x[:, None, :, :]
        d2 = np.einsum("nijd,nijd->nij", d, d).reshape(len(idx), -1)
        best = d2.argmax(axis=1)
        avec = d.reshape(len(idx), -1, 3)[np.arange(len(idx)), best]
        a = np.sqrt(d2[np.arange(len(idx)), best])
        ea = avec / a[:, None]
        y = x - np.einsum("nvd,nd->nv", x, ea)[..., None] * ea[:, None, :]
        dy = y[:, :, None, :] - y[:, None, :, :]
        dy2 = np.einsum("nijd,nijd->nij", dy, dy).reshape(len(idx), -1)
        bb = dy2.argmax(axis=1)
        bvec = dy.reshape(len(idx), -1, 3)[np.arange(len(idx)), bb]
        b = np.sqrt(dy2[np.arange(len(idx)), bb])
        eb = bvec / b[:, None]
        ec = np.cross(ea, eb)
        pc = np.einsum("nvd,nd->nv", x, ec)
        c = pc.max(axis=1) - pc.min(axis=1)
        lengths[idx] = np.column_stack([a, b, c])
        axes[idx] = np.stack([ea, eb, ec], axis=1)
    a = np.where(lengths[:, 0] > 0, lengths[:, 0], 1.0)
    return {"lengths": lengths, "axes": axes, "y1": lengths[:, 2] / a, "y2": lengths[:, 1] / a}


def _edge_directions(p: Polyhedra) -> np.ndarray:
    k = p.edge_darts
    e = p.vertices[p.head[k]] - p.vertices[p.corners[k]]
    return e / np.linalg.norm(e, axis=1, keepdims=True)


def min_volume_box(p: Polyhedra) -> dict:
    """The smallest-volume enclosing box of every polyhedron (method in the module docstring).

    Returns
    -------
    dict
        ``lengths`` (K, 3) sorted a ≥ b ≥ c, ``axes`` (K, 3, 3) unit rows matching,
        ``volume`` (K,), ``Y1`` = c/a and ``Y2`` = b/a (K,).

    Examples
    --------
    >>> import numpy as np
    >>> from mosaic3d.polyhedra import from_points
    >>> box = np.array([[i, j, k] for i in (0, 4) for j in (0, 2) for k in (0, 1)], float)
    >>> rot = np.linalg.qr(np.arange(9.0).reshape(3, 3) + np.eye(3))[0]
    >>> b = min_volume_box(from_points([box @ rot.T])[0])
    >>> np.round(b["lengths"][0], 9).tolist(), round(float(b["Y1"][0]), 9)
    ([4.0, 2.0, 1.0], 0.25)
    """
    k = len(p)
    edirs = _edge_directions(p)
    en1 = p.normals[p.corner_face[p.edge_darts]]
    en2 = p.normals[p.corner_face[p.rev[p.edge_darts]]]
    eoff = np.searchsorted(p.edge_cell, np.arange(k + 1))
    ne = np.diff(eoff)
    nf = p.n_faces
    nv = p.n_vertices
    lengths = np.zeros((k, 3))
    axes = np.zeros((k, 3, 3))
    tau = (np.arange(_ARC) + 0.5) / _ARC
    size = nv * (nf + ne * (1 + _ARC)) * ne  # padded work per cell
    for idx in _groups(size, lambda s: s):
        vm, fm, em = int(nv[idx].max()), int(nf[idx].max()), int(ne[idx].max())
        x = p.vertices[_pad_index(p.vertex_offsets[idx], nv[idx], vm)]
        nrm = p.normals[_pad_index(p.cell_face_offsets[idx], nf[idx], fm)]
        ei = _pad_index(eoff[idx], ne[idx], em)
        ed = edirs[ei]
        # first axes inside the normal cone of every edge (O'Rourke's edge-flush boxes)
        n1, n2 = en1[ei], en2[ei]
        ang = np.arccos(np.clip(np.einsum("ned,ned->ne", n1, n2), -1, 1))[..., None, None]
        sl = (np.sin((1 - tau)[:, None] * ang) * n1[:, :, None] + np.sin(tau[:, None] * ang) * n2[:, :, None])
        sl = (sl / np.maximum(np.sin(ang), 1e-300)).reshape(len(idx), em * _ARC, 3)
        ea = em if _EDGE_AXES else 0
        w = np.concatenate([nrm, ed[:, :ea], sl], axis=1)             # (n, W, 3) first axis
        # second axis u ∝ e − (e·w) w, third t = w × u; projections as elementwise products
        # of (V, n, W, E) arrays, vertex axis first so that the extents are V − 1 elementwise
        # max/min (numpy's reductions over a short last axis dominate the run time otherwise)
        xv = np.moveaxis(x, 1, 0)                                     # (V, n, 3)
        pw = np.einsum("nwd,vnd->vnw", w, xv)                         # (V, n, W)
        pe = np.einsum("ned,vnd->vne", ed, xv)                        # (V, n, E)
        ew = w @ np.swapaxes(ed, 1, 2)                                # (n, W, E)
        un = np.linalg.norm(np.cross(w[:, :, None], ed[:, None]), axis=-1)  # |u|, accurate when small
        # padded normals and edges repeat the cell's last one: leave them out
        wvalid = np.concatenate([np.arange(fm)[None, :] < nf[idx][:, None],
                                 np.arange(ea)[None, :] < ne[idx][:, None],
                                 np.repeat(np.arange(em)[None, :] < ne[idx][:, None], _ARC, axis=1)],
                                axis=1)
        evalid = np.arange(em)[None, :] < ne[idx][:, None]
        ok = (un > 1e-7) & wvalid[:, :, None] & evalid[:, None, :]
        lu = _ptp0(pe[:, :, None, :] - ew[None] * pw[..., None])      # |u| × extent along u
        ex = np.cross(ed[None, :, :, :], xv[:, :, None, :])           # (V, n, E, 3) e × x
        lt = _ptp0(np.einsum("nwd,vned->vnwe", w, ex))                # (w × e)·x = |u| t·x
        del ex
        lw = _ptp0(pw)
        safe = np.where(ok, un, 1.0)
        vol = np.where(ok, lw[:, :, None] * lu * lt / (safe * safe), np.inf).reshape(len(idx), -1)
        nstart = min(_STARTS, vol.shape[1])
        best = np.argpartition(vol, nstart - 1, axis=1)[:, :nstart] if vol.shape[1] > nstart \
            else np.argsort(vol, axis=1)
        iw, ie = np.divmod(best, em)
        r = np.arange(len(idx))[:, None]
        fw = w[r, iw]
        fu = (ed[r, ie] - ew[r, iw, ie][..., None] * fw) / safe[r, iw, ie][..., None]
        frames = np.stack([fw, fu, np.cross(fw, fu)], axis=2)         # (n, s, 3, 3)
        # starts from an edge's normal cone: search that O'Rourke family (first face flush
        # with edge i, second axis from edge j) along the cone before the descent
        arc = iw >= fm + ea
        if arc.any():
            ii = np.where(arc, (iw - fm - ea) // _ARC, 0)
            frames = np.where(arc[..., None, None],
                              _arc_search(x, n1[r, ii], n2[r, ii], ang[r, ii, 0, 0], ed[r, ie]), frames)
        if frames.shape[1] > _DESCEND:  # descend from the best few only (the costly part)
            keep = np.argsort(_box_volume(x, frames), axis=1)[:, :_DESCEND]
            frames = np.take_along_axis(frames, keep[..., None, None], axis=1)
        frames, fvol = _descend(x, frames)
        pick = fvol.argmin(axis=1)
        ax = frames[np.arange(len(idx)), pick]
        proj = np.einsum("nad,nvd->nav", ax, x)
        ls = proj.max(-1) - proj.min(-1)
        o = np.argsort(-ls, axis=1)
        lengths[idx] = np.take_along_axis(ls, o, axis=1)
        axes[idx] = np.take_along_axis(ax, o[:, :, None], axis=1)
    a = np.where(lengths[:, 0] > 0, lengths[:, 0], 1.0)
    return {"lengths": lengths, "axes": axes, "volume": lengths.prod(axis=1),
            "Y1": lengths[:, 2] / a, "Y2": lengths[:, 1] / a}


def _ptp0(a):
    """max − min over the first axis, as elementwise maxima/minima of its slices."""
    hi = a[0].copy()
    lo = a[0].copy()
    for i in range(1, len(a)):
        np.maximum(hi, a[i], out=hi)
        np.minimum(lo, a[i], out=lo)
    return hi - lo


def _box_volume(x, frames):
    """Volumes of the boxes with axes ``frames`` (n, s, 3, 3) around the points x (n, V, 3)."""
    proj = frames @ np.swapaxes(x, 1, 2)[:, None]
    return np.prod(proj.max(-1) - proj.min(-1), axis=-1)


def _arc_frames(n1, n2, ang, ej, tau):
    """Frames with first axis slerp(n1, n2, τ) and second axis along ej projected off it."""
    sa = np.maximum(np.sin(ang), 1e-300)[..., None]
    w = (np.sin((1 - tau) * ang)[..., None] * n1 + np.sin(tau * ang)[..., None] * n2) / sa
    u = ej - np.einsum("nsd,nsd->ns", ej, w)[..., None] * w
    u /= np.maximum(np.linalg.norm(u, axis=-1, keepdims=True), 1e-300)
    return np.stack([w, u, np.cross(w, u)], axis=2)


def _arc_search(x, n1, n2, ang, ej, *, iters: int | None = None):
    """Golden-section search of the box volume over τ ∈ [0, 1] of each start's edge cone."""
    iters = _ARC_ITERS if iters is None else iters
    gr = (np.sqrt(5) - 1) / 2
    lo, hi = np.zeros(ang.shape), np.ones(ang.shape)
    c, d = hi - gr * (hi - lo), lo + gr * (hi - lo)
    fc = _box_volume(x, _arc_frames(n1, n2, ang, ej, c))
    fd = _box_volume(x, _arc_frames(n1, n2, ang, ej, d))
    for _ in range(iters):
        left = fc < fd
        hi = np.where(left, d, hi)
        lo = np.where(left, lo, c)
        c_new = hi - gr * (hi - lo)
        d_new = lo + gr * (hi - lo)
        # one new evaluation per bracket: the surviving interior point is reused
        probe = np.where(left, c_new, d_new)
        fp = _box_volume(x, _arc_frames(n1, n2, ang, ej, probe))
        c2 = np.where(left, c_new, d)
        fc2 = np.where(left, fp, fd)
        d2 = np.where(left, c, d_new)
        fd2 = np.where(left, fc, fp)
        c, fc, d, fd = c2, fc2, d2, fd2
    tau = np.where(fc < fd, c, d)
    return _arc_frames(n1, n2, ang, ej, tau)


def _generators():
    """Skew matrices of the rotation axes tried: the frame's axes and the six diagonals, both senses."""
    e = np.eye(3)
    dirs = np.vstack([e, (e[[0, 0, 1]] + e[[1, 2, 2]]) / np.sqrt(2), (e[[0, 0, 1]] - e[[1, 2, 2]]) / np.sqrt(2)])
    k = np.zeros((len(dirs), 3, 3))
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -dirs[:, 2], dirs[:, 1], -dirs[:, 0]
    k -= np.swapaxes(k, 1, 2)
    k = np.concatenate([k, -k])
    return k, k @ k


def _descend(x, frames, *, steps: int | None = None, delta: float = 0.03):
    """Local descent of the box volume over rotations, from several start frames at once.

    Each step tries rotations by ±δ about the frame's axes and their diagonals (in the
    frame's own coordinates, so a trial is nine elementwise products), keeps the best if
    it shrinks the box and halves δ otherwise (δ from 0.03 rad, halved at most ``_STEPS`` times).
    """
    steps = _STEPS if steps is None else steps
    n, s = frames.shape[:2]
    y = np.einsum("nsad,vnd->vnsa", frames, np.moveaxis(x, 1, 0))  # (V, n, s, 3) frame coordinates
    vol = np.prod(_ptp0(y), axis=-1)
    d = np.full((n, s), delta)
    k1, k2 = _generators()                                # (G, 3, 3)
    eye = np.eye(3)
    for _ in range(steps):
        g = eye + np.sin(d)[..., None, None, None] * k1 + (1 - np.cos(d))[..., None, None, None] * k2
        # (V, n, s, G, 3): rotated coordinates, summed over the three input axes
        yr = (g[..., 0] * y[:, :, :, None, None, 0] + g[..., 1] * y[:, :, :, None, None, 1]
              + g[..., 2] * y[:, :, :, None, None, 2])
        cv = np.prod(_ptp0(yr), axis=-1)                  # (n, s, G)
        j = cv.argmin(axis=2)
        bestv = np.take_along_axis(cv, j[..., None], axis=2)[..., 0]
        better = bestv < vol
        gj = np.take_along_axis(g, j[..., None, None, None], axis=2)[:, :, 0]
        ybest = np.take_along_axis(yr, j[None, ..., None, None], axis=3)[:, :, :, 0]
        y = np.where(better[None, ..., None], ybest, y)
        frames = np.where(better[..., None, None], gj @ frames, frames)
        vol = np.where(better, bestv, vol)
        d = np.where(better, d, d / 2)
    # re-orthonormalize (rounding drift over the steps)
    q, rr = np.linalg.qr(np.swapaxes(frames, -1, -2))
    frames = np.swapaxes(q * np.sign(np.diagonal(rr, axis1=-2, axis2=-1))[..., None, :], -1, -2)
    return frames, _box_volume(x, frames)


def min_projected_area(p: Polyhedra, areas=None) -> np.ndarray:
    """(K,) smallest area of an orthogonal projection (shadow) of every polyhedron (exact).

    Examples
    --------
    >>> import numpy as np
    >>> from mosaic3d.polyhedra import from_points
    >>> box = np.array([[i, j, k] for i in (0, 4) for j in (0, 2) for k in (0, 1)], float)
    >>> float(min_projected_area(from_points([box])[0])[0])
    2.0
    """
    from ._mass import face_areas

    areas = face_areas(p) if areas is None else areas
    nf = p.n_faces
    out = np.zeros(len(p))
    for idx in _groups(nf, lambda f: f ** 3 + 3 * f * f):
        fm = int(nf[idx].max())
        pi = _pad_index(p.cell_face_offsets[idx], nf[idx], fm)
        n = p.normals[pi]
        ar = np.where(np.arange(fm)[None, :] < nf[idx][:, None], areas[pi], 0.0)
        c = np.cross(n[:, :, None, :], n[:, None, :, :]).reshape(len(idx), -1, 3)
        c = np.concatenate([c, n], axis=1)  # face normals too (harmless, never below the minimum)
        cn = np.linalg.norm(c, axis=-1)
        ok = cn > 1e-9
        c = c / np.where(ok, cn, 1.0)[..., None]
        proj = 0.5 * np.einsum("nf,ncf->nc", ar, np.abs(np.einsum("ncd,nfd->ncf", c, n)))
        out[idx] = np.where(ok, proj, np.inf).min(axis=1)
    return out
