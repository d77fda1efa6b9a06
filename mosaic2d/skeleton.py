"""Crack skeleton → graph: junction nodes, free tips, branches and their directions at each node.

The mask is padded by edge replication before skeletonizing (zero padding would
pull cracks away from the frame and merge border cells), skeletonized with Lee's
method (tight junctions), cropped back, and the image frame is added as a line so
that every region between cracks is a closed cell. Junction pixel clusters become
one node; two junctions joined by a short branch are merged into an X only when
their outer branches form two straight cracks whose fitted lines coincide (an X
crossing is often skeletonized as two close Y's), chains and hubs of close junctions likewise when
their outer branches pair into straight cracks (one node per crossing; :mod:`mosaic2d._xclusters`),
and a single four-branch cluster that fails that test is split into two nodes
(:mod:`mosaic2d._junctions`); close junctions left apart on one straight crack are
two T's on it (:mod:`mosaic2d._xpairs`); spurs shorter than a few
local crack widths are pruned; free crack tips are kept and reported. Parallel
branches between the same two nodes stay separate branches.

Pixel coordinates are (row, col); branch directions are returned in geometry
(x, y) with y up, converted by :func:`mosaic2d.image_io.pixel_to_xy` conventions
(x = col, y = H − 1 − row).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._directions import _continue_short, _finish_fits, _raw_fits, _refine_nodes
from ._convex import THROUGH_COMMON, THROUGH_OFFSET, THROUGH_TOL, convex_short
from ._junctions import fit_points, split_nodes
from ._kinks import dissolve_kinks
from ._tprior import MIN_RESOLVED, resolved_t_share
from ._xclusters import line_clusters, split_arrangements
from ._xpairs import _bar_pairs, _pair_outer, _stem_pairs, _x_pairs, fork_merges

__all__ = ["skeletonize_mask", "crack_graph", "CrackGraph", "GRAPH_TOL"]

#: Graph tolerances, all in units of the (local) crack width w.
GRAPH_TOL = {
    "merge": 1.0,     # junctions joined by a branch of at most merge·w pixels become one node
    "spur": 1.5,      # tip branches shorter than spur·w (local width) are pruned
    "fit_inner": 0.5,  # branch direction fitted over pixels at distance fit_inner·w ...
    "fit_len": 3.0,   # ... to (fit_inner + fit_len)·w from the node
    "x_slack": 3.0,   # ... and their joining branch is at most merge·w / sin((α − x_slack°)/2) + 1 px long
                      # for cracks measured crossing at α (the overlap of cracks crossing at α is
                      # w / sin(α/2); at a shallow crossing a few degrees' error in α is pixels of it)
    "x_shallow": 5.0,  # ... down to crossings at x_shallow° (degrees) when the joining branch is wide:
    "x_wide": 1.25,    # its mean width at least x_wide·w (where two cracks overlap)
    "x_fork": 15.0,   # degrees: a three-branch junction whose two outer branches open at most this
                      # much and whose third is wide is one end of a shallow crossing (_xpairs._fork_pairs)
    "fork_len": 1.5,  # ... when that third branch is longer than fork_len·w (shorter ones lie within the
                      # two junctions' blobs, widened by them: close T's and Y's of a breakup)
    "x_tol": 0.5,     # two close junctions merge into an X when their outer branches are straight
                      # within x_tol·θ_straight (stricter than θ_straight: two close Y's rarely pass)
    "offset": 0.5,    # a straight crack runs through two close junctions when within offset·w + 1 px
    "offset_rare": 0.0,  # ... within offset_rare·w + 1 px where T's are rare (under t_common of the
    "t_common": 0.5,     # resolved junctions: mosaic2d._tprior) for the two-T's-on-one-crack tests,
    "offset_common": 1.0,  # ... within offset_common·w + 1 px where they dominate (t_dominant or more)
                           # and crossings are rare (t_pairs_share, below)
    "t_dominant": 0.8,
    "x_cluster": 1.0,  # one four-branch junction cluster is an X when opposite branches are straight
                       # within x_cluster·θ_straight and their fitted lines within offset·w + 1 px ...
    "x_offset_common": 0.0,  # ... or within x_offset_common·w + 1 px where T's dominate (t_dominant,
                             # t_pairs_share): two T's on the two sides of a crack, stems a pixel or
                             # two apart, then share one cluster far more often than two cracks cross
    "t_pairs_share": 0.8,  # ... and X's rare: of the close junctions read as two T's on one crack
                           # (at the neutral offset) or as a crossing (X merges, X clusters), this
                           # share or more are T's (breakup at 18-27 px per edge, clean and noisy:
                           # 0.86-1.0; a real joint network, KB11 drawn at 40-240 px/m: 0.21-0.68)
    "y_pairs_x_share": 0.1,  # where T's are rare (t_rare) and under this share of the junctions have
                             # four branches, every four-branch cluster is two Y's (_junctions): Voronoi at
                             # 15-27 px per edge 3-8 %, Poisson lines at 20-94 px 33-61 %
    "stem_cont": 25.0,  # degrees: a short branch from a T's stem continues a branch of the junction at its
                        # other end when within stem_cont of straight (see _xpairs._stem_pairs)
    "x_link_far": 3.5,  # ... first tried with links up to x_link_far·w + 2 px (chains of crossings)
    "x_link": 2.5,    # junctions joined by branches of at most x_link·w + 2 px form a cluster: one node
                      # when its outer branches pair into straight cracks crossing at one point
    "convex_len": 2.0,  # edges between two junctions shorter than convex_len·w take the direction that
                        # keeps the cells around them convex (mosaic2d._convex; 0 or convex=False: off)
}

BAR_PASSES = 2  # passes of the tests of two close junctions on one crack (chains of T's, crack_graph)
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
    node_rad: np.ndarray       # (N,) float, how far the node's own pixels reach from node_px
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
    # one pass over the skeleton's pixels (a few % of the image) instead of full-image scans
    sr, sc = np.nonzero(sk)
    isj = nb[sr, sc] >= 3
    jr, jc, er, ec = sr[isj], sc[isj], sr[~isj], sc[~isj]
    junc = np.zeros(sk.shape, np.uint8)
    junc[jr, jc] = 1
    nj, jlab = cv2.connectedComponents(junc, connectivity=8)
    ne, elab = cv2.connectedComponents(sk.view(np.uint8) - junc, connectivity=8)
    el = elab[er, ec]
    H, W = sk.shape
    # branch/junction contacts: the branch pixels among each junction pixel's 8 neighbours
    jj = jlab[jr, jc]
    ce, cj = [], []
    for dr, dc in _OFFS:
        rr, cc = jr + dr, jc + dc
        ok = (rr >= 0) & (rr < H) & (cc >= 0) & (cc < W)
        e = np.zeros(jr.size, np.int32)
        e[ok] = elab[rr[ok], cc[ok]]
        hit = e > 0
        ce.append(e[hit])
        cj.append(jj[hit])
    ce, cj = np.concatenate(ce), np.concatenate(cj)
    key = np.unique(ce.astype(np.int64) * (nj + 1) + cj)
    contact_e, contact_j = key // (nj + 1), key % (nj + 1)
    tip = nb[er, ec] == 1  # over the branch pixels (er, ec): free ends
    return nb, jlab, nj, elab, ne, er, ec, el, contact_e, contact_j, tip, jr, jc


def crack_graph(skel: np.ndarray, width: float, *, dt: np.ndarray | None = None, tol: dict | None = None,
                straight_tol: float = 15.0, outside: np.ndarray | None = None) -> CrackGraph:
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
    outside : (H, W) ndarray of bool, optional
        Pixels outside the mapped area: junctions on its edge are not evidence for the prior on
        close junctions (:mod:`mosaic2d._tprior`).
    """
    t = {**GRAPH_TOL, **(tol or {}), "straight_tol": float(straight_tol)}  # joint straight test at junctions
    w = max(float(width), 1.0)
    sk = _with_frame(np.asarray(skel, dtype=bool))
    H, W = sk.shape
    n_spurs = 0
    for _ in range(3):  # prune spurs, then rebuild (a pruned spur can expose another)
        nb, jlab, nj, elab, ne, er, ec, el, cje, cjj, tip, jr, jc = dissolve_kinks(_topology(sk), sk.shape)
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
        # a pruned spur's stub pixel(s) beside its junction (never the frame line's own pixels)
        edge_px = (er == 0) | (ec == 0) | (er == H - 1) | (ec == W - 1)
        spur |= (ncont == 1) & (ntip == 0) & (elen <= 2) & (np.bincount(el[edge_px], minlength=ne) == 0)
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
    cand_len = t["merge"] * w / np.sin((x_min - np.radians(t["x_slack"])) / 2) + 1
    cand = (ncont == 2) & (elen <= cand_len)
    wide = np.zeros(ne, bool)
    if dt is not None:
        # shallow crossings (under θ_straight, down to x_shallow): the two cracks overlap along
        # w / sin(α/2), a stretch of crack up to twice as wide as the others (1.5 w on average),
        # with a junction at each end; only such wide branches are candidates beyond cand_len
        long_len = t["merge"] * w / np.sin(np.radians(t["x_shallow"]) / 2) + 1
        longer = (ncont == 2) & (elen > cand_len) & (elen <= long_len)
        on = (longer | cand)[el]  # the width only along those branches
        mean_w = np.bincount(el[on], 2 * dt[er[on], ec[on]] - 1, minlength=ne) / np.maximum(elen, 1)
        wide = mean_w >= t["x_wide"] * w
        cand |= longer & wide
    cand[0] = False
    # the X test needs directions only at the junctions of candidate branches: fit just their branches
    near_cand = np.zeros(nj, bool)
    near_cand[cjj[cand[cje]]] = True
    # ... and of their neighbours: a short outer branch takes the direction of the crack continuing
    # straight through its far junction (Poisson lines: the next crossing is often a few px away)
    fit_e = np.bincount(cje[near_cand[cjj]], minlength=ne) > 0
    near2 = np.zeros(nj, bool)
    short_out = fit_e & (elen < t["fit_len"] * w)  # only short branches are continued
    near2[cjj[short_out[cje]]] = True
    fit_e |= np.bincount(cje[near2[cjj]], minlength=ne) > 0
    first = _assemble(topo, np.zeros(ne, bool), w, dt, t, H, W, cand_len, fit_edges=fit_e)
    # merge a pair of junctions only where its four outer branches look like two straight cracks
    # crossing (an X) and the branch joining them is no longer than the overlap of cracks crossing
    # at the measured angle; otherwise they are separate close junctions (two Y's, two T's)
    short2 = _x_pairs(first, cand, elen, w * t["merge"], np.radians(t["x_slack"]), np.radians(t["x_tol"] * straight_tol), ne,
                      t["offset"] * w + 1)
    n_pairs = int(short2.sum())
    # chains and hubs of close junctions whose outer branches pair into straight cracks crossing at
    # one point: one node (acute crossings, three cracks crossing about one point)
    kw = dict(tol=np.radians(t["x_tol"] * straight_tol), max_offset=t["offset"] * w + 1, w=w)
    xcl, n_xcl, arrangements = line_clusters(first, cand, ne, link_len=t["x_link_far"] * w + 2,
                                             **kw)
    # where the wider clusters (chains of crossings a few crack widths apart) fail, the tighter ones
    # may still be crossings: tested again with the shorter links, away from the accepted clusters
    be1, bn1 = first["be"], first["bnode"]
    covered = np.zeros(len(first["node_rc"]), bool)
    covered[bn1[xcl[be1]]] = True
    free = cand & (np.bincount(be1[covered[bn1]], minlength=ne) == 0)
    xcl2, n_xcl2, arr2 = line_clusters(first, free, ne, link_len=t["x_link"] * w + 2, **kw)
    xcl, n_xcl, arrangements = xcl | xcl2, n_xcl + n_xcl2, arrangements + arr2
    # the junction at one end of a shallow crossing's overlap whose other end another crack
    # crosses (a junction of more branches): merged into it (else a node of one corner)
    forks, fork_j = fork_merges(first, cand, elen, wide, short2, xcl, arrangements, nj, t, w, ne)
    res = _assemble(topo, short2 | xcl | forks, w, dt, t, H, W, cand_len, off_centre=(forks, fork_j),
                    reuse=first)
    # close junctions left apart: where one outer branch of each lies on one straight crack, that
    # crack runs through both (two T's on its sides); their joining branch takes its direction
    cand_left = cand & ~short2 & (elen <= 2 * w + 2)  # longer joins are fitted well on their own
    # twice: in a chain of close T's along one crack, the crack's half at a junction is itself the
    # short branch to the next T, straightened only by the first pass
    pairs = _pair_outer(res, cand_left, ne)
    t_share, n_resolved = resolved_t_share(res, w, straight_tol, outside=outside)
    t_rare = n_resolved >= MIN_RESOLVED and t_share < t["t_common"]
    t_common = n_resolved >= MIN_RESOLVED and t_share >= t["t_dominant"]
    x_rare = False
    if t_common:
        # are crossings rare too? Count the close junctions that the neutral tolerance reads as two T's
        # on one crack, against those merged into crossings (a dry pass: directions unchanged)
        _, k0 = _bar_pairs(res, cand_left, ne, np.radians(t["x_tol"] * straight_tol), t["offset"] * w + 1,
                           pairs=pairs)
        n_close = k0 + n_pairs + n_xcl
        x_rare = n_close >= MIN_RESOLVED and k0 >= t["t_pairs_share"] * n_close
    # the priors of T-dominated images (two close junctions on one crack are two T's on less evidence,
    # a four-branch cluster is an X only on more) hold where crossings are rare as well
    t_common = t_common and x_rare
    pair_off = (t["offset_rare"] if t_rare else t["offset_common"] if t_common else t["offset"]) * w + 1
    n_tpairs = n_stems = 0
    straightened = np.zeros(res["bangle"].size, bool)
    for _ in range(BAR_PASSES):
        before = res["bangle"]
        res["bangle"], k1 = _bar_pairs(res, cand_left, ne, np.radians(t["x_tol"] * straight_tol),
                                       pair_off, pairs=pairs)
        res["bangle"], k2 = _stem_pairs(res, cand_left, ne, np.radians(t["x_tol"] * straight_tol),
                                        np.radians(t["stem_cont"]), pairs=pairs)
        n_tpairs, n_stems = n_tpairs + k1, n_stems + k2
        # the next pass looks again only at pairs one of whose outer branches was straightened
        changed = res["bangle"] != before
        straightened |= changed
        again = changed[pairs[5]].any(axis=1) | changed[pairs[6]].any(axis=1)
        pairs = tuple(x[again] for x in pairs)
    ng, nt = res["ng"], res["nt"]
    # one junction cluster of four branches is an X only if they pair into two straight cracks
    # (x_cluster·θ_straight) whose fitted lines coincide; otherwise two close Y's or T's
    # there, a four-branch cluster is two T's unless its lines all but coincide
    x_off = (t["x_offset_common"] if t_common else t["offset"]) * w + 1
    # where T's are rare and so are four-branch junctions, a cluster of four is two Y's, not an X
    deg = np.bincount(res["bnode"], minlength=ng)[:ng]
    x_share = float(np.mean(deg[deg >= 3] >= 4)) if np.any(deg >= 3) else 0.0
    y_pairs = bool(t_rare and x_share < t["y_pairs_x_share"])
    n_split = split_nodes(res, np.radians(t["x_cluster"] * straight_tol), x_off, ne,
                          reach=2 * (t["offset"] * w + 1) + 2,
                          t_pairs=t_common, y_pairs=y_pairs)
    # clusters whose straight cracks cross at several points around a resolved cell: a node at each
    n_cross = split_arrangements(res, arrangements, w)
    n_convex = 0
    if t["convex_len"] > 0:
        # edges too short to measure between two junctions that are not T's on a straight crack
        # (those were straightened above): the direction that keeps the cells around them convex
        be_r = res["be"]
        short = np.zeros(be_r.size, bool)
        known = be_r < ne
        short[known] = elen[be_r[known]] < t["convex_len"] * w
        short[~known] = True                      # hidden edges of split clusters: inside one blob
        short[:straightened.size] &= ~straightened

        node_ok = ~res["node_frame"] & ~res["node_tip"]
        nfit = res["fit_mx"].size                 # ends appended by the splits have no fit
        fitted_part = {**res, "bnode": res["bnode"][:nfit]}
        res["bangle"], n_convex = convex_short(res["bangle"], be_r, res["bnode"], short, node_ok,
                                               np.radians(straight_tol), fit_xy=fit_points(fitted_part),
                                               max_offset=pair_off,
                                               tight_tol=THROUGH_COMMON if t_common else (THROUGH_TOL, THROUGH_OFFSET),
                                               keep_measured=t_common)
    stats = {"junction_clusters": int(nj - 1), "junctions_merged": int(nj - 1 - ng), "spurs_pruned": n_spurs,
             "x_merges": n_pairs, "fork_merges": int(forks.sum()), "x_clusters": n_xcl, "x_crossings_split": n_cross, "close_junctions_kept": int(cand.sum()) - n_pairs, "bar_pairs": n_tpairs, "stem_pairs": n_stems, "clusters_split": n_split, "convex_short_edges": n_convex,
             "t_share_resolved": round(t_share, 3), "x_rare": bool(x_rare), "y_pairs": y_pairs,
             "x_share_clusters": round(x_share, 3), "resolved_junctions": n_resolved, "t_rare": bool(t_rare),
             "free_tips": int(nt), "branches": int(np.unique(res["be"]).size),
             "merge_len_px": round(float(cand_len), 3), "spur_len_factor": t["spur"],
             "fit_radius_px": [t["fit_inner"] * w, (t["fit_inner"] + t["fit_len"]) * w]}
    return CrackGraph(skel=sk, node_rc=res["node_rc"], node_px=res["node_px"], node_rad=res["node_rad"], node_frame=res["node_frame"], node_tip=res["node_tip"],
                      branch_node=res["bnode"], branch_angle=res["bangle"], branch_edge=res["be"],
                      edge_labels=elab, stats=stats)


def _assemble(topo, merge_edges, w, dt, t, H, W, cand_len, final=True, fit_edges=None, off_centre=None,
              reuse=None):
    """Nodes (merged junction groups, then tips), branch ends and their directions.

    ``fit_edges`` (bool per branch, optional): fit directions of these branches only (the others
    get meaningless directions; for a first pass that looks at a few junctions).
    ``reuse`` (optional): the result of a pass without merges; the raw fits of its ends whose
    branch has no end at a merged or two-branch node here are taken over instead of refitted (they
    depend only on the branch's pixels and the junction clusters at its ends: the same numbers).
    ``off_centre`` (optional: bool per branch, bool per junction): merged branches and junctions
    left out of their node's centre (forks of shallow crossings: the node stays at the crossing
    the fork was merged into, where the cells around it are probed; its radius still covers them).
    """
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
    wt = np.ones(rr.size)
    if off_centre is not None:
        wt = np.concatenate([~off_centre[1][jl], ~off_centre[0][elab[ir, ic]]]).astype(float)
    cnt = np.maximum(np.bincount(nn, wt, minlength=ng), 1e-9)
    gr = np.bincount(nn, rr * wt, minlength=ng) / cnt
    gc = np.bincount(nn, cc * wt, minlength=ng) / cnt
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
    key, first_c = np.unique(ke[keep] * (ng + nt + 1) + kn[keep], return_index=True)
    be = np.concatenate([key // (ng + nt + 1), te])
    bnode = np.concatenate([key % (ng + nt + 1), ng + np.arange(nt)])
    # each end's fit is centred on the junction pixel cluster it leaves from, not on the centre
    # of a node merged from several (see _fit_directions)
    jcnt = np.maximum(np.bincount(jl, minlength=nj), 1)
    jcen = np.column_stack([np.bincount(jl, jr, minlength=nj), np.bincount(jl, jc, minlength=nj)]) / jcnt[:, None]
    jrad = np.zeros(nj)
    np.maximum.at(jrad, jl, np.hypot(jr - jcen[jl, 0], jc - jcen[jl, 1]))
    ej = cjj[keep][first_c]
    end_rc = np.vstack([jcen[ej], np.column_stack([tr, tc]).astype(float)])
    end_rad = np.concatenate([jrad[ej], np.zeros(nt)])
    o = np.argsort(be, kind="stable")
    be, bnode, end_rc, end_rad = be[o], bnode[o], end_rc[o], end_rad[o]
    node_rad = np.concatenate([grad[:ng], np.zeros(nt)])
    # an end's key: its branch and the junction (or, for a free tip, the pixel) it leaves from
    end_id = np.concatenate([ej, nj + tr.astype(np.int64) * W + tc])[o]
    end_key = be.astype(np.int64) * (nj + H * W + 1) + end_id
    fit_e = np.ones(ne, bool) if fit_edges is None else fit_edges.copy()
    take = None
    if reuse is not None:
        deg = np.bincount(bnode, minlength=ng + nt)
        gsize = np.bincount(node_of_j[1:], minlength=ng)
        odd = np.concatenate([gsize > 1, np.zeros(nt, bool)]) | (deg == 2)
        bad_e = np.bincount(be[odd[bnode]], minlength=ne) > 0
        rk, rraw, rfit = reuse["end_key"], reuse["fit_raw"], reuse["fit_e"]
        take = np.zeros(be.size, bool)
        pos = np.zeros(be.size, np.int64)
        if rk.size:
            ro = np.argsort(rk)
            at = np.minimum(np.searchsorted(rk[ro], end_key), rk.size - 1)
            pos = ro[at]
            take = (rk[pos] == end_key) & ~bad_e[be] & rfit[be]
        fit_e &= np.bincount(be[~take], minlength=ne) > 0   # refit only the other branches
    use = ~inl & fit_e[el]
    raw = _raw_fits((er[use], ec[use], el[use]), be, bnode, node_rc, w, dt, t, node_rad, ne,
                    end_rc=end_rc, end_rad=end_rad)
    if take is not None and take.any():
        for k in raw:
            raw[k][take] = rraw[k][pos[take]]
    bangle, mx, my, npx = _finish_fits(raw, bnode, t)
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
    return {"ng": ng, "nt": nt, "node_rc": node_rc, "node_px": node_px, "node_rad": node_rad, "node_frame": node_frame, "node_tip": node_tip,
            "be": be, "bnode": bnode, "bangle": bangle, "fit_mx": mx, "fit_my": my, "elen": elen, "node_of_j": node_of_j, "short_edges": short_edges,
            "short_a": sa, "short_b": sb, "fit_raw": raw, "end_key": end_key, "fit_e": fit_e}
