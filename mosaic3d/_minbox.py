"""The edge–edge family of O'Rourke's smallest boxes, searched over all edge pairs at once.

A box whose face with normal n1 contains hull edge i has n1 in the normal cone of
edge i: n1(θ) = cos θ·a + sin θ·b, θ ∈ [0, φ_i], between the normals a, m of the
two faces at edge i (b = the unit part of m orthogonal to a, φ_i = ∠(a, m)). If the
adjacent box face contains edge j, its normal is n2 = n1 × e_j / |n1 × e_j| and
lies in ± the normal cone of edge j, which (since e_j × (e_j × m) = −m for m ⟂ e_j)
is the condition (n1·m_j1)(n1·m_j2) ≤ 0 on the two face normals m_j1, m_j2 of edge j:
two sinusoids in θ, so the feasible θ of a pair are at most two intervals of
[0, φ_i], split at their zeros. The volume V(θ) = w(n1) w(n2) w(n1 × n2) (w the
width) is smooth between the θ where a supporting vertex changes.

With the vertices' coordinates X_a, X_b, X_e along a, b, e_j and X_ae, X_be along
a × e_j, b × e_j computed once per interval, g = n1·e_j and u = n1 × e_j
(= c a × e_j + s b × e_j, its length taken from the vector: 1 − g² cancels near n1 ∥ e_j):
x·n1 = c X_a + s X_b, x·n2 = (c X_ae + s X_be)/|u|, x·n3 = (g x·n1 − X_e)/|u|, so a
sample costs a few multiply-adds per vertex.

:func:`edge_pair_candidates` samples V at ``m0`` evenly spaced θ (ends included) on every
feasible interval of every pair i < j ((i, j) and (j, i) describe the same boxes),
then at ``m`` on the intervals whose coarse minimum is within ``slack0`` of the best
box of the body, takes every discrete local minimum within ``slack`` and refines it
by a golden-section search on the bracket between its neighbouring samples
(``iters`` steps, bracket ≤ 10⁻¹⁰ rad). :func:`edge_pair_candidates` returns every
refined box; :func:`choose_boxes` picks one per body among the candidates of all
three families at once, so the choice does not depend on which family found which box.
"""

from __future__ import annotations

import numpy as np

_M0 = 7         # coarse samples per feasible interval
_SLACK0 = 0.2   # intervals whose coarse minimum is within 20 % of the best get the dense samples
_M = 17         # dense samples (spacing ≤ π/16)
_SLACK = 0.15   # refine local minima within 15 % of the body's best sample
_ITERS = 48     # golden-section steps: bracket shrinks by 0.618^48 ≈ 1e-10
_SUB = 2_000_000  # samples × vertices per evaluation batch
_PRUNE = 6      # golden-section steps between prunings of hopeless brackets
_PARALLEL = 1e-6  # |n1 × e_j| below this: the family-2 box the search closes in on (see the end)


def _coordinates(xq, a, b, e):
    """(5, V, Q) vertex coordinates along a, b, a × e, b × e, e of every interval, and (Q, 8):
    a·e, b·e and the vectors a × e, b × e."""
    ae, be = np.cross(a, e), np.cross(b, e)
    dirs = np.stack([a, b, ae, be, e])                                   # (5, Q, 3)
    X = xq[None, :, :, 0] * dirs[:, None, :, 0]
    X += xq[None, :, :, 1] * dirs[:, None, :, 1]
    X += xq[None, :, :, 2] * dirs[:, None, :, 2]
    return (X,
            np.column_stack([np.einsum("qd,qd->q", a, e), np.einsum("qd,qd->q", b, e), ae, be]))


def _volume(X, G, theta):
    """Box volumes (Q, S) at the angles theta (Q, S); X, G from :func:`_coordinates`."""
    c, s = np.cos(theta), np.sin(theta)
    g = c * G[:, 0, None] + s * G[:, 1, None]
    # |u|² = |n1 × e|² from the vector itself: 1 − g² loses all digits where n1 ≈ ±e
    u2 = sum((c * G[:, 2 + d, None] + s * G[:, 5 + d, None]) ** 2 for d in range(3))
    # one pass over the vertices with six running extrema (reductions over a short
    # axis are slow in numpy)
    p1, p2, p3, tmp = (np.empty_like(theta) for _ in range(4))
    hi = [None] * 3
    lo = [None] * 3
    for v in range(X.shape[1]):
        np.multiply(c, X[0, v, :, None], out=p1)
        np.multiply(s, X[1, v, :, None], out=tmp)
        p1 += tmp
        np.multiply(c, X[2, v, :, None], out=p2)
        np.multiply(s, X[3, v, :, None], out=tmp)
        p2 += tmp
        np.multiply(g, p1, out=p3)
        p3 -= X[4, v, :, None]
        for k, p in enumerate((p1, p2, p3)):
            if v == 0:
                hi[k], lo[k] = p.copy(), p.copy()
            else:
                np.maximum(hi[k], p, out=hi[k])
                np.minimum(lo[k], p, out=lo[k])
    ext = [h - l_ for h, l_ in zip(hi, lo)]
    ok = u2 > 1e-13  # n1 ∥ e_j: no second axis from edge j (that box has an edge along e_j: family 2)
    return np.where(ok, ext[0] * ext[1] * ext[2] / np.where(ok, u2, 1.0), np.inf)


def _frames(a, b, e, theta):
    """(R, 3, 3) box axes (rows n1, n2, n3) at the angles theta (R,)."""
    n1 = np.cos(theta)[:, None] * a + np.sin(theta)[:, None] * b
    u = np.cross(n1, e)
    n2 = u / np.maximum(np.linalg.norm(u, axis=1), 1e-300)[:, None]
    return np.stack([n1, n2, np.cross(n1, n2)], axis=1)


def _batched(X, G, theta):
    """:func:`_volume` over batches of intervals so that samples × vertices stays within _SUB."""
    q, s = theta.shape
    step = max(1, _SUB // max(1, s * X.shape[1]))
    if q <= step:
        return _volume(X, G, theta)
    return np.concatenate([_volume(X[:, :, i:i + step], G[i:i + step], theta[i:i + step])
                           for i in range(0, q, step)])


def _ranks(cells, n):
    """Position of every item among those of its body (bodies ``cells``, sorted or not) and the
    largest count."""
    order = np.argsort(cells, kind="stable")
    counts = np.bincount(cells, minlength=n)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    pos = np.empty(len(cells), np.int64)
    pos[order] = np.arange(len(cells)) - starts[cells[order]]
    return pos, int(counts.max()) if len(cells) else 0


def _extents(frames, xs):
    """(R, 3) widths of the bodies' vertices xs (R, V, 3) along the frames' rows (R, 3, 3)."""
    proj = np.einsum("rad,rvd->rav", frames, xs)
    return proj.max(-1) - proj.min(-1)


def choose_boxes(vol, lengths):
    """(n,) index of the box that gives Y1, Y2 among candidates (n, C) with sides (n, C, 3).

    The smallest volume up to ``BOX_TIE`` (relative), then the largest Y1 = c/a up to ``BOX_Y_TIE``,
    then the largest Y2 = b/a (``mosaic3d._desc_tol``): the same box for the same body however it
    is rounded, rotated or numbered, since ties of the volume are structural (a perturbation of the
    vertices splits them by far less than BOX_TIE). Infinite volumes are no candidates.

    >>> v = np.array([[2.0, 2.0 * (1 + 1e-7), 3.0]])
    >>> sides = np.array([[[2.0, 1.0, 1.0], [2.0, 1.6, 0.625], [3.0, 1.0, 1.0]]])
    >>> int(choose_boxes(v, sides)[0])   # the second is 1e-7 larger but less isotropic: the first
    0
    """
    from ._desc_tol import BOX_TIE, BOX_Y_TIE

    ls = -np.sort(-lengths, axis=-1)
    a = np.where(ls[..., 0] > 0, ls[..., 0], 1.0)
    y1, y2 = ls[..., 2] / a, ls[..., 1] / a
    ok = np.isfinite(vol) & (vol <= np.min(vol, axis=1, keepdims=True) * (1 + BOX_TIE))
    top = np.max(np.where(ok, y1, -np.inf), axis=1, keepdims=True)
    ok &= y1 >= top - BOX_Y_TIE
    best = np.argmax(np.where(ok, y2, -np.inf), axis=1)
    return np.where(ok.any(axis=1), best, np.argmin(vol, axis=1))


def edge_pair_candidates(x, ed, m1, m2, evalid, *, bound=None, m0: int = _M0, slack0: float = _SLACK0,
                         m: int = _M, slack: float = _SLACK, iters: int = _ITERS):
    """The refined edge–edge boxes of every body of a padded chunk: the candidates for its smallest.

    Parameters
    ----------
    x : (n, V, 3) ndarray of float
        Vertices (padding repeats a vertex).
    ed, m1, m2 : (n, E, 3) ndarray of float
        Unit edge directions and the normals of the two faces at every edge.
    evalid : (n, E) ndarray of bool
        Real (not padding) edges.
    bound : (n,) ndarray of float, optional
        Volume of a known box of every body (the face-flush one): the slacks are relative
        to the smaller of it and the best sample.

    Returns
    -------
    cell : (R,) ndarray of int
        The body of every candidate (none when no pair is feasible).
    volume : (R,) ndarray of float
    frame : (R, 3, 3) ndarray of float
        Its axes as rows.
    """
    n, em = evalid.shape
    none = (np.zeros(0, np.int64), np.zeros(0), np.zeros((0, 3, 3)))
    iu, ju = np.triu_indices(em, 1)
    ok = evalid[:, iu] & evalid[:, ju]                            # (n, P)
    cell, pair = np.nonzero(ok)
    if not len(cell):
        return none
    i, j = iu[pair], ju[pair]
    a, bm, ej = m1[cell, i], m2[cell, i], ed[cell, j]
    mj1, mj2 = m1[cell, j], m2[cell, j]
    cphi = np.clip(np.einsum("pd,pd->p", a, bm), -1.0, 1.0)
    phi = np.arccos(cphi)
    b = bm - cphi[:, None] * a
    b /= np.maximum(np.linalg.norm(b, axis=1), 1e-300)[:, None]
    # zeros of n1(θ)·m_j1 and n1(θ)·m_j2 inside [0, φ_i] cut it into ≤ 3 intervals
    cuts = [np.zeros_like(phi), phi]
    for mj in (mj1, mj2):
        z = np.mod(np.arctan2(-np.einsum("pd,pd->p", a, mj), np.einsum("pd,pd->p", b, mj)), np.pi)
        cuts.append(np.where(z < phi, z, phi))
    cuts = np.sort(np.stack(cuts, axis=1), axis=1)                # (P, 4)
    lo, hi = cuts[:, :-1], cuts[:, 1:]
    mid = 0.5 * (lo + hi)
    nm = np.cos(mid)[..., None] * a[:, None] + np.sin(mid)[..., None] * b[:, None]
    feas = (np.einsum("pkd,pd->pk", nm, mj1) * np.einsum("pkd,pd->pk", nm, mj2) <= 0) & (hi > lo)
    pi, k = np.nonzero(feas)
    if not len(pi):
        return none
    cell, ilo, ihi = cell[pi], lo[pi, k], hi[pi, k]
    a, b, ej = a[pi], b[pi], ej[pi]
    X, G = _coordinates(np.moveaxis(x[cell], 1, 0), a, b, ej)      # (5, V, Q), (Q, 8)
    best = np.full(n, np.inf) if bound is None else np.asarray(bound, float).copy()
    # coarse samples everywhere, dense samples on the intervals that come near the best
    keep = None
    for level, mm in enumerate((m0, m)):
        if keep is not None:
            cell, ilo, ihi, a, b, ej, G = (z[keep] for z in (cell, ilo, ihi, a, b, ej, G))
            X = X[:, :, keep]
        t = ilo[:, None] + (ihi - ilo)[:, None] * np.linspace(0.0, 1.0, mm)[None, :]   # (Q, mm)
        vs = _batched(X, G, t)
        np.minimum.at(best, cell, vs.min(axis=1))
        keep = vs.min(axis=1) <= best[cell] * (1 + slack0)
    q = len(cell)
    # discrete local minima (ends included) within slack of the body's best
    left = np.concatenate([np.full((q, 1), np.inf), vs[:, :-1]], axis=1)
    right = np.concatenate([vs[:, 1:], np.full((q, 1), np.inf)], axis=1)
    cand = (vs <= left) & (vs <= right) & np.isfinite(vs) & (vs <= best[cell, None] * (1 + slack))
    qi, si = np.nonzero(cand)
    sm, sp = np.maximum(si - 1, 0), np.minimum(si + 1, m - 1)
    tv, fv = _golden(X[:, :, qi], G[qi], t[qi, sm], t[qi, sp], vs[qi, sm], vs[qi, sp],
                     t[qi, si], vs[qi, si], iters, cell[qi], best)
    a, b, ej = a[qi], b[qi], ej[qi]
    n1 = np.cos(tv)[:, None] * a + np.sin(tv)[:, None] * b
    # a search closing in on n1 ∥ e_j (where V is undefined) stops ~3e-7 rad short of a box with an edge
    # along a box edge, which family 2 gives exactly: that last point is no box of its own (nor a tie)
    keep = np.isfinite(fv) & (np.linalg.norm(np.cross(n1, ej), axis=1) > _PARALLEL)
    return cell[qi][keep], fv[keep], _frames(a[keep], b[keep], ej[keep], tv[keep])


def _golden(X, G, lo, hi, flo, fhi, t0, v0, iters, cc, cbest):
    """Golden-section minimization of V on [lo, hi] (R,), keeping the best point seen (t0, v0).

    ``flo``, ``fhi`` are V at the bracket ends. Every ``_PRUNE`` steps a bracket is
    dropped when it cannot come within ``BOX_TIE`` of the best box of its body (``cbest``,
    bodies ``cc``) even if V fell from its lowest probe at twice the steepest slope between
    the four points (ends and probes) over the whole bracket width.
    """
    from ._desc_tol import BOX_TIE

    gr = (np.sqrt(5.0) - 1.0) / 2.0
    act = np.arange(len(lo))
    Xa, Ga = X, G
    ev = lambda th: _batched(Xa, Ga, th[:, None])[:, 0]  # noqa: E731
    c, d = hi - gr * (hi - lo), lo + gr * (hi - lo)
    fc, fd = ev(c), ev(d)
    bt, bv = t0.copy(), v0.copy()
    cbest = cbest.copy()
    for it in range(iters):
        left = fc < fd
        fhi = np.where(left, fd, fhi)
        flo = np.where(left, flo, fc)
        hi = np.where(left, d, hi)
        lo = np.where(left, lo, c)
        probe = np.where(left, hi - gr * (hi - lo), lo + gr * (hi - lo))
        fp = ev(probe)
        c, fc, d, fd = (np.where(left, probe, d), np.where(left, fp, fd),
                        np.where(left, c, probe), np.where(left, fc, fp))
        if (it + 1) % _PRUNE == 0 or it + 1 == iters:
            for tt, ff in ((c, fc), (d, fd)):
                better = ff < bv[act]
                bt[act] = np.where(better, tt, bt[act])
                bv[act] = np.where(better, ff, bv[act])
            np.minimum.at(cbest, cc[act], bv[act])
            # brackets touching a non-finite value (n1 ∥ e_j) are kept
            fin = np.isfinite(flo) & np.isfinite(fc) & np.isfinite(fd) & np.isfinite(fhi)
            slope = np.zeros(len(act))
            for f0, f1, t0_, t1_ in ((flo, fc, lo, c), (fc, fd, c, d), (fd, fhi, d, hi)):
                df = np.where(fin, f1, 0.0) - np.where(fin, f0, 0.0)
                dt = t1_ - t0_
                slope = np.maximum(slope, np.abs(np.divide(df, dt, where=dt > 0, out=np.zeros(len(act)))))
            floor = np.where(fin, np.where(fin, np.minimum(fc, fd), 0.0) - 2 * slope * (hi - lo), -np.inf)
            # a bracket that may reach a tie of the best (BOX_TIE) is refined to the end: a tie must be
            # a converged box, not a point of some bracket left on the way to it
            keep = ~(floor > cbest[cc[act]] * (1 + BOX_TIE))
            act, lo, hi, flo, fhi, c, d, fc, fd = (z[keep] for z in (act, lo, hi, flo, fhi, c, d, fc, fd))
            Xa, Ga = X[:, :, act], G[act]
            if not len(act):
                break
    return bt, bv
