"""Branch directions at skeleton nodes (private to :mod:`mosaic2d.skeleton`).

Directions are fitted as the principal axis of a branch's skeleton pixels in an
annulus around its node (pixels in geometry coordinates, y up), junctions are
moved to where their branch lines meet, and short branches between two close
junctions take the direction of the crack continuing through them.
"""

from __future__ import annotations

import numpy as np


def _node_table(bnode, n_nodes, width=8):
    """(n_nodes, width) branch-end indices of every node, -1 padded (nodes of more branches truncated)."""
    order = np.argsort(bnode, kind="stable")
    sb = bnode[order]
    start = np.searchsorted(sb, np.arange(n_nodes))
    pos = np.arange(sb.size) - start[sb]
    tab = np.full((n_nodes, width), -1, dtype=np.int64)
    keep = pos < width
    tab[sb[keep], pos[keep]] = order[keep]
    return tab


def _fit_directions(pixels, be, bnode, node_rc, w, dt, t, node_rad, ne):
    """Direction of each branch end: principal axis of its pixels in an annulus around the node.

    Each branch pixel belongs to the nearer of its branch's two end nodes, so a
    short branch is split in the middle. The principal axis does not depend on
    where inside the junction the node centre falls (Lee's skeleton pulls it
    towards the stem of a T), which keeps the two sides of a T straight.
    """
    B = be.size
    if B == 0:
        return np.zeros(0)
    # per edge: first and second branch-end index
    first = np.full(ne, -1)
    second = np.full(ne, -1)
    cnt = np.bincount(be, minlength=ne)
    st = np.searchsorted(be, np.arange(ne))
    has1 = cnt >= 1
    first[has1] = st[has1]
    has2 = cnt >= 2
    second[has2] = st[has2] + 1
    pr, pc, pe = pixels
    b0, b1 = first[pe], second[pe]
    ok = b0 >= 0
    pr, pc, pe, b0, b1 = pr[ok], pc[ok], pe[ok], b0[ok], b1[ok]
    c0 = node_rc[bnode[b0]]
    d0 = np.hypot(pr - c0[:, 0], pc - c0[:, 1])
    d1 = np.full(d0.shape, np.inf)
    h1 = b1 >= 0
    c1 = node_rc[bnode[b1[h1]]]
    d1[h1] = np.hypot(pr[h1] - c1[:, 0], pc[h1] - c1[:, 1])
    lw = np.full(B, w)
    if dt is not None:
        nr = np.clip(np.round(node_rc[bnode, 0]).astype(int), 0, dt.shape[0] - 1)
        nc = np.clip(np.round(node_rc[bnode, 1]).astype(int), 0, dt.shape[1] - 1)
        lw = np.clip(2 * dt[nr, nc] - 1, 0.5 * w, 3 * w)
    # start fitting outside the junction: beyond the node's own pixels (a merged X is long)
    r_in_b = np.maximum(t["fit_inner"] * lw, node_rad[bnode] + 0.5 * lw)
    r_out_b = r_in_b + t["fit_len"] * lw
    b1s = np.where(h1, b1, b0)
    rin0, rout0, rin1 = r_in_b[b0], r_out_b[b0], np.where(h1, r_in_b[b1s], 0.0)
    rout1 = np.where(h1, r_out_b[b1s], 0.0)
    # a pixel serves every end it is within reach of, outside the junction zone of the other end:
    # a straight branch is then fitted over its whole usable length from both ends
    use0 = (d0 >= rin0) & (d0 <= rout0) & (d1 >= rin1)
    use1 = h1 & (d1 >= rin1) & (d1 <= rout1) & (d0 >= rin0)
    near1 = d1 < d0
    side_all = np.where(near1, b1s, b0)

    def rel(b):
        loc = node_rc[bnode[b]]
        return pc - loc[:, 1], -(pr - loc[:, 0])  # y up

    x0, y0 = rel(b0)
    x1, y1 = rel(b1s)

    def sums(side, x, y):
        f = lambda v: np.bincount(side, v, minlength=B)
        return f(np.ones(side.size)), f(x), f(y), f(x * x), f(x * y), f(y * y)

    ann = sums(np.concatenate([b0[use0], b1s[use1]]), np.concatenate([x0[use0], x1[use1]]),
               np.concatenate([y0[use0], y1[use1]]))
    xs, ys = np.where(near1, x1, x0), np.where(near1, y1, y0)
    dist = np.minimum(d0, d1)
    disc_sel = dist <= r_out_b[side_all]
    disc = sums(side_all[disc_sel], xs[disc_sel], ys[disc_sel])
    alls = sums(side_all, xs, ys)
    n, sx, sy, sxx, sxy, syy = ann
    for alt in (disc, alls):
        weak = n < 3
        n, sx, sy, sxx, sxy, syy = (np.where(weak, a2, a1) for a1, a2 in zip((n, sx, sy, sxx, sxy, syy), alt))
    nn = np.maximum(n, 1)
    mx, my = sx / nn, sy / nn
    cxx, cxy, cyy = sxx / nn - mx * mx, sxy / nn - mx * my, syy / nn - my * my
    theta = 0.5 * np.arctan2(2 * cxy, cxx - cyy)
    flip = np.cos(theta) * mx + np.sin(theta) * my < 0
    theta = np.where(flip, theta + np.pi, theta)
    # with fewer than 2 pixels the axis is undefined: point at the pixels' mean
    few = n < 2
    theta = np.where(few, np.arctan2(my, mx), theta)
    return np.mod(theta, 2 * np.pi), mx, my, n


def _refine_nodes(node_rc, bnode, theta, mx, my, n, fitted, n_junctions, limit):
    """Move each junction to the least-squares intersection of its fitted branch lines.

    Lee's skeleton pulls a junction's pixels towards the stem of a T; the lines
    of the branches meet where the cracks really meet. Nodes whose lines are
    nearly parallel, and shifts beyond ``limit`` pixels, keep the pixel centroid.
    """
    out = node_rc.copy()
    sel = fitted & (bnode < n_junctions) & (n >= 3)
    if not sel.any():
        return out
    b, dx, dy, qx, qy = bnode[sel], np.cos(theta[sel]), np.sin(theta[sel]), mx[sel], my[sel]
    a11, a12, a22 = 1 - dx * dx, -dx * dy, 1 - dy * dy
    f = lambda v: np.bincount(b, v, minlength=n_junctions)
    s11, s12, s22 = f(a11), f(a12), f(a22)
    r1, r2 = f(a11 * qx + a12 * qy), f(a12 * qx + a22 * qy)
    cnt = np.bincount(b, minlength=n_junctions)
    det = s11 * s22 - s12 * s12
    ok = (cnt >= 3) & (det > 0.1 * np.maximum(cnt, 1) ** 2 * 0.25)
    with np.errstate(divide="ignore", invalid="ignore"):
        sx = np.where(ok, (s22 * r1 - s12 * r2) / np.where(ok, det, 1), 0.0)
        sy = np.where(ok, (s11 * r2 - s12 * r1) / np.where(ok, det, 1), 0.0)
    ok &= np.hypot(sx, sy) <= limit[:n_junctions]
    out[:n_junctions, 0] -= np.where(ok, sy, 0.0)  # y up, rows down
    out[:n_junctions, 1] += np.where(ok, sx, 0.0)
    return out


def _continue_short(bangle, be, bnode, elen, max_len, ne, tol=np.radians(20)):
    """A short branch A–B lying on a straight crack through B takes the direction of that crack.

    Two junctions a pixel or two apart on opposite sides of one crack (two T's)
    cannot be told apart by their own short branch, whose ends are bent by both
    junctions; the crack continuing beyond B gives the direction far better.
    """
    out = bangle.copy()
    cnt = np.bincount(be, minlength=ne)
    st = np.searchsorted(be, np.arange(ne))
    short = np.flatnonzero((cnt == 2) & (elen < max_len) & (np.arange(ne) > 0))
    if short.size == 0:
        return out
    here = np.concatenate([st[short], st[short] + 1])
    there = np.concatenate([st[short] + 1, st[short]])
    a, b = bnode[here], bnode[there]
    sel = a != b
    here, there, b = here[sel], there[sel], b[sel]
    tab = _node_table(bnode, int(bnode.max()) + 1)[b]          # branch ends at B
    valid = (tab >= 0) & (tab != there[:, None])
    want = bangle[there] + np.pi                                 # continuing A→B beyond B
    dev = np.abs(np.angle(np.exp(1j * (bangle[np.maximum(tab, 0)] - want[:, None]))))
    dev = np.where(valid, dev, np.inf)
    k = np.argmin(dev, axis=1)
    best = dev[np.arange(k.size), k]
    take = best <= tol
    out[here[take]] = np.mod(bangle[tab[np.arange(k.size), k][take]], 2 * np.pi)
    return out
