"""Snapping, clipping and noding of traced fracture maps (after fractopo's conventions).

Hand-digitised traces end *near* the trace they abut, rarely exactly on it.
Within the snapping tolerance an end point is moved onto the trace it nearly
touches (its nearest point, made a vertex of that trace), so the noder then
finds the junction exactly, with no offset probing; an end
point near the area boundary is extended onto it and becomes a frame (E) node.
Duplicate traces (equal at the tolerance's precision) are dropped; after
clipping, pieces shorter than about twice the tolerance are dropped as
fractopo does. Every step is counted for the report.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import LineString, Point

from ._vector_net import TOL, too_much_dropped

__all__ = ["prepare_traces"]

MAX_SNAP_ROUNDS = 10
#: noding grid as a fraction of the snapping tolerance
TOL_GRID = 0.01


def _dedupe(traces: np.ndarray, snap: float):
    digits = max(0, int(np.ceil(-np.log10(snap)))) if snap > 0 else 12
    seen, keep = set(), []
    for i, t in enumerate(traces):
        c = np.round(shapely.get_coordinates(t), digits) + 0.0  # + 0.0 turns -0.0 into 0.0 (same bytes)
        key = min(c.tobytes(), c[::-1].tobytes())  # a trace digitised backwards is the same trace
        if key not in seen:
            seen.add(key)
            keep.append(i)
    return traces[keep], len(traces) - len(keep)


def _insert(line: LineString, p) -> LineString:
    """``line`` bent through point ``p`` (inserted after the segment it projects on, or appended)."""
    c = shapely.get_coordinates(line)
    s = line.project(Point(p))
    if s <= 0:
        return LineString(np.vstack([[p], c]))
    if s >= line.length:
        return LineString(np.vstack([c, [p]]))
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(c, axis=0).T))])
    i = int(np.clip(np.searchsorted(cum, s, side="right"), 1, len(c) - 1))
    return LineString(np.vstack([c[:i], [p], c[i:]]))


def _snap_to_traces(traces: list, snap: float, *, move_ends: bool = True) -> int:
    """Move end points within ``snap`` of another trace onto it (in place); return the count.

    The end goes to the nearest point of the nearest other trace, which gets that point as a
    vertex, so the noder finds the junction exactly. Moving the end, not bending the other trace
    through it, is what makes two pieces digitised short of a through trace from either side meet
    it at one point: one X, not two T's a gap apart.

    ``move_ends=False`` bends instead every trace within ``snap`` of an end through that end, the
    end staying where it is: for line work whose ends were placed on purpose (the straight-crack
    reader's, each stem half a pixel past the crack it ends on), where several traces near one end
    are one junction.
    """
    if not move_ends:
        return _bend_through_ends(traces, snap)
    total = 0
    for _ in range(MAX_SNAP_ROUNDS):
        n = len(traces)
        ends, owner, pi, ti, dist = _ends_near_traces(traces, snap)
        if not pi.size:
            break
        # each end to its nearest other trace only
        order = np.lexsort((dist, pi))
        pi, ti = pi[order], ti[order]
        first = np.concatenate([[True], pi[1:] != pi[:-1]])
        moved = 0
        for k, j in zip(pi[first].tolist(), ti[first].tolist()):
            end = Point(ends[k])
            q = shapely.get_coordinates(shapely.shortest_line(end, traces[j]))[1]
            tc = shapely.get_coordinates(traces[j])
            if not np.all(np.isfinite(q)) or min(np.hypot(*(q - tc[0])), np.hypot(*(q - tc[-1]))) <= 1e-9 * snap:
                continue  # end to end: the node merge joins them, moving one would turn its trace
            o = int(owner[k])
            c = shapely.get_coordinates(traces[o]).copy()
            c[0 if k < n else -1] = q
            traces[o] = LineString(c)
            traces[j] = _insert(traces[j], q)
            moved += 1
        if not moved:  # only ends near other ends are left: the node merge joins those
            break
        total += moved
    return total


def _ends_near_traces(traces: list, snap: float):
    """Every trace end (starts, then ends) within ``snap`` of another trace without touching it:
    (end points, owner of each end, end index, trace index, distance) of each such pair."""
    arr = np.asarray(traces, dtype=object)
    ends = np.vstack([shapely.get_coordinates(shapely.get_point(arr, 0)),
                      shapely.get_coordinates(shapely.get_point(arr, -1))])
    owner = np.concatenate([np.arange(arr.size)] * 2)
    pts = shapely.points(ends)
    pi, ti = shapely.STRtree(arr).query(pts, predicate="dwithin", distance=snap)
    ok = owner[pi] != ti
    pi, ti = pi[ok], ti[ok]
    dist = shapely.distance(pts[pi], arr[ti]) if pi.size else np.zeros(0)
    keep = dist > 0
    return ends, owner, pi[keep], ti[keep], dist[keep]


def _bend_through_ends(traces: list, snap: float) -> int:
    total = 0
    for _ in range(MAX_SNAP_ROUNDS):
        ends, _, pi, ti, _ = _ends_near_traces(traces, snap)
        if not pi.size:
            break
        for k, j in zip(pi.tolist(), ti.tolist()):
            traces[j] = _insert(traces[j], ends[k])
        total += int(pi.size)
    return total


def _node_on_boundary(pieces: np.ndarray, rings: np.ndarray, snap: float) -> np.ndarray:
    """Bend the boundary rings through the clipped ends of traces that lie (almost) on them.

    Clipping computes the crossing point in floating point: it lies within
    rounding of the boundary but not exactly on it, so the noder would miss it.
    """
    rings = list(rings)
    if not pieces.size or not rings:
        return np.asarray(rings, dtype=object)
    ends = np.vstack([shapely.get_coordinates(shapely.get_point(pieces, 0)),
                      shapely.get_coordinates(shapely.get_point(pieces, -1))])
    pts = shapely.points(ends)
    pi, ri = shapely.STRtree(np.asarray(rings, dtype=object)).query(pts, predicate="dwithin", distance=snap)
    for k, j in zip(pi.tolist(), ri.tolist()):
        if rings[j].distance(pts[k]) > 0:
            rings[j] = _insert(rings[j], ends[k])
    return np.asarray(rings, dtype=object)


def _snap_to_boundary(traces: list, area, boundary, snap: float) -> int:
    """Extend end points inside the area and within ``snap`` of its boundary just across it."""
    arr = np.asarray(traces, dtype=object)
    count = 0
    for which in (0, -1):
        ends = shapely.get_coordinates(shapely.get_point(arr, which))
        pts = shapely.points(ends)
        dist = shapely.distance(pts, boundary)
        # only ends inside: an end just outside is cut at the crossing by the clip anyway
        near = np.flatnonzero((dist > 0) & (dist < snap) & shapely.contains(area, pts))
        for k in near.tolist():
            q = shapely.get_coordinates(shapely.shortest_line(pts[k], boundary))[1]
            step = q - ends[k]
            beyond = q + step / np.hypot(*step) * 0.1 * snap
            c = shapely.get_coordinates(arr[k])
            c = np.vstack([c, [beyond]]) if which == -1 else np.vstack([[beyond], c])
            arr[k] = LineString(c)
            count += 1
    traces[:] = list(arr)
    return count


def short_branch_share(traces: np.ndarray, area, snap: float) -> tuple[float, float]:
    """(share, median): of the map's line work noded as given, before any snapping (clipped to
    ``area``, its boundary included), the share of the length in branches no longer than
    ``TOL.min_branch × snap``, and the median branch length.

    The scale of the map against a tolerance: ends within ``snap`` of another trace move onto it
    and such branches contract into a node, so when they hold most of the map, snapping merges its
    cells away (ends jumping to the next trace over, cells collapsing into points).
    """
    lines = traces
    if area is not None:
        lines = shapely.get_parts(shapely.intersection(traces, area))
        lines = np.concatenate([lines[np.isin(shapely.get_type_id(lines), (1, 5))],
                                shapely.get_parts(shapely.boundary(area))])
    with np.errstate(divide="ignore", invalid="ignore"):  # GEOS raises FP flags on denormal input
        noded = shapely.get_parts(shapely.unary_union(lines)) if lines.size else lines
    length = shapely.length(noded[shapely.get_type_id(noded) == 1]) if noded.size else np.zeros(0)
    total = float(length.sum())
    if total <= 0:
        return 0.0, 0.0
    return float(length[length <= TOL.min_branch * snap].sum()) / total, float(np.median(length))


def prepare_traces(traces, *, area, snap: float, move_ends: bool = True, check_scale: bool = False):
    """Dedupe, snap, clip and node traced fracture lines.

    Parameters
    ----------
    traces : (T,) array of LineString
        Traces in (shifted) map coordinates.
    area : Polygon or MultiPolygon or None
        Mapped area; its boundary becomes part of the network (the frame).
    snap : float
        Snapping tolerance, map units.
    move_ends : bool
        How an end near another trace is joined to it (:func:`_snap_to_traces`).
    check_scale : bool
        Refuse a tolerance whose branches (:func:`short_branch_share`) hold more than
        ``TOL.dropped_max`` of the map before snapping anything (for tolerances given by the user;
        the default is far below any map's branches).

    Returns
    -------
    branches : (B,) array of LineString
        Noded line work: trace branches and, with an area, the boundary pieces.
    stats : dict
        ``n_traces``, ``n_duplicates_removed``, ``n_snapped_to_traces``,
        ``n_snapped_to_boundary``, ``n_short_pieces_removed``, ``snap_dropped_share`` (the share
        of the traces' length in the area those pieces held; over ``TOL.dropped_max`` the map is
        refused) and, with ``check_scale``, ``snap_short_branch_share``.
    """
    traces = np.asarray(traces, dtype=object)
    stats = {"n_traces": int(traces.size)}
    if check_scale and traces.size:
        share, median = short_branch_share(traces, area, snap)
        stats["snap_short_branch_share"] = share
        too_much_dropped(share, snap, f"{100 * share:.0f}% of its line work lies in branches no longer than "
                         f"{TOL.min_branch * snap:.3g}, whose ends it joins (the median branch is {median:.3g} long)")
    traces, stats["n_duplicates_removed"] = _dedupe(traces, snap)
    work = list(traces)
    boundary = None if area is None else shapely.boundary(area)
    stats["n_snapped_to_boundary"] = _snap_to_boundary(work, area, boundary, snap) if area is not None and work else 0
    stats["n_snapped_to_traces"] = _snap_to_traces(work, snap, move_ends=move_ends) if len(work) > 1 \
        else 0
    lines = np.asarray(work, dtype=object)
    if area is not None:
        lines = shapely.get_parts(shapely.intersection(lines, area))
        lines = lines[np.isin(shapely.get_type_id(lines), (1, 2))]
        lines = shapely.get_parts(lines)
        length = shapely.length(lines)
        short = length <= 2.01 * snap
        stats["n_short_pieces_removed"] = int(short.sum())
        total = float(length.sum())
        stats["snap_dropped_share"] = float(length[short].sum()) / total if total > 0 else 0.0
        too_much_dropped(stats["snap_dropped_share"], snap,
                         f"{int(short.sum())} of {short.size} trace pieces in the area, "
                         f"{100 * stats['snap_dropped_share']:.0f}% of their length, are shorter than twice it and "
                         f"are dropped (the median piece is {float(np.median(length)):.3g} long)")
        lines = lines[~short]
        lines = np.concatenate([lines, _node_on_boundary(lines, shapely.get_parts(boundary), snap)])
    else:
        stats["n_short_pieces_removed"], stats["snap_dropped_share"] = 0, 0.0
    if lines.size == 0:
        return lines, stats
    # snap rounding on a fine grid makes the noding robust (no floating-point near misses)
    with np.errstate(divide="ignore", invalid="ignore"):  # GEOS raises FP flags on denormal input
        noded = shapely.get_parts(shapely.unary_union(lines, grid_size=TOL_GRID * snap if snap > 0 else None))
    return noded[shapely.get_type_id(noded) == 1], stats
