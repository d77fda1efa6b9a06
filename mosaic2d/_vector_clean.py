"""Polygon maps as GIS files hold them: cells whose shared edges do not quite match.

Private to :mod:`mosaic2d.vector`. Two neighbouring polygons of a map digitised or exported
separately share an edge only up to rounding or digitising: one overlaps the other by a sliver,
or a sliver of nothing lies between them. Noded as they are, each sliver is a face of its own:
an overlap sliver becomes a cell of the mosaic (with its own nodes), a gap sliver a strip of
outside that makes its two neighbours frame cells. So the map's faces are classed first:
a face whose width (2 × area / perimeter) is under :data:`SLIVER` of the typical cell's, or
under a few snapping steps, is a sliver and joins the neighbouring cell it shares the longest
boundary with; other faces covered by two polygons (real overlaps, reported) go to the first
of them; uncovered faces that are no slivers stay gaps (outside the map). The cells returned
are the unions of their faces, so neighbours share their edges exactly.
"""

from __future__ import annotations

import numpy as np

#: A face narrower than this share of the median cell's width is a sliver of a shared edge.
SLIVER = 1e-3
#: ... and any face narrower than this many snapping steps.
SLIVER_STEPS = 20.0


def sliver_width(polys: np.ndarray, snap: float) -> float:
    """Width under which a face of the map is a sliver: :data:`SLIVER` of the typical cell's, or
    :data:`SLIVER_STEPS` snapping steps."""
    import shapely

    typical = float(np.median(2 * shapely.area(polys) / np.maximum(shapely.length(polys), 1e-300)))
    return max(SLIVER * typical, SLIVER_STEPS * snap)


def snap_to_neighbours(polys: np.ndarray, tol: float):
    """Each polygon's vertices snapped, within ``tol``, to its earlier neighbours' (as moved).

    The GIS repair of a layer whose shared edges do not quite match: a polygon takes the
    vertices of the ones before it where it comes within ``tol`` of them (GEOS snapping also
    puts their vertices on its edges), so gaps and overlaps narrower than ``tol`` close.
    Returns (polygons, number moved).
    """
    import shapely

    out = list(polys)
    tree = shapely.STRtree(polys)
    moved = 0
    for k in range(len(out)):
        near = tree.query(polys[k], predicate="dwithin", distance=tol)
        near = near[near < k]
        if not near.size:
            continue
        ref = shapely.union_all(shapely.boundary(np.asarray([out[j] for j in near], dtype=object)))
        snapped = shapely.snap(out[k], ref, tol)
        if shapely.is_valid(snapped) and shapely.get_type_id(snapped) == 3 and shapely.area(snapped) > 0 \
                and not shapely.equals_exact(snapped, out[k], 0.0):
            out[k] = snapped
            moved += 1
    return np.asarray(out, dtype=object), moved


def mismatched(polys: np.ndarray, snap: float, grid: float) -> bool:
    """Whether the map's shared edges disagree: a face of the noded boundaries covered by two
    polygons (an overlap), or a thin face covered by none (a gap between neighbours)."""
    import shapely

    if polys.size < 2:
        return False
    with np.errstate(divide="ignore", invalid="ignore"):
        noded = shapely.unary_union(shapely.boundary(polys), grid_size=grid)
        faces = shapely.get_parts(shapely.polygonize(shapely.get_parts(noded)))
    faces = faces[shapely.area(faces) > 0]
    if faces.size == 0:
        return False
    tree = shapely.STRtree(polys)
    pi, _ = tree.query(shapely.point_on_surface(faces), predicate="within")
    count = np.bincount(pi, minlength=faces.size)
    tol = sliver_width(polys, snap)
    width = 2 * shapely.area(faces) / np.maximum(shapely.length(faces), 1e-300)
    if np.any(count >= 2) or np.any((count == 0) & (width < tol)):
        return True
    # a gap open to the map's edge is no face: corners that neighbours should share but each holds
    # a copy of its own, a little apart (in a matching map a shared corner is one point of several
    # cells; a short edge's two corners are both shared)
    from scipy.spatial import cKDTree

    xy, idx = shapely.get_coordinates(shapely.get_exterior_ring(polys), return_index=True)
    _, first, inv, mult = np.unique(np.round(xy, 12), axis=0, return_index=True, return_inverse=True,
                                    return_counts=True)
    inv = inv.ravel()
    owners = np.zeros(len(first), np.int64)
    np.maximum.at(owners, inv, idx)                    # any owner; singles have one
    single = mult[inv] <= 2                            # a ring repeats its first point
    u = np.unique(inv[single])
    if u.size == 0:
        return False
    pts = xy[first[u]]
    pairs = cKDTree(xy[first]).query_ball_point(pts, tol)
    lone = sum(1 for k, near in zip(u, pairs) if any(m != k and owners[m] != owners[k] for m in near))
    return lone > 0.05 * len(first)


def clean_cells(polys: np.ndarray, snap: float, grid: float):
    """(cells, stats): ``polys`` rebuilt from the faces of their noded boundaries (module docstring).

    ``cells`` holds one polygon per input polygon that keeps any face (in input order);
    ``stats`` counts the sliver faces merged (``n_slivers_merged``) and the input polygons left
    with no face of their own (``n_polygons_absorbed``).
    """
    import shapely

    none = {"n_slivers_merged": 0, "n_polygons_absorbed": 0}
    if polys.size < 2:
        return polys, none
    with np.errstate(divide="ignore", invalid="ignore"):
        noded = shapely.unary_union(shapely.boundary(polys), grid_size=grid)
        faces = shapely.get_parts(shapely.polygonize(shapely.get_parts(noded)))
    faces = faces[shapely.area(faces) > 0]
    if faces.size == 0:
        return polys, none
    tree = shapely.STRtree(polys)
    pi, ci = tree.query(shapely.point_on_surface(faces), predicate="within")
    owner = np.full(faces.size, -1, np.int64)
    order = np.lexsort((ci, pi))                      # the first covering polygon owns a face
    pi, ci = pi[order], ci[order]
    first = np.concatenate([[True], pi[1:] != pi[:-1]]) if pi.size else np.zeros(0, bool)
    owner[pi[first]] = ci[first]
    width = 2 * shapely.area(faces) / np.maximum(shapely.length(faces), 1e-300)
    covered = owner >= 0
    # the typical cell from the input polygons (slivers may outnumber the cells' own faces); a gap
    # face with holes is the space between cells, no sliver of one edge: it stays a gap
    holes = shapely.get_num_interior_rings(faces) > 0
    sliver = (width < sliver_width(polys, snap)) & ~(holes & ~covered)
    keep = ~sliver & covered
    if not sliver.any():
        return polys, none
    # each sliver joins the kept face it shares the longest boundary with (none: it stays as it was)
    ftree = shapely.STRtree(faces)
    si = np.flatnonzero(sliver)
    a, b = ftree.query(faces[si], predicate="intersects")
    ok = keep[b]
    a, b = a[ok], b[ok]
    shared = shapely.length(shapely.intersection(shapely.boundary(faces[si[a]]), shapely.boundary(faces[b])))
    merged = 0
    if a.size:
        o = np.lexsort((-shared, a))
        a, b, shared = a[o], b[o], shared[o]
        best = np.concatenate([[True], a[1:] != a[:-1]])
        take = best & (shared > 0)
        owner[si[a[take]]] = owner[b[take]]
        merged = int(take.sum())
    groups = {}
    for f, o in zip(faces, owner):
        if o >= 0:
            groups.setdefault(int(o), []).append(f)
    ids = sorted(groups)
    with np.errstate(divide="ignore", invalid="ignore"):
        cells = np.array([shapely.union_all(groups[k], grid_size=grid) for k in ids], dtype=object)
    cells = np.array([max(shapely.get_parts(c), key=shapely.area) if shapely.get_type_id(c) == 6 else c
                      for c in cells], dtype=object)
    return cells, {"n_slivers_merged": merged, "n_polygons_absorbed": int(polys.size - len(ids))}
