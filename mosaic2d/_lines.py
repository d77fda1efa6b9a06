"""The straight-crack reader: a crack graph read as straight cracks, then noded exactly.

Private to :mod:`mosaic2d.image` (``reader="lines"``; noded in :mod:`mosaic2d._lines_mosaic`).
Where cracks are straight and run through their junctions (joint sets, Poisson-like line
mosaics), a junction cluster of the skeleton is where the raster fails: crossings a few pixels
apart merge into one blob, the
cells between them are covered, and each branch's short fit is bent by its neighbours. The
cracks themselves are long and straight, so they can be measured far better than any one
junction. The reader

1. pairs the branches at each junction that continue each other (anti-parallel within
   θ_straight, best first), so that a crack runs on through the crossings and T bars it passes;
2. follows the pairs into chains of branches and fits each chain's skeleton pixels with one
   line (total least squares); a chain that is not straight (pixel residuals over
   ``rms``·w + 0.5 or a 95th percentile over ``p95``·w + 1 px) is split at its worst junction;
3. joins the straight pieces of one crack that a cluster cut apart (or a shallow crossing, where a
   chain can turn onto the other crack for a stretch): a piece goes to the longer piece whose
   line holds both its ends best (within ``offset``·w + 1 px, at most ``merge_deg``° or the
   angle that offset allows over the piece's length) when the gap between them is crack in the
   mask (``coverage`` of the points along it);
4. drops pieces between two junctions that cracks pass through and lying within the crack bands
   (w + 1 px) of longer ones all along: the inside of a junction cluster or of an acute crossing's
   overlap (the skeleton runs along its bisector there), not cracks of their own;
5. extends each crack to the frame where it ends on it, a stem by w + 1 px through the crack it
   ends on (the stub is pruned), and ends it at its junction elsewhere (Y's share the point);

and the cracks are then noded and polygonized by :func:`mosaic2d.vector.analyze_traces`, so
crossings fall where the fitted lines cross and the cells the cracks cover come back. This is a
prior about the mosaic (its cracks are straight and continue through crossings); for curved
cracks or Voronoi-like mosaics of short edges the default graph reader is the right one.
"""

from __future__ import annotations

import numpy as np

#: The reader's tolerances (in crack widths w unless marked).
LINE_TOL = {
    "rms": 0.35,       # a chain is straight when its pixels' rms distance from the line is ≤ rms·w + 0.5 px
    "p95": 0.5,        # ... their 95th percentile ≤ p95·w + 1 px, and its junctions (≤ 4 branches) too
    "offset": 0.5,     # two pieces are one crack when the longer one's line holds the other's ends within this·w + 1 px
    "merge_deg": 3.0,  # ... and their directions agree within this (degrees; more for short pieces)
    "max_gap": None,   # ... across a gap of at most this·w + 2 px (None: any; the coverage decides)
    "coverage": 0.95,  # ... that is crack in the mask (share of points along it, mask dilated by 1 px)
    "short": None,     # pieces (shorter than this·w + 2 px; None: any) inside longer cracks' bands are dropped
    "snap": 0.5,       # px: the noding's snapping tolerance
}


def _wrap(a):
    return np.angle(np.exp(1j * a))


def _edge_pixels(edge_labels: np.ndarray):
    """Per skeleton branch label, its pixels as (x, y) rows: a function of the label."""
    H = edge_labels.shape[0]
    rr, cc = np.nonzero(edge_labels > 0)
    el = edge_labels[rr, cc]
    o = np.argsort(el, kind="stable")
    rr, cc, el = rr[o], cc[o], el[o]
    start = np.searchsorted(el, np.arange(int(el.max()) + 2 if el.size else 1))
    xy = np.column_stack([cc, (H - 1) - rr]).astype(float)

    def of(e):
        return xy[start[e]:start[e + 1]] if 0 <= e < len(start) - 1 else xy[:0]
    return of


def _pairs(bnode, bangle, usable, node_ok, tol):
    """Partner of each branch end at its junction (−1: none) and which junctions pass a crack on."""
    partner = np.full(bnode.size, -1)
    through = np.zeros(int(bnode.max()) + 1 if bnode.size else 0, bool)
    idx = np.flatnonzero(usable & node_ok[bnode])
    order = idx[np.argsort(bnode[idx], kind="stable")]
    nodes, first, count = np.unique(bnode[order], return_index=True, return_counts=True)
    for node, f, c in zip(nodes, first, count):
        if c < 2:
            continue
        ks = order[f:f + c]
        dev = np.abs(_wrap(bangle[ks][:, None] - bangle[ks][None, :] - np.pi))
        iu = np.triu_indices(c, 1)
        ok = dev[iu] <= tol
        for s in np.argsort(dev[iu][ok], kind="stable"):
            a, b = ks[iu[0][ok][s]], ks[iu[1][ok][s]]
            if partner[a] < 0 and partner[b] < 0:
                partner[a], partner[b] = b, a
                through[node] = True
    return partner, through


def _chains(bnode, bedge, usable, partner):
    """Chains of branches joined at their junctions' pairs: lists of (nodes, edge labels)."""
    other = np.full(bnode.size, -1)
    o = np.argsort(bedge, kind="stable")
    same = np.flatnonzero(bedge[o][1:] == bedge[o][:-1])
    other[o[same]], other[o[same + 1]] = o[same + 1], o[same]
    seen = ~usable.copy()
    chains = []
    # start at the ends where a chain stops, then whatever is left (closed loops of pairs)
    for s in np.concatenate([np.flatnonzero(usable & (partner < 0)), np.flatnonzero(usable)]):
        if seen[s]:
            continue
        nodes, edges, k = [int(bnode[s])], [], s
        while True:
            seen[k] = True
            e = other[k]
            if e < 0:
                break
            seen[e] = True
            edges.append(int(bedge[k]))
            nodes.append(int(bnode[e]))
            k = partner[e]
            if k < 0 or seen[k]:
                break
        if edges:
            chains.append((nodes, edges))
    return chains


def _fit(pts):
    c = pts.mean(axis=0)
    d = np.linalg.svd(pts - c, full_matrices=False)[2][0]
    return c, d


def straight_cracks(graph, mask, width: float, *, straight_tol: float, tol: dict | None = None):
    """Straight cracks of a crack graph as (x, y) line segments (and polylines where not straight).

    Parameters
    ----------
    graph : mosaic2d.skeleton.CrackGraph
    mask : (H, W) bool
        The crack mask the graph was read from (gaps between pieces are checked on it).
    width : float
        Crack width w in pixels.
    straight_tol : float
        θ_straight in degrees: branches continuing each other within it are one crack.

    Returns
    -------
    traces : list of (k, 2) float arrays
        In geometry coordinates (x, y) = (col, H − 1 − row).
    stats : dict
        ``chains``, ``pieces`` (straight), ``joined``, ``dropped``, ``curved``, ``cracks``.
    """
    import cv2
    import shapely

    t = {**LINE_TOL, **(tol or {})}
    w = float(width)
    H, W = graph.skel.shape
    P = np.column_stack([graph.node_rc[:, 1], (H - 1) - graph.node_rc[:, 0]])
    bn, ba, be = graph.branch_node, graph.branch_angle, graph.branch_edge
    px_of = _edge_pixels(graph.edge_labels)
    frame, tip = graph.node_frame, graph.node_tip
    # the frame line of the skeleton is no crack: the mapped area's boundary closes the cells
    lab = graph.edge_labels
    rim = np.zeros(lab.shape, bool)
    rim[0, :] = rim[-1, :] = rim[:, 0] = rim[:, -1] = True
    n_lab = max(int(lab.max()), int(be.max()) if be.size else 0) + 1
    on = lab > 0
    total = np.bincount(lab[on], minlength=n_lab)
    border = np.bincount(lab[on & rim], minlength=n_lab) > 0.5 * np.maximum(total, 1)
    border &= total > 0
    usable = ~border[be]
    node_ok = ~frame & ~tip
    partner, through = _pairs(bn, ba, usable, node_ok, np.radians(straight_tol))
    chains = _chains(bn, be, usable, partner)
    degree = np.bincount(bn, minlength=len(P))
    traces, pieces = [], []
    stats = {"chains": len(chains), "curved": 0}

    def emit(nodes, edges):
        pts = np.vstack([px_of(e) for e in edges] + [np.empty((0, 2))])
        if len(pts) < 4:
            pts = np.vstack([pts, P[nodes]])
        c, d = _fit(pts)
        nrm = np.array([-d[1], d[0]])
        r = np.abs((pts - c) @ nrm)
        rn = np.abs((P[nodes] - c) @ nrm) * (degree[nodes] <= 4)   # cluster centres lie off every line
        straight = (np.sqrt(np.mean(r ** 2)) <= t["rms"] * w + 0.5 and np.percentile(r, 95) <= t["p95"] * w + 1
                    and rn.max() <= t["p95"] * w + 1)
        if not straight and len(nodes) > 2:
            k = 1 + int(np.argmax(rn[1:-1] + 1e-9))
            emit(nodes[:k + 1], edges[:k])
            emit(nodes[k:], edges[k:])
        elif not straight:
            traces.append(P[nodes].copy())
            stats["curved"] += 1
        else:
            pieces.append((nodes, pts))

    for nodes, edges in chains:
        emit(nodes, edges)
    covered = cv2.dilate(mask.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0   # crack, give or take a pixel
    groups, stats["joined"] = _join(pieces, P, covered, w, t)
    cracks, stems, end_nodes = [], [], []
    margin = 3 * w + 2
    for members in groups:
        pts = np.vstack([pieces[i][1] for i in members])
        c, d = _fit(pts)
        ends = [nd for i in members for nd in pieces[i][0]]
        tn = (P[ends] - c) @ d
        seg = []
        for k, (nd, sgn) in enumerate(((ends[int(np.argmin(tn))], -1), (ends[int(np.argmax(tn))], 1))):
            tp = (P[nd] - c) @ d
            if frame[nd]:
                seg.append(c + d * (tp + sgn * margin))      # clipped by the frame
            elif through[nd] and (end := _to_frame(P[nd], sgn * d, covered, w)) is not None:
                # not a stem: the crack runs on to the frame inside another crack's band (a
                # shallow crossing near the frame merges the two), so its stretch there is lost
                seg.append(end + sgn * d * margin)
            elif through[nd]:
                seg.append(c + d * (tp + sgn * (w + 1)))     # a stem: on to the crack it ends on (below)
                stems.append((len(cracks), k, nd))
            else:
                # a dead end: on along the line while the mask is crack, where the junction is a
                # cluster (four or more branches: the crack's pair there was not found) or the crack
                # then reaches the frame (a crack cut short near it); at a Y the junction stays
                end = _grow(P[nd], sgn * d, covered, least=int(np.ceil((w + 1) / 0.7)))
                if end is not None and degree[nd] < 4 and not _at_frame(end, H, W, w):
                    end = None                               # a Y's own blob, or on along a branch of it
                if end is None:
                    seg.append(P[nd].copy())                 # Y, tip: the junction, shared
                elif _at_frame(end, H, W, w):
                    seg.append(end + sgn * d * margin)
                else:
                    seg.append(end)
        cracks.append(np.array(seg))
        end_nodes.append((ends[int(np.argmin(tn))], ends[int(np.argmax(tn))]))
    stats["pieces"] = len(pieces)
    # pieces inside longer cracks' bands: the inside of a junction cluster
    lengths = np.array([float(np.hypot(*(s[-1] - s[0]))) for s in cracks])
    order = np.argsort(-lengths, kind="stable")
    tree = shapely.STRtree(shapely.linestrings(cracks)) if cracks else None
    is_kept = np.zeros(len(cracks), bool)
    kept, dropped = [], 0
    for i in order:
        s, length = cracks[i], lengths[i]
        inside = any(through[nd] for nd in end_nodes[i])   # at a crossing (a Y–Y edge is a crack)
        if kept and inside and (t["short"] is None or length < t["short"] * w + 2):
            sample = shapely.points(s[0] + np.linspace(0, 1, max(5, int(length / 2)))[:, None] * (s[-1] - s[0]))
            hit_s, hit_c = tree.query(sample, predicate="dwithin", distance=w + 1)
            near = np.zeros(len(sample), bool)
            near[hit_s[is_kept[hit_c]]] = True
            if near.all():
                dropped += 1
                continue
        kept.append(int(i))
        is_kept[i] = True
    _end_stems(cracks, kept, stems, P, w)
    stats["dropped"] = dropped
    stats["cracks"] = len(kept)
    return [cracks[i] for i in kept] + traces, stats


def _grow(p, d, covered, step=0.7, least=None):
    """How far the line from ``p`` along unit ``d`` stays on crack pixels: the last such point, or
    None when it leaves them within ``least`` (default 2) steps."""
    H, W = covered.shape
    least = 2 if least is None else least
    k = 0
    while True:
        q = p + (k + 1) * step * d
        c, r = int(round(q[0])), int(round((H - 1) - q[1]))
        if not (0 <= c < W and 0 <= r < H) or not covered[r, c]:
            break
        k += 1
    return None if k <= least else p + k * step * d


def _to_frame(p, d, covered, w):
    """Where the line from ``p`` along ``d`` reaches the frame without leaving crack pixels, else None."""
    H, W = covered.shape
    end = _grow(p, d, covered, least=int(np.ceil((w + 1) / 0.7)))
    return end if end is not None and _at_frame(end, H, W, w) else None


def _at_frame(p, H, W, w):
    return min(p[0], p[1], W - 1 - p[0], H - 1 - p[1]) <= 1.0


def _end_stems(cracks, kept, stems, P, w):
    """End each stem where its line meets the crack it ends on (in place).

    Extended blindly by w + 1, a stem ending on a crack next to a crossing can reach the other
    crack and give that crossing a fifth branch. The crack it ends on is the one whose line it
    meets nearest its junction (within 2w + 2 px, inside that crack's extent, crossing at 10° or
    more); the stem stops half a pixel beyond it.
    """
    keep = set(kept)
    segs = np.array([cracks[i] for i in kept])
    if segs.size == 0:
        return
    a, b = segs[:, 0], segs[:, 1]
    u = b - a
    ln = np.hypot(u[:, 0], u[:, 1])
    u = u / np.maximum(ln, 1e-12)[:, None]
    for ci, k, nd in stems:
        if ci not in keep:
            continue
        s = cracks[ci]
        d = s[1] - s[0]
        d = d / max(float(np.hypot(*d)), 1e-12)
        sgn = 1.0 if k == 1 else -1.0
        den = d[0] * u[:, 1] - d[1] * u[:, 0]
        ok = np.abs(den) >= np.sin(np.radians(10.0))
        rel = a - s[k]
        den = np.where(ok, den, 1.0)
        tt = (rel[:, 0] * u[:, 1] - rel[:, 1] * u[:, 0]) / den      # along the stem from its end
        uu = (rel[:, 0] * d[1] - rel[:, 1] * d[0]) / den            # along the other crack from a
        x = s[k] + tt[:, None] * d
        ok &= (np.hypot(*(x - P[nd]).T) <= 2 * w + 2) & (uu >= -w) & (uu <= ln + w)
        ok &= np.array([i != ci for i in kept])
        if ok.any():
            j = np.flatnonzero(ok)[np.argmin(np.hypot(*(x[ok] - P[nd]).T))]
            cracks[ci][k] = x[j] + sgn * 0.5 * d


def _line_candidates(C, D, A0, A1, rank, tol_d, rows: int = 256):
    """Pairs (i, j), i the longer, whose j has both ends within ``tol_d`` of i's line (in row blocks:
    the k × k distances never all at once)."""
    k = len(C)
    nrm = np.column_stack([-D[:, 1], D[:, 0]])
    out_i, out_j = [], []
    for s0 in range(0, k, rows):
        blk = slice(s0, min(k, s0 + rows))
        c, n = C[blk], nrm[blk]
        d0 = np.abs((A0[None, :, 0] - c[:, None, 0]) * n[:, None, 0] + (A0[None, :, 1] - c[:, None, 1]) * n[:, None, 1])
        d1 = np.abs((A1[None, :, 0] - c[:, None, 0]) * n[:, None, 0] + (A1[None, :, 1] - c[:, None, 1]) * n[:, None, 1])
        ok = (d0 <= tol_d) & (d1 <= tol_d) & (rank[blk][:, None] > rank[None, :])
        a, b = np.nonzero(ok)
        out_i.append(a + s0)
        out_j.append(b)
    return np.concatenate(out_i), np.concatenate(out_j)


def _join(pieces, P, covered, w, t):
    """Groups of straight pieces that are one crack (module docstring, step 3); ``covered``: the
    crack mask dilated by a pixel."""
    import shapely

    k = len(pieces)
    if k == 0:
        return [], 0
    H, W = covered.shape
    fits = [_fit(pts) for _, pts in pieces]
    C = np.array([f[0] for f in fits])
    D = np.array([f[1] for f in fits])
    ext = np.array([[float(np.min(v)), float(np.max(v))] for v in
                    (np.concatenate([(pts - c) @ d, (P[nodes] - c) @ d]) for (nodes, pts), (c, d) in zip(pieces, fits))])
    A0, A1 = C + ext[:, :1] * D, C + ext[:, 1:] * D
    length = ext[:, 1] - ext[:, 0]
    rank = np.empty(k, int)
    rank[np.lexsort((np.arange(k), length))] = np.arange(k)     # a piece joins a longer one
    tol_d = t["offset"] * w + 1
    ii, jj = _line_candidates(C, D, A0, A1, rank, tol_d)
    if t["max_gap"] is not None and ii.size:
        segs = shapely.linestrings(np.stack([A0, A1], axis=1))
        near = shapely.dwithin(segs[ii], segs[jj], t["max_gap"] * w + 2)
        ii, jj = ii[near], jj[near]
    nrm = np.column_stack([-D[ii, 1], D[ii, 0]])
    d0 = np.abs(np.einsum("ij,ij->i", nrm, A0[jj] - C[ii]))
    d1 = np.abs(np.einsum("ij,ij->i", nrm, A1[jj] - C[ii]))
    ang = np.arccos(np.clip(np.abs(np.einsum("ij,ij->i", D[ii], D[jj])), 0, 1))
    angtol = np.maximum(np.radians(t["merge_deg"]), np.arctan2(2 * tol_d, np.maximum(length[jj], 1)))
    ok = (ang <= angtol) & (d0 <= tol_d) & (d1 <= tol_d)
    ii, jj = ii[ok], jj[ok]
    score = ang[ok] / angtol[ok] + (d0[ok] + d1[ok]) / (2 * tol_d)
    parent = np.arange(k)
    for s in np.argsort(score, kind="stable"):
        i, j = ii[s], jj[s]
        if parent[j] != j:
            continue
        c, d = C[i], D[i]
        tj = sorted(((A0[j] - c) @ d, (A1[j] - c) @ d))
        lo, hi = (ext[i, 1], tj[0]) if ext[i, 1] < tj[0] else (tj[1], ext[i, 0]) if tj[1] < ext[i, 0] else (0, 0)
        if hi - lo > 0.7:
            q = c + np.arange(lo, hi, 0.7)[:, None] * d
            cols = np.clip(np.round(q[:, 0]).astype(int), 0, W - 1)
            rows = np.clip(np.round((H - 1) - q[:, 1]).astype(int), 0, H - 1)
            if covered[rows, cols].mean() < t["coverage"]:
                continue
        parent[j] = i
    root = parent.copy()
    for _ in range(k):                       # parents are longer: the chains end within k steps
        nxt = parent[root]
        if np.array_equal(nxt, root):
            break
        root = nxt
    groups = {}
    for i in range(k):
        groups.setdefault(int(root[i]), []).append(i)
    return list(groups.values()), int(k - len(groups))
