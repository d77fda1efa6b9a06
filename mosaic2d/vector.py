"""Traced maps and polygon maps: planar mosaics from vector data.

Traced fracture maps (line strings) are snapped, clipped to the mapped area and
noded; polygon maps (cells) have their shared boundaries noded; both are then
polygonized into cells and measured by :func:`mosaic2d.from_wedges`, so the
report is the same as for photos. Geometry is map (x, y), y up, in the map's
units; the snapping tolerance is in those units.

Node kinds: in geometric mode X, Y, T by angles (a junction where one cell runs
straight is a T), I for free ends; junctions on the area boundary (traces
ending on it) are frame nodes, called E in fracture-network studies, excluded
from the means and counted. The report's ``topology_counts`` gives the counts
by number of branches (I = 1, Y = 3 with T lumped in, X = 4 or more, E on the
frame), which is how fractopo (Ovaskainen et al.) counts them.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from globalchart._checks import check_choice
from globalchart.errors import MosaicInputError, MosaicTypeError, MosaicValueError

from ._vector_area import _no_overlap, _overlaps, _read_area, _within_lonlat, read_area
from ._vector_counts import network_branch_count, topology_counts
from ._vector_net import TOL, bbox_diagonal, network_mosaic, too_much_dropped
from .corners import DEFAULT_STRAIGHT_TOL, MODES
from .mosaic import PlanarMosaic

__all__ = ["analyze_traces", "analyze_polygons", "analyze_vector_file", "vector_file_mosaic", "write_vector_outputs",
           "topology_counts", "network_branch_count", "read_area"]


def _check_snap(snap, default: float, floor: float) -> tuple[float, bool]:
    """The snapping tolerance to use and whether it is the default.

    Below ``floor`` (``TOL.snap_polygons`` of the map's size, rounding noise) the
    noding would not be robust, so smaller values, 0 included, are raised to it.
    """
    if snap is None:
        return max(default, floor), True
    try:
        snap = float(snap)
    except (TypeError, ValueError):
        raise MosaicTypeError(f"snap must be a number of map units, got {snap!r:.40}") from None
    if not (np.isfinite(snap) and snap >= 0):
        raise MosaicValueError(f"snap must be a finite number >= 0 (map units), got {snap}")
    return max(snap, floor), False


def _as_geoms(items, kinds, what: str) -> np.ndarray:
    import shapely

    arr = np.asarray(list(items) if not isinstance(items, np.ndarray) else items, dtype=object).ravel()
    if arr.size and not all(isinstance(g, shapely.Geometry) for g in arr):
        raise MosaicTypeError(f"{what} must be shapely geometries")
    arr = shapely.get_parts(arr) if arr.size else arr
    bad = [g.geom_type for g in arr if g.geom_type not in kinds]
    if bad:
        raise MosaicTypeError(f"{what} must be {' or '.join(kinds)}; got a {bad[0]}")
    return arr


def _shift(geoms: np.ndarray, *others):
    """Move geometries to a local origin (float64 keeps its precision on projected maps)."""
    import shapely

    b = shapely.total_bounds(geoms)
    origin = (float(b[0]), float(b[1])) if np.all(np.isfinite(b)) else (0.0, 0.0)
    move = lambda g: None if g is None else shapely.transform(g, lambda c: c - origin)
    return origin, move(geoms), *(move(o) for o in others)


def analyze_traces(traces, *, area=None, snap=None, mode: str = "geometric",
                   straight_tol: float = DEFAULT_STRAIGHT_TOL, dangles: str = "prune",
                   params=None) -> PlanarMosaic:
    """The planar mosaic of a traced fracture map.

    Parameters
    ----------
    traces : sequence of LineString or MultiLineString
        Traces in map coordinates.
    area : Polygon or MultiPolygon, optional
        Mapped area: traces are clipped to it and its boundary closes the cells;
        junctions on it are frame (E) nodes. Without it the frame is the outer
        boundary of the network.
    snap : float, optional
        Snapping tolerance in map units (end points this close to another trace
        or to the boundary are joined to it). Default: ``TOL.snap_traces`` times
        the bounding-box diagonal; the value used is in ``params["snap"]``.
    mode : {"geometric", "topological"}
    straight_tol : float
        θ_straight in degrees (geometric mode).
    dangles : {"prune", "keep"}
        ``"prune"`` (default): the mosaic is the closed cells; dangling branches
        (those ending in a free end) are removed first, so a crack ending inside
        a cell neither splits it nor gives it corners. ``"keep"``: the whole
        network, free ends as I nodes (its :func:`topology_counts` are
        fractopo's counts). :func:`analyze_vector_file` reports both.

    Examples
    --------
    A square frame cut by a cross and one crack ending on it (a T):

    >>> from shapely.geometry import LineString, box
    >>> lines = [LineString([(0, 2), (4, 2)]), LineString([(2, 0), (2, 4)]),
    ...          LineString([(3, 2), (3, 4)])]
    >>> m = analyze_traces(lines, area=box(0, 0, 4, 4))
    >>> sorted(m.nodes["kind"][m.interior_nodes].tolist())
    ['T', 'X']
    >>> topology_counts(m)["E"]
    5
    >>> lines.append(LineString([(1, 2), (1, 3)]))      # a crack ending inside a cell
    >>> topology_counts(analyze_traces(lines, area=box(0, 0, 4, 4), dangles="keep"))["I"]
    1
    >>> analyze_traces(lines, area=box(0, 0, 4, 4)).report().n_nodes    # pruned: still X and T
    2
    """
    return _traces(traces, area=area, snap=snap, mode=mode, straight_tol=straight_tol, params=params,
                   dangles=dangles)[0]


DANGLES = ("prune", "keep")


def _traces(traces, *, area, snap, mode, straight_tol, params, dangles="prune", move_ends=True, check_scale=None):
    """:func:`analyze_traces` with its geometry, stats and timings. ``check_scale`` (default: when
    ``snap`` is given) refuses a tolerance as large as the map's branches before snapping."""
    import shapely

    check_choice(mode, MODES, "mode")
    check_choice(dangles, DANGLES, "dangles")
    t0 = time.perf_counter()
    lines = _as_geoms(traces, ("LineString",), "traces")
    if area is not None:
        area = read_area(area)
    origin, lines, area_s = _shift(lines if area is None else np.concatenate([lines, [area]]), area)
    lines = lines[:-1] if area is not None else lines
    diag = bbox_diagonal(lines if area is None else np.concatenate([lines, [area_s]]))
    snap, default = _check_snap(snap, TOL.snap_traces * diag, TOL.snap_polygons * diag)
    from ._vector_snap import prepare_traces

    if area_s is not None and not np.any(shapely.intersects(lines, area_s)):
        raise MosaicInputError(_no_overlap("trace", area_s, lines, origin))
    branches, stats = prepare_traces(lines, area=area_s, snap=snap, move_ends=move_ends, 
                                     check_scale=not default if check_scale is None else check_scale)
    t1 = time.perf_counter()
    p = {"snap": snap, "snap_default": default, "source": "traces", "dangles": dangles, **stats,
         **(params or {})}
    kw = {"snap": snap, "mode": mode, "straight_tol": straight_tol, "origin": origin, "params": p,
          "area": area_s}
    network, geom = network_mosaic(branches, **kw)
    # what the snapping took: trace pieces dropped at the clip, then branches contracted into nodes
    stats["snap_dropped_share"] = 1 - (1 - stats["snap_dropped_share"]) * (1 - geom["contracted_share"])
    # node counts from the whole network (free ends included); the means from the closed mosaic
    stats["network_node_counts"] = network.counts()
    stats["topology_counts"] = topology_counts(network)
    stats["n_network_branches"] = network_branch_count(network)
    mosaic, full_geom = network, geom
    if dangles == "prune":
        mosaic, geom = network_mosaic(branches, prune=True, **kw)
    stats["n_dangling_branches_pruned"] = int(geom["n_pruned"])
    geom["network"], geom["network_branches"] = network, full_geom["branches"]
    return mosaic, geom, stats, {"snap_and_node": t1 - t0, "mosaic": time.perf_counter() - t1}


def analyze_polygons(polygons, *, frame=None, mode: str = "geometric",
                     straight_tol: float = DEFAULT_STRAIGHT_TOL, snap=None, params=None) -> PlanarMosaic:
    """The planar mosaic of a map of cells given as polygons.

    Shared boundaries are noded (a vertex of one cell on the edge of its
    neighbour becomes a T or Y node there), faces are matched back to the input
    polygons (``cells["source"]``), and faces covered by no polygon are gaps,
    treated as outside the map (their neighbours become frame cells).

    Parameters
    ----------
    polygons : sequence of Polygon or MultiPolygon
    frame : Polygon, optional
        Window of the map (a section plane's window, a mapped area): cells are
        clipped to it and cells touching its boundary are frame cells. Default:
        the union of the polygons (its outer boundary is the frame).
    mode : {"geometric", "topological"}
        Topological mode suits wiggly polygon edges (every junction of 3+ cells
        is a corner of each).
    snap : float, optional
        Vertex snapping grid in map units; default ``TOL.snap_polygons`` times the
        bounding-box diagonal (rounding noise only).

    Examples
    --------
    Four unit squares: one interior X node, four frame cells (their outer
    corners are kinks of the frame, not junctions, so frame cells count 3).

    >>> from shapely.geometry import box
    >>> m = analyze_polygons([box(0, 0, 1, 1), box(1, 0, 2, 1), box(0, 1, 1, 2), box(1, 1, 2, 2)])
    >>> m.nodes["kind"][m.interior_nodes].tolist(), m.cells["v"].tolist(), m.cells["frame"].all()
    (['X'], [3, 3, 3, 3], np.True_)
    """
    return _polygons(polygons, frame=frame, mode=mode, straight_tol=straight_tol, snap=snap, params=params)[0]


def _refuse_snap_of_branches(polys, frame, snap: float, grid: float) -> None:
    """Refuse a user's tolerance as long as most branches of the polygon map as given (before any
    snapping moves them), so that the line quotes the map the user knows."""
    import shapely

    lines = shapely.boundary(polys)
    if frame is not None:
        lines = np.concatenate([lines, [shapely.boundary(frame)]])
    with np.errstate(divide="ignore", invalid="ignore"):
        noded = shapely.line_merge(shapely.unary_union(lines, grid_size=grid))
    parts = shapely.get_parts(noded)
    length = shapely.length(parts[shapely.get_type_id(parts) == 1])
    total = float(length.sum())
    if total <= 0:
        return
    tiny = length <= TOL.min_branch * snap
    too_much_dropped(float(length[tiny].sum()) / total, snap,
                     f"{int(tiny.sum())} of {tiny.size} branches of the map as given, "
                     f"{100 * float(length[tiny].sum()) / total:.0f}% of its line work, are no longer than "
                     f"{TOL.min_branch * snap:.3g} and would contract into their nodes (the median branch "
                     f"of the map as given is {float(np.median(length)):.3g} long)")


def _polygons(polygons, *, frame, mode, straight_tol, snap, params):
    import shapely

    check_choice(mode, MODES, "mode")
    t0 = time.perf_counter()
    polys = _as_geoms(polygons, ("Polygon",), "polygons")
    if frame is not None:
        frame = read_area(frame)
    bad = np.flatnonzero(~shapely.is_valid(polys)) if polys.size else np.zeros(0, int)
    if bad.size:
        why = shapely.is_valid_reason(polys[bad[0]])
        more = f"; {bad.size - 1} more are invalid" if bad.size > 1 else ""
        raise MosaicInputError(f"polygon {bad[0]} is not a valid cell ({why}); a cell is one simple ring "
                               f"(a bow-tie is two cells){more}")
    origin, polys, frame_s = _shift(polys, frame)
    diag = bbox_diagonal(polys)
    user_snap = snap is not None
    snap, default = _check_snap(snap, TOL.snap_polygons * diag, TOL.snap_polygons * diag)
    grid = snap
    if frame_s is not None:
        if not np.any(shapely.intersects(polys, frame_s)):
            raise MosaicInputError(_no_overlap("polygon", frame_s, polys, origin))
        with np.errstate(divide="ignore", invalid="ignore"):  # spurious FP flags from GEOS on denormals
            polys = shapely.intersection(polys, frame_s, grid_size=grid)
        polys = shapely.get_parts(polys)
        polys = polys[(shapely.get_type_id(polys) == 3) & (shapely.area(polys) > 0)]
    from ._vector_clean import clean_cells, mismatched, sliver_width, snap_to_neighbours

    if user_snap and polys.size:
        _refuse_snap_of_branches(polys, frame_s, snap, TOL.snap_polygons * diag)   # noded at rounding noise

    # shared edges that do not quite match (GIS layers): snap each cell onto its neighbours within a
    # sliver's width, then merge the slivers left; nodes closer than that are one node. A map whose
    # shared edges agree is left exactly as it is.
    cleaned, absorbed = {}, 0.0
    if polys.size > 1 and mismatched(polys, snap, grid):
        size0 = float(np.median(shapely.area(polys))) ** 0.5  # the cells as given, to choose a --snap by
        tol = sliver_width(polys, snap) if not user_snap else snap
        polys, n_moved = snap_to_neighbours(polys, tol)
        polys, cleaned = clean_cells(polys, snap, grid)
        cleaned["n_polygons_snapped"], cleaned["sliver_width"] = n_moved, float(tol)
        n_in = polys.size + cleaned["n_polygons_absorbed"]
        absorbed = cleaned["n_polygons_absorbed"] / n_in
        too_much_dropped(absorbed, snap, f"{cleaned['n_polygons_absorbed']} of {n_in} polygons are merged into their "
                         f"neighbours (the median cell of the map as given is {size0:.3g} across)")
        snap_nodes = max(snap, tol)
    else:
        snap_nodes = snap
    overlap = _overlaps(polys, snap)   # what is left: real overlaps
    snap = snap_nodes
    lines = shapely.boundary(polys)
    if frame_s is not None:
        lines = np.concatenate([lines, [shapely.boundary(frame_s)]])
    with np.errstate(divide="ignore", invalid="ignore"):
        noded = shapely.get_parts(shapely.unary_union(lines, grid_size=grid)) if lines.size else lines
    noded = noded[shapely.get_type_id(noded) == 1] if noded.size else noded
    tree = shapely.STRtree(polys)

    def source(cells):
        # the input polygon holding each face's interior point; -1 for gaps
        pts = shapely.point_on_surface(cells)
        out = np.full(cells.size, -1, np.int64)
        pi, ci = tree.query(pts, predicate="within")
        out[pi] = ci
        return out

    t1 = time.perf_counter()
    p = {"snap": snap, "snap_default": default, "source": "polygons", **(params or {})}
    mosaic, geom = network_mosaic(noded, snap=snap, mode=mode, straight_tol=straight_tol, origin=origin,
                                  cell_source=source, params=p)
    # a cell inside another's hole meets no other cell at a node: no corner, no convex cell; left out
    island = (np.asarray(mosaic.cells["v"]) == 0) & ~np.asarray(mosaic.cells["frame"])
    if island.any():
        mosaic.cells["frame"] = np.asarray(mosaic.cells["frame"]) | island
    stats = {"n_polygons": int(polys.size), "n_gap_faces": geom["n_gap_faces"], "overlaps": overlap, **cleaned,
             "n_islands": int(island.sum()),
             "snap_dropped_share": 1 - (1 - absorbed) * (1 - geom["contracted_share"])}
    mosaic.params.update(stats)
    return mosaic, geom, stats, {"node": t1 - t0, "mosaic": time.perf_counter() - t1}


def analyze_vector_file(path, *, area=None, mode: str = "geometric", snap=None,
                        straight_tol: float = DEFAULT_STRAIGHT_TOL, bootstrap: int = 0, seed=0,
                        tables=None, overlay=None, label: str | None = None, dangles: str = "prune"):
    """Analyse a vector map file (.geojson/.json, .wkt, .csv of segments) into a planar report.

    Traces are analysed with :func:`analyze_traces`, polygon maps with
    :func:`analyze_polygons` (``area`` then is the frame). Writes ``nodes.csv``
    and ``cells.csv`` (the closed mosaic) and, for traces with pruned dangles,
    ``network_nodes.csv`` (every node, free ends included) into ``tables``, and a
    picture to ``overlay``, when given.

    Returns
    -------
    Report
        The planar report of the closed mosaic; ``extra`` holds ``node_counts`` (of
        that mosaic), ``network_node_counts`` (X/Y/T/I of the whole network, Y and T
        split by angle), ``topology_counts`` (fractopo-style I/Y/X/E counts by number
        of branches) and ``vector`` (reader repairs, snapping statistics).

    Examples
    --------
    A CSV of segments: a cross in a square frame and one crack ending inside a cell
    (three branches where it starts, a free end; pruned, the closed mosaic has the X only).

    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "cracks.csv").write_text("x1,y1,x2,y2\\n0,2,4,2\\n2,0,2,4\\n1,2,1,3\\n"
    ...                                        "0,0,4,0\\n4,0,4,4\\n4,4,0,4\\n0,4,0,0\\n")
    >>> r = analyze_vector_file(folder / "cracks.csv")
    >>> r.extra["topology_counts"], r.n_nodes, r.n_cells_total
    ({'I': 1, 'K': 0, 'Y': 1, 'X': 1, 'E': 4}, 1, 4)
    """
    from globalchart._io import check_picture

    check_choice(mode, MODES, "mode")
    if overlay is not None:
        check_picture(overlay)
    report, m, geom = vector_file_mosaic(path, area=area, mode=mode, snap=snap, straight_tol=straight_tol,
                                         bootstrap=bootstrap, seed=seed, label=label, dangles=dangles)
    write_vector_outputs(report, m, geom, tables=tables, overlay=overlay)
    return report


#: A user's --snap on a traced map is compared with the default tolerance: noted when it moves the
#: interior n̄ or v̄ by at least SNAP_EFFECT (KB11: 5 cm moves n̄ 2.34 → 2.41 with 0.1 % of the line
#: work dropped, under the warning for dropped line work, as ends join neighbouring traces).
SNAP_EFFECT = 0.02


def _snap_effect(m, topo, lines, area, dangles, mode, straight_tol) -> str | None:
    """The note on what a user's snapping tolerance changed against the default, or None."""
    used = float(m.params["snap"])
    m0, _, stats0, _ = _traces(lines, area=area, params=None, dangles=dangles, mode=mode,
                               straight_tol=straight_tol, snap=None)
    default = float(m0.params["snap"])
    if used <= default:
        return None
    inn, inn0 = m.interior_nodes, m0.interior_nodes
    inc, inc0 = m.interior_cells, m0.interior_cells
    if not (inn.any() and inn0.any() and inc.any() and inc0.any()):
        return None
    n1, n0 = float(m.nodes["n"][inn].mean()), float(m0.nodes["n"][inn0].mean())
    v1, v0 = float(m.cells["v"][inc].mean()), float(m0.cells["v"][inc0].mean())
    if max(abs(n1 - n0), abs(v1 - v0)) < SNAP_EFFECT:
        return None
    i0 = (stats0.get("topology_counts") or topology_counts(m0))["I"]
    return (f"the snapping tolerance ({used:.3g} map units) moves n̄ {n0:.3f} → {n1:.3f} and v̄ {v0:.3f} → "
            f"{v1:.3f} against the default ({default:.3g}): trace ends within it of another trace are read as "
            f"meeting it ({i0} free ends at the default, {topo['I']} here); keep it only if the map's "
            "digitising error is that large")


def vector_file_mosaic(path, *, area=None, mode: str = "geometric", snap=None,
                       straight_tol: float = DEFAULT_STRAIGHT_TOL, bootstrap: int = 0, seed=0,
                       label: str | None = None, dangles: str = "prune"):
    """:func:`analyze_vector_file` without writing anything: (report, mosaic, geometry) for
    :func:`write_vector_outputs`, so a caller can check the report before any file exists."""
    from globalchart import __version__

    from ._vector_io import read_vector

    check_choice(mode, MODES, "mode")
    t0 = time.perf_counter()
    data = read_vector(path)
    area_geom, area_crs = _read_area(area) if area is not None else (None, "")
    t_read = time.perf_counter() - t0
    common = {"mode": mode, "straight_tol": straight_tol, "snap": snap}
    if data.lines:
        m, geom, stats, timings = _traces(data.lines, area=area_geom, params=None, dangles=dangles, **common)
    else:
        m, geom, stats, timings = _polygons(data.polygons, frame=area_geom, params=None, **common)
    topo = stats.pop("topology_counts", None) or topology_counts(m)
    network_counts = stats.pop("network_node_counts", None) or m.counts()
    extra = {"topology_counts": topo, "network_node_counts": network_counts,
             "vector": {"file": str(path), "kind": "traces" if data.lines else "polygons",
                        "crs": data.crs, "repairs": dict(data.repairs), **stats,
                        "n_branches": int(geom["branches"].size)}}
    warnings = [f"repaired: {n} {what}" for what, n in data.repairs.items()]
    if stats.get("n_polygons_snapped"):
        warnings.append(f"repaired: {stats['n_polygons_snapped']} polygon(s) snapped onto their neighbours within "
                        f"{stats['sliver_width']:.3g} map units (shared edges that did not quite match)"
                        + (f", {stats['n_slivers_merged']} sliver(s) merged into a neighbour"
                           if stats.get("n_slivers_merged") else ""))
    dropped = max(stats.get("snap_dropped_share", 0.0), stats.get("snap_short_branch_share", 0.0))
    if dropped > TOL.dropped_warn:
        what = ("the map's line work (trace pieces in the area shorter than twice it, branches shorter than it)"
                if data.lines else "the map (polygons merged into their neighbours, branches shorter than it)")
        warnings.append(f"the snapping ({m.params['snap']:.3g} map units) dropped {100 * dropped:.0f}% of {what}: "
                        "a smaller --snap (snap= in Python) keeps them, if they are real")
    if stats.get("n_islands"):
        warnings.append(f"{stats['n_islands']} cell(s) lie inside another cell's hole and meet no other cell at a "
                        "node (no corner): left out of the means, as a convex mosaic has no such cell")
    ov = stats.get("overlaps")
    if ov:
        warnings.append(f"{ov['pairs']} pair(s) of cells overlap (area {ov['area']:.6g} in map units², first "
                        f"polygons {ov['first'][0]} and {ov['first'][1]}): each overlap went to one of them; "
                        "fix the outlines for a true mosaic, or pass --snap with the digitising error if they "
                        "are meant to share their edges")
    from ._vector_io import crs_code

    if area_crs and data.crs and crs_code(area_crs) != crs_code(data.crs):
        warnings.append(f"the area's CRS ({area_crs}) is not the map's ({data.crs}): they are compared "
                        "as they are, not reprojected")
    if crs_code(data.crs) in ("EPSG:4326", "CRS84", "EPSG:4258"):
        warnings.append(f"the file's CRS is {data.crs}: lon/lat degrees distort lengths and angles; "
                        "reproject to a projected CRS, or use 'mosaic sphere' for cells on the globe")
    elif not data.crs and Path(path).suffix.lower() in (".geojson", ".json") and _within_lonlat(geom):
        warnings.append("the file names no CRS, and GeoJSON's default is longitude/latitude (RFC 7946), which "
                        "its coordinates fit: if they are degrees, lengths and angles are distorted (reproject, "
                        "or use 'mosaic sphere'); if they are planar units, add a \"crs\" member")
    if topo["I"]:
        pruned = stats.get("n_dangling_branches_pruned", 0)
        warnings.append(f"{topo['I']} free ends (I nodes): the network is not a closed mosaic; they are "
                        "counted in topology_counts" + (f", and the {pruned} dangling branches were pruned "
                        "before measuring the closed cells (--dangles keep, dangles='keep' in Python, "
                        "measures the whole network)"
                        if pruned else ", not part of n̄"))
    if data.lines and snap is not None:
        note = _snap_effect(m, topo, data.lines, area_geom, dangles, mode, straight_tol)
        if note:
            warnings.append(note)
    params = {"file": str(path), "area": None if area is None else str(area) if isinstance(area, (str, Path))
              else "polygon", "seed": seed, "version": __version__}
    timings = {"read": t_read, **timings}
    report = m.report(bootstrap=bootstrap, rng=seed, label=label or Path(path).stem, params=params,
                      timings=timings, extra=extra, warnings=warnings)
    return report, m, geom


def write_vector_outputs(report, m, geom, *, tables=None, overlay=None) -> None:
    """The tables (nodes.csv, cells.csv, network_nodes.csv) and the overlay of a vector map's mosaic."""
    if tables is not None:
        m.write_tables(tables)
        if geom.get("n_pruned"):  # the whole network's nodes too, free ends included
            from globalchart._io import atomic_write_text

            from .mosaic import _csv

            atomic_write_text(Path(tables) / "network_nodes.csv", _csv(geom["network"].nodes))
    if overlay is not None:
        from ._vector_plot import plot_vector_overlay

        plot_vector_overlay(m, geom, overlay, title=report.label)
