"""Axis lengths of convex polyhedra: geologists' axes, the smallest box, the smallest shadow.

- :func:`geological_axes`: the field protocol of the paper (SI 5.1): a = the
  largest diameter, b = the largest diameter orthogonal to a (the diameter of the
  projection along a), c = the extent orthogonal to both; y1 = c/a, y2 = b/a.
- :func:`min_volume_box`: the smallest-volume enclosing box, a ≥ b ≥ c, and
  Y1 = c/a, Y2 = b/a (Table S1). Method: **O'Rourke's characterization searched
  exhaustively** (J. O'Rourke, "Finding minimal enclosing boxes", Int. J. Comput.
  Inf. Sci. 14, 1985): a smallest box has two adjacent faces each containing an
  edge of the hull. Three families cover that:

  1. *face-flush*: a box face contains a hull face. Every face normal is tried as
     the first axis and every projected edge direction as the second (by
     Freeman–Shapira the smallest rectangle around the projection has a side on a
     projected edge, the projection of a hull edge): exact.
  2. *edge along a box edge* (both faces contain the same hull edge): every edge
     direction as the first axis, then as in 1: exact.
  3. *edge–edge* (:mod:`mosaic3d._minbox`): for every pair of edges i < j, the first
     normal n1 sweeps edge i's normal cone (one angle θ), n2 = n1 × e_j must lie in
     ± edge j's normal cone — the condition (n1·m_j1)(n1·m_j2) ≤ 0 on its two face
     normals, which cuts θ into at most two intervals — and n3 = n1 × n2. The volume
     is sampled on every interval (7 points, then 17 on the intervals within 20 %
     of the best), and every discrete local minimum within 15 % is refined by a
     golden-section search to a bracket below 10⁻¹⁰ rad; a bracket is dropped early
     only when its lowest probe minus twice its steepest observed slope times its
     width still exceeds the best box.

  The answer is always a real enclosing box. Family 3 is a one-dimensional search,
  exact up to the sampling resolving every dip of V(θ) (the volume is smooth
  between the θ where a supporting vertex changes): on random hulls it matches a
  Nelder–Mead brute force over rotations from many starts to 10⁻¹⁰ (never worse
  than 10⁻⁹), and on 13,000 cut-model cells and 1,500 random hulls a run with 97
  samples per interval, no pruning and 60 refinement steps finds no box smaller by
  more than 10⁻⁹. The
  regular tetrahedron shows why family 3 matters: its smallest box is the cube on
  its edges (volume 1/2 of the best face-flush box). Boxes within ``BOX_TIE`` = 10⁻⁴ of
  the smallest volume are ties (:mod:`mosaic3d._desc_tol`; they are structural: around a
  right triangle the rectangles on the legs and on the hypotenuse have equal areas, and
  the optimum often sits where two rectangles around a projection are equal); the most
  isotropic one (largest Y1 up to ``BOX_Y_TIE``, then largest Y2) is returned, chosen
  among the boxes of all three families at once, so Y1, Y2 do not depend on the body's
  position, numbering or rounding (float32 copies, 10⁻⁶ perturbations of the vertices).
  Only converged boxes take part: a bracket that may come within ``BOX_TIE`` of the best
  is refined to the end, and the point where a family-3 search closes in on a family-2
  box (n1 ∥ e_j, where its V is undefined) is left to family 2.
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
_BOX_BUDGET = 6_000_000  # the same for the smallest box (larger chunks: less per-call overhead)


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
    """The smallest-volume enclosing box of every polyhedron (exact; method in the module docstring).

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
    from . import _minbox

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
    # padded floats per cell in the largest temporaries: the flush enumeration's (V, W, E)
    # arrays and the edge-pair samples (≈ one interval a pair, ne²/2 pairs, _M samples)
    size = nv * np.maximum(3 * (nf + ne) * ne, ne * ne * _minbox._M // 2)
    for idx in _groups(size, lambda s: s, budget=_BOX_BUDGET):
        vm, fm, em = int(nv[idx].max()), int(nf[idx].max()), int(ne[idx].max())
        x = p.vertices[_pad_index(p.vertex_offsets[idx], nv[idx], vm)]
        nrm = p.normals[_pad_index(p.cell_face_offsets[idx], nf[idx], fm)]
        ei = _pad_index(eoff[idx], ne[idx], em)
        ed = edirs[ei]
        evalid = np.arange(em)[None, :] < ne[idx][:, None]
        wvalid = np.concatenate([np.arange(fm)[None, :] < nf[idx][:, None], evalid], axis=1)
        fvol, fsides, fframes = _flush_boxes(x, np.concatenate([nrm, ed], axis=1), wvalid, ed, evalid)
        cc, evol, eframes = _minbox.edge_pair_candidates(x, ed, en1[ei], en2[ei], evalid,
                                                         bound=fvol.min(axis=1))
        # one choice among the boxes of all families (the smallest; among ties the most isotropic)
        n, nfl = fvol.shape
        pos, width = _minbox._ranks(cc, n)
        vol = np.concatenate([fvol, np.full((n, width), np.inf)], axis=1)
        sides = np.concatenate([fsides, np.ones((n, width, 3))], axis=1)
        vol[cc, nfl + pos] = evol
        sides[cc, nfl + pos] = _minbox._extents(eframes, x[cc])
        best = _minbox.choose_boxes(vol, sides)
        ax = fframes(np.minimum(best, nfl - 1))
        row = np.full((n, width), 0)
        row[cc, pos] = np.arange(len(cc))
        from_e = best >= nfl
        if from_e.any():
            ax[from_e] = eframes[row[np.flatnonzero(from_e), best[from_e] - nfl]]
        ls = np.ptp(np.einsum("nad,nvd->nav", ax, x), axis=-1)
        o = np.argsort(-ls, axis=1)
        lengths[idx] = np.take_along_axis(ls, o, axis=1)
        axes[idx] = np.take_along_axis(ax, o[:, :, None], axis=1)
    a = np.where(lengths[:, 0] > 0, lengths[:, 0], 1.0)
    return {"lengths": lengths, "axes": axes, "volume": lengths.prod(axis=1),
            "Y1": lengths[:, 2] / a, "Y2": lengths[:, 1] / a}


def _flush_boxes(x, w, wvalid, ed, evalid):
    """Boxes with first axis among w (n, W, 3) and second axis along a projected edge.

    With w a face normal these are O'Rourke's face-flush boxes, with w an edge direction
    the boxes with an edge along a box edge; both exact by Freeman–Shapira (the smallest
    rectangle around the projection has a side on a projected edge).

    Returns the volumes (n, W·E) of all of them (inf where undefined), their sides (n, W·E, 3)
    and ``frames(index)``, the (n, 3, 3) axes of the box ``index`` (n,) of every body.
    """
    # second axis u ∝ e − (e·w) w, third t = w × u; projections as elementwise products
    # of (V, n, W, E) arrays, vertex axis first so that the extents are V − 1 elementwise
    # max/min (numpy's reductions over a short last axis dominate the run time otherwise)
    xv = np.moveaxis(x, 1, 0)                                     # (V, n, 3)
    pw = np.einsum("nwd,vnd->vnw", w, xv)                         # (V, n, W)
    pe = np.einsum("ned,vnd->vne", ed, xv)                        # (V, n, E)
    ew = w @ np.swapaxes(ed, 1, 2)                                # (n, W, E)
    un = np.linalg.norm(np.cross(w[:, :, None], ed[:, None]), axis=-1)  # |u|, accurate when small
    ok = (un > 1e-7) & wvalid[:, :, None] & evalid[:, None, :]
    lu = _ptp0(pe[:, :, None, :] - ew[None] * pw[..., None])      # |u| × extent along u
    ex = np.cross(ed[None, :, :, :], xv[:, :, None, :])           # (V, n, E, 3) e × x
    lt = _ptp0(np.einsum("nwd,vned->vnwe", w, ex))                # (w × e)·x = |u| t·x
    del ex
    lw = _ptp0(pw)
    safe = np.where(ok, un, 1.0)
    vol = np.where(ok, lw[:, :, None] * lu * lt / (safe * safe), np.inf).reshape(len(x), -1)
    sides = np.stack([np.broadcast_to(lw[:, :, None], lu.shape), lu / safe, lt / safe], axis=-1)

    def frames(best):
        iw, ie = np.divmod(best, ed.shape[1])
        r = np.arange(len(x))
        fw = w[r, iw]
        fu = (ed[r, ie] - ew[r, iw, ie][..., None] * fw) / safe[r, iw, ie][..., None]
        return np.stack([fw, fu, np.cross(fw, fu)], axis=1)

    return vol, sides.reshape(len(x), -1, 3), frames


def _ptp0(a):
    """max − min over the first axis, as elementwise maxima/minima of its slices."""
    hi = a[0].copy()
    lo = a[0].copy()
    for i in range(1, len(a)):
        np.maximum(hi, a[i], out=hi)
        np.minimum(lo, a[i], out=lo)
    return hi - lo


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
