"""Readers of vector maps: GeoJSON, WKT and CSV of segments, with bounded loading.

Every reader checks what it loads (file size, feature and vertex counts, finite
coordinates, geometry types, closed rings of at least three distinct points)
and raises :class:`~globalchart.errors.MosaicInputError` with one line naming
the file, the feature and what to do. Repairs that are safe (an open ring
closed, a consecutive duplicate vertex dropped) are made and counted, so the
report can name them.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from globalchart.errors import MosaicInputError

__all__ = ["MAX_BYTES", "MAX_FEATURES", "MAX_VERTICES", "VECTOR_SUFFIXES", "VectorData", "read_text",
           "geojson_features", "read_vector"]

#: Largest file a reader loads (bytes), most features and most vertices: a bound on memory and time.
MAX_BYTES = 256 * 2**20
MAX_FEATURES = 1_000_000
MAX_VERTICES = 20_000_000
VECTOR_SUFFIXES = (".geojson", ".json", ".wkt", ".csv")
LINE_TYPES = ("LineString", "MultiLineString")
POLYGON_TYPES = ("Polygon", "MultiPolygon")


@dataclass
class VectorData:
    """What a vector file holds: traces or cells (never both), with per-feature properties."""

    path: str
    lines: list = field(default_factory=list)       # shapely LineStrings
    polygons: list = field(default_factory=list)    # shapely Polygons
    polygon_feature: list = field(default_factory=list)  # feature index of each polygon
    properties: list = field(default_factory=list)  # one dict per feature
    repairs: dict = field(default_factory=dict)     # defect -> count
    crs: str = ""

    def count(self, defect: str, n: int = 1) -> None:
        self.repairs[defect] = self.repairs.get(defect, 0) + n


def read_text(path, *, what: str = "vector file") -> str:
    """The text of ``path``, refusing files over :data:`MAX_BYTES` (the message names the limit)."""
    path = Path(path)
    if not path.exists():
        raise MosaicInputError(f"{what} {path} does not exist")
    if path.is_dir():
        raise MosaicInputError(f"{what} {path} is a folder; give a file")
    size = path.stat().st_size
    if size > MAX_BYTES:
        raise MosaicInputError(f"{what} {path} is {size / 2**20:.0f} MiB, over the {MAX_BYTES // 2**20} MiB "
                               "limit of the readers; split it or simplify its lines")
    try:
        return path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        if path.suffix.lower() in GIS_BINARY:
            raise MosaicInputError(f"{what} {path.name}: {path.suffix} files are not read; export the layer as "
                                   "GeoJSON (.geojson) or WKT (.wkt), e.g. with QGIS or ogr2ogr") from None
        raise MosaicInputError(f"{what} {path} is not UTF-8 text") from None


def geojson_features(path, text: str | None = None, *, nulls: list | None = None):
    """Parse GeoJSON into ``[(index, geometry_dict, properties)]``; one line on any defect.

    Accepts a FeatureCollection, a Feature, a bare geometry or a GeometryCollection.
    Features without geometry are skipped (counted by the callers from the indices).
    """
    text = read_text(path, what="GeoJSON file") if text is None else text
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise MosaicInputError(f"{path}: invalid GeoJSON ({exc.msg} at line {exc.lineno}, column {exc.colno})") from None
    if not isinstance(data, dict) or "type" not in data:
        raise MosaicInputError(f"{path}: not GeoJSON (expected an object with a 'type', such as a FeatureCollection)")
    kind = data["type"]
    if kind == "FeatureCollection":
        feats = data.get("features")
        if not isinstance(feats, list):
            raise MosaicInputError(f"{path}: FeatureCollection without a 'features' list")
    elif kind == "Feature":
        feats = [data]
    elif kind == "GeometryCollection":
        feats = [{"type": "Feature", "geometry": g, "properties": {}} for g in data.get("geometries") or []]
    else:
        feats = [{"type": "Feature", "geometry": data, "properties": {}}]
    if len(feats) > MAX_FEATURES:
        raise MosaicInputError(f"{path}: {len(feats)} features, over the limit of {MAX_FEATURES}; split the file")
    out = []
    for i, f in enumerate(feats):
        if not isinstance(f, dict):
            raise MosaicInputError(f"{path}: feature {i} is not a JSON object")
        geom = f.get("geometry")
        if geom is None:          # a GIS layer's feature without geometry: skipped, counted if asked
            if nulls is not None:
                nulls.append(i)
            continue
        if not isinstance(geom, dict) or not isinstance(geom.get("type"), str):
            raise MosaicInputError(f"{path}: feature {i} has a geometry without a 'type'")
        if geom["type"] == "GeometryCollection":
            for g in geom.get("geometries") or []:
                out.append((i, g, f.get("properties") or {}))
            continue
        out.append((i, geom, f.get("properties") or {}))
    crs = ""
    if isinstance(data.get("crs"), dict):
        props = data["crs"].get("properties") or {}
        if props.get("name"):
            crs = str(props["name"])
        elif data["crs"].get("type") == "EPSG" and props.get("code") is not None:  # GeoJSON 2008's form
            crs = f"EPSG:{props['code']}"
        elif props.get("href"):                                                    # a linked CRS
            crs = str(props["href"])
    return out, crs


#: Binary GIS formats a user may hand over: named in the refusal, with the way to GeoJSON.
GIS_BINARY = (".shp", ".gpkg", ".dbf", ".shx", ".mdb", ".gdb", ".tab")


def crs_code(crs: str) -> str:
    """A CRS string reduced to what tells two apart: 'EPSG:3067' for every way of writing it.

    >>> crs_code("urn:ogc:def:crs:EPSG::3067") == crs_code("EPSG:3067") == "EPSG:3067"
    True
    >>> crs_code("urn:ogc:def:crs:OGC:1.3:CRS84")
    'CRS84'
    """
    import re

    m = re.search(r"EPSG\D*?(\d+)\s*$", crs.upper()) or re.search(r"EPSG\D*?(\d+)", crs.upper())
    if m:
        return f"EPSG:{int(m.group(1))}"
    return "CRS84" if "CRS84" in crs.upper() else crs.strip()


def _points(coords, path, i, depth_name):
    """Validate a list of [x, y(, z)] positions; return [(x, y)] floats."""
    if not isinstance(coords, list):
        raise MosaicInputError(f"{path}: feature {i}: {depth_name} must be a list of positions")
    pts = []
    for c in coords:
        if not isinstance(c, (list, tuple)) or len(c) < 2:
            raise MosaicInputError(f"{path}: feature {i}: position {c!r:.40} is not [x, y]")
        try:
            x, y = float(c[0]), float(c[1])
        except (TypeError, ValueError):
            shown = ["NaN" if v is None else v for v in c]   # a WKT 'nan' arrives as None
            raise MosaicInputError(f"{path}: feature {i}: non-numeric coordinate {shown!r:.40} (each must be a "
                                   "finite number)") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise MosaicInputError(f"{path}: feature {i}: coordinate {c!r:.40} is not finite")
        pts.append((x, y))
    return pts


def _dedupe_consecutive(pts, data: VectorData):
    out = [pts[0]] if pts else []
    for p in pts[1:]:
        if p != out[-1]:
            out.append(p)
    if len(out) < len(pts):
        data.count("consecutive duplicate vertices removed", len(pts) - len(out))
    return out


def _ring(coords, path, i, data: VectorData):
    pts = _dedupe_consecutive(_points(coords, path, i, "a polygon ring"), data)
    if len(pts) >= 2 and pts[0] != pts[-1]:
        data.count("open rings closed")
        pts = pts + [pts[0]]
    distinct = len(set(pts))
    if distinct < 3:
        raise MosaicInputError(f"{path}: feature {i}: a polygon ring has {distinct} distinct point(s); "
                               "a cell needs at least 3")
    return pts


def _add_geometry(geom: dict, path, i, data: VectorData) -> None:
    from shapely.geometry import LineString, Polygon

    kind, coords = geom.get("type"), geom.get("coordinates")
    if kind in LINE_TYPES:
        parts = [coords] if kind == "LineString" else coords
        for part in parts if isinstance(parts, list) else [None]:
            pts = _dedupe_consecutive(_points(part, path, i, "a line"), data)
            if len(pts) < 2:
                data.count("degenerate traces (fewer than 2 distinct points) dropped")
                continue
            data.lines.append(LineString(pts))
    elif kind in POLYGON_TYPES:
        polys = [coords] if kind == "Polygon" else coords
        if not isinstance(polys, list):
            raise MosaicInputError(f"{path}: feature {i}: {kind} coordinates must be a list")
        for rings in polys:
            if not isinstance(rings, list) or not rings:
                raise MosaicInputError(f"{path}: feature {i}: a polygon needs at least its outer ring")
            shell, holes = _ring(rings[0], path, i, data), [_ring(r, path, i, data) for r in rings[1:]]
            data.polygons.append(Polygon(shell, holes))
            data.polygon_feature.append(i)
    else:
        raise MosaicInputError(f"{path}: feature {i} is a {kind}; expected traces (LineString, MultiLineString) "
                               "or cells (Polygon, MultiPolygon)")
    if len(data.lines) + len(data.polygons) > MAX_FEATURES:
        raise MosaicInputError(f"{path}: more than {MAX_FEATURES} geometries; split the file")


def _from_shapely(geoms, path, data: VectorData) -> None:
    import shapely

    for i, g in enumerate(geoms):
        _add_geometry(json.loads(shapely.to_geojson(g)), path, i, data)


def _read_wkt(path, text: str, data: VectorData) -> None:
    import shapely

    try:
        geoms = [shapely.from_wkt(text.strip())]
    except shapely.errors.GEOSException:
        geoms = []
        for n, line in enumerate(text.splitlines(), 1):
            if line.strip() and not line.lstrip().startswith("#"):
                try:
                    geoms.append(shapely.from_wkt(line.strip()))
                except shapely.errors.GEOSException as exc:
                    raise MosaicInputError(f"{path}: line {n} is not WKT ({str(exc).splitlines()[0]})") from None
    flat = []
    for g in geoms:
        flat.extend(shapely.get_parts(g).tolist() if g.geom_type == "GeometryCollection" else [g])
    _from_shapely(flat, path, data)


def _read_csv(path, text: str, data: VectorData) -> None:
    from shapely.geometry import LineString

    rows = list(csv.reader(io.StringIO(text)))
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if not rows:
        raise MosaicInputError(f"{path}: empty CSV; expected segments as x1,y1,x2,y2")
    header = [c.strip().lower() for c in rows[0]]
    cols = [0, 1, 2, 3]
    start = 0
    if all(k in header for k in ("x1", "y1", "x2", "y2")):
        cols = [header.index(k) for k in ("x1", "y1", "x2", "y2")]
        start = 1
    if len(rows) - start > MAX_FEATURES:
        raise MosaicInputError(f"{path}: {len(rows) - start} segments, over the limit of {MAX_FEATURES}")
    for n, r in enumerate(rows[start:], start + 1):
        try:
            x1, y1, x2, y2 = (float(r[c]) for c in cols)
        except (ValueError, IndexError):
            raise MosaicInputError(f"{path}: line {n}: expected four numbers x1,y1,x2,y2, got {','.join(r)!r:.60}") from None
        if not all(map(math.isfinite, (x1, y1, x2, y2))):
            raise MosaicInputError(f"{path}: line {n}: coordinates must be finite")
        if (x1, y1) == (x2, y2):
            data.count("degenerate traces (fewer than 2 distinct points) dropped")
            continue
        data.lines.append(LineString([(x1, y1), (x2, y2)]))


def read_vector(path) -> VectorData:
    """Read a vector map (.geojson/.json, .wkt, .csv of segments) into traces or cells.

    Raises
    ------
    MosaicInputError
        Unknown suffix, unreadable or invalid content, limits exceeded, a file
        mixing traces and cells, or one holding neither.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in VECTOR_SUFFIXES:
        raise MosaicInputError(f"{path}: unknown vector format {suffix!r}; use one of {', '.join(VECTOR_SUFFIXES)}")
    text = read_text(path)
    data = VectorData(path=str(path))
    if suffix in (".geojson", ".json"):
        nulls: list = []
        feats, data.crs = geojson_features(path, text, nulls=nulls)
        if nulls:
            data.count("features without geometry skipped", len(nulls))
        for i, geom, props in feats:
            _add_geometry(geom, path, i, data)
        data.properties = [props for _, _, props in feats]
    elif suffix == ".wkt":
        _read_wkt(path, text, data)
    else:
        _read_csv(path, text, data)
    if data.lines and data.polygons:
        raise MosaicInputError(f"{path}: holds both traces ({len(data.lines)} lines) and cells "
                               f"({len(data.polygons)} polygons); split them into two files")
    if not data.lines and not data.polygons:
        raise MosaicInputError(f"{path}: no traces or cells found (no LineString or Polygon geometry)")
    nv = sum(len(g.coords) for g in data.lines) + sum(len(g.exterior.coords) for g in data.polygons)
    if nv > MAX_VERTICES:
        raise MosaicInputError(f"{path}: {nv} vertices, over the limit of {MAX_VERTICES}; simplify the lines")
    return data
