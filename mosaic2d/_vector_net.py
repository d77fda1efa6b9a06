"""Noded line networks to :class:`~mosaic2d.mosaic.PlanarMosaic`: the shared back end of vector maps.

Traced maps and polygon maps both end here as a set of *branches*: line
strings meeting only at their end points. This module merges end points closer
than the node tolerance into nodes, polygonizes the branches into cells, finds
the cell on each side of every branch exactly (from the oriented cell rings,
no probing with small offsets), measures the direction of every branch where
it leaves its node and hands the wedges to :func:`mosaic2d.from_wedges`.

Geometry is (x, y) with y up (map coordinates). Coordinates are shifted to a
local origin by the callers so that float64 keeps sub-micrometre precision on
projected maps with coordinates of millions of metres.
"""

from __future__ import annotations

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from .mosaic import from_wedges

__all__ = ["TOL", "network_mosaic", "bbox_diagonal", "too_much_dropped"]


class TOL:
    """Every tolerance of the vector readers, relative to the map's scale (one place).

    ``snap_traces``: default snapping tolerance of traced maps, a fraction of the
    bounding-box diagonal (KB11, 70.7 m across: 1.4 mm, near fractopo's 1 mm).
    ``snap_polygons``: default for polygon maps, whose shared edges differ only by
    rounding; it is also the floor of every snapping tolerance (smaller ones, 0
    included, are raised to it so that noding stays robust). ``merge``: end points closer than ``merge × snap`` are one node (as
    fractopo does with its snapping threshold). ``min_branch``: branches shorter than
    ``min_branch × snap`` are snapping debris and dropped (fractopo: 1.01).
    ``fit``: branch directions are measured to the point ``fit × snap`` along the
    branch (at most half its length). ``dropped_warn`` / ``dropped_max``: the share of
    the map's line work (length) that snapping may drop (trace pieces in the area
    shorter than twice the tolerance) or contract (branches shorter than
    ``min_branch × snap``) before the report warns / the map is refused: a tolerance
    as large as the cells merges them away (a 5 × 5 grid of unit cells at snap 3 was
    its frame alone, n̄ = v̄ = 0; a unit polygon grid at snap 0.7 lost a third of its lines and
    kept one node, a traced one at 0.99 40 % and four nodes); with the default tolerance the share
    is nil (KB11: 0.12 % at 5 cm, 17 % at 0.5 m, 42 % at 1 m where n̄ is already 4.9).
    """

    snap_traces = 2e-5
    snap_polygons = 1e-9
    merge = 1.0
    min_branch = 1.01
    fit = 10.0
    dropped_warn = 0.05
    dropped_max = 0.25


def too_much_dropped(share: float, snap: float, what: str) -> None:
    """Refuse, in one line, a snapping tolerance that drops more than ``TOL.dropped_max`` of the map."""
    if share > TOL.dropped_max:
        from globalchart.errors import MosaicInputError

        raise MosaicInputError(f"the snapping tolerance ({snap:.4g} map units) merges too much of the map: {what}; "
                               "give a smaller --snap (snap= in Python)")


def bbox_diagonal(geoms) -> float:
    """Diagonal of the bounding box of an array of geometries (1.0 when degenerate)."""
    b = shapely.total_bounds(np.asarray(geoms, dtype=object))
    d = float(np.hypot(b[2] - b[0], b[3] - b[1])) if np.all(np.isfinite(b)) else 0.0
    return d if d > 0 else 1.0


def _merge_endpoints(pts: np.ndarray, tol: float, pairs=None):
    """Cluster (M, 2) points: those within ``tol`` of each other (transitively) are one node, and so
    are the two points of each of ``pairs`` ((2, P) indices)."""
    if pts.shape[0] == 0:
        return np.zeros(0, np.int64), np.zeros((0, 2))
    geoms = shapely.points(pts)
    tree = shapely.STRtree(geoms)
    if tol > 0:
        i, j = tree.query(geoms, predicate="dwithin", distance=tol)
    else:
        i, j = tree.query(geoms, predicate="intersects")
    if pairs is not None:
        i, j = np.concatenate([i, pairs[0]]), np.concatenate([j, pairs[1]])
    m = pts.shape[0]
    graph = coo_matrix((np.ones(i.size, np.int8), (i, j)), shape=(m, m))
    _, label = connected_components(graph, directed=False)
    # the node sits on one of its end points (the first), so rebuilt branches stay exact
    first = np.full(label.max() + 1, -1, np.int64)
    first[label[::-1]] = np.arange(m)[::-1]
    return label.astype(np.int64), pts[first]


def _rebuild(branches: np.ndarray, start_xy: np.ndarray, end_xy: np.ndarray) -> np.ndarray:
    """Replace the first and last point of every branch (one vectorized pass)."""
    coords, idx = shapely.get_coordinates(branches, return_index=True)
    counts = np.bincount(idx, minlength=branches.size)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    coords[starts] = start_xy
    coords[starts + counts - 1] = end_xy
    return shapely.linestrings(coords, indices=idx)


def _ring_sides(cells: np.ndarray):
    """Map every directed ring segment of the oriented cells to the cell on its left."""
    cells = shapely.orient_polygons(cells)  # exteriors CCW, holes CW: the cell is left of every edge
    rings, ring_cell = shapely.get_rings(cells, return_index=True)
    coords, ring_idx = shapely.get_coordinates(rings, return_index=True)
    same = ring_idx[:-1] == ring_idx[1:]
    seg = np.hstack([coords[:-1][same], coords[1:][same]])
    owner = ring_cell[ring_idx[:-1][same]]
    return {tuple(s): int(c) for s, c in zip(seg.tolist(), owner.tolist())}


def _prune(ns: np.ndarray, ne: np.ndarray) -> np.ndarray:
    """Branches left once dangling ones (ending in a free end) are removed, repeatedly."""
    alive = np.ones(ns.size, bool)
    n = int(max(ns.max(initial=-1), ne.max(initial=-1))) + 1
    while True:
        deg = np.bincount(ns[alive], minlength=n) + np.bincount(ne[alive], minlength=n)
        dead = alive & ((deg[ns] == 1) | (deg[ne] == 1))
        if not dead.any():
            return alive
        alive &= ~dead


def network_mosaic(branches, *, snap: float, mode: str, straight_tol: float, origin=(0.0, 0.0),
                   cell_source=None, params=None, extra_cell_columns=None, prune: bool = False, area=None):
    """Build the planar mosaic of a noded network of branches.

    Parameters
    ----------
    branches : (B,) array of LineString
        Noded line work (branches meet only at their ends), in shifted coordinates.
    snap : float
        Snapping tolerance (map units): sets the node merge distance, the
        shortest kept branch and the direction-fitting distance (see :class:`TOL`).
    origin : (2,) float
        Shift to add back to node and cell coordinates.
    cell_source : callable, optional
        ``cell_source(cells) -> (K,) int`` names the input polygon of each face;
        faces mapped to -1 are gaps and treated as outside the map.
    area : Polygon or MultiPolygon, optional
        The mapped area (shifted coordinates): faces outside it (the holes of an area
        with holes) are gaps, outside the map, like ``cell_source``'s -1.
    prune : bool
        Remove dangling branches first (repeatedly), leaving the closed mosaic:
        a crack ending inside a cell does not split it, and the cell runs
        straight past the point where it branches off.

    Returns
    -------
    mosaic : PlanarMosaic
    geometry : dict
        ``branches`` and ``cells`` (shifted shapely arrays, cells in table order),
        ``origin``, ``n_gap_faces`` and ``contracted_share`` (the share of the branches'
        length in branches too short to keep), for overlays and diagnostics.
    """
    br = shapely.remove_repeated_points(np.asarray(branches, dtype=object))
    br = br[~shapely.is_empty(br) & (shapely.get_num_coordinates(br) >= 2)]
    nb = br.size
    start = shapely.get_coordinates(shapely.get_point(br, 0))
    end = shapely.get_coordinates(shapely.get_point(br, -1))
    # a branch too short to keep is contracted, not just dropped: its two ends become one node even
    # when they lie a little over the merge distance apart (length up to min_branch·snap), else the
    # ring it closed would stay open
    length0 = shapely.length(br)
    tiny = np.flatnonzero(length0 <= TOL.min_branch * snap)
    total = float(length0.sum())
    contracted = float(length0[tiny].sum()) / total if total > 0 else 0.0
    label, node_xy = _merge_endpoints(np.vstack([start, end]), TOL.merge * snap, pairs=(tiny, tiny + nb))
    ns, ne = label[:nb], label[nb:]
    keep = np.ones(nb, bool)
    keep[tiny] = False
    br, ns, ne, nb = br[keep], ns[keep], ne[keep], int(keep.sum())
    if nb == 0:
        from globalchart.errors import MosaicInputError

        raise MosaicInputError(f"nothing is left of the map once its ends within {TOL.merge * snap:.3g} map units "
                               "are merged: the snapping tolerance is as large as its branches; give a smaller "
                               "--snap (snap= in Python)")
    too_much_dropped(contracted, snap, f"{tiny.size} of {tiny.size + nb} branches, {100 * contracted:.0f}% of its "
                     f"line work, are no longer than {TOL.min_branch * snap:.3g} and contract into their nodes "
                     f"(the median branch is {float(np.median(length0)):.3g} long)")
    br = _rebuild(br, node_xy[ns], node_xy[ne])
    # drop what the merge collapsed into a point
    length = shapely.length(br)
    keep = ~((ns == ne) & (length <= 2 * TOL.merge * snap))
    br, ns, ne, length = br[keep], ns[keep], ne[keep], length[keep]
    # merged end points can make two branches identical (a sliver collapsed): keep one of each
    _, first = np.unique(shapely.to_wkb(shapely.normalize(br)), return_index=True)
    first = np.sort(first)
    br, ns, ne, length = br[first], ns[first], ne[first], length[first]
    n_pruned = 0
    if prune and br.size:
        alive = _prune(ns, ne)
        n_pruned = int(np.sum(~alive))
        br, ns, ne, length = br[alive], ns[alive], ne[alive], length[alive]
    nb = br.size

    cells = np.asarray(shapely.get_parts(shapely.polygonize(br)), dtype=object)
    cells = cells[shapely.area(cells) > 0] if cells.size else cells
    gap = np.zeros(cells.size, bool)
    source = None
    if cell_source is not None and cells.size:
        source = np.asarray(cell_source(cells), dtype=np.int64)
        gap = source < 0
    if area is not None and cells.size:
        gap |= ~shapely.covers(area, shapely.point_on_surface(cells))
    # faces that are gaps count as outside: renumber the others 0..K-1
    newid = np.where(gap, -1, np.cumsum(~gap) - 1)
    kept_cells = cells[~gap]

    left = np.full(nb, -2, np.int64)
    right = np.full(nb, -2, np.int64)
    if cells.size:
        sides = _ring_sides(cells)
        coords, idx = shapely.get_coordinates(br, return_index=True)
        counts = np.bincount(idx, minlength=nb)
        s0 = np.concatenate([[0], np.cumsum(counts)[:-1]])
        a, b = coords[s0], coords[s0 + 1]
        for k, (p, q) in enumerate(zip(a.tolist(), b.tolist())):
            left[k] = sides.get((p[0], p[1], q[0], q[1]), -2)
            right[k] = sides.get((q[0], q[1], p[0], p[1]), -2)
    # a branch in no ring (dangle, bridge) has the same face on both sides: find it
    loose = (left == -2) & (right == -2)
    if np.any(loose):
        mid = shapely.line_interpolate_point(br[loose], 0.5, normalized=True)
        face = np.full(mid.size, -1, np.int64)
        if cells.size:
            pi, ci = shapely.STRtree(cells).query(mid, predicate="within")
            face[pi] = ci
        left[loose] = right[loose] = face
    left[left == -2] = -1  # one side in a ring, the other the unbounded face
    right[right == -2] = -1
    lut = np.append(newid, -1)  # index -1 (outside) maps to -1
    left, right = lut[left], lut[right]

    # directions where each branch leaves its nodes, over a short fitting distance
    d = np.minimum(TOL.fit * snap, length / 2)
    p_start = shapely.get_coordinates(shapely.line_interpolate_point(br, d))
    p_end = shapely.get_coordinates(shapely.line_interpolate_point(br, length - d))
    xy_s, xy_e = node_xy[ns], node_xy[ne]
    ang_s = np.arctan2(p_start[:, 1] - xy_s[:, 1], p_start[:, 0] - xy_s[:, 0])
    ang_e = np.arctan2(p_end[:, 1] - xy_e[:, 1], p_end[:, 0] - xy_e[:, 0])
    branch_node = np.concatenate([ns, ne])
    branch_angle = np.concatenate([ang_s, ang_e])
    branch_cell = np.concatenate([left, right])  # CCW of a branch leaving a node = its left

    n_nodes = node_xy.shape[0]
    node_frame = np.bincount(branch_node[branch_cell < 0], minlength=n_nodes) > 0
    n_cells = int(kept_cells.size)
    at_frame = node_frame[branch_node] & (branch_cell >= 0)
    cell_frame = np.bincount(branch_cell[at_frame], minlength=n_cells)[:n_cells] > 0
    ox, oy = origin
    cent = shapely.get_coordinates(shapely.centroid(kept_cells)) if n_cells else np.zeros((0, 2))
    columns = {"area": shapely.area(kept_cells), "perimeter": shapely.length(kept_cells),
               "cx": cent[:, 0] + ox, "cy": cent[:, 1] + oy}
    if source is not None:
        columns["source"] = source[~gap]
    columns.update(extra_cell_columns or {})
    mosaic = from_wedges(node_xy + [ox, oy], branch_node, branch_angle, branch_cell, n_cells=n_cells,
                         node_frame=node_frame, cell_frame=cell_frame, cell_columns=columns,
                         mode=mode, straight_tol=straight_tol, params=params)
    geometry = {"branches": br, "cells": kept_cells, "origin": (ox, oy), "n_gap_faces": int(gap.sum()),
                "n_pruned": n_pruned, "contracted_share": contracted}
    return mosaic, geometry
