"""Pairs of close junctions: one X, or two T's on one crack (private to :mod:`mosaic2d.skeleton`).

:func:`_x_pairs`: two junctions joined by a short branch whose four outer branches
form two straight cracks, each with one half at either junction, crossing along
the branch, are one X. :func:`_bar_pairs`: two close junctions with one crack
running through both keep it straight (two T's, also when Lee's skeleton pulled
each towards its stem). :func:`_stem_pairs`: a short branch that is the stem of a
T at one end and continues a crack through the junction at its other end is
straight there (a T on the stem of a T). The short joining branch itself, a few
pixels bent by both junctions, never decides.
"""

from __future__ import annotations

import numpy as np

from ._directions import _node_table
from ._junctions import _meet, fit_points, line_offset

#: The skeleton's junctions of an X lie up to X_LEN times the overlap w / sin(α/2) apart (measured on
#: rendered crossings at 14-40°: 1.0-1.1 times).
X_LEN = 1.15
#: Two junctions lie on one crack when the edge between them deviates from it by at most the
#: tolerance angle, give or take BAR_SLACK pixels.
BAR_SLACK = 1.0
#: ... and are placed where the crack meets their stem when the stem crosses it at an angle whose
#: sine is at least STEM_SIN
STEM_SIN = 0.94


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


def _bar_pairs(asm, cand, ne, tol, max_offset, pairs=None):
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
    bangle = asm["bangle"].copy()
    edges, i0, i1, a, b, oa, ob = _pair_outer(asm, cand, ne) if pairs is None else pairs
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


def _stem_pairs(asm, cand, ne, tol, cont_tol, pairs=None):
    """A short branch from the stem of a T to a junction through which that crack goes on.

    Junction A with a straight crack through it (its two outer branches anti-parallel within
    ``tol``) has the short branch A–B as its stem; at B one outer branch continues that stem
    within ``cont_tol`` of straight: the crack runs from B on through the short branch and ends
    at A, so the short branch takes that branch's direction at both ends (B a T on it). The few
    pixels of the short branch, bent by both junctions, cannot tell.
    """
    bangle = asm["bangle"].copy()
    edges, i0, i1, a, b, oa, ob = _pair_outer(asm, cand, ne) if pairs is None else pairs
    if edges.size == 0:
        return bangle, 0
    done = 0
    for ia, ib, own, other in ((i0, i1, oa, ob), (i1, i0, ob, oa)):  # A = the T whose stem it is
        straight = np.abs(np.angle(np.exp(1j * (bangle[own[:, 0]] - bangle[own[:, 1]] - np.pi)))) <= tol
        dev = np.stack([np.abs(np.angle(np.exp(1j * (bangle[other[:, k]] - bangle[ib] - np.pi))))
                        for k in (0, 1)], axis=1)
        k = np.argmin(dev, axis=1)
        cont = other[np.arange(k.size), k]
        ok = straight & (dev[np.arange(k.size), k] <= cont_tol)
        # the other outer branch at B must not continue it as well (B a Y of two straight-ish pairs)
        ok &= dev[np.arange(k.size), 1 - k] > cont_tol
        bangle[ia[ok]] = bangle[cont[ok]]
        bangle[ib[ok]] = np.mod(bangle[cont[ok]] + np.pi, 2 * np.pi)
        done += int(ok.sum())
    return bangle, done


def _fork_pairs(asm, cand, elen, wide, wm, slack, tol, x_max, x_min, min_len, ne, taken, paired):
    """One end of a shallow crossing beside another crossing: merged into that crossing's node.

    Two cracks crossing at α under θ_straight overlap along ``wm / sin(α/2)``: the skeleton
    has a junction at each end of that wide stretch, where the pair forks into two branches
    α apart. When a third crack crosses the overlap, the junction there has more branches (or
    is merged into an X with its neighbour) and the pair test of two three-branch junctions
    (:func:`_x_pairs`) cannot take the fork, which is left as a node of one corner (its two wide
    wedges straight) several crack widths from any vertex. Here junction A with three branches
    forks: its two outer branches open at most ``x_max`` and their bisector continues the joining
    branch within ``tol``; the joining branch is wide (``wide``: two overlapping cracks), longer
    than ``min_len`` (shorter ones lie in the two junctions' blobs, widened by them) and no longer
    than the overlap of cracks crossing at the fork's angle; B has four or more branches or is
    in an accepted X (``paired``), and is not on the frame. ``taken``: junctions of clusters
    that will be split into their crossings (left alone: they keep exactly their own branches).
    Returns a bool per branch (edges to merge) and a bool per node (the forks A).
    """
    be, bnode, bangle = asm["be"], asm["bnode"], asm["bangle"]
    out = np.zeros(ne, bool)
    free = ~taken & ~paired
    edges = np.flatnonzero(cand & wide)
    if edges.size == 0 or be.size == 0:
        return out, np.zeros(taken.size, bool)
    st = np.searchsorted(be, np.arange(ne))
    edges = edges[np.bincount(be, minlength=ne)[edges] == 2]
    nn = int(bnode.max()) + 1
    deg = np.bincount(bnode, minlength=nn)
    tab = _node_table(bnode, nn, 3)
    for ia, ib in ((st[edges], st[edges] + 1), (st[edges] + 1, st[edges])):
        a, b = bnode[ia], bnode[ib]
        ok = (a != b) & (deg[a] == 3) & free[a] & ~taken[b] & ((deg[b] > 3) | paired[b]) & ~asm["node_frame"][b]
        ia, a, ed = ia[ok], a[ok], edges[ok]
        oa = tab[a][tab[a] != ia[:, None]].reshape(-1, 2)
        e1, e2 = np.exp(1j * bangle[oa[:, 0]]), np.exp(1j * bangle[oa[:, 1]])
        alpha = np.abs(np.angle(e1 / e2))
        back = np.abs(np.angle(np.exp(1j * (bangle[ia] - np.angle(e1 + e2) - np.pi))))
        good = (alpha <= x_max) & (alpha > 0) & (back <= tol) & (elen[ed] > min_len)
        good &= elen[ed] <= X_LEN * wm / np.sin(np.maximum(alpha - slack, x_min) / 2) + 1
        out[ed[good]] = True
        free[a[good]] = False   # B may take a fork from either side (both ends of one overlap)
    return out, ~free & ~taken & ~paired


def fork_merges(first, cand, elen, wide, short2, xcl, arrangements, nj, t, w, ne):
    """The forks of :func:`_fork_pairs` on the first assembly: (edges to merge, fork junctions).

    A fork may join an accepted X pair or cluster as its B, but not a cluster that will be split
    into its crossings (those keep exactly their own branches). ``t``: the graph tolerances.
    """
    be1, bn1 = first["be"], first["bnode"]
    taken, paired = np.zeros((2, len(first["node_rc"])), bool)
    paired[bn1[(short2 | xcl)[be1]]] = True
    if arrangements:
        split_lab = np.concatenate([sp["labels"] for sp in arrangements])
        taken[bn1[np.isin(be1, split_lab)]] = True
        taken &= paired
    tol = np.radians(t["x_tol"] * t["straight_tol"])
    forks, fork_a = _fork_pairs(first, cand, elen, wide, w * t["merge"], np.radians(t["x_slack"]), tol,
                                np.radians(t["x_fork"]), np.radians(t["x_shallow"]), t["fork_len"] * w, ne,
                                taken, paired)
    fork_j = np.zeros(nj, bool)
    fork_j[1:] = fork_a[first["node_of_j"][1:]]
    return forks, fork_j
