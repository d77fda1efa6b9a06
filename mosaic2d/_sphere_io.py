"""Readers of spherical cell maps: PB2002-style ``.dig`` blocks and GeoJSON lon/lat polygons.

Both give a list of :class:`SphereCell` (a name and one or more rings of
(lon, lat) degrees). Rings are kept as written: crossing the antimeridian or
looping around a pole is resolved later on the unit sphere, never in lon/lat.
Ranges, finiteness, ring sizes and the reader limits are checked here, each
defect in one line naming the cell.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from globalchart.errors import MosaicInputError

from ._vector_io import MAX_FEATURES, MAX_VERTICES, geojson_features, read_text

__all__ = ["SphereCell", "read_dig", "read_sphere_geojson", "read_sphere_file"]

END_MARK = "*** end of line segment ***"
_NUM = re.compile(r"^\s*([-+0-9.eE]+)\s*,\s*([-+0-9.eE]+)\s*$")


@dataclass
class SphereCell:
    """One cell: its name and rings, each an (M, 2) array of (lon, lat) in degrees.

    ``holes[k]`` says whether ring k is a hole (an inner ring of a GeoJSON polygon).
    """

    name: str
    rings: list = field(default_factory=list)
    holes: list = field(default_factory=list)


def _check_lonlat(arr: np.ndarray, path, name: str) -> None:
    if not np.all(np.isfinite(arr)):
        raise MosaicInputError(f"{path}: cell {name}: coordinates must be finite")
    lon, lat = arr[:, 0], arr[:, 1]
    if np.any(np.abs(lat) > 90):
        raise MosaicInputError(f"{path}: cell {name}: latitude {lat[np.abs(lat) > 90][0]:g} is out of range "
                               "[-90, 90]; are the coordinates (lon, lat) degrees?")
    if np.any((lon < -180) | (lon > 360)):
        bad = lon[(lon < -180) | (lon > 360)][0]
        raise MosaicInputError(f"{path}: cell {name}: longitude {bad:g} is out of range [-180, 360]; "
                               "are the coordinates (lon, lat) degrees?")


def _check_ring(arr: np.ndarray, path, name: str) -> None:
    _check_lonlat(arr, path, name)
    if len({(round(x, 9), round(y, 9)) for x, y in arr.tolist()}) < 3:
        raise MosaicInputError(f"{path}: cell {name}: a ring has fewer than 3 distinct points; "
                               "a cell needs at least 3")


_BOUNDARY_TITLE = re.compile(r"^([A-Za-z0-9]{2})[-/\\]([A-Za-z0-9]{2})$")


#: Boundary segments of one plate are joined end to start when their ends are closer than this
#: (degrees of arc; PB2002 writes the three ends at a triple junction up to ~0.3 km apart).
BOUNDARY_JOIN_DEG = 0.05


def _chain(name: str, pieces: list, path) -> list:
    """Join directed polylines end to start (nearest start within BOUNDARY_JOIN_DEG) into closed rings."""
    from ._spherical_geom import lonlat_to_xyz

    starts = lonlat_to_xyz(np.array([p[0] for p in pieces]))
    ends = lonlat_to_xyz(np.array([p[-1] for p in pieces]))
    reach = 2 * np.sin(np.radians(BOUNDARY_JOIN_DEG) / 2)
    used = np.zeros(len(pieces), bool)
    rings = []
    for k0 in range(len(pieces)):
        if used[k0]:
            continue
        ring, k = [], k0
        while True:
            used[k] = True
            ring.append(pieces[k])
            d = np.linalg.norm(starts - ends[k], axis=1)
            d[used & (np.arange(len(pieces)) != k0)] = np.inf
            j = int(np.argmin(d))
            if d[j] > reach:
                raise MosaicInputError(f"{path}: the boundaries of plate {name} do not close: no segment "
                                       f"starts near lon {pieces[k][-1][0]:g}, lat {pieces[k][-1][1]:g}")
            if j == k0:
                break
            k = j
        rings.append(np.vstack([r[:-1] for r in ring] + [ring[0][:1]]))
    return rings


def cells_from_boundaries(blocks, path) -> list[SphereCell]:
    """Plates from PB2002-style boundary segments titled ``LL-RR`` (left and right plate, seen from outside).

    Each segment is the left plate's boundary walked counter-clockwise, the
    right plate's walked backwards; each plate's segments are chained into rings.
    """
    pieces: dict = {}
    for title, arr in blocks:
        m = _BOUNDARY_TITLE.match(title)
        if not m:
            raise MosaicInputError(f"{path}: block {title} is neither a closed outline nor a boundary titled "
                                   "like 'AF-AN' (left and right plate)")
        left, right = m.groups()
        pieces.setdefault(left, []).append(arr)
        pieces.setdefault(right, []).append(arr[::-1])
    return [SphereCell(name, rings, [False] * len(rings))
            for name, rings in ((n, _chain(n, p, path)) for n, p in pieces.items())]


def read_dig(path, text: str | None = None) -> list[SphereCell]:
    """Read a PB2002-style ``.dig`` file: a title line, ``lon,lat`` lines, an end marker, repeated.

    Blocks that are closed outlines are cells (PB2002_plates.dig.txt). A file of
    open blocks titled ``LL-RR`` (PB2002_boundaries.dig.txt: the plates on the left
    and right of each segment) is assembled into cells by :func:`cells_from_boundaries`.
    """
    text = read_text(path, what="dig file") if text is None else text
    cells, open_blocks, title, pts, n_vertices = [], [], None, [], 0
    for n, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("***"):
            if title is None or not pts:
                raise MosaicInputError(f"{path}: line {n}: end marker without a title and points before it")
            arr = np.asarray(pts, dtype=float)
            if len(cells) + len(open_blocks) >= MAX_FEATURES:
                raise MosaicInputError(f"{path}: more than {MAX_FEATURES} blocks; split the file")
            _check_lonlat(arr, path, title)
            if arr.shape[0] >= 2 and np.max(np.abs(arr[0] - arr[-1])) > 1e-6:
                open_blocks.append((title, arr))
            else:
                _check_ring(arr, path, title)
                cells.append(SphereCell(title, [arr], [False]))
            title, pts = None, []
            continue
        m = _NUM.match(s)
        if title is None:
            if m:
                raise MosaicInputError(f"{path}: line {n}: coordinates before a title line; expected a block "
                                       "title (such as a plate code), lon,lat lines and an end marker")
            title = " ".join(s.split()[:1])  # PB2002: the code, then attribution after byte 27
            continue
        if not m:
            raise MosaicInputError(f"{path}: line {n}: expected 'lon,lat' in block {title}, got {s!r:.40}")
        try:
            pts.append((float(m.group(1)), float(m.group(2))))
        except ValueError:
            raise MosaicInputError(f"{path}: line {n}: not numbers: {s!r:.40}") from None
        n_vertices += 1
        if n_vertices > MAX_VERTICES:
            raise MosaicInputError(f"{path}: more than {MAX_VERTICES} vertices; simplify the outlines")
    if title is not None or pts:
        raise MosaicInputError(f"{path}: the last block ({title}) has no end marker '{END_MARK}'")
    if open_blocks and cells:
        raise MosaicInputError(f"{path}: mixes closed outlines ({cells[0].name}) and open segments "
                               f"({open_blocks[0][0]}); give one kind")
    if open_blocks:
        cells = cells_from_boundaries(open_blocks, path)
    if not cells:
        raise MosaicInputError(f"{path}: no cells found; expected blocks of a title, lon,lat lines, '{END_MARK}'")
    return cells


def read_sphere_geojson(path, *, cell_key: str | None = None, text: str | None = None):
    """Read GeoJSON (Multi)Polygons in lon/lat into cells.

    Without ``cell_key`` every feature is one cell (the parts of a
    MultiPolygon are parts of that cell); with it, features with the same
    value of that property are one cell (a plate split at the antimeridian).

    Returns
    -------
    cells : list of SphereCell
    repairs : dict
        Open rings closed, counted.
    """
    feats, _ = geojson_features(path, text)
    repairs: dict = {}
    cells: dict = {}
    n_vertices = 0
    on_antimeridian = []          # (feature, its properties) of pieces with an edge along lon ±180
    for i, geom, props in feats:
        kind = geom.get("type")
        if kind not in ("Polygon", "MultiPolygon"):
            raise MosaicInputError(f"{path}: feature {i} is a {kind}; a spherical mosaic needs cells "
                                   "(Polygon or MultiPolygon in lon/lat)")
        if cell_key is not None:
            if cell_key not in props:
                keys = ", ".join(sorted(props)) or "none"
                raise MosaicInputError(f"{path}: feature {i} has no property {cell_key!r} (--cell-key); "
                                       f"its properties: {keys}")
            key = name = str(props[cell_key])
        else:
            key, name = f"#{i}", str(props.get("Code", props.get("name", props.get("id", i))))
        polys = geom.get("coordinates")
        polys = [polys] if kind == "Polygon" else polys
        if not isinstance(polys, list):
            raise MosaicInputError(f"{path}: feature {i}: coordinates must be a list")
        cell = cells.setdefault(key, SphereCell(name))
        for rings in polys:
            if not isinstance(rings, list) or not rings:
                raise MosaicInputError(f"{path}: feature {i}: a polygon needs at least its outer ring")
            for k, ring in enumerate(rings):
                try:
                    arr = np.asarray(ring, dtype=float)
                except (TypeError, ValueError):
                    raise MosaicInputError(f"{path}: feature {i}: a ring holds non-numeric coordinates") from None
                if arr.ndim != 2 or arr.shape[1] < 2 or arr.shape[0] < 1:
                    raise MosaicInputError(f"{path}: feature {i}: a ring must be a list of [lon, lat] positions")
                arr = arr[:, :2]
                _check_ring(arr, path, cell.name)
                edge = (np.abs(np.abs(arr[:-1, 0]) - 180) < 1e-9) & (np.abs(np.abs(arr[1:, 0]) - 180) < 1e-9) \
                    & (np.abs(arr[:-1, 1] - arr[1:, 1]) > 0) if len(arr) > 1 else np.zeros(0, bool)
                if edge.any() and (not on_antimeridian or on_antimeridian[-1][0] != i):
                    on_antimeridian.append((i, props))
                if np.max(np.abs(arr[0] - arr[-1])) > 0:
                    repairs["open rings closed"] = repairs.get("open rings closed", 0) + 1
                    arr = np.vstack([arr, arr[:1]])
                n_vertices += arr.shape[0]
                if n_vertices > MAX_VERTICES:
                    raise MosaicInputError(f"{path}: more than {MAX_VERTICES} vertices; simplify the outlines")
                cell.rings.append(arr)
                cell.holes.append(k > 0)
    if not cells:
        raise MosaicInputError(f"{path}: no Polygon features found")
    if cell_key is None:
        names = [c.name for c in cells.values()]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            repairs["hint"] = (f"{len(dup)} cell names occur in several features ({', '.join(dup[:6])}): "
                               "if they are parts of one cell split at the antimeridian, pass --cell-key")
        elif len(on_antimeridian) > 1:
            # pieces cut at lon ±180, whatever the property names: one that two of them share pairs them
            keys = sorted({k for _, p in on_antimeridian for k in p})
            shared = [k for k in keys if len({str(p.get(k)) for _, p in on_antimeridian if k in p})
                      < sum(k in p for _, p in on_antimeridian)]
            if shared:
                repairs["hint"] = (f"{len(on_antimeridian)} features have edges along lon ±180, some sharing a "
                                   f"{shared[0]!r}: if they are pieces of cells split at the antimeridian, pass "
                                   f"--cell-key {shared[0]} (each feature is read as a cell of its own)")
    return list(cells.values()), repairs


def read_sphere_file(path, *, cell_key: str | None = None):
    """Cells from a ``.dig``/``.txt`` block file or a GeoJSON file (chosen by content)."""
    path = Path(path)
    from ._vector_io import GIS_BINARY

    if path.suffix.lower() in GIS_BINARY:
        raise MosaicInputError(f"cell file {path.name}: {path.suffix} files are not read; export the layer as "
                               "GeoJSON (.geojson, lon/lat) or write a .dig block file")
    text = read_text(path, what="cell file")
    head = text.lstrip()[:1]
    if head in ("{", "["):
        return read_sphere_geojson(path, cell_key=cell_key, text=text)
    if cell_key is not None:
        raise MosaicInputError(f"{path}: --cell-key applies to GeoJSON; this is a block (.dig) file")
    return read_dig(path, text), {}
