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
    "x_tol": 0.5,     # two close junctions merge into an X when their outer branches are straight
                      # within x_tol·θ_straight (stricter than θ_straight: two close Y's rarely pass)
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
    node_rc: np.ndarray        # (N, 2) float, node positions (row, col): where the branch lines meet
    node_px: np.ndarray        # (N, 2) float, centroid of the node's skeleton pixels (on the skeleton)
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
    nj, jlab = cv2.connectedComponents(junc.view(np.uint8), connectivity=8)
    epx = sk & ~junc
    ne, elab = cv2.connectedComponents(epx.view(np.uint8), connectivity=8)
    er, ec = np.nonzero(epx)
    el = elab[er, ec]
    H, W = sk.shape
    # only branch pixels next to a junction can touch one: find them with one dilation
    near = cv2.dilate(junc.view(np.uint8), np.ones((3, 3), np.uint8)).view(bool) & epx
    nr, nc = np.nonzero(near)
    nl = elab[nr, nc]
    ce, cj = [], []
    for dr, dc in _OFFS:
        rr, cc = nr + dr, nc + dc
        ok = (rr >= 0) & (rr < H) & (cc >= 0) & (cc < W)
        j = np.zeros(nr.size, np.int32)
        j[ok] = jlab[rr[ok], cc[ok]]
        hit = j > 0
        ce.append(nl[hit])
        cj.append(j[hit])
    ce, cj = np.concatenate(ce), np.concatenate(cj)
    key = np.unique(ce.astype(np.int64) * (nj + 1) + cj)
    contact_e, contact_j = key // (nj + 1), key % (nj + 1)
    tip = nb[er, ec] == 1  # over the branch pixels (er, ec): free ends
    jr, jc = np.nonzero(junc)
    return nb, jlab, nj, elab, ne, er, ec, el, contact_e, contact_j, tip, jr, jc


def crack_graph(skel: np.ndarray, width: float, *, dt: np.ndarray | None = None, tol: dict | None = None,
                straight_tol: float = 15.0) -> CrackGraph:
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
    straight_tol : float
        θ_straight (degrees): junction clusters closer than the merge length stay one
        node only if their four branches form two straight crossing cracks.
    """
    import cv2

    t = {**GRAPH_TOL, **(tol or {})}
    w = max(float(width), 1.0)
    sk = _with_frame(np.asarray(skel, dtype=bool))
    H, W = sk.shape
    n_spurs = 0
    for _ in range(3):  # prune spurs, then rebuild (a pruned spur can expose another)
        nb, jlab, nj, elab, ne, er, ec, el, cje, cjj, tip, jr, jc = _topology(sk)
        elen = np.bincount(el, minlength=ne)
        ncont = np.bincount(cje, minlength=ne)
        ntip = np.bincount(el[tip], minlength=ne)
        # local width at the junction a spur hangs on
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
        gone = drop[el]
        sk[er[gone], ec[gone]] = False
    topo = (jlab, nj, elab, ne, cje, cjj, tip, elen, ncont, ntip, jr, jc, jl, er, ec, el)
    # candidate merges: junctions joined by a branch no longer than the overlap of two cracks
    # crossing at the smallest angle that still makes an X (θ_straight)
    x_min = np.radians(max(straight_tol, 10.0))
    cand_len = t["merge"] * w / np.sin(x_min / 2) + 1
    cand = (ncont == 2) & (elen <= cand_len)
    cand[0] = False
    first = _assemble(topo, np.zeros(ne, bool), w, dt, t, H, W, cand_len, final=False)
    # merge a pair of junctions only where its four outer branches look like two straight cracks
    # crossing (an X) and the branch joining them is no longer than the overlap of cracks crossing
    # at the measured angle; otherwise they are separate close junctions (two Y's, two T's)
    short2 = _x_pairs(first, cand, elen, w * t["merge"], np.radians(t["x_tol"] * straight_tol), ne)
    n_pairs = int(short2.sum())
    res = _assemble(topo, short2, w, dt, t, H, W, cand_len)
    ng, nt = res["ng"], res["nt"]
    stats = {"junction_clusters": int(nj - 1), "junctions_merged": int(nj - 1 - ng), "spurs_pruned": n_spurs,
             "x_merges": n_pairs, "close_junctions_kept": int(cand.sum()) - n_pairs,
             "free_tips": int(nt), "branches": int(np.unique(res["be"]).size),
             "merge_len_px": round(float(cand_len), 3), "spur_len_factor": t["spur"],
             "fit_radius_px": [t["fit_inner"] * w, (t["fit_inner"] + t["fit_len"]) * w]}
    del cv2
    return CrackGraph(skel=sk, node_rc=res["node_rc"], node_px=res["node_px"], node_frame=res["node_frame"], node_tip=res["node_tip"],
                      branch_node=res["bnode"], branch_angle=res["bangle"], branch_edge=res["be"],
                      edge_labels=elab, stats=stats)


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


def _x_pairs(asm, cand, elen, wm, tol, ne):
    """Short branches whose two junctions together form an X (see :func:`crack_graph`)."""
    be, bnode, bangle = asm["be"], asm["bnode"], asm["bangle"]
    out = np.zeros(ne, bool)
    edges = np.flatnonzero(cand)
    if edges.size == 0 or be.size == 0:
        return out
    st = np.searchsorted(be, np.arange(ne))
    cnt = np.bincount(be, minlength=ne)
    edges = edges[cnt[edges] == 2]
    i0, i1 = st[edges], st[edges] + 1
    a, b = bnode[i0], bnode[i1]
    nn = int(bnode.max()) + 1
    deg = np.bincount(bnode, minlength=nn)
    ok = (a != b) & (deg[a] == 3) & (deg[b] == 3)
    edges, i0, i1, a, b = edges[ok], i0[ok], i1[ok], a[ok], b[ok]
    if edges.size == 0:
        return out
    tab = _node_table(bnode, nn, 3)
    ta, tb = tab[a], tab[b]
    oa = ta[ta != i0[:, None]].reshape(-1, 2)
    ob = tb[tb != i1[:, None]].reshape(-1, 2)
    ang = np.sort(np.mod(bangle[np.hstack([oa, ob])], 2 * np.pi), axis=1)
    op = np.diff(np.hstack([ang, ang[:, :1] + 2 * np.pi]), axis=1)
    x = (np.abs(op[:, 0] + op[:, 1] - np.pi) <= tol) & (np.abs(op[:, 1] + op[:, 2] - np.pi) <= tol)
    alpha = np.clip(op.min(axis=1), 1e-3, np.pi / 2)
    x &= elen[edges] <= wm / np.sin(alpha / 2) + 1
    used = set()
    for k in np.flatnonzero(x)[np.argsort(elen[edges[x]], kind="stable")]:  # shortest first, once each
        if a[k] in used or b[k] in used:
            continue
        out[edges[k]] = True
        used.update((a[k], b[k]))
    return out


def _assemble(topo, merge_edges, w, dt, t, H, W, cand_len, final=True):
    """Nodes (merged junction groups, then tips), branch ends and their directions."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    jlab, nj, elab, ne, cje, cjj, tip, elen, ncont, ntip, jr, jc, jl, er, ec, el = topo
    order = np.argsort(cje, kind="stable")
    cje_s, cjj_s = cje[order], cjj[order]
    start = np.searchsorted(cje_s, np.arange(ne))
    short_edges = np.flatnonzero(merge_edges)
    sa = cjj_s[start[short_edges]]
    sb = cjj_s[np.minimum(start[short_edges] + 1, cje_s.size - 1)]
    two = np.flatnonzero(merge_edges)
    a = cjj_s[start[two]]
    b = cjj_s[start[two] + 1]
    short_ok = a != b
    g = coo_matrix((np.ones(int(short_ok.sum())), (a[short_ok], b[short_ok])), shape=(nj, nj))
    _, group = connected_components(g, directed=False)
    group[0] = -1
    internal = np.zeros(ne, bool)
    internal[two[short_ok]] = True
    # branches leaving a junction and coming straight back to it (tiny loops) are internal too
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
    inl = internal[el]
    ir, ic = er[inl], ec[inl]
    inode = node_of_j[cjj_s[start[elab[ir, ic]]]]
    rr = np.concatenate([jr, ir])
    cc = np.concatenate([jc, ic])
    nn = np.concatenate([node_of_j[jl], inode])
    cnt = np.maximum(np.bincount(nn, minlength=ng), 1)
    gr = np.bincount(nn, rr, minlength=ng) / cnt
    gc = np.bincount(nn, cc, minlength=ng) / cnt
    # node radius: how far its junction (and merged-away) pixels reach from the centre
    grad = np.zeros(ng + 1)
    if nn.size:
        np.maximum.at(grad, nn, np.hypot(rr - gr[nn], cc - gc[nn]))  # junction pixels only: few
    gframe = np.zeros(ng, bool)
    ring_lab = np.concatenate([jlab[0, :], jlab[-1, :], jlab[:, 0], jlab[:, -1]])
    gframe[np.unique(node_of_j[ring_lab[ring_lab > 0]])] = True
    # free tips: one node each
    tr, tc = er[tip], ec[tip]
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
    node_rad = np.concatenate([grad[:ng], np.zeros(nt)])
    bangle, mx, my, npx = _fit_directions((er[~inl], ec[~inl], el[~inl]), be, bnode, node_rc, w, dt, t,
                                          node_rad, ne)
    # a branch too short to fit (a few pixels): its direction is the chord between its two nodes,
    # placed where the fitted lines of their other branches meet
    cntb = np.bincount(be, minlength=ne)
    stb = np.searchsorted(be, np.arange(ne))
    chord_e = np.flatnonzero((cntb == 2) & (elen < 1.5 * t["fit_inner"] * w + 2) & (np.arange(ne) > 0))
    fitted = ~np.isin(be, chord_e)
    node_px = node_rc
    node_rc = _refine_nodes(node_rc, bnode, bangle, mx, my, npx, fitted, ng, node_rad + w)
    if chord_e.size:
        i0, i1 = stb[chord_e], stb[chord_e] + 1
        n0, n1 = bnode[i0], bnode[i1]
        d_r = node_rc[n1, 0] - node_rc[n0, 0]
        d_c = node_rc[n1, 1] - node_rc[n0, 1]
        okc = (n0 != n1) & (np.hypot(d_r, d_c) > 0)
        ang = np.arctan2(-d_r, d_c)
        bangle[i0[okc]] = np.mod(ang[okc], 2 * np.pi)
        bangle[i1[okc]] = np.mod(ang[okc] + np.pi, 2 * np.pi)
    if final:
        bangle = _continue_short(bangle, be, bnode, elen, t["fit_len"] * w, ne)
    return {"ng": ng, "nt": nt, "node_rc": node_rc, "node_px": node_px, "node_frame": node_frame, "node_tip": node_tip,
            "be": be, "bnode": bnode, "bangle": bangle, "node_of_j": node_of_j, "short_edges": short_edges,
            "short_a": sa, "short_b": sb}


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
