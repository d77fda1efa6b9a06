"""Synthetic planar mosaics with exact truth, and their rendering as crack images.

Each generator returns a :class:`Synthetic`: the crack lines (for drawing), the
cells as conforming polygons (every junction is a vertex of every cell touching
it, T junctions included as 180° vertices), and ``truth()``, the
:class:`~mosaic2d.mosaic.PlanarMosaic` built from the polygons' exact vertex
angles through :func:`mosaic2d.from_wedges`: truth from the geometry, never
from the image. Coordinates are (x, y) with y up, in units; the frame is
``[0, width] × [0, height]``. :func:`render` draws the cracks at a chosen
resolution, line width, blur, noise, texture and uneven light.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from globalchart._checks import check_choice

from .corners import DEFAULT_STRAIGHT_TOL
from .mosaic import PlanarMosaic, from_wedges

__all__ = ["Synthetic", "truth_from_polygons", "voronoi", "poisson_lines", "breakup", "bricks",
           "lattice", "square_lattice", "render", "LATTICES"]

#: Lattice names (SI Fig. S3 patterns 1–7 of the paper) → pattern id in globalchart.reference.PATTERNS_2D.
LATTICES = {"hexagonal": 1, "mixed hexagonal/square": 2, "square": 3, "hexagonal/triangular": 4,
            "triangular": 5, "brick": 6, "irregular triangular": 7}


@dataclass
class Synthetic:
    """A synthetic mosaic: crack lines, conforming cell polygons, frame size, lattice period if any."""

    lines: list
    polygons: list
    width: float
    height: float
    period: tuple | None = None
    meta: dict = field(default_factory=dict)

    def truth(self, *, straight_tol: float = DEFAULT_STRAIGHT_TOL, mode: str = "geometric") -> PlanarMosaic:
        """The exact mosaic, from the polygon vertices."""
        return truth_from_polygons(self.polygons, straight_tol=straight_tol, mode=mode)


def truth_from_polygons(polygons, *, straight_tol: float = DEFAULT_STRAIGHT_TOL, mode: str = "geometric",
                        decimals: int = 7) -> PlanarMosaic:
    """Exact :class:`PlanarMosaic` of a conforming polygon tiling.

    At every vertex of every counter-clockwise polygon the cell's wedge runs from
    the edge to the next vertex, counter-clockwise, to the edge from the previous
    one; so each directed edge is a branch end with its cell on the left. Edges
    with no cell on one side (the frame) get -1 there. Vertices are identified by
    rounding to ``decimals``.

    Examples
    --------
    Two unit squares side by side and a third on top of both (a T junction):

    >>> sq = lambda x, y, w: [(x, y), (x + w, y), (x + w, y + 1), (x, y + 1)]
    >>> top = [(0, 1), (1, 1), (2, 1), (2, 2), (0, 2)]
    >>> m = truth_from_polygons([sq(0, 0, 1), sq(1, 0, 1), top])
    >>> inner = m.nodes["is_node"] & ~m.nodes["frame"]
    >>> m.nodes["kind"][inner].tolist(), m.nodes["n"][inner].tolist(), m.cells["frame"].tolist()
    (['T'], [2], [True, True, True])
    """
    import shapely

    polys = []
    for p in polygons:
        g = p if isinstance(p, shapely.Polygon) else shapely.Polygon(p)
        g = shapely.orient_polygons(g) if hasattr(shapely, "orient_polygons") else shapely.geometry.polygon.orient(g)
        c = np.asarray(g.exterior.coords)[:-1]
        polys.append(c)
    counts = np.array([len(c) for c in polys])
    allv = np.concatenate(polys) if polys else np.zeros((0, 2))
    cell = np.repeat(np.arange(len(polys)), counts)
    keys = np.round(allv, decimals)
    uniq, node = np.unique(keys, axis=0, return_inverse=True)
    node = node.ravel()
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    pos = np.arange(allv.shape[0]) - np.repeat(start, counts)
    nxt = np.where(pos + 1 < np.repeat(counts, counts), np.arange(allv.shape[0]) + 1, np.repeat(start, counts))
    a, b = node, node[nxt]
    nn = uniq.shape[0]
    fwd = a.astype(np.int64) * nn + b
    rev = b.astype(np.int64) * nn + a
    missing = ~np.isin(rev, fwd)
    bn = np.concatenate([a, b[missing]])
    tgt = np.concatenate([b, a[missing]])
    bc = np.concatenate([cell, np.full(int(missing.sum()), -1)])
    d = uniq[tgt] - uniq[bn]
    ang = np.arctan2(d[:, 1], d[:, 0])
    cell_frame = np.bincount(cell[missing], minlength=len(polys)) > 0
    sh = [shapely.Polygon(c) for c in polys]
    cols = {"area": shapely.area(sh), "perimeter": shapely.length(sh),
            "cx": shapely.get_x(shapely.centroid(sh)), "cy": shapely.get_y(shapely.centroid(sh))}
    return from_wedges(uniq, bn, ang, bc, n_cells=len(polys), cell_frame=cell_frame, cell_columns=cols,
                       mode=mode, straight_tol=straight_tol, params={"source": "synthetic polygons"})


def _from_lines(lines, width, height, *, period=None, meta=None) -> Synthetic:
    """Node the lines with the frame and polygonize them (the cells are then conforming)."""
    import shapely

    frame = shapely.box(0, 0, width, height)
    geoms = [shapely.LineString(l) for l in lines] + [frame.exterior]
    clipped = shapely.intersection(shapely.MultiLineString([np.asarray(g.coords) for g in geoms]), frame)
    noded = shapely.union_all([clipped])
    polys = [p for p in shapely.get_parts(shapely.polygonize(shapely.get_parts(noded))) if p.area > 1e-12]
    return Synthetic(lines=[np.asarray(l, float) for l in lines], polygons=polys, width=float(width),
                     height=float(height), period=period, meta=dict(meta or {}))


def voronoi(n_points: int, *, width: float = 1.0, height: float = 1.0, rng=None) -> Synthetic:
    """Poisson–Voronoi mosaic of ``n_points`` uniform seeds in the frame.

    In topological mode every Voronoi vertex is a Y; geometrically, vertices with
    an angle within θ_straight of 180° are T's.

    >>> s = voronoi(50, rng=0)
    >>> s.truth(mode="topological").report().p, s.truth().report().p < 1
    (1.0, True)
    """
    import shapely

    gen = np.random.default_rng(rng)
    pts = gen.uniform([0, 0], [width, height], size=(int(n_points), 2))
    frame = shapely.box(0, 0, width, height)
    cells = shapely.get_parts(shapely.voronoi_polygons(shapely.MultiPoint(pts), extend_to=frame))
    edges = shapely.union_all(shapely.intersection(shapely.boundary(cells), frame))
    lines = [np.asarray(g.coords) for g in shapely.get_parts(shapely.line_merge(edges))]
    return _from_lines(lines, width, height, meta={"model": "voronoi", "n_points": int(n_points)})


def poisson_lines(n_lines: int, *, width: float = 1.0, height: float = 1.0, rng=None) -> Synthetic:
    """Isotropic Poisson lines crossing the frame (the 2D cut model: X nodes, n̄ = v̄ = 4)."""
    gen = np.random.default_rng(rng)
    cx, cy, rad = width / 2, height / 2, np.hypot(width, height) / 2
    lines = []
    while len(lines) < n_lines:
        th = gen.uniform(0, np.pi)
        d = gen.uniform(-rad, rad)
        nx, ny = np.cos(th), np.sin(th)
        p0 = np.array([cx + d * nx, cy + d * ny])
        t = np.array([-ny, nx])
        seg = np.array([p0 - 2 * rad * t, p0 + 2 * rad * t])
        if _crosses_frame(seg, width, height):
            lines.append(seg)
    return _from_lines(lines, width, height, meta={"model": "poisson lines", "n_lines": int(n_lines)})


def _crosses_frame(seg, width, height) -> bool:
    import shapely

    return shapely.LineString(seg).intersects(shapely.box(0, 0, width, height).buffer(-1e-9))


def breakup(n_cells: int, *, width: float = 1.0, height: float = 1.0, jitter: float = 0.6,
            min_aspect_cut: bool = True, rng=None) -> Synthetic:
    """Binary breakup (2D break model): split cells one at a time by a chord ending on their sides.

    Each step picks a cell with probability proportional to its area and cuts it
    through a point near its centre, across its long axis (± ``jitter`` radians),
    so every cut ends in two T junctions. The result tends to [n̄, v̄] = [2, 4].
    """
    import shapely

    gen = np.random.default_rng(rng)
    cells = [shapely.box(0, 0, width, height)]
    chords = []
    while len(cells) < n_cells:
        areas = np.array([c.area for c in cells])
        i = int(gen.choice(len(cells), p=areas / areas.sum()))
        c = cells[i]
        xy = np.asarray(c.exterior.coords)[:-1]
        centred = xy - xy.mean(axis=0)
        _, _, vt = np.linalg.svd(centred, full_matrices=False)
        long_axis = np.arctan2(vt[0, 1], vt[0, 0])
        th = long_axis + np.pi / 2 + gen.uniform(-jitter, jitter)
        # cut through a uniform point of the cell's middle half along its long axis, so that
        # the T junctions of neighbouring cells do not pile up at the same spot
        proj = centred @ vt[0]
        ctr = np.asarray(c.centroid.coords[0]) + vt[0] * gen.uniform(proj.min(), proj.max()) * 0.5
        if not c.contains(shapely.Point(ctr)):
            ctr = np.asarray(c.centroid.coords[0])
        diam = 4 * np.sqrt(c.area) + c.length
        dvec = np.array([np.cos(th), np.sin(th)])
        line = shapely.LineString([ctr - diam * dvec, ctr + diam * dvec])
        chord = c.intersection(line)
        if chord.geom_type != "LineString" or chord.length < 1e-9:
            continue
        nrm = np.array([-dvec[1], dvec[0]])
        half = shapely.Polygon([ctr - diam * dvec, ctr + diam * dvec, ctr + diam * dvec + diam * nrm,
                                ctr - diam * dvec + diam * nrm])
        a, b = c.intersection(half), c.difference(half)
        if a.geom_type != "Polygon" or b.geom_type != "Polygon" or min(a.area, b.area) < 1e-9 * c.area:
            continue
        cells[i:i + 1] = [a, b]
        e = np.asarray(chord.coords)
        dd = (e[1] - e[0]) / np.linalg.norm(e[1] - e[0])
        chords.append(np.array([e[0] - 1e-9 * dd, e[1] + 1e-9 * dd]))  # cross the sides: noded exactly
    out = _from_lines(chords, width, height, meta={"model": "breakup", "n_cells": int(n_cells)})
    out.lines = [c for c in chords]
    return out


def bricks(nx: int, ny: int, *, length: float = 2.0, height: float = 1.0) -> Synthetic:
    """Running-bond brick wall: every interior node a T (pattern 6: n̄ = 2, v̄ = 4, p = 0)."""
    return lattice("brick", nx, ny, spacing=height, aspect=length / height)


def square_lattice(nx: int, ny: int, *, spacing: float = 1.0) -> Synthetic:
    """Square lattice of nx × ny cells (pattern 3)."""
    return lattice("square", nx, ny, spacing=spacing)


def lattice(name: str, nx: int, ny: int, *, spacing: float = 1.0, aspect: float = 2.0) -> Synthetic:
    """A periodic pattern of the paper (SI Fig. S3, patterns 1–7), about nx × ny periods.

    ``period`` of the result holds ``(origin, a1, a2)``: the nodes and cells whose
    positions fall in one period parallelogram reproduce the pattern's exact
    n̄, v̄, p (``globalchart.reference.PATTERNS_2D``).
    """
    from ._lattices import LATTICE_BUILDERS

    check_choice(name, tuple(LATTICES), "lattice")
    lines, w, h, period = LATTICE_BUILDERS[name](int(nx), int(ny), float(spacing), float(aspect))
    return _from_lines(lines, w, h, period=period, meta={"model": name, "pattern": LATTICES[name]})


def render(syn: Synthetic, *, px_per_unit: float, line_width: float = 3.0, blur: float = 0.0,
           noise: float = 0.0, texture: float = 0.0, uneven: float = 0.0, ground: float = 0.8,
           crack: float = 0.2, supersample: int = 4, rng=None) -> np.ndarray:
    """Draw the cracks as an 8-bit gray image (dark cracks on light ground).

    Parameters
    ----------
    px_per_unit : float
        Resolution: pixels per unit of the mosaic's coordinates.
    line_width : float
        Crack width in pixels.
    blur : float
        Gaussian blur sigma in pixels.
    noise : float
        Standard deviation of white noise (gray range 0..1).
    texture : float
        Amplitude of a smooth random ground texture (correlation ~ 4 crack widths).
    uneven : float
        Amplitude of a smooth illumination gradient across the image.
    rng : int or Generator, optional

    Pixel (row, col) shows the point x = (col + 0.5) / px_per_unit, y = height − (row + 0.5) / px_per_unit.
    """
    import cv2

    gen = np.random.default_rng(rng)
    s = float(px_per_unit)
    W, H = int(round(syn.width * s)), int(round(syn.height * s))
    ss = int(supersample)
    canvas = np.zeros((H * ss, W * ss), np.uint8)
    shift = 4
    thick = max(1, int(round(line_width * ss)))
    for line in syn.lines:
        pts = np.column_stack([line[:, 0] * s * ss - 0.5, (syn.height - line[:, 1]) * s * ss - 0.5])
        pts = np.round(pts * (1 << shift)).astype(np.int64)
        pts = np.clip(pts, -(1 << 28), 1 << 28).astype(np.int32)
        cv2.polylines(canvas, [pts.reshape(-1, 1, 2)], False, 255, thick, cv2.LINE_AA, shift)
    cov = cv2.resize(canvas.astype(np.float32) / 255.0, (W, H), interpolation=cv2.INTER_AREA)
    img = ground + (crack - ground) * cov
    if texture:
        tex = cv2.GaussianBlur(gen.normal(0, 1, (H, W)).astype(np.float32), (0, 0), 4 * line_width)
        img = img + texture * tex / max(float(tex.std()), 1e-9)
    if uneven:
        yy, xx = np.mgrid[0:H, 0:W].astype(np.float32)
        ang = gen.uniform(0, 2 * np.pi)
        ramp = (np.cos(ang) * xx / W + np.sin(ang) * yy / H)
        img = img * (1 - uneven * (ramp - ramp.min()) / max(float(np.ptp(ramp)), 1e-9))
    if blur:
        img = cv2.GaussianBlur(img.astype(np.float32), (0, 0), blur)
    if noise:
        img = img + gen.normal(0, noise, img.shape)
    return np.clip(np.round(img * 255), 0, 255).astype(np.uint8)
