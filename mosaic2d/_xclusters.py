"""Close junctions that are straight cracks crossing (private to :mod:`mosaic2d.skeleton`).

Pairs (:func:`_x_pairs`): two junctions joined by a short branch whose four
outer branches form two straight cracks are one X; two close junctions with one
crack running through both keep it straight (:func:`_bar_pairs`).

Where cracks cross at an acute angle, or three cross nearly at one point, the
skeleton shows several junctions joined by short branches (a chain, or a hub
joined to each corner of a cell too small to survive the crack width). Two
junctions at a time do not show the crossing: one "outer" branch of each is the
short branch to the next junction of the cluster. The whole cluster does: its
outer branches pair up into straight cracks (opposite branches anti-parallel and
their fitted lines coinciding), and those cracks cross at one point inside the
cluster. Such a cluster is merged into one node; where the cracks cross at
several points with room for a cell between them (two parallel cracks a few
crack widths apart crossed by a third), it gets one node at each crossing, joined
along the cracks by hidden edges (:func:`split_arrangements`). A cluster whose
outer branches do not pair up into straight cracks (close Y's of a Voronoi
mosaic, T's) is left as it is.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np

from ._directions import _node_table
from ._junctions import fit_points, line_offset

#: Clusters with more outer branches than this are left alone (four straight cracks at one point).
MAX_OUTER = 8
#: The skeleton's junctions of an X lie up to X_LEN times the overlap w / sin(α/2) apart (measured on
#: rendered crossings at 14-40°: 1.0-1.1 times).
X_LEN = 1.15
#: Two junctions lie on one crack when the edge between them deviates from it by at most the
#: tolerance angle, give or take BAR_SLACK pixels.
BAR_SLACK = 1.0
#: ... and are placed where the crack meets their stem when the stem crosses it at an angle whose
#: sine is at least STEM_SIN
STEM_SIN = 0.94


def _matchings(k):
    """All perfect matchings of range(k) (k even) as (n_matchings, k // 2, 2) int array."""
    def rec(items):
        if not items:
            yield []
            return
        a = items[0]
        for i in range(1, len(items)):
            rest = items[1:i] + items[i + 1:]
            for m in rec(rest):
                yield [(a, items[i])] + m
    return np.array(list(rec(list(range(k)))), dtype=np.int64)


_MATCH = {k: _matchings(k) for k in range(4, MAX_OUTER + 1, 2)}


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _across(pts, d, p):
    """How wide the region between the crossing points ``pts`` of lines (p, d) is (pixels).

    Two points: the strip between the two other lines through them, measured across
    (distance times the sine of the angle at which the line through both meets the others).
    More: twice the inradius, 4·area/perimeter, of their convex hull.
    """
    if len(pts) == 2:
        e = pts[1] - pts[0]
        L = np.hypot(*e)
        if L == 0:
            return 0.0
        e = e / L
        s = [abs(_cross(e, d[k])) for k in range(len(d))
             if min(abs(_cross(pts[0] - p[k], d[k])), abs(_cross(pts[1] - p[k], d[k]))) < 1.0]
        s = [v for v in s if v > 0.05]  # not the line through both points
        return L * (min(s) if s else 1.0)
    from scipy.spatial import ConvexHull, QhullError

    try:
        h = ConvexHull(pts)
    except QhullError:  # collinear points: no room between them
        return 0.0
    return 4 * h.volume / h.area


def _arrangement(labels, i, j, d, p, pts):
    """Crossings of straight cracks (p, d) at ``pts``: which crossing each outer branch leaves from, and
    the hidden edges between consecutive crossings along each crack.

    ``labels`` are the outer branches' labels; branch ``i[l]`` runs along ``+d[l]``, ``j[l]`` along ``-d[l]``.
    """
    # merge crossings less than a pixel apart
    keep = []
    for x in pts:
        if not any(np.hypot(*(x - y)) <= 1.0 for y in keep):
            keep.append(x)
    pts = np.array(keep)
    at = np.zeros(len(labels), np.int64)
    hidden = []
    for l in range(len(d)):
        off = np.abs(_cross(pts - p[l], d[l]))
        on = np.flatnonzero(off <= 1.5)
        if on.size == 0:
            on = np.array([int(np.argmin(off))])
        tt = (pts[on] - p[l]) @ d[l]
        order = on[np.argsort(tt)]
        at[i[l]], at[j[l]] = order[-1], order[0]
        ang = np.arctan2(d[l][1], d[l][0])
        hidden += [(a, b, ang) for a, b in zip(order[:-1], order[1:])]
    return {"labels": np.asarray(labels), "at": at, "pts": pts, "hidden": hidden}


def split_arrangements(res, splits, w):
    """Give each crossing of an assembled cluster node its own node (in place; see :func:`line_clusters`).

    The cluster's outer branches move to the crossing they leave from; consecutive crossings along
    a crack are joined by a hidden edge (two branch ends along the crack, new labels). Returns the
    number of nodes added.
    """
    be, bnode = res["be"], res["bnode"]
    next_label = int(be.max()) + 1 if be.size else 0
    new_xy, new_b, new_a, new_e, moved = [], [], [], [], 0
    n0 = len(res["node_rc"])
    bnode = bnode.copy()
    for sp in splits:
        ends = np.flatnonzero(np.isin(be, sp["labels"]))
        if ends.size == 0:
            continue
        node = np.bincount(bnode[ends]).argmax()
        mine = np.flatnonzero(bnode == node)
        # the node must hold exactly the cluster's outer branches (nothing else merged into it)
        if mine.size != sp["labels"].size or not np.array_equal(np.sort(be[mine]), np.sort(sp["labels"])):
            continue
        pts = sp["pts"]
        ids = np.concatenate([[node], n0 + len(new_xy) + np.arange(len(pts) - 1)]).astype(np.int64)
        new_xy.extend(pts[1:])
        res["node_rc"][node] = (-pts[0, 1], pts[0, 0])
        res["node_px"][node] = (-pts[0, 1], pts[0, 0])
        res["node_rad"][node] = 0.5 * w
        lab_at = dict(zip(sp["labels"].tolist(), sp["at"].tolist()))
        for k in mine:
            bnode[k] = ids[lab_at[int(be[k])]]
        for a, b, ang in sp["hidden"]:
            new_b += [ids[a], ids[b]]
            new_a += [np.mod(ang, 2 * np.pi), np.mod(ang + np.pi, 2 * np.pi)]
            new_e += [next_label, next_label]
            next_label += 1
        moved += len(pts) - 1
    if not moved:
        return 0
    xy = np.array(new_xy)
    rc = np.column_stack([-xy[:, 1], xy[:, 0]])
    res["node_rc"] = np.vstack([res["node_rc"], rc])
    res["node_px"] = np.vstack([res["node_px"], rc])
    res["node_rad"] = np.concatenate([res["node_rad"], np.full(moved, 0.5 * w)])
    res["node_frame"] = np.concatenate([res["node_frame"], np.zeros(moved, bool)])
    res["node_tip"] = np.concatenate([res["node_tip"], np.zeros(moved, bool)])
    res["bnode"] = np.concatenate([bnode, np.asarray(new_b, np.int64)])
    res["bangle"] = np.concatenate([res["bangle"], np.asarray(new_a, float)])
    res["be"] = np.concatenate([be, np.asarray(new_e, np.int64)])
    return moved


def line_clusters(asm, cand, ne, *, tol, max_offset, w, link_len):
    """Branches (bool per label) joining junction clusters that are straight cracks crossing at one point.

    Parameters
    ----------
    asm : dict
        A first-pass assembly (no merges) of :func:`mosaic2d.skeleton._assemble`.
    cand : (ne,) bool
        Short branches joining two junctions; those no longer than ``link_len`` pixels link a cluster.
    tol : float
        Opposite outer branches are anti-parallel within ``tol`` radians ...
    max_offset : float
        ... and their fitted lines within ``max_offset`` pixels of each other.
    w : float
        Crack width (pixels). The cluster's junctions must lie within half the overlap
        ``w / sin(α/2)`` of two cracks crossing at α (plus ``w + 1``) of the crossing. Where the
        cracks cross at several points (more than a pixel apart), the cluster is merged only if no
        cell can lie between them: its links form a tree (no skeleton loop around a cell), and
        either one junction has links only (a hub: the skeleton of a cell the cracks filled) or the
        region between the crossings is less than ``w + 1`` across (a strip or triangle that thin
        is covered by the cracks' width).
    link_len : float

    Returns
    -------
    (ne,) bool array of the links to merge, the number of clusters merged, and for the clusters whose
    cracks cross at several points with room for a cell between them, the arrangement
    (:func:`_arrangement`) that :func:`split_arrangements` turns into one node per crossing after the
    cluster was assembled as one node.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    out = np.zeros(ne, bool)
    be, bnode, bangle = asm["be"], asm["bnode"], asm["bangle"]
    ng = asm["ng"]
    if be.size == 0 or ng == 0:
        return out, 0, []
    cnt = np.bincount(be, minlength=ne)
    st = np.searchsorted(be, np.arange(ne))
    edges = np.flatnonzero(cand & (cnt == 2) & (asm["elen"] <= link_len))
    a, b = bnode[st[edges]], bnode[st[edges] + 1]
    frame = asm["node_frame"]
    ok = (a != b) & (a < ng) & (b < ng)
    ok[ok] &= ~frame[a[ok]] & ~frame[b[ok]]
    edges, a, b = edges[ok], a[ok], b[ok]
    if edges.size == 0:
        return out, 0, []
    nn = len(asm["node_rc"])
    g = coo_matrix((np.ones(edges.size), (a, b)), shape=(nn, nn))
    _, comp = connected_components(g, directed=False)
    size = np.bincount(comp, minlength=nn)
    # a longer branch with both ends in one cluster closes a loop around a cell: it is a piece of
    # crack between two of its crossings, not a pair of outer branches
    two = np.flatnonzero((cnt == 2) & (np.arange(ne) > 0))
    ea, eb = bnode[st[two]], bnode[st[two] + 1]
    loop = (ea != eb) & (comp[ea] == comp[eb]) & (size[comp[ea]] >= 2)
    loop[loop] &= ~np.isin(two[loop], edges)
    if loop.any():
        edges, a, b = np.concatenate([edges, two[loop]]), np.concatenate([a, ea[loop]]), np.concatenate([b, eb[loop]])
    link = np.zeros(ne, bool)
    link[edges] = True
    n_links = np.bincount(comp[a], minlength=nn)
    # a hub: a junction all of whose branches are links (the skeleton of a cell filled by the cracks)
    deg = np.bincount(bnode, minlength=nn)
    hub = np.zeros(nn, bool)
    hub[bnode[link[be]]] = True
    hub &= np.bincount(bnode[link[be]], minlength=nn) == deg
    has_hub = np.bincount(comp[hub], minlength=nn) > 0
    in_cl = size[comp[bnode]] >= 2
    outer = np.flatnonzero(in_cl & ~link[be] & (bnode < ng))
    oc = comp[bnode[outer]]
    n_out = np.bincount(oc, minlength=nn)
    fit = fit_points(asm)
    rc = asm["node_rc"]
    nxy = np.column_stack([rc[:, 1], -rc[:, 0]])
    o = np.argsort(oc, kind="stable")
    outer, oc = outer[o], oc[o]
    starts = np.searchsorted(oc, np.arange(nn))
    comps = np.flatnonzero((size >= 2) & np.isin(n_out, list(_MATCH)))
    node_order = np.argsort(comp, kind="stable")
    node_start = np.searchsorted(comp[node_order], np.arange(nn))
    # the pairing test for all clusters of k outer branches at once; the geometry of the few that
    # pair up is then checked one by one
    cand_c, best_m = [], []
    for k, m in _MATCH.items():
        ck = comps[n_out[comps] == k]
        if ck.size == 0:
            continue
        e = outer[starts[ck][:, None] + np.arange(k)]                  # (n, k)
        th = bangle[e]
        u = np.stack([np.cos(th), np.sin(th)], axis=-1)
        q = fit[e]
        dev = np.abs(np.angle(np.exp(1j * (th[:, :, None] - th[:, None, :] - np.pi))))
        dq = q[:, None, :, :] - q[:, :, None, :]
        off = 0.5 * (np.abs(_cross(dq, u[:, :, None, :])) + np.abs(_cross(dq, u[:, None, :, :])))
        good = (dev <= tol) & (off <= max_offset)
        valid = good[:, m[..., 0], m[..., 1]].all(axis=2)             # (n, n_matchings)
        cost = np.where(valid, dev[:, m[..., 0], m[..., 1]].sum(axis=2), np.inf)
        has = valid.any(axis=1)
        cand_c.extend(ck[has].tolist())
        best_m.extend(m[np.argmin(cost[has], axis=1)])
    accepted, splits = [], []
    for c, best in zip(cand_c, best_m):
        e = outer[starts[c]:starts[c] + n_out[c]]
        th = bangle[e]
        u = np.column_stack([np.cos(th), np.sin(th)])
        q = fit[e]
        i, j = best[:, 0], best[:, 1]
        d = u[i] - u[j]
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        p = 0.5 * (q[i] + q[j])
        nodes = node_order[node_start[c]:node_start[c] + size[c]]
        ctr = nxy[nodes].mean(axis=0)
        reach = np.hypot(*(nxy[nodes] - ctr).T).max() + w + 1
        pts, alphas, on = [], [], np.zeros(len(d), bool)
        for l1, l2 in combinations(range(len(d)), 2):
            s = _cross(d[l1], d[l2])
            if abs(s) < np.sin(np.radians(5)):
                continue  # (near) parallel cracks: no crossing here
            x = p[l1] + _cross(p[l2] - p[l1], d[l2]) / s * d[l1]
            if np.hypot(*(x - ctr)) <= reach:
                pts.append(x)
                alphas.append(np.arcsin(min(abs(s), 1.0)))
                on[[l1, l2]] = True
        if not pts or not on.all():
            continue
        pts = np.array(pts)
        half = 0.5 * w / np.sin(min(alphas) / 2)
        near = np.hypot(*(nxy[nodes][:, None, :] - pts[None, :, :]).transpose(2, 0, 1)).min(axis=1)
        if near.max() > half + w + 1:  # every junction close to a crossing
            continue
        accepted.append(c)
        X = pts.mean(axis=0)
        if np.hypot(*(pts - X).T).max() > 1.0 and (n_links[c] != size[c] - 1 or not (
                has_hub[c] or _across(pts, d, p) < w + 1)):
            # the cracks cross at several points with room for a cell between them: one node at
            # each crossing, joined along the cracks by hidden edges
            splits.append(_arrangement(be[e], i, j, d, p, pts))
    if accepted:
        out[edges[np.isin(comp[a], accepted)]] = True
    return out, len(accepted), splits


def _collinear(asm, a, b, ea, eb, tol, max_offset, along=False):
    """Branch ends ea (at node a) and eb (at b) anti-parallel within tol and on one line.

    B lies within ``max_offset`` of the line of ``ea`` through A; with ``along``, also the edge
    AB runs along that line within ``tol`` (give or take BAR_SLACK pixels).
    """
    bangle, rc = asm["bangle"], asm["node_rc"]
    dev = np.abs(np.angle(np.exp(1j * (bangle[ea] - bangle[eb] - np.pi))))
    d_r, d_c = rc[b, 0] - rc[a, 0], rc[b, 1] - rc[a, 1]
    th = bangle[ea]
    offset = np.abs(d_c * np.sin(th) + d_r * np.cos(th))  # |AB × u|, y up
    if along:  # two Y's a few pixels apart whose outer branches happen to be anti-parallel
        max_offset = np.minimum(max_offset, np.hypot(d_r, d_c) * np.sin(tol) + BAR_SLACK)
    return (dev <= tol) & (offset <= max_offset)


def _x_pairs(asm, cand, elen, wm, slack, tol, ne, max_offset):
    """Short branches whose two junctions together form an X (see :func:`crack_graph`).

    The four outer branches must form two straight cracks crossing (opposite
    branches straight within ``tol``), which the skeleton split into two junctions
    along the overlap of the two cracks: the joining branch is no longer than the
    overlap ``wm / sin(α/2)`` of cracks crossing at the measured α less ``slack``.
    """
    bangle = asm["bangle"]
    out = np.zeros(ne, bool)
    edges, i0, i1, a, b, oa, ob = _pair_outer(asm, cand, ne)
    if edges.size == 0:
        return out
    ends = np.hstack([oa, ob])
    ang = np.mod(bangle[ends], 2 * np.pi)
    o = np.argsort(ang, axis=1)
    ang, ends = np.take_along_axis(ang, o, axis=1), np.take_along_axis(ends, o, axis=1)
    from_a = o < 2
    op = np.diff(np.hstack([ang, ang[:, :1] + 2 * np.pi]), axis=1)
    # each straight crack runs through both junctions (one half at A, the other at B): two parallel
    # cracks joined by a rung (a ladder of two T's) have each crack's halves at one junction
    split_ok = (from_a[:, 0] != from_a[:, 2]) & (from_a[:, 1] != from_a[:, 3])
    # opposite outer branches straight, and their fitted lines coincide (the junction points of an
    # acute X lie on its bisector, off both cracks, so the lines, not the nodes, are compared):
    # two T's on the two sides of a crack have their stems parallel but apart
    x = split_ok & (np.abs(op[:, 0] + op[:, 1] - np.pi) <= tol) & (np.abs(op[:, 1] + op[:, 2] - np.pi) <= tol)
    if "fit_mx" in asm:
        pts = fit_points(asm)[ends]
        u = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
        x &= (line_offset(pts, u, 0, 2) <= max_offset) & (line_offset(pts, u, 1, 3) <= max_offset)
    # the crossing angle of the two cracks, each the mean direction of its two halves (one fitted
    # at each junction: at a shallow crossing one half's fit bends towards its junction)
    c02 = np.angle(np.exp(1j * ang[:, 0]) + np.exp(1j * (ang[:, 2] - np.pi)))
    c13 = np.angle(np.exp(1j * ang[:, 1]) + np.exp(1j * (ang[:, 3] - np.pi)))
    alpha = np.abs(np.angle(np.exp(2j * (c13 - c02)))) / 2
    alpha = np.clip(alpha, 1e-3, np.pi / 2)
    x &= elen[edges] <= X_LEN * wm / np.sin(np.maximum(alpha - slack, 0.05) / 2) + 1
    used = set()
    for k in np.flatnonzero(x)[np.argsort(elen[edges[x]], kind="stable")]:  # shortest first, once each
        if a[k] in used or b[k] in used:
            continue
        out[edges[k]] = True
        used.update((a[k], b[k]))
    return out


def _pair_outer(asm, cand, ne):
    """For short branches joining two 3-branch junctions A, B: the branch ends and the outer ones.

    Returns (edges, i0, i1, a, b, oa, ob): i0/i1 the joining branch's ends at A/B,
    oa/ob the (k, 2) other branch ends of A and of B.
    """
    be, bnode = asm["be"], asm["bnode"]
    edges = np.flatnonzero(cand)
    empty = np.zeros(0, np.int64)
    if edges.size == 0 or be.size == 0:
        return empty, empty, empty, empty, empty, empty.reshape(0, 2), empty.reshape(0, 2)
    st = np.searchsorted(be, np.arange(ne))
    cnt = np.bincount(be, minlength=ne)
    edges = edges[cnt[edges] == 2]
    i0, i1 = st[edges], st[edges] + 1
    a, b = bnode[i0], bnode[i1]
    nn = int(bnode.max()) + 1
    deg = np.bincount(bnode, minlength=nn)
    ok = (a != b) & (deg[a] == 3) & (deg[b] == 3)
    edges, i0, i1, a, b = edges[ok], i0[ok], i1[ok], a[ok], b[ok]
    tab = _node_table(bnode, nn, 3)
    ta, tb = tab[a], tab[b]
    oa = ta[ta != i0[:, None]].reshape(-1, 2)
    ob = tb[tb != i1[:, None]].reshape(-1, 2)
    return edges, i0, i1, a, b, oa, ob


def _bar_pairs(asm, cand, ne, tol, max_offset):
    """Two close junctions on one straight crack: their joining branch takes the crack's direction.

    One outer branch of each (A's ``ia``, B's ``ib``) must be anti-parallel within ``tol`` and B
    lie within ``max_offset`` pixels of A's line (:func:`_collinear`); or, their fitted lines within
    ``max_offset`` of each other, the junctions placed where that line meets each one's other
    outer branch (the stem of a T, crossing it at 70° or more: STEM_SIN) must have the edge between
    them along it. Lee's skeleton pulls the junction of a T a pixel or two towards its stem, so two
    T's on the two sides of a crack a few pixels apart sit off the crack on either side and their
    short joining branch crosses it obliquely (two Y's); the branch itself tells little. Pairs
    accepted so keep those positions.
    Returns the new branch angles and the number of pairs (``asm["node_rc"]`` updated in place).
    """
    from ._junctions import _meet

    bangle = asm["bangle"].copy()
    edges, i0, i1, a, b, oa, ob = _pair_outer(asm, cand, ne)
    if edges.size == 0:
        return bangle, 0
    # the pairing of an outer branch of A with one of B that is straightest, and among those within
    # tol, whose fitted lines lie closest (a T pair's two stems are anti-parallel too, but apart)
    dev = np.stack([np.abs(np.angle(np.exp(1j * (bangle[oa[:, i]] - bangle[ob[:, j]] - np.pi))))
                    for i in (0, 1) for j in (0, 1)], axis=1)
    score = dev
    if "fit_mx" in asm:
        fit = fit_points(asm)
        off = np.stack([line_offset(np.stack([fit[oa[:, i]], fit[ob[:, j]]], axis=1),
                                    np.stack([np.column_stack([np.cos(bangle[oa[:, i]]), np.sin(bangle[oa[:, i]])]),
                                              np.column_stack([np.cos(bangle[ob[:, j]]), np.sin(bangle[ob[:, j]])])],
                                             axis=1), 0, 1)
                        for i in (0, 1) for j in (0, 1)], axis=1)
        score = np.where(dev <= tol, off, np.inf + dev)
        score = np.where(np.isfinite(score).any(axis=1)[:, None], score, dev)
    k = np.argmin(score, axis=1)
    rows = np.arange(k.size)
    ia, ib = oa[rows, k // 2], ob[rows, k % 2]
    sa, sb = oa[rows, 1 - k // 2], ob[rows, 1 - k % 2]       # the other outer branches (stems)
    rc = asm["node_rc"]
    moved = rc.copy()
    if "fit_mx" in asm:
        fit = fit_points(asm)                                  # (x, y) = (col, -row)
        u = lambda e: np.column_stack([np.cos(bangle[e]), np.sin(bangle[e])])
        lines = line_offset(np.stack([fit[ia], fit[ib]], axis=1), np.stack([u(ia), -u(ia)], axis=1), 0, 1)
        for node, crack, stem in ((a, ia, sa), (b, ib, sb)):
            crossing = np.abs(u(crack)[:, 0] * u(stem)[:, 1] - u(crack)[:, 1] * u(stem)[:, 0]) >= STEM_SIN
            p = _meet(fit[crack], u(crack), fit[stem], u(stem))
            new = np.column_stack([-p[:, 1], p[:, 0]])
            near = np.hypot(*(new - rc[node]).T) <= asm["node_rad"][node] + max_offset
            use = crossing & np.isfinite(new).all(axis=1) & near & (lines <= max_offset)
            moved[node[use]] = new[use]
    # the junctions as they are within max_offset of the crack's line, or placed on it where it
    # meets their stems with the edge between them along it
    ok = _collinear(asm, a, b, ia, ib, tol, max_offset) | \
        _collinear({**asm, "node_rc": moved}, a, b, ia, ib, tol, max_offset, along=True)
    bangle[i0[ok]] = bangle[ib[ok]]   # at A, towards B: along the crack as it leaves B
    bangle[i1[ok]] = bangle[ia[ok]]
    for node in (a, b):
        rc[node[ok]] = moved[node[ok]]
    return bangle, int(ok.sum())
