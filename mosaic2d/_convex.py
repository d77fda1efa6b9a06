"""Short edges between two junctions: their direction from the convexity of the cells around them.

Private to :mod:`mosaic2d.skeleton`. An edge between two junctions shorter than a
few crack widths cannot be measured in the raster: its pixels lie inside the
two junctions' blobs and the fit of its direction is off by 15–50° (against the
exact edges of the bench's Voronoi draw rendered with 3 px cracks at 18 px per
edge: median error 16° under 2 px, 8° at 2–9 px with a 90th percentile of
25°, 1° beyond 4 crack widths). That direction decides the two wedges on either side
of it at each end, and so whether each junction is a Y or a T. The four outer
branches, long and well fitted, bound it: in a mosaic of convex cells no wedge
exceeds 180°, so at a junction with outer branches at ``o1``, ``o2`` (wedge α between them)
the edge lies within α/2 of the direction opposite their bisector, and at the other end
likewise. The edge takes the middle of the range both ends allow — the direction
that keeps every one of the four wedges farthest from 180° — when the range is not
empty. This is a prior about convex crack mosaics: a junction next to a short
edge is read as a T only when its outer branches leave no room for a Y. Where T's
are common among the image's resolved junctions (:mod:`mosaic2d._tprior`) that prior
leans the wrong way (a T beside a short edge read as a Y: binary breakup at 18 px per
edge, Δp +0.046 over 12 draws), and the edge keeps its measured direction, moved
into the range only where it falls outside (``keep_measured``). Two
exceptions come from the other prior of crack patterns, that cracks run straight
through T's: where an outer branch at each end lies on one line, the edge is the
piece of that crack between two T's and takes its direction; where one end is a T
on a straight crack, the edge is its stem, and goes on through the other end along
the outer branch there that continues it (:func:`_stem_through`).
"""

from __future__ import annotations

import numpy as np

from ._directions import _node_table

#: Two T's on one crack, a pixel or two apart: an outer branch at each end anti-parallel within
#: THROUGH_TOL·θ_straight, their fitted lines within THROUGH_OFFSET pixels; the short edge between
#: them then takes the crack's direction (as :func:`mosaic2d._xpairs._bar_pairs` does for longer
#: ones). Looser than this, two Y's a pixel or two apart pass as well (their outer branches are
#: nearly anti-parallel in pairs, their lines L·sin 60° apart): at θ_straight and w/2 + 1 px the
#: test straightened Voronoi Y's into T's (bench draw, Δp −0.05 at 18 and −0.06 at 27 px per edge).
THROUGH_TOL = 0.5
THROUGH_OFFSET = 1.0
#: The same where T's are common among the image's resolved junctions (mosaic2d._tprior): the prior
#: then favours two T's on one crack, so less evidence is asked (breakup held out at 18 px per edge:
#: 1 → 3 of 6 draws within the clean targets, noisy Δv̄ +0.36 → +0.28).
THROUGH_COMMON = (1.5, 3.0)
#: An edge that is the stem of a T (the junction at one end has a straight crack through it) goes on
#: through the junction at its other end along the outer branch there on the stem's side within
#: STEM_DEV of its measured direction (a short edge's direction is off by up to ~50°; the 25° of
#: :func:`mosaic2d._xpairs._stem_pairs` is for edges that can be measured). Binary breakup at 27 px
#: per edge: p +0.053 → +0.041; Voronoi unchanged within 0.03.
STEM_DEV = np.radians(45.0)


def _wrap(a):
    return np.angle(np.exp(1j * a))


def _stem_through(bangle, meas, o_t, o_o):
    """Where the edge is the stem of a T (outer branches ``o_t`` one straight crack), the outer branch
    of the other end that the stem goes on along.

    ``meas``: the edge's measured direction leaving the T. The crack that ends as the T's stem runs
    through the other junction along one of its outer branches ``o_o``; from the T the edge then
    points along that branch. Of the two, the one on the stem's side of the T's crack and within
    STEM_DEV of the measured direction (closer first). Returns (found, direction leaving the T).
    """
    cr = bangle[o_t[:, 0]]
    side = np.sign(np.sin(meas - cr))
    best = np.full(meas.size, np.inf)
    out = np.zeros(meas.size)
    for k in (0, 1):
        d = bangle[o_o[:, k]]
        dev = np.abs(_wrap(d - meas))
        better = (np.sign(np.sin(d - cr)) == side) & (dev < best) & (dev <= STEM_DEV)
        best = np.where(better, dev, best)
        out = np.where(better, d, out)
    return np.isfinite(best), out


def convex_short(bangle, be, bnode, short, node_ok, straight_tol, fit_xy=None, max_offset=np.inf,
                 tight_tol=(THROUGH_TOL, THROUGH_OFFSET), keep_measured=False):
    """New branch angles: short edges joining two 3-branch junctions point mid-range (see module docstring).

    Parameters
    ----------
    bangle, be, bnode : (B,) arrays
        Branch-end directions (radians, CCW, y up), branch labels, nodes.
    short : (B,) bool
        Branch ends of edges too short to be measured: they take the convexity prior.
    node_ok : (N,) bool
        Junctions that may take part (not on the frame, not free tips).
    straight_tol : float
        θ_straight (radians): a junction whose two outer branches are straight within it is a T
        on a through-going crack whatever the edge's direction: the edge is its stem
        (:func:`_stem_through`), or left alone.
    fit_xy : (B', 2) float, optional
        A point on each branch end's fitted line (ends ``>= B'`` have none).
    max_offset : float
        An outer branch at one end anti-parallel (within ``straight_tol``) to one at the other,
        their fitted lines within ``max_offset`` of each other, may be one crack running through both
        junctions (two T's on it): the edge takes no convexity prior; within ``tight_tol``
        (θ_straight factor, pixels; default THROUGH_TOL, THROUGH_OFFSET) it is a piece of that
        crack and takes its direction.
    keep_measured : bool
        The edge keeps its measured direction where it lies in the range both ends allow, and
        takes the nearer end of the range where it does not (T's common: see the module docstring);
        by default it takes the middle of the range.

    Returns
    -------
    (bangle, n_changed)

    Examples
    --------
    Two Y's 2 px apart whose short edge was measured at 90° (read as two T's): the outer
    branches at the origin leave at 150° and 270°, those at (2, 0) at 30° and 270°.

    >>> import numpy as np
    >>> r = np.radians
    >>> ang = r(np.array([90.0, 150.0, 270.0, 270.0, 30.0, 270.0]))
    >>> be = np.array([1, 2, 3, 1, 4, 5]); bn = np.array([0, 0, 0, 1, 1, 1])
    >>> out, k = convex_short(ang, be, bn, be == 1, np.ones(2, bool), r(15))
    >>> k, (np.round(np.degrees(out[be == 1])) % 360).tolist()
    (1, [0.0, 180.0])
    """
    out = bangle.copy()
    if be.size == 0:
        return out, 0
    order = np.argsort(be, kind="stable")
    _, first, cnt = np.unique(be[order], return_index=True, return_counts=True)
    sel = (cnt == 2) & short[order[first]]
    i0, i1 = order[first[sel]], order[first[sel] + 1]
    a, b = bnode[i0], bnode[i1]
    nn = int(bnode.max()) + 1
    deg = np.bincount(bnode, minlength=nn)
    ok = (a != b) & (deg[a] == 3) & (deg[b] == 3) & node_ok[a] & node_ok[b]
    i0, i1, a, b = i0[ok], i1[ok], a[ok], b[ok]
    if i0.size == 0:
        return out, 0
    tab = _node_table(bnode, nn, 3)
    ta, tb = tab[a], tab[b]
    oa = ta[ta != i0[:, None]].reshape(-1, 2)
    ob = tb[tb != i1[:, None]].reshape(-1, 2)

    def cone(o):
        """Centre (opposite the outer branches' bisector) and half-width of the allowed range."""
        u = np.exp(1j * bangle[o])
        alpha = np.abs(_wrap(bangle[o[:, 0]] - bangle[o[:, 1]]))      # the smaller wedge between them
        bis = np.angle(u[:, 0] + u[:, 1])
        return bis + np.pi, alpha / 2, np.pi - alpha <= straight_tol

    ca, ha, st_a = cone(oa)
    cb, hb, st_b = cone(ob)
    cb = cb + np.pi                                                    # at B the edge points back
    # an outer branch at A and one at B on one line: a crack running through both junctions
    through = np.zeros(i0.size, bool)      # loosely (θ_straight, max_offset): no convexity prior
    tight = np.zeros(i0.size, bool)        # tightly (THROUGH_TOL, THROUGH_OFFSET): the crack's direction
    crack_dir = np.zeros(i0.size)
    for ka in (0, 1):
        for kb in (0, 1):
            ea, eb = oa[:, ka], ob[:, kb]
            dev = np.abs(_wrap(bangle[ea] - bangle[eb] - np.pi))
            off = np.zeros(i0.size)
            if fit_xy is not None:
                has = (ea < len(fit_xy)) & (eb < len(fit_xy))
                dd = fit_xy[np.where(has, eb, 0)] - fit_xy[np.where(has, ea, 0)]
                off = 0.5 * (np.abs(dd[:, 0] * np.sin(bangle[ea]) - dd[:, 1] * np.cos(bangle[ea]))
                             + np.abs(dd[:, 0] * np.sin(bangle[eb]) - dd[:, 1] * np.cos(bangle[eb])))
                off = np.where(has, off, np.inf)
            through |= (dev <= straight_tol) & (off <= max_offset)
            hit = (dev <= tight_tol[0] * straight_tol) & (off <= tight_tol[1]) & ~tight
            crack_dir = np.where(hit, bangle[eb], crack_dir)   # from A towards B, along the crack
            tight |= hit
    d = _wrap(cb - ca)
    lo = np.maximum(-ha, d - hb)
    hi = np.minimum(ha, d + hb)
    free = ~st_a & ~st_b
    rel = np.clip(_wrap(bangle[i0] - ca), lo, hi) if keep_measured else 0.5 * (lo + hi)
    phi = np.where(tight, crack_dir, ca + rel)
    take = free & (tight | ((lo <= hi) & ~through))
    # one end a T whose stem is the edge: the stem goes on through the other end
    for t_end, o_t, o_o, back in ((st_a & ~st_b & ~tight, oa, ob, 0.0), (st_b & ~st_a & ~tight, ob, oa, np.pi)):
        hit, d = _stem_through(bangle, bangle[i0] + back, o_t, o_o)
        hit &= t_end
        phi = np.where(hit, d + back, phi)
        take |= hit
    out[i0[take]] = np.mod(phi[take], 2 * np.pi)
    out[i1[take]] = np.mod(phi[take] + np.pi, 2 * np.pi)
    return out, int(take.sum())
