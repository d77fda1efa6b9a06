"""Short edges between two Y's: their direction from where each junction's outer lines meet.

Private to :mod:`mosaic2d.skeleton`. An edge a few crack widths long between two
junctions is fitted on pixels that lie mostly inside the two junctions' blobs, and its
direction is off by many degrees (Voronoi at 18 px per edge, 3 px cracks: 13° standard
deviation for edges under 4w, against 2° for the longer ones). Each junction's two outer
branches are long and well fitted, and where their lines meet is the junction's position
to about half a pixel; the chord between the two positions is the edge's direction.
"""

from __future__ import annotations

import numpy as np

from ._directions import _node_table
from ._junctions import _meet


def chord_short(bangle, be, bnode, fit_xy, sel, node_ok, straight_tol, *, outer_ok, min_chord):
    """New branch angles: the edges ``sel`` (bool per branch end) point along the chord between
    the points where each end's two outer branch lines meet.

    Only edges joining two distinct three-branch junctions (``node_ok``), each with both outer
    ends fitted (``outer_ok``, bool per branch end) and not straight within ``straight_tol``
    (a T on a crack: its place along the crack is not fixed by its lines), and a chord of at
    least ``min_chord`` pixels. Returns (bangle, changed ends as a bool mask).
    """
    out = bangle.copy()
    changed = np.zeros(bangle.size, bool)
    nfit = len(fit_xy)
    order = np.argsort(be, kind="stable")
    _, first, cnt = np.unique(be[order], return_index=True, return_counts=True)
    pick = (cnt == 2) & sel[order[first]]
    i0, i1 = order[first[pick]], order[first[pick] + 1]
    a, b = bnode[i0], bnode[i1]
    nn = int(bnode.max()) + 1
    deg = np.bincount(bnode, minlength=nn)
    ok = (a != b) & (deg[a] == 3) & (deg[b] == 3) & node_ok[a] & node_ok[b]
    i0, i1, a, b = i0[ok], i1[ok], a[ok], b[ok]
    if i0.size == 0:
        return out, changed
    tab = _node_table(bnode, nn, 3)
    oa = tab[a][tab[a] != i0[:, None]].reshape(-1, 2)
    ob = tab[b][tab[b] != i1[:, None]].reshape(-1, 2)

    def meet(o):
        good = (o < nfit).all(axis=1)
        good &= outer_ok[o].all(axis=1)
        oo = np.where(o < nfit, o, 0)
        alpha = np.abs(np.angle(np.exp(1j * (bangle[o[:, 0]] - bangle[o[:, 1]]))))
        good &= np.pi - alpha > straight_tol
        u = np.stack([np.cos(bangle[o]), np.sin(bangle[o])], axis=-1)
        p = _meet(fit_xy[oo[:, 0]], u[:, 0], fit_xy[oo[:, 1]], u[:, 1])
        return p, good & np.isfinite(p).all(axis=1)

    pa, ga = meet(oa)
    pb, gb = meet(ob)
    d = pb - pa
    take = ga & gb & (np.hypot(d[:, 0], d[:, 1]) >= min_chord)
    phi = np.arctan2(d[:, 1], d[:, 0])
    out[i0[take]] = np.mod(phi[take], 2 * np.pi)
    out[i1[take]] = np.mod(phi[take] + np.pi, 2 * np.pi)
    changed[i0[take]] = changed[i1[take]] = True
    return out, changed
