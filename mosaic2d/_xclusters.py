"""Clusters of close junctions that are straight cracks crossing (private to :mod:`mosaic2d.skeleton`).

Pairs of junctions are tested in :mod:`mosaic2d._xpairs`. Where cracks cross at an acute angle, or three cross nearly at one point, the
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

from ._junctions import fit_points

#: Clusters with more outer branches than this are left alone (four straight cracks at one point).
MAX_OUTER = 8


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
