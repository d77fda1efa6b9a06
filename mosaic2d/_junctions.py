"""Four-branch junction clusters: one X, or two close Y's / T's (private to :mod:`mosaic2d.skeleton`).

Two junctions closer than about one crack width share one skeleton pixel cluster
and look like one node with four branches. It is an X only when the four
branches pair into two straight cracks (opposite branches anti-parallel) whose
fitted lines also coincide (each pair's two lines within ``max_offset`` pixels of
each other): the two lines then cross inside the cluster. Otherwise the cluster
is split into two nodes joined by a short hidden edge: each keeps two
neighbouring branches and sits where their fitted lines meet. Of the two ways to
pair neighbouring branches, the one is taken for which the hidden edge runs
through the two wedges it must cross. Where the two halves' lines meet at one
point (closer than half a pixel) the cluster stays one node: there is no
evidence of an edge between them.

Where T's and crossings are both rare among the image's junctions (a Voronoi-like
image: ``y_pairs``), every four-branch cluster is split, as two Y's: two Y's whose
edge is shorter than about 2.9 px (its outer lines 0.87 L apart) pass the X test, and
a crossing is far rarer there than such an edge. Either pairing gives the same n, v
and p; the halves' lines place the two nodes where they meet apart, else half a pixel
apart about the cluster's centre.
"""

from __future__ import annotations

import numpy as np

from ._directions import _node_table


def _wrap(a):
    return np.mod(a, 2 * np.pi)


def _meet(p, u, q, v):
    """Intersection of lines p + s·u and q + t·v (rows of (k, 2) arrays); NaN where near parallel."""
    den = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    d = q - p
    s = (d[:, 0] * v[:, 1] - d[:, 1] * v[:, 0]) / np.where(np.abs(den) > 0.17, den, np.nan)
    return p + s[:, None] * u


def line_offset(pts, u, i, j):
    """How far apart the lines of branch ends i and j lie: each one's point from the other line, averaged.

    ``pts`` (k, 4, 2) points on the lines, ``u`` (k, 4, 2) their unit directions.
    """
    d = pts[:, j] - pts[:, i]
    return 0.5 * (np.abs(d[:, 0] * u[:, i, 1] - d[:, 1] * u[:, i, 0])
                  + np.abs(d[:, 0] * u[:, j, 1] - d[:, 1] * u[:, j, 0]))


def split_clusters(node_xy, bnode, bangle, fit_xy, n_junctions, node_frame, *, tol, max_offset, reach=None,
                   t_pairs=False, y_pairs=False):
    """Split four-branch junctions that are not an X (see the module docstring).

    Parameters
    ----------
    node_xy : (N, 2) float
        Node positions, (x, y) with y up.
    bnode, bangle : (B,) arrays
        Node and direction (radians, CCW from +x) of every branch end.
    fit_xy : (B, 2) float
        A point on each branch end's fitted line (the mean of its fit pixels), (x, y).
    n_junctions : int
        Nodes ``0 .. n_junctions - 1`` are junctions (the others free tips).
    node_frame : (N,) bool
        Frame nodes are never split.
    tol : float
        Opposite branches of an X are anti-parallel within ``tol`` radians.
    max_offset : float
        ... and their fitted lines within ``max_offset`` pixels of each other.
    reach : float, optional
        The split nodes lie within this many pixels of the old one (default ``2 max_offset + 2``).
    t_pairs : bool
        T's dominate the image: a cluster with one straight crack through it (one opposite pair
        anti-parallel within ``tol``, its two lines within ``max_offset``) and the other pair not
        is two T's on that crack, split even where the stems meet it at one point.
    y_pairs : bool
        T's and crossings are rare in the image: no cluster is an X; each is split into two
        junctions (see the module docstring).

    Returns
    -------
    (new_node_xy, parent, bnode, new_ends) : positions of the appended nodes, the node each was split
    from, the updated ``bnode``, and for every split the (2,) hidden-edge ends as
    (node, angle) rows ``(k, 2, 2)``; ``node_xy`` is updated in place for the kept halves.
    """
    nn = len(node_xy)
    empty = (np.zeros((0, 2)), np.zeros(0, np.int64), bnode, np.zeros((0, 2, 2)))
    if bnode.size == 0:
        return empty
    deg = np.bincount(bnode, minlength=nn)
    cand = np.flatnonzero((deg[:n_junctions] == 4) & ~node_frame[:n_junctions])
    if cand.size == 0:
        return empty
    tab = _node_table(bnode, nn, 4)[cand]                     # (k, 4) branch ends
    ang = _wrap(bangle[tab])
    o = np.argsort(ang, axis=1)
    tab = np.take_along_axis(tab, o, axis=1)
    ang = np.take_along_axis(ang, o, axis=1)
    gap = _wrap(np.roll(ang, -1, axis=1) - ang)                # gap i: from branch i to branch i+1, CCW
    gap[:, -1] = np.where(gap[:, -1] == 0, 2 * np.pi, gap[:, -1])
    # X test: both opposite pairs anti-parallel, and each pair's fitted lines coincide
    dev02 = np.abs(gap[:, 0] + gap[:, 1] - np.pi)
    dev13 = np.abs(gap[:, 1] + gap[:, 2] - np.pi)
    pts, u = fit_xy[tab], np.stack([np.cos(ang), np.sin(ang)], axis=-1)

    off = lambda i, j: line_offset(pts, u, i, j)
    angles_x = (dev02 <= tol) & (dev13 <= tol)
    o02, o13 = off(0, 2) <= max_offset, off(1, 3) <= max_offset
    is_x = angles_x & o02 & o13
    if y_pairs:
        is_x[:] = False
    # two straight cracks of which one has its two halves apart: two T's on the sides of the other
    crack = np.where(angles_x & o02 & ~o13, 0, np.where(angles_x & o13 & ~o02, 1, -1))
    if t_pairs:
        # ... and, where T's dominate, one straight crack with a stem on either side
        s02, s13 = (dev02 <= tol) & o02, (dev13 <= tol) & o13
        crack = np.where(s02 & ~s13, 0, np.where(s13 & ~s02, 1, -1))
    split = ~is_x
    if not split.any():
        return empty
    k = np.flatnonzero(split)
    tab, ang, gap, pts, u, cand, crack = tab[k], ang[k], gap[k], pts[k], u[k], cand[k], crack[k]
    best_score = np.full(k.size, -np.inf)
    best = np.zeros(k.size, np.int64)
    best_p = np.zeros((k.size, 2, 2))
    best_phi = np.zeros(k.size)
    for s in (0, 1):  # pairing {s, s+1} / {s+2, s+3}: kept wedges s and s+2
        i0, i1, i2, i3 = s, s + 1, (s + 2) % 4, (s + 3) % 4
        p1 = _meet(pts[:, i0], u[:, i0], pts[:, i1], u[:, i1])
        p2 = _meet(pts[:, i2], u[:, i2], pts[:, i3], u[:, i3])
        d = p2 - p1
        far = np.hypot(d[:, 0], d[:, 1]) > 0.5
        far &= np.isfinite(d).all(axis=1)
        phi = np.arctan2(d[:, 1], d[:, 0])
        # the hidden edge leaves node 1 inside the CCW range from branch i1 to branch i0,
        # and node 2 inside the range from branch i3 to branch i2
        m1 = np.minimum(_wrap(phi - ang[:, i1]), _wrap(ang[:, i0] - phi))
        ok1 = _wrap(phi - ang[:, i1]) < _wrap(ang[:, i0] - ang[:, i1])
        m2 = np.minimum(_wrap(phi + np.pi - ang[:, i3]), _wrap(ang[:, i2] - phi - np.pi))
        ok2 = _wrap(phi + np.pi - ang[:, i3]) < _wrap(ang[:, i2] - ang[:, i3])
        geo = np.where(far & ok1 & ok2, np.minimum(m1, m2), -1.0)
        # coincident nodes: the kept wedges are the larger pair; the edge runs opposite the bisectors
        bis1 = ang[:, i0] + gap[:, i0] / 2
        bis2 = ang[:, i2] + gap[:, i2] / 2
        phi0 = np.angle(np.exp(1j * (bis1 + np.pi)) + np.exp(1j * bis2))
        score = np.where(far, geo, -10 + gap[:, i0] + gap[:, i2])
        phi = np.where(far, phi, phi0)
        c = np.nanmean(np.stack([pts[:, i] for i in range(4)]), axis=0)
        p1 = np.where(np.isfinite(p1) & far[:, None], p1, c)
        p2 = np.where(np.isfinite(p2) & far[:, None], p2, c)
        take = score > best_score
        best_score = np.where(take, score, best_score)
        best = np.where(take, s, best)
        best_p[take, 0], best_p[take, 1] = p1[take], p2[take]
        best_phi = np.where(take, phi, best_phi)
    # split only where the two halves' lines meet apart, consistently with the wedges the hidden edge
    # crosses (coincident halves: too little evidence, stays one node), and within a few pixels of
    # the old node (fits of branches too short to be straight can meet far away)
    ctr = node_xy[cand]
    reach = 2 * max_offset + 2 if reach is None else reach
    near = (best_score > 0) & (np.hypot(*(best_p[:, 0] - ctr).T) <= reach) & \
           (np.hypot(*(best_p[:, 1] - ctr).T) <= reach)
    best_p = np.where(near[:, None, None], best_p, ctr[:, None, :])
    if y_pairs:
        forced = ~near
        if forced.any():
            ctr_f = ctr[forced]
            # the halves' lines give no two points: half a pixel apart along the hidden edge
            d = np.stack([np.cos(best_phi[forced]), np.sin(best_phi[forced])], axis=1)
            best_p[forced, 0] = ctr_f - 0.25 * d
            best_p[forced, 1] = ctr_f + 0.25 * d
            near |= forced
    if t_pairs:
        forced = ~near & (crack >= 0)
        if forced.any():
            best[forced], best_p[forced] = _two_t_split(pts[forced], u[forced], crack[forced], ctr[forced], reach)
            near |= forced
    k = int(near.sum())
    tab, best, best_p, best_phi, cand = tab[near], best[near], best_p[near], best_phi[near], cand[near]
    ang, crack = ang[near], crack[near]
    if k == 0:
        return empty
    # two T's: the hidden edge is a piece of the crack through both, so it takes that crack's
    # direction (its branch at the other node), not the less certain chord between the halves
    rows = np.arange(k)
    t2 = crack >= 0
    c0 = np.where(crack == 1, 1, 0)                        # the crack's two branches: c0 and c0 + 2
    own0 = ((c0 - best) % 4) < 2                            # c0 is in the first half
    far_end = np.where(own0, (c0 + 2) % 4, c0)              # the crack branch at the second node
    near_end = np.where(own0, c0, (c0 + 2) % 4)
    best_phi = np.where(t2, ang[rows, far_end], best_phi)
    phi2 = np.where(t2, ang[rows, near_end], best_phi + np.pi)
    new_id = nn + np.arange(k)
    bnode = bnode.copy()
    for j in (2, 3):  # the second pair moves to the new node
        bnode[tab[rows, (best + j) % 4]] = new_id
    node_xy[cand] = best_p[:, 0]
    ends = np.stack([np.stack([cand, _wrap(best_phi)], axis=1),
                     np.stack([new_id, _wrap(phi2)], axis=1)], axis=1)
    return best_p[:, 1], cand, bnode, ends


def _two_t_split(pts, u, crack, ctr, reach):
    """Pairing and node positions of clusters read as two T's on one straight crack.

    Branches ``crack`` and ``crack + 2`` are the crack's halves, the other two the stems. Each node
    keeps one half and one stem, where the stem's line meets the crack's; of the two pairings, the
    one whose second node lies farther along the crack (towards its second half); nodes closer
    than half a pixel are set half a pixel apart along the crack, about their midpoint.
    """
    rows = np.arange(crack.size)
    c0, c2 = crack, (crack + 2) % 4
    best = np.zeros(crack.size, np.int64)
    best_p = np.zeros((crack.size, 2, 2))
    best_proj = np.full(crack.size, -np.inf)
    ahead = u[rows, c2]
    for s in (0, 1):  # s = 0: pairing {c0, c0+1} / {c0+2, c0+3}; s = 1: {c0+3, c0} / {c0+1, c0+2}
        stem_a = (c0 + (1 if s == 0 else 3)) % 4
        stem_b = (c0 + (3 if s == 0 else 1)) % 4
        pa = _meet(pts[rows, stem_a], u[rows, stem_a], pts[rows, c0], u[rows, c0])
        pb = _meet(pts[rows, stem_b], u[rows, stem_b], pts[rows, c2], u[rows, c2])
        ok = np.isfinite(pa).all(axis=1) & np.isfinite(pb).all(axis=1)
        ok &= (np.hypot(*(pa - ctr).T) <= reach) & (np.hypot(*(pb - ctr).T) <= reach)
        pa, pb = np.where(ok[:, None], pa, ctr), np.where(ok[:, None], pb, ctr)
        proj = np.einsum("ij,ij->i", pb - pa, ahead)
        take = proj > best_proj
        best = np.where(take, c0 if s == 0 else (c0 + 3) % 4, best)
        best_p[take, 0], best_p[take, 1] = pa[take], pb[take]
        best_proj = np.where(take, proj, best_proj)
    tight = best_proj < 0.5
    mid = best_p[tight].mean(axis=1)
    best_p[tight, 0] = mid - 0.25 * ahead[tight]
    best_p[tight, 1] = mid + 0.25 * ahead[tight]
    return best, best_p


def fit_points(res):
    """A point on each branch end's fitted line (mean of its fit pixels), (x, y) = (col, −row)."""
    px, b = res["node_px"], res["bnode"]
    return np.column_stack([px[b, 1] + res["fit_mx"], -px[b, 0] + res["fit_my"]])


def split_nodes(res, tol, max_offset, ne, reach=None, t_pairs=False, y_pairs=False):
    """Split the four-branch junctions of an assembled graph ``res`` that are not an X (in place).

    Appends the new nodes and the two ends of each hidden edge (branch label ``ne + i``);
    returns the number of splits. ``reach``, ``t_pairs``: as in :func:`split_clusters`.
    """
    rc, bnode = res["node_rc"], res["bnode"]
    xy = np.column_stack([rc[:, 1], -rc[:, 0]])               # any y-up frame will do
    fit = fit_points(res)
    new_xy, parent, bnode, ends = split_clusters(xy, bnode, res["bangle"], fit, res["ng"], res["node_frame"],
                                                 tol=tol, max_offset=max_offset, reach=reach,
                                                 t_pairs=t_pairs, y_pairs=y_pairs)
    k = parent.size
    if k == 0:
        return 0
    xy = np.vstack([xy, new_xy])
    res["node_rc"] = np.column_stack([-xy[:, 1], xy[:, 0]])
    res["node_px"] = np.vstack([res["node_px"], res["node_px"][parent]])
    res["node_rad"] = np.concatenate([res["node_rad"], res["node_rad"][parent]])
    res["node_frame"] = np.concatenate([res["node_frame"], np.zeros(k, bool)])
    res["node_tip"] = np.concatenate([res["node_tip"], np.zeros(k, bool)])
    res["bnode"] = np.concatenate([bnode, ends[:, :, 0].ravel().astype(np.int64)])
    res["bangle"] = np.concatenate([res["bangle"], ends[:, :, 1].ravel()])
    res["be"] = np.concatenate([res["be"], np.repeat(ne + np.arange(k), 2)])
    return k
