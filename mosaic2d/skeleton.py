"""Crack skeleton → graph: junction nodes, free tips, branches and their directions at each node.

The mask is padded by edge replication before skeletonizing (zero padding would
pull cracks away from the frame and merge border cells), skeletonized with Lee's
method (tight junctions), cropped back, and the image frame is added as a line so
that every region between cracks is a closed cell. Junction pixel clusters become
one node; junctions joined by a branch shorter than the crack width are merged
(an X crossing is often skeletonized as two close Y's); spurs shorter than a few
local crack widths are pruned; free crack tips are kept and reported. Parallel
branches between the same two nodes stay separate branches.

Pixel coordinates are (row, col); branch directions are returned in geometry
(x, y) with y up, converted by :func:`mosaic2d.image_io.pixel_to_xy` conventions
(x = col, y = H − 1 − row).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["skeletonize_mask", "crack_graph", "CrackGraph", "GRAPH_TOL"]

#: Graph tolerances, all in units of the (local) crack width w.
GRAPH_TOL = {
    "merge": 1.0,     # junctions joined by a branch of at most merge·w pixels become one node
    "spur": 1.5,      # tip branches shorter than spur·w (local width) are pruned
    "fit_inner": 0.5,  # branch direction fitted over pixels at distance fit_inner·w ...
    "fit_len": 3.0,   # ... to (fit_inner + fit_len)·w from the node
}

_OFFS = np.array([(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)])


def skeletonize_mask(mask: np.ndarray, *, pad: int = 4) -> np.ndarray:
    """Lee skeleton of a crack mask after edge-replication padding, cropped back to the mask's shape.

    >>> m = np.zeros((9, 9), bool); m[3:6, :] = True
    >>> skeletonize_mask(m).sum(axis=0).tolist()
    [1, 1, 1, 1, 1, 1, 1, 1, 1]
    """
    from skimage.morphology import skeletonize

    m = np.pad(np.asarray(mask, dtype=bool), pad, mode="edge")
    sk = skeletonize(m, method="lee")
    return np.ascontiguousarray(sk[pad:-pad, pad:-pad] > 0)


@dataclass
class CrackGraph:
    """Nodes (junctions, then free tips) and branch ends of a skeleton, with the skeleton itself."""

    skel: np.ndarray           # (H, W) bool, includes the frame line
    node_rc: np.ndarray        # (N, 2) float, node centres (row, col)
    node_frame: np.ndarray     # (N,) bool, junctions on the frame line
    node_tip: np.ndarray       # (N,) bool, free crack tips
    branch_node: np.ndarray    # (B,) int
    branch_angle: np.ndarray   # (B,) float, radians CCW from +x, y up
    branch_edge: np.ndarray    # (B,) int, skeleton branch label
    edge_labels: np.ndarray    # (H, W) int32, branch label of every non-junction skeleton pixel
    stats: dict = field(default_factory=dict)


def _neighbours(sk: np.ndarray) -> np.ndarray:
    import cv2

    s = sk.astype(np.uint8)
    nb = cv2.filter2D(s, cv2.CV_16S, np.ones((3, 3), np.float32), borderType=cv2.BORDER_CONSTANT)
    return (nb - s).astype(np.int16)


def _with_frame(sk: np.ndarray) -> np.ndarray:
    sk = sk.copy()
    sk[0, :] = sk[-1, :] = True
    sk[:, 0] = sk[:, -1] = True
    return sk


def _topology(sk: np.ndarray):
    """Junction clusters, branches and their contacts (before merging and pruning)."""
    import cv2

    nb = _neighbours(sk)
    junc = sk & (nb >= 3)
    nj, jlab = cv2.connectedComponents(junc.astype(np.uint8), connectivity=8)
    epx = sk & ~junc
    ne, elab = cv2.connectedComponents(epx.astype(np.uint8), connectivity=8)
    er, ec = np.nonzero(epx)
    el = elab[er, ec]
    H, W = sk.shape
    ce, cj = [], []
    for dr, dc in _OFFS:
        rr, cc = er + dr, ec + dc
        ok = (rr >= 0) & (rr < H) & (cc >= 0) & (cc < W)
        j = np.zeros(er.size, np.int32)
        j[ok] = jlab[rr[ok], cc[ok]]
        hit = j > 0
        ce.append(el[hit])
        cj.append(j[hit])
    ce, cj = np.concatenate(ce), np.concatenate(cj)
    key = np.unique(ce.astype(np.int64) * (nj + 1) + cj)
    contact_e, contact_j = key // (nj + 1), key % (nj + 1)
    tip = epx & (nb == 1)
    return nb, jlab, nj, elab, ne, er, ec, el, contact_e, contact_j, tip


def crack_graph(skel: np.ndarray, width: float, *, dt: np.ndarray | None = None, tol: dict | None = None
                ) -> CrackGraph:
    """Build the crack graph of a (cropped) skeleton.

    Parameters
    ----------
    skel : (H, W) ndarray of bool
        Skeleton without the frame line (it is added here).
    width : float
        Typical crack width in pixels.
    dt : (H, W) ndarray of float, optional
        Distance transform of the crack mask; gives the local crack width at each node.
    tol : dict, optional
        Overrides of :data:`GRAPH_TOL`.
    """
    import cv2
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    t = {**GRAPH_TOL, **(tol or {})}
    w = max(float(width), 1.0)
    sk = _with_frame(np.asarray(skel, dtype=bool))
    H, W = sk.shape
    n_spurs = 0
    for _ in range(3):  # prune spurs, then rebuild (a pruned spur can expose another)
        nb, jlab, nj, elab, ne, er, ec, el, cje, cjj, tip = _topology(sk)
        elen = np.bincount(el, minlength=ne)
        ncont = np.bincount(cje, minlength=ne)
        ntip = np.bincount(elab[tip], minlength=ne)
        # local width at the junction a spur hangs on
        jr, jc = np.nonzero(jlab)
        jl = jlab[jr, jc]
        jcnt = np.maximum(np.bincount(jl, minlength=nj), 1)
        jcr = np.bincount(jl, jr, minlength=nj) / jcnt
        jcc = np.bincount(jl, jc, minlength=nj) / jcnt
        lw = np.full(nj, w)
        if dt is not None:
            lw = np.clip(2 * dt[np.round(jcr).astype(int), np.round(jcc).astype(int)] - 1, 0.5 * w, 3 * w)
        spur_w = np.zeros(ne)
        np.maximum.at(spur_w, cje, lw[cjj])  # few contacts: a tiny scatter
        spur = (ntip >= 1) & (ncont == 1) & (elen < t["spur"] * np.maximum(spur_w, w))
        isolated = (ntip >= 2) & (ncont == 0) & (elen < t["spur"] * w)
        spur[0] = isolated[0] = False
        drop = spur | isolated
        if not drop.any():
            break
        n_spurs += int(spur.sum())
        sk[elab > 0] &= ~drop[elab[elab > 0]]
    # merge junction clusters joined by short branches
    two = np.flatnonzero((ncont == 2) & (elen <= max(2.0, t["merge"] * w)))
    order = np.argsort(cje, kind="stable")
    cje_s, cjj_s = cje[order], cjj[order]
    start = np.searchsorted(cje_s, np.arange(ne))
    a = cjj_s[start[two]]
    b = cjj_s[start[two] + 1]
    short_ok = a != b
    g = coo_matrix((np.ones(int(short_ok.sum())), (a[short_ok], b[short_ok])), shape=(nj, nj))
    _, group = connected_components(g, directed=False)
    group[0] = -1
    internal = np.zeros(ne, bool)
    internal[two[short_ok]] = True
    # edges touching the same junction only through short loops are internal too
    loops = (ncont == 1) & (ntip == 0) & (elen <= max(2.0, t["merge"] * w))
    internal |= loops
    internal[0] = False
    gid = np.unique(group[1:])
    gmap = np.full(group.max() + 2 if nj > 1 else 1, -1)
    gmap[gid] = np.arange(gid.size)
    ng = gid.size
    node_of_j = np.full(nj, -1)
    node_of_j[1:] = gmap[group[1:]]
    # node centres: junction pixels and the pixels of internal (merged-away) branches
    ir, ic = np.nonzero((elab > 0) & internal[elab])
    inode = node_of_j[cjj_s[start[elab[ir, ic]]]]
    rr = np.concatenate([jr, ir])
    cc = np.concatenate([jc, ic])
    nn = np.concatenate([node_of_j[jl], inode])
    cnt = np.maximum(np.bincount(nn, minlength=ng), 1)
    gr = np.bincount(nn, rr, minlength=ng) / cnt
    gc = np.bincount(nn, cc, minlength=ng) / cnt
    ring = np.zeros((H, W), bool)
    ring[0, :] = ring[-1, :] = ring[:, 0] = ring[:, -1] = True
    gframe = np.zeros(ng, bool)
    gframe[np.unique(node_of_j[jlab[ring & (jlab > 0)]])] = True
    # free tips: one node each
    tr, tc = np.nonzero(tip & (elab > 0))
    te = elab[tr, tc]
    keep_t = ~internal[te]
    tr, tc, te = tr[keep_t], tc[keep_t], te[keep_t]
    nt = tr.size
    node_rc = np.column_stack([np.concatenate([gr, tr]), np.concatenate([gc, tc])]).astype(float)
    node_frame = np.concatenate([gframe, np.zeros(nt, bool)])
    node_tip = np.concatenate([np.zeros(ng, bool), np.ones(nt, bool)])
    # branch ends: (edge, node) for junction contacts (unique after merging) and tips
    ke = cje.astype(np.int64)
    kn = node_of_j[cjj]
    keep = ~internal[ke] & (ke > 0)
    key = np.unique(ke[keep] * (ng + nt + 1) + kn[keep])
    be = np.concatenate([key // (ng + nt + 1), te])
    bnode = np.concatenate([key % (ng + nt + 1), ng + np.arange(nt)])
    o = np.argsort(be, kind="stable")
    be, bnode = be[o], bnode[o]
    bangle = _fit_directions(elab, internal, be, bnode, node_rc, H, w, dt, t)
    lwn = np.full(ng + nt, w)
    stats = {"junction_clusters": int(nj - 1), "junctions_merged": int(nj - 1 - ng), "spurs_pruned": n_spurs,
             "free_tips": int(nt), "branches": int(np.unique(be).size), "merge_len_px": max(2.0, t["merge"] * w),
             "spur_len_factor": t["spur"], "fit_radius_px": [t["fit_inner"] * w, (t["fit_inner"] + t["fit_len"]) * w]}
    del lwn, cv2
    return CrackGraph(skel=sk, node_rc=node_rc, node_frame=node_frame, node_tip=node_tip, branch_node=bnode,
                      branch_angle=bangle, branch_edge=be, edge_labels=elab, stats=stats)


def _fit_directions(elab, internal, be, bnode, node_rc, H, w, dt, t):
    """Direction of each branch end: principal axis of its pixels in an annulus around the node.

    Each branch pixel belongs to the nearer of its branch's two end nodes, so a
    short branch is split in the middle. The principal axis does not depend on
    where inside the junction the node centre falls (Lee's skeleton pulls it
    towards the stem of a T), which keeps the two sides of a T straight.
    """
    B = be.size
    if B == 0:
        return np.zeros(0)
    ne = int(elab.max()) + 1
    # per edge: first and second branch-end index
    first = np.full(ne, -1)
    second = np.full(ne, -1)
    cnt = np.bincount(be, minlength=ne)
    st = np.searchsorted(be, np.arange(ne))
    has1 = cnt >= 1
    first[has1] = st[has1]
    has2 = cnt >= 2
    second[has2] = st[has2] + 1
    pr, pc = np.nonzero((elab > 0) & ~internal[elab])
    pe = elab[pr, pc]
    b0, b1 = first[pe], second[pe]
    ok = b0 >= 0
    pr, pc, pe, b0, b1 = pr[ok], pc[ok], pe[ok], b0[ok], b1[ok]
    c0 = node_rc[bnode[b0]]
    d0 = np.hypot(pr - c0[:, 0], pc - c0[:, 1])
    d1 = np.full(d0.shape, np.inf)
    h1 = b1 >= 0
    c1 = node_rc[bnode[b1[h1]]]
    d1[h1] = np.hypot(pr[h1] - c1[:, 0], pc[h1] - c1[:, 1])
    side = np.where(d1 < d0, b1, b0)
    dist = np.minimum(d0, d1)
    nodeloc = node_rc[bnode[side]]
    dx = pc - nodeloc[:, 1]
    dy = -(pr - nodeloc[:, 0])  # y up
    lw = np.full(B, w)
    if dt is not None:
        nr = np.clip(np.round(node_rc[bnode, 0]).astype(int), 0, dt.shape[0] - 1)
        nc = np.clip(np.round(node_rc[bnode, 1]).astype(int), 0, dt.shape[1] - 1)
        lw = np.clip(2 * dt[nr, nc] - 1, 0.5 * w, 3 * w)
    r_in = t["fit_inner"] * lw[side]
    r_out = (t["fit_inner"] + t["fit_len"]) * lw[side]

    def sums(sel):
        s = side[sel]
        x, y = dx[sel], dy[sel]
        f = lambda v: np.bincount(s, v, minlength=B)
        return f(np.ones(s.size)), f(x), f(y), f(x * x), f(x * y), f(y * y)

    ann = sums((dist >= r_in) & (dist <= r_out))
    disc = sums(dist <= r_out)
    alls = sums(np.ones(dist.size, bool))
    n, sx, sy, sxx, sxy, syy = ann
    for alt in (disc, alls):
        weak = n < 2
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
    return np.mod(theta, 2 * np.pi)
