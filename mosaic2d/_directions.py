"""Branch directions at skeleton nodes (private to :mod:`mosaic2d.skeleton`).

Directions are fitted as the principal axis of a branch's skeleton pixels in an
annulus around its node (pixels in geometry coordinates, y up), reaching through
kinks into the branch beyond; a short branch points from where its junction's
longer branches meet to its pixels; the most nearly anti-parallel pair at a
junction is read as one straight crack when one line fits both as well as two;
junctions are moved to where their branch lines meet, and short branches between
two close junctions take the direction of the crack continuing through them.
"""

from __future__ import annotations

import numpy as np

#: Direction-fit tolerances (pixel counts, crack widths w, angles in units of θ_straight).
DIR_TOL = {
    # a branch fitted on fewer pixels than short_px, or than short_frac·fit_len·w, is "short"
    "short_px": 5,
    "short_frac": 0.35,
    # a short branch points from its junction to its pixels' centroid when that centroid lies at
    # least anchor_reach·w out and the junction is where two longer branches' lines meet, crossing
    # at an angle whose sine is at least anchor_sin
    "anchor_reach": 1.5,
    "anchor_sin": 0.5,
    # straight test: pairs of longer branches within pair_gate·θ_straight of anti-parallel; one line
    # is kept when it costs at most pair_chi2 pixel variances of squared residual over two lines,
    # the variance never below pixel_var (px², the quantization of a digital line)
    "pair_gate": 2.0,
    "pair_chi2": 6.0,
    "pixel_var": 1.0 / 12,
}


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


def _fit_directions(pixels, be, bnode, node_rc, w, dt, t, node_rad, ne, end_rc=None, end_rad=None):
    """Direction of each branch end: principal axis of its pixels in an annulus around the node.

    :func:`_raw_fits` then :func:`_finish_fits`; returns (theta, mx, my, n).
    """
    return _finish_fits(_raw_fits(pixels, be, bnode, node_rc, w, dt, t, node_rad, ne, end_rc, end_rad), bnode, t)


def _raw_fits(pixels, be, bnode, node_rc, w, dt, t, node_rad, ne, end_rc=None, end_rad=None):
    """Each branch end's own fit: principal axis of its pixels in an annulus around the node.

    Each branch pixel belongs to the nearer of its branch's two end nodes, so a
    short branch is split in the middle. The principal axis does not depend on
    where inside the junction the node centre falls (Lee's skeleton pulls it
    towards the stem of a T), which keeps the two sides of a T straight.

    ``end_rc`` / ``end_rad`` (per branch end, optional): the centre and reach of the junction
    pixel cluster the branch leaves from, where the annulus is centred. A node merged from
    several junctions (an X, a chain of crossings) is wide; an annulus around its centre would
    cut a branch leaving from its far side in a few pixels. The returned means (mx, my) and
    the fits' moment sums are relative to the node (``node_rc``) all the same.

    Returns a dict of per-end arrays: ``theta`` (before the node-level corrections of
    :func:`_finish_fits`), ``mx``, ``my``, the moment sums ``n, sx, sy, sxx, sxy, syy`` and the
    local crack width ``lw``. An end's entries depend only on its branch's pixels and on the
    junction pixel clusters at the branch's two ends.
    """
    B = be.size
    if B == 0:
        z = np.zeros(0)
        return {k: z for k in ("theta", "mx", "my", "n", "sx", "sy", "sxx", "sxy", "syy", "lw")}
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
    erc = node_rc[bnode] if end_rc is None else end_rc
    erad = node_rad[bnode] if end_rad is None else end_rad
    c0 = erc[b0]
    d0 = np.hypot(pr - c0[:, 0], pc - c0[:, 1])
    d1 = np.full(d0.shape, np.inf)
    h1 = b1 >= 0
    c1 = erc[b1[h1]]
    d1[h1] = np.hypot(pr[h1] - c1[:, 0], pc[h1] - c1[:, 1])
    lw = np.full(B, w)
    if dt is not None:
        nr = np.clip(np.round(erc[:, 0]).astype(int), 0, dt.shape[0] - 1)
        nc = np.clip(np.round(erc[:, 1]).astype(int), 0, dt.shape[1] - 1)
        lw = np.clip(2 * dt[nr, nc] - 1, 0.5 * w, 3 * w)
    # start fitting outside the junction: beyond the node's own pixels (a merged X is long)
    r_in_b = np.maximum(t["fit_inner"] * lw, erad + 0.5 * lw)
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
        loc = erc[b]
        return pc - loc[:, 1], -(pr - loc[:, 0])  # y up

    x0, y0 = rel(b0)
    x1, y1 = rel(b1s)

    def sums(side, x, y):
        f = lambda v: np.bincount(side, v, minlength=B)
        return f(np.ones(side.size)), f(x), f(y), f(x * x), f(x * y), f(y * y)

    kb, kx, ky = _through_kinks(pr, pc, b0, b1s, h1, be, bnode, erc, r_in_b, r_out_b, first, second)
    ann = sums(np.concatenate([b0[use0], b1s[use1], kb]), np.concatenate([x0[use0], x1[use1], kx]),
               np.concatenate([y0[use0], y1[use1], ky]))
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
    if end_rc is not None:  # the means and moment sums relative to the node from here on
        dx, dy = erc[:, 1] - node_rc[bnode, 1], node_rc[bnode, 0] - erc[:, 0]  # y up
        sxx, sxy, syy = sxx + 2 * dx * sx + n * dx * dx, sxy + dx * sy + dy * sx + n * dx * dy, \
            syy + 2 * dy * sy + n * dy * dy
        sx, sy = sx + n * dx, sy + n * dy
        mx, my = np.where(n > 0, mx + dx, mx), np.where(n > 0, my + dy, my)
    return {"theta": theta, "mx": mx, "my": my, "n": n, "sx": sx, "sy": sy, "sxx": sxx, "sxy": sxy,
            "syy": syy, "lw": lw}


def _finish_fits(raw, bnode, t):
    """The node-level corrections of the raw fits: short branches anchored where their junction's
    longer branches meet, the straightest pair of longer branches read as one crack when one line
    fits both. Returns (theta, mx, my, n)."""
    theta, mx, my, n, lw = raw["theta"], raw["mx"], raw["my"], raw["n"], raw["lw"]
    if theta.size == 0:
        return theta, mx, my, n
    sums = tuple(raw[k] for k in ("n", "sx", "sy", "sxx", "sxy", "syy"))
    # "short": fitted on fewer pixels than a few, or than half the fit length in crack widths
    short = n < np.maximum(DIR_TOL["short_px"], DIR_TOL["short_frac"] * t["fit_len"] * lw)
    theta = _anchor_short(theta, bnode, mx, my, short, DIR_TOL["anchor_reach"] * lw)
    theta = _straight_pairs(theta, bnode, sums, t.get("straight_tol"), short)
    return np.mod(theta, 2 * np.pi), mx, my, n


def _lines_meet(b, theta, mx, my, nn):
    """Least-squares meeting point of the lines through (mx, my) at angles theta, per node b.

    Returns the line count and the normal matrix's determinant per node, and a function
    giving the point (x, y) where ``ok`` and 0 elsewhere.
    """
    dx, dy = np.cos(theta), np.sin(theta)
    a11, a12, a22 = 1 - dx * dx, -dx * dy, 1 - dy * dy
    f = lambda v: np.bincount(b, v, minlength=nn)
    s11, s12, s22 = f(a11), f(a12), f(a22)
    r1, r2 = f(a11 * mx + a12 * my), f(a12 * mx + a22 * my)
    cnt = np.bincount(b, minlength=nn)
    det = s11 * s22 - s12 * s12

    def solve(ok):
        with np.errstate(divide="ignore", invalid="ignore"):
            d = np.where(ok, det, 1)
            return (np.where(ok, (s22 * r1 - s12 * r2) / d, 0.0),
                    np.where(ok, (s11 * r2 - s12 * r1) / d, 0.0))

    return cnt, det, solve


def _anchor_short(theta, bnode, mx, my, short, reach):
    """Direction of a short branch as seen from where its junction's well-fitted branches meet.

    The principal axis of three or four pixels of a digital line can be off by 20°;
    the direction from the junction to their centroid is off by about their offset
    across the crack over their distance, a few degrees, provided the junction
    itself is placed well: at the intersection of two longer branches' lines
    (crossing at an angle, so the point is well defined).
    """
    long_ = ~short
    nn = int(bnode.max()) + 1 if bnode.size else 0
    if nn == 0 or long_.all():
        return theta
    cnt, det, sol = _lines_meet(bnode[long_], theta[long_], mx[long_], my[long_], nn)
    # two unit lines at angle φ give det = sin²φ; more lines only add to it
    ok = (cnt >= 2) & (det >= DIR_TOL["anchor_sin"] ** 2)
    px, py = sol(ok)
    short = short & ok[bnode]
    vx, vy = mx - px[bnode], my - py[bnode]
    short &= np.hypot(vx, vy) > np.maximum(reach, 1.0)
    return np.where(short, np.arctan2(vy, vx), theta)


def _through_kinks(pr, pc, b0, b1, h1, be, bnode, erc, r_in, r_out, first, second):
    """Pixels that a branch end reaches through a kink: (branch end, x, y) rows to add to its fit.

    A node of two branches (a kink: what is left where a spur of a noisy crack was
    pruned, or a bend of one crack) cuts a straight crack into two short branches;
    the end beyond the kink would be fitted on a few pixels. Here the pixels of the
    branch on the far side of the kink serve it too, outside the kink's own zone.
    """
    nn = int(bnode.max()) + 1
    deg = np.bincount(bnode, minlength=nn)
    # far end beyond the kink for every branch end lying at a kink node
    tab = _node_table(bnode, nn, 2)
    at_k = deg[bnode] == 2
    other = np.where(tab[bnode, 0] == np.arange(bnode.size), tab[bnode, 1], tab[bnode, 0])
    e2 = be[other]
    far = np.where(first[e2] == other, second[e2], first[e2])
    far = np.where(at_k & (e2 != be) & (far >= 0), far, -1)
    rows, xs, ys = [], [], []
    for end, ok in ((b0, np.ones(b0.size, bool)), (b1, h1)):
        f = np.where(ok, far[end], -1)
        sel = f >= 0
        if not sel.any():
            continue
        f, k = f[sel], end[sel]
        r, c = pr[sel], pc[sel]
        cf, ck = erc[f], erc[k]
        df = np.hypot(r - cf[:, 0], c - cf[:, 1])
        dk = np.hypot(r - ck[:, 0], c - ck[:, 1])
        use = (df >= r_in[f]) & (df <= r_out[f]) & (dk >= r_in[k])
        rows.append(f[use])
        xs.append(c[use] - cf[use, 1])
        ys.append(-(r[use] - cf[use, 0]))  # y up
    if not rows:
        return np.zeros(0, np.int64), np.zeros(0), np.zeros(0)
    return np.concatenate(rows), np.concatenate(xs), np.concatenate(ys)


def _tls_ssr(n, sx, sy, sxx, sxy, syy):
    """Squared residual of the total-least-squares line through points given by their moment sums."""
    nn = np.maximum(n, 1)
    mx, my = sx / nn, sy / nn
    cxx, cxy, cyy = sxx / nn - mx * mx, sxy / nn - mx * my, syy / nn - my * my
    lam = 0.5 * (cxx + cyy) - np.sqrt(np.maximum(0.25 * (cxx - cyy) ** 2 + cxy * cxy, 0.0))
    return nn * np.maximum(lam, 0.0), 0.5 * np.arctan2(2 * cxy, cxx - cyy), mx, my


def _straight_pairs(theta, bnode, sums, straight_tol, short):
    """At each junction, read the most nearly anti-parallel pair of branches as one straight crack
    when one line through both branches' pixels fits them as well as two lines do.

    Each side's own direction is off by a few degrees on a digital line, more where
    noise wiggles the skeleton, and a T whose two sides disagree by 15° reads as a Y;
    fitted jointly, the two sides of a through-going crack share their precision.
    Short branches (``short``) take no part: a few pixels cannot tell a straight
    line from a 20° bend, and would tip true Y's into T's. The test is a likelihood ratio: the extra squared residual
    of one line over two, in units of the pixel variance (estimated from the two fits,
    never below the quantization of a digital line), must stay below ``pair_chi2``
    (about the 95% point of χ² with 2 degrees of freedom). Pairs measured more than
    ``pair_gate``·θ_straight from 180° are not tested.
    """
    if straight_tol is None or theta.size == 0:
        return theta
    n = sums[0]
    nn = int(bnode.max()) + 1
    tab = _node_table(bnode, nn, 6)
    deg = (tab >= 0).sum(axis=1)
    nodes = np.flatnonzero(deg >= 3)
    if nodes.size == 0:
        return theta
    tab = tab[nodes]
    i, j = np.triu_indices(6, 1)
    a, b = tab[:, i], tab[:, j]
    valid = (a >= 0) & (b >= 0)
    a0, b0 = np.maximum(a, 0), np.maximum(b, 0)
    dev = np.abs(np.angle(np.exp(1j * (theta[a0] - theta[b0] - np.pi))))
    dev = np.where(valid & ~short[a0] & ~short[b0], dev, np.inf)
    k = np.argmin(dev, axis=1)
    rows = np.arange(nodes.size)
    best, a, b = dev[rows, k], a0[rows, k], b0[rows, k]
    sel = best <= DIR_TOL["pair_gate"] * np.radians(straight_tol)
    a, b = a[sel], b[sel]
    if a.size == 0:
        return theta
    ssr_a = _tls_ssr(*(s[a] for s in sums))[0]
    ssr_b = _tls_ssr(*(s[b] for s in sums))[0]
    ssr_j, th_j, mxj, myj = _tls_ssr(*(s[a] + s[b] for s in sums))
    dof = np.maximum(n[a] + n[b] - 4, 1)
    var = np.maximum((ssr_a + ssr_b) / dof, DIR_TOL["pixel_var"])
    one = (ssr_j - ssr_a - ssr_b) / var <= DIR_TOL["pair_chi2"]
    a, b, th_j = a[one], b[one], th_j[one]
    # the joint line, oriented towards each branch's own pixels
    ux, uy = np.cos(th_j), np.sin(th_j)
    toward_a = ux * sums[1][a] + uy * sums[2][a] >= 0
    out = theta.copy()
    out[a] = np.where(toward_a, th_j, th_j + np.pi)
    out[b] = out[a] + np.pi
    return out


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
    cnt, det, sol = _lines_meet(bnode[sel], theta[sel], mx[sel], my[sel], n_junctions)
    ok = (cnt >= 3) & (det > 0.1 * np.maximum(cnt, 1) ** 2 * 0.25)
    sx, sy = sol(ok)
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
