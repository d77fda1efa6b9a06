"""The mapped area of a vector map: reading it, and what it says about the map (overlaps, lon/lat, misses)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from globalchart.errors import MosaicInputError, MosaicTypeError, MosaicValueError

__all__ = ["read_area"]


def _overlaps(polys, snap: float) -> dict | None:
    """Pairs of cells overlapping by more than their shared edges' rounding: count, area, the first pair.

    Each face of an overlap goes to one of the cells (the first holding it), so the mosaic is
    still built; the report warns, as a gap or overlap changes what the cells are.
    """
    import shapely

    if polys.size < 2:
        return None
    i, j = shapely.STRtree(polys).query(polys, predicate="intersects")  # "overlaps" misses equal cells
    keep = i < j
    i, j = i[keep], j[keep]
    if not i.size:
        return None
    area = shapely.area(shapely.intersection(polys[i], polys[j]))
    # shared edges that differ by rounding overlap by slivers of about snap × length
    real = area > 10 * snap * np.minimum(shapely.length(polys[i]), shapely.length(polys[j]))
    if not real.any():
        return None
    k = int(np.flatnonzero(real)[0])
    return {"pairs": int(real.sum()), "area": float(area[real].sum()), "first": [int(i[k]), int(j[k])]}


def _within_lonlat(geom) -> bool:
    """Whether every branch of the map lies within longitude ±180, latitude ±90."""
    import shapely

    br = geom.get("branches")
    if br is None or not len(br):
        return False
    ox, oy = geom.get("origin", (0.0, 0.0))
    x0, y0, x1, y1 = shapely.total_bounds(br)
    return -180 <= x0 + ox and x1 + ox <= 180 and -90 <= y0 + oy and y1 + oy <= 90


def _no_overlap(what: str, area, geoms, origin) -> str:
    """The one line for an area that misses the map (most often: the two in different CRSs or units)."""
    import shapely

    ox, oy = origin
    a = shapely.bounds(area) + [ox, oy, ox, oy]
    g = shapely.total_bounds(geoms) + [ox, oy, ox, oy]
    box = lambda b: f"x {b[0]:.6g}..{b[2]:.6g}, y {b[1]:.6g}..{b[3]:.6g}"
    return (f"the area ({box(a)}) overlaps no {what} of the map ({box(g)}): are both in the same "
            "coordinate system and units?")


def read_area(area):
    """An area polygon from a shapely (Multi)Polygon or a vector file holding one or more polygons."""
    return _read_area(area)[0]


def _read_area(area):
    """(area polygon, the file's CRS or "") from a geometry or a vector file of polygons."""
    import shapely

    crs = ""
    if isinstance(area, (str, Path)):
        from ._vector_io import read_vector

        if not Path(area).exists():
            raise MosaicInputError(f"area file {area} does not exist")
        data = read_vector(area)
        crs = data.crs
        if not data.polygons:
            raise MosaicInputError(f"area file {area} holds lines, not a polygon")
        area = shapely.union_all(data.polygons)
    if not isinstance(area, shapely.Geometry) or area.geom_type not in ("Polygon", "MultiPolygon"):
        raise MosaicTypeError(f"area must be a Polygon, a MultiPolygon or a file of them; got {type(area).__name__}")
    if area.is_empty or area.area <= 0:
        raise MosaicValueError("area polygon is empty")
    if not area.is_valid:
        area = shapely.make_valid(area)
        area = shapely.union_all([g for g in shapely.get_parts(area) if g.geom_type == "Polygon"])
    return area, crs
