"""From rings of unit vectors to the topology of a spherical mosaic (nodes, edges, v, areas).

Vertices are merged in two steps: points equal to rounding (written twice,
the two sides of the antimeridian, the points of a pole) and then points of
different cells closer than the snapping distance, closest first (never two
groups that three or more cells each share: two nodes, however close, are not
a mismatch). Rings are cleaned of
repeats and zero-width spikes after each step, and every removal is counted.
A segment used twice by the same cell is the cut of a cell split into parts
(at the antimeridian) and is not a boundary. Nodes are vertices where three
or more cells meet; edges are the chains of segments between nodes.
"""

from __future__ import annotations

from collections import deque

import numpy as np
from scipy.spatial import cKDTree

from globalchart.errors import MosaicInputError

from ._spherical_geom import EXACT_RAD, clean_ring, cluster, ring_left_area, xyz_to_lonlat

__all__ = ["build_topology"]

FOUR_PI = 4 * np.pi
#: Off-arc distance per distance from the nearer end for a vertex to count as lying on an arc (tan 2°).
ON_ARC_SLOPE = float(np.tan(np.radians(2.0)))


def _clean_all(rings, label, pos, counts, tips_out, names, ring_cell, stage: str):
    """Clean every ring after relabelling its vertices; spike tips are recorded as (cell, lon, lat)."""
    out = []
    for r, ids in enumerate(rings):
        ids = label[ids]
        cleaned, rep, spk, tips = clean_ring(ids)
        counts[f"repeated points removed{stage}"] += rep
        counts[f"zero-width spike points removed{stage}"] += spk
        for ll in xyz_to_lonlat(pos[tips]) if tips else ():
            tips_out.append({"cell": names[ring_cell[r]], "lon": round(float(ll[0]), 4),
                             "lat": round(float(ll[1]), 4)})
        out.append(cleaned)
    return out


def _snap_clusters(xyz: np.ndarray, radius: float, ids: np.ndarray, rings, ring_cell):
    """Group points closer than ``radius``, closest first, never joining two nodes.

    Snapping mends copies of one vertex that cells wrote apart. A group that three or more cells
    share is a node; two nodes stay two however close (a dense Voronoi map has edges under a km, and
    nodes two short edges apart), while a copy that fewer cells share joins its nearest group first
    (one cell's copy of a node a few metres off, a digitizing jog). Returns labels (one per point)
    and cluster centres.
    """
    m = xyz.shape[0]
    pairs = cKDTree(xyz).query_pairs(radius, output_type="ndarray")
    parent = np.arange(m)
    if len(pairs):
        pos = np.full(int(ids.max()) + 1, -1, np.int64)
        pos[ids] = np.arange(m)
        cells: list = [set() for _ in range(m)]
        for k, r in enumerate(rings):
            for u in pos[r].tolist():
                cells[u].add(int(ring_cell[k]))
        d = np.einsum("ij,ij->i", xyz[pairs[:, 0]] - xyz[pairs[:, 1]], xyz[pairs[:, 0]] - xyz[pairs[:, 1]])

        def root(u):
            while parent[u] != u:
                parent[u] = parent[parent[u]]
                u = parent[u]
            return u

        for u, v in pairs[np.argsort(d, kind="stable")].tolist():
            ru, rv = root(u), root(v)
            if ru == rv or (len(cells[ru]) >= 3 and len(cells[rv]) >= 3):
                continue
            parent[rv] = ru
            cells[ru] |= cells[rv]
        parent = np.array([root(u) for u in range(m)])
    _, label = np.unique(parent, return_inverse=True)
    k = int(label.max()) + 1
    centre = np.column_stack([np.bincount(label, weights=xyz[:, j], minlength=k) for j in range(3)])
    centre /= np.linalg.norm(centre, axis=1, keepdims=True)
    return label.astype(np.int64), centre


def _check_rings(rings, names, ring_cell) -> None:
    for r, ids in enumerate(rings):
        if np.unique(ids).size < 3:
            raise MosaicInputError(f"cell {names[ring_cell[r]]}: a ring has fewer than 3 distinct points "
                                   "after cleaning (a cell needs at least 3); check it or lower --snap-km")


def _node_rings(rings, xyz: np.ndarray, tol: float):
    """Insert into every segment the vertices (of any ring) lying on its great-circle arc.

    A cell split at the antimeridian, or a neighbour with one more vertex on a
    shared boundary, then has the same vertices on both sides, so shared
    segments match exactly. Returns the new rings and the number of insertions.
    """
    a = np.concatenate(rings)
    b = np.concatenate([np.roll(r, -1) for r in rings])
    pa, pb = xyz[a], xyz[b]
    mid = pa + pb
    mid /= np.linalg.norm(mid, axis=1, keepdims=True)
    reach = np.linalg.norm(pa - mid, axis=1) + tol
    hits = cKDTree(xyz).query_ball_point(mid, reach)
    seg = np.repeat(np.arange(a.size), [len(h) for h in hits])
    if seg.size == 0:
        return rings, 0
    cand = np.concatenate([np.asarray(h, np.int64) for h in hits])
    ok = (cand != a[seg]) & (cand != b[seg])
    seg, cand = seg[ok], cand[ok]
    normal = np.cross(pa, pb)
    nlen = np.linalg.norm(normal, axis=1)
    good = nlen[seg] > 0
    seg, cand = seg[good], cand[good]
    nrm = normal[seg] / nlen[seg, None]
    pc = xyz[cand]
    off = np.abs(np.einsum("ij,ij->i", pc, nrm))  # sine of the distance from the great circle
    within = (np.einsum("ij,ij->i", np.cross(pa[seg], pc), nrm) > 0) & \
             (np.einsum("ij,ij->i", np.cross(pc, pb[seg]), nrm) > 0)
    # near an end the tolerance narrows to a 2° wedge: a vertex a short edge away from a node is the
    # end of that edge, not a point on the node's other edges (which would turn them into spikes)
    near = np.minimum(np.linalg.norm(pc - pa[seg], axis=1), np.linalg.norm(pc - pb[seg], axis=1))
    on = (off < np.minimum(tol, np.maximum(near * ON_ARC_SLOPE, EXACT_RAD))) & within
    seg, cand = seg[on], cand[on]
    if seg.size == 0:
        return rings, 0
    along = np.arctan2(np.linalg.norm(np.cross(pa[seg], xyz[cand]), axis=1),
                       np.einsum("ij,ij->i", pa[seg], xyz[cand]))
    order = np.lexsort((along, seg))
    seg, cand = seg[order], cand[order]
    # rebuild each ring: after segment i's start vertex come the vertices inserted on it, in order
    n_ins = np.bincount(seg, minlength=a.size)
    slot = np.concatenate([[0], np.cumsum(1 + n_ins)[:-1]])  # where each original vertex lands
    flat = np.empty(a.size + seg.size, np.int64)
    flat[slot] = a
    rank = np.arange(seg.size) - np.searchsorted(seg, seg)  # order among the insertions of a segment
    flat[slot[seg] + 1 + rank] = cand
    sizes = np.array([r.size for r in rings])
    ring_end = np.cumsum(sizes)
    bounds = np.concatenate([[0], slot[ring_end[:-1]], [flat.size]])
    out = [flat[bounds[r]:bounds[r + 1]] for r in range(len(rings))]
    return out, int(seg.size)


def _orient(rings, ring_cell, ring_hole, xyz):
    """Consistent orientation of all rings (neighbours traverse shared segments oppositely)."""
    n = len(rings)
    seg_ring, seg_dir, keys = [], [], []
    k = xyz.shape[0]
    for r, ids in enumerate(rings):
        a, b = ids, np.roll(ids, -1)
        keys.append(np.minimum(a, b) * k + np.maximum(a, b))
        seg_dir.append(a < b)
        seg_ring.append(np.full(ids.size, r))
    keys, seg_dir, seg_ring = map(np.concatenate, (keys, seg_dir, seg_ring))
    order = np.argsort(keys, kind="stable")
    keys, seg_dir, seg_ring = keys[order], seg_dir[order], seg_ring[order]
    pair = np.flatnonzero(keys[1:] == keys[:-1])
    adj = [[] for _ in range(n)]
    for i in pair.tolist():
        r, s = int(seg_ring[i]), int(seg_ring[i + 1])
        if r != s:
            same = bool(seg_dir[i] == seg_dir[i + 1])
            adj[r].append((s, same))
            adj[s].append((r, same))
    flip = np.full(n, -1, np.int64)
    comp = np.full(n, -1, np.int64)
    conflicts = 0
    for start in range(n):
        if flip[start] >= 0:
            continue
        flip[start], comp[start] = 0, start
        queue = deque([start])
        while queue:
            r = queue.popleft()
            for s, same in adj[r]:
                want = flip[r] ^ int(same)
                if flip[s] < 0:
                    flip[s], comp[s] = want, start
                    queue.append(s)
                elif flip[s] != want:
                    conflicts += 1
    left = np.array([ring_left_area(xyz[ids]) for ids in rings])
    hole = np.asarray(ring_hole, bool)

    def contribution(f):
        return np.where(f == 1, FOUR_PI - left, left) - FOUR_PI * hole

    # Per connected piece of the mosaic choose the orientation that leaves no cell with a negative
    # area or one above 4π, then the smaller total (for a complete sphere the other sums to
    # 4π(N − 1)). A piece inside a hole ties on the total; the cell areas decide. Two sweeps, largest
    # pieces first, since a cell with a hole spans two pieces.
    comps, sizes = np.unique(comp, return_counts=True)
    ring_cell = np.asarray(ring_cell)
    n_cells = int(ring_cell.max()) + 1
    for c in np.tile(comps[np.argsort(-sizes, kind="stable")], 2):
        sel = comp == c
        scores = []
        for f in (flip, np.where(sel, 1 - flip, flip)):
            a = contribution(f)
            cell = np.bincount(ring_cell, weights=a, minlength=n_cells)
            bad = int(np.sum((cell < -1e-9) | (cell > FOUR_PI * (1 + 1e-9))))
            scores.append((bad, float(a[sel].sum())))
        if scores[1] < scores[0]:
            flip = np.where(sel, 1 - flip, flip)
    area = contribution(flip)
    if conflicts:  # not orientable consistently: fall back to the smaller side of each ring
        area = np.minimum(left, FOUR_PI - left) * np.where(hole, -1, 1)
        flip = ((left > 2 * np.pi) ^ hole).astype(np.int64)
    # flip[r] == 1: ring r as stored has its cell on the right (clockwise seen from outside)
    return area, conflicts // 2, flip


def build_topology(xyz_rings, ring_cell, ring_hole, names, *, snap_rad: float):
    """Topology and areas of a spherical mosaic from rings of unit vectors.

    Parameters
    ----------
    xyz_rings : list of (M, 3) ndarray
    ring_cell : (R,) ints, the cell of each ring
    ring_hole : (R,) bools
    names : list of str, one per cell
    snap_rad : float
        Vertices of different cells closer than this (radians) are merged.

    Returns
    -------
    dict with nodes (vertex ids, n), cell v and area, n_edges, euler, cleaning
    counts, defects, the merged vertices and cleaned rings.
    """
    n_cells = len(names)
    ring_cell = np.asarray(ring_cell, np.int64)
    sizes = np.array([len(r) for r in xyz_rings])
    pts = np.vstack(xyz_rings)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    raw = [np.arange(s, s + m) for s, m in zip(starts, sizes)]
    counts = {k + s: 0 for s in ("", " after snapping")
              for k in ("repeated points removed", "zero-width spike points removed")}
    tips: list = []
    # 1. points equal to rounding; the closing point of each ring is not a defect
    lab0, cen0 = cluster(pts, EXACT_RAD)
    closed = np.array([lab0[r[0]] == lab0[r[-1]] for r in raw])
    raw = [r[:-1] if c and r.size > 1 else r for r, c in zip(raw, closed)]
    counts["open rings closed"] = int(np.sum(~closed))
    rings = _clean_all(raw, lab0, cen0, counts, tips, names, ring_cell, "")
    # 2. vertices of different cells within the snapping distance
    used = np.unique(np.concatenate(rings)) if rings else np.zeros(0, np.int64)
    lab1 = np.arange(cen0.shape[0])
    if snap_rad > 0 and used.size:
        sub, cen1 = _snap_clusters(cen0[used], snap_rad, used, rings, ring_cell)
        lab1 = np.full(cen0.shape[0], -1, np.int64)
        lab1[used] = sub
        counts["vertices merged by snapping"] = int(used.size - cen1.shape[0])
        xyz = cen1
    else:
        counts["vertices merged by snapping"] = 0
        xyz = cen0
    rings = _clean_all(rings, lab1, xyz, counts, tips, names, ring_cell, " after snapping")
    _check_rings(rings, names, ring_cell)
    # 3. vertices lying on another ring's edge become vertices of that edge too
    rings, counts["vertices inserted on edges of other rings"] = _node_rings(rings, xyz, max(snap_rad, EXACT_RAD))
    ident = np.arange(xyz.shape[0])
    rings = _clean_all(rings, ident, xyz, counts, tips, names, ring_cell, " after snapping")
    _check_rings(rings, names, ring_cell)
    k = xyz.shape[0]
    # segments of every ring, as unordered vertex pairs
    a = np.concatenate(rings)
    b = np.concatenate([np.roll(r, -1) for r in rings])
    sc = np.concatenate([np.full(r.size, ring_cell[i]) for i, r in enumerate(rings)])
    skey = np.minimum(a, b) * k + np.maximum(a, b)
    useg, sinv = np.unique(skey, return_inverse=True)
    pkey, pcount = np.unique(sinv * n_cells + sc, return_counts=True)
    pseg, pcell = pkey // n_cells, pkey % n_cells
    internal = pcount >= 2  # the same cell on both sides: a cut between parts of one cell
    pseg_b, pcell_b = pseg[~internal], pcell[~internal]
    seg_cells = np.bincount(pseg_b, minlength=useg.size)
    kept = np.flatnonzero(seg_cells > 0)
    lo, hi = useg // k, useg % k
    vc = np.unique(np.concatenate([lo[pseg_b] * n_cells + pcell_b, hi[pseg_b] * n_cells + pcell_b]))
    vert, vcell = vc // n_cells, vc % n_cells
    n_at = np.bincount(vert, minlength=k)
    is_node = n_at >= 3
    v = np.bincount(vcell[is_node[vert]], minlength=n_cells)
    deg = np.bincount(np.concatenate([lo[kept], hi[kept]]), minlength=k)
    chain_inner = (~is_node) & (deg == 2)
    n_edges = int(kept.size - chain_inner.sum())
    nodes = np.flatnonzero(is_node)
    defects = {"segments bordering one cell only (gap or overlap)": int(np.sum(seg_cells == 1)),
               "segments shared by more than two cells": int(np.sum(seg_cells > 2)),
               "branch points of fewer than three cells": int(np.sum((~is_node) & (deg > 2))),
               "cells without nodes": int(np.sum(v == 0))}
    # a partial mosaic: cells with a segment that borders no other cell (the gap) are frame cells,
    # and the nodes on such segments frame nodes (DESIGN.md: the means are over the interior)
    gap = np.flatnonzero(seg_cells == 1)
    on_gap = np.isin(pseg_b, gap)
    cell_frame = np.bincount(pcell_b[on_gap], minlength=n_cells)[:n_cells] > 0
    vert_frame = np.zeros(k, bool)
    vert_frame[lo[gap]] = vert_frame[hi[gap]] = True
    area, conflicts, flip = _orient(rings, ring_cell, ring_hole, xyz)
    defects["rings that cannot be oriented consistently"] = conflicts
    cell_area = np.bincount(ring_cell, weights=area, minlength=n_cells)
    spikes = tips
    return {"xyz": xyz, "rings": rings, "node_ids": nodes, "n": n_at[nodes], "v": v, "cell_area": cell_area,
            "n_edges": n_edges, "euler": int(nodes.size - n_edges + n_cells), "cleaning": counts,
            "spikes": spikes, "defects": defects, "flip": flip, "is_node": is_node, "n_at": n_at,
            "cell_frame": cell_frame, "node_frame": vert_frame[nodes]}
