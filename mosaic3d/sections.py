"""Planar sections of 3D mosaics: the 2D mosaic a plane cuts from the cells.

A section of a primitive mosaic is a primitive mosaic (v̄ → 4), of a Voronoi
mosaic a Voronoi one (v̄ → 6) (Domokos et al. 2020, SI). Every cell the plane
crosses gives one convex polygon, in plane coordinates ``(u, w)`` with
``(u, w, normal)`` right-handed; a polygon is a *frame* polygon when its cell
has a boundary face along the section (it touches the edge of the window).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from globalchart.errors import MosaicValueError

from . import _tol
from ._index import owner
from ._split import split_kernel
from .cells import Cells, concat_cells
from .polytope import _plane, add_planes

__all__ = ["Section", "section", "periodic_section", "section_report", "plane_basis"]


@dataclass(frozen=True)
class Section:
    """Polygons of a planar section: ``coords`` (P, 2) flat with ``offsets`` (K + 1,)."""

    coords: np.ndarray
    offsets: np.ndarray
    cell: np.ndarray          # (K,) source cell of each polygon
    frame: np.ndarray         # (K,) bool: touches the window's edge
    origin: np.ndarray        # (3,) point of the plane at (u, w) = (0, 0)
    basis: np.ndarray         # (2, 3) rows u, w
    window: object = None     # shapely Polygon of the section window, when known

    @property
    def n_polygons(self) -> int:
        return int(self.offsets.size - 1)

    @property
    def v(self) -> np.ndarray:
        """Corners of every polygon, (K,) int64."""
        return np.diff(self.offsets)

    def polygons(self):
        """The polygons as a shapely array."""
        import shapely

        return shapely.polygons(shapely.linearrings(self.coords, indices=owner(self.offsets)))


def plane_basis(normal) -> np.ndarray:
    """Rows u, w spanning the plane, (u, w, n) right-handed; z-planes get u = x, w = y.

    >>> plane_basis([0, 0, 1]).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    """
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    e = np.eye(3)[0] if abs(n[2]) >= max(abs(n[0]), abs(n[1])) else np.eye(3)[2]
    u = e - (e @ n) * n
    u /= np.linalg.norm(u)
    return np.stack([u, np.cross(n, u)])


def section(cells: Cells, normal, offset) -> Section:
    """Section of the cells by the plane ``normal · x = offset``.

    Examples
    --------
    >>> from mosaic3d.polytope import box, split
    >>> cells, _ = split(box(), [1, 0, 0], 0.5)
    >>> s = section(cells, [0, 0, 1], 0.5)
    >>> s.n_polygons, s.v.tolist(), s.frame.tolist()
    (2, [4, 4], [True, True])
    """
    n, d = _plane(normal, offset)
    cells, ids = add_planes(cells, n, d)
    out, _parent, sidx = split_kernel(cells, n, d, int(ids[0]))
    basis = plane_basis(n)
    origin = n * d
    if sidx.size == 0:
        return Section(np.zeros((0, 2)), np.zeros(1, dtype=np.int64), sidx, np.zeros(0, bool), origin, basis)
    n_keep = cells.n_cells - sidx.size
    minus = out.take(np.arange(n_keep + sidx.size, n_keep + 2 * sidx.size))
    last = minus.cell_face_offsets[1:] - 1                   # the cap is each part's last face
    lens = np.diff(minus.face_offsets)[last]
    from ._index import ranges

    corner = ranges(minus.face_offsets[last], lens)
    g = minus.faces[corner] + np.repeat(minus.offsets[:-1], lens)
    pts = minus.vertices[g]
    # cap loops are outward (+n) for the - part: counter-clockwise in (u, w)
    coords = (pts - origin) @ basis.T
    # frame: a boundary face of the part with two vertices on the plane (an edge of the cap)
    starts = minus.offsets[:-1]
    ext = (np.maximum.reduceat(minus.vertices, starts, 0) - np.minimum.reduceat(minus.vertices, starts, 0)).max(1)
    on = np.abs(minus.vertices @ n - d) <= 4 * _tol.PLANE * ext[minus.vertex_cell]
    corner_face = owner(minus.face_offsets)
    gall = minus.faces + minus.offsets[:-1][minus.face_cell[corner_face]]
    face_on = np.bincount(corner_face, weights=on[gall], minlength=minus.face_offsets.size - 1)
    touch = minus.face_boundary & (face_on >= 2)
    frame = np.bincount(minus.face_cell[touch], minlength=minus.n_cells) > 0
    from ._index import offsets_from_counts

    return Section(coords, offsets_from_counts(lens), sidx, frame, origin, basis)


def periodic_section(cells: Cells, z: float, *, size: float = 1.0) -> Section:
    """Section ``z = const`` of a mosaic periodic in the cube ``[0, size)³`` (Voronoi, columnar).

    Cells and their periodic images are cut by the plane, the polygons wrapped
    by their images in x and y and clipped to the window ``[0, size]²``;
    polygons cut by the window are frame polygons.
    """
    import shapely

    if not 0 <= z <= size:
        raise MosaicValueError(f"z must be in [0, {size}]; got {z}")
    starts = cells.offsets[:-1]
    zlo = np.minimum.reduceat(cells.vertices[:, 2], starts)
    zhi = np.maximum.reduceat(cells.vertices[:, 2], starts)
    parts, src = [], []
    for dz in (-size, 0.0, size):
        hit = np.flatnonzero((zlo + dz < z) & (zhi + dz > z))
        if hit.size:
            sub = cells.take(hit)
            parts.append(Cells(sub.vertices + [0, 0, dz], sub.offsets, sub.faces, sub.face_offsets,
                               sub.cell_face_offsets, sub.face_plane, sub.planes, sub.plane_boundary,
                               sub.volume))
            src.append(hit)
    base = section(concat_cells(parts, shared_planes=True), [0, 0, 1], z)
    src = np.concatenate(src)[base.cell]
    window = shapely.box(0, 0, size, size)
    polys = base.polygons()
    area = shapely.area(polys)
    out_poly, out_src, out_frame = [], [], []
    for dx in (-size, 0.0, size):
        for dy in (-size, 0.0, size):
            moved = shapely.transform(polys, lambda c, s=(dx, dy): c + s) if (dx or dy) else polys
            hit = np.flatnonzero(shapely.intersects(moved, window))
            clipped = shapely.intersection(moved[hit], window)
            ok = (shapely.get_type_id(clipped) == 3) & (shapely.area(clipped) > 0)
            whole = np.abs(shapely.area(clipped) - area[hit]) <= 1e-12 * area[hit]
            # a polygon inside the window keeps its own corners (no re-noding by GEOS)
            out_poly.append(np.where(whole, moved[hit], clipped)[ok])
            out_src.append(src[hit][ok])
            out_frame.append(~whole[ok])
    from ._index import offsets_from_counts

    out_poly = np.concatenate(out_poly)
    xy, idx = shapely.get_coordinates(shapely.get_exterior_ring(out_poly), return_index=True)
    counts = np.bincount(idx, minlength=out_poly.size)
    last = np.cumsum(counts) - 1                               # drop each ring's closing point
    keep = np.ones(len(xy), dtype=bool)
    keep[last] = False
    coords, out_n = xy[keep], counts - 1
    out_src, out_frame = np.concatenate(out_src), np.concatenate(out_frame)
    return Section(coords, offsets_from_counts(out_n), out_src.astype(np.int64), out_frame.astype(bool),
                   np.array([0.0, 0.0, z]), plane_basis([0, 0, 1]), window)


def section_report(sec: Section, *, label: str = "", params=None, mode: str = "geometric",
                   straight_tol: float = 0.01):
    """A planar report of the section through :func:`mosaic2d.analyze_polygons`.

    ``straight_tol`` (degrees) defaults to 0.01, not the 15 used for photos:
    section polygons are exact, so any turn of the boundary is a corner.

    Interior polygons (not frame) give v̄; nodes, n̄ and p come from the noded map.
    The polygons' own corner count (all convex corners) is kept in
    ``extra["v_mean_corners"]`` as an independent check of v̄.
    """
    import shapely

    from mosaic2d import analyze_polygons

    window = sec.window
    if window is None:      # a bounded mosaic: the union of the section is its window
        window = shapely.union_all(sec.polygons())
    inner = ~sec.frame
    m = analyze_polygons(list(sec.polygons()), frame=window, mode=mode, straight_tol=straight_tol,
                         params=dict(params or {}))
    extra = {"v_mean_corners": float(sec.v[inner].mean()) if inner.any() else 0.0,
             "n_polygons": sec.n_polygons, "section": "planar section of a 3D mosaic"}
    return m.report(label=label, extra=extra)
