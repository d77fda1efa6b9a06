"""Crack photos and crack masks → :class:`~mosaic2d.mosaic.PlanarMosaic`.

The pipeline: read → gray → segment (polarity, illumination, threshold, cleaning
scaled to the crack width) → Lee skeleton after edge-replication padding →
crack graph (merged junctions, pruned spurs, free tips) → cells between the
cracks → branch directions fitted over a few crack widths → corners by angle
through :func:`mosaic2d.from_wedges` (the one place the DESIGN.md definitions live).

Pixel (row, col) maps to geometry (x, y) = (col, H − 1 − row), y up. The rasters
(``mask``, ``labels``, ``gray``, ``graph``) are at the working resolution, ``scale``
times the input image's; the mosaic (its tables, cell areas and node positions) and
``polygons()`` are in the input image's pixels (:mod:`mosaic2d._input_pixels`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from globalchart._checks import check_bootstrap, check_choice
from globalchart.errors import MosaicInputError, MosaicTypeError, MosaicValueError

from ._edge_scale import edge_scale
from ._outside import transparent, margin, nodata
from ._input_pixels import mosaic_in_input_pixels, to_input, to_working
from .cells_raster import cell_labels_stats, cell_polygons, cell_table, wedge_cells
from .corners import DEFAULT_STRAIGHT_TOL, MODES
from .image_io import MAX_PIXELS, photo_mask_line, read_image, read_mask, to_gray
from .mosaic import PlanarMosaic, from_wedges
from .segment import clean_mask, crack_width, segment
from .skeleton import GRAPH_TOL, crack_graph, skeletonize_mask

__all__ = ["analyze_image", "analyze_mask", "ImageAnalysis", "PRESETS", "MIN_SIDE",
           "bootstrap_counts"]

#: Presets: working resolution (megapixels, None = as given), direction-fit length (crack widths),
#: upsampling of thin cracks, and bootstrap resamples.
PRESETS = {
    "fast": {"max_megapixels": 4.0, "fit_len": 2.5, "upsample_below": None, "bootstrap": 200},
    "balanced": {"max_megapixels": 16.0, "fit_len": 3.0, "upsample_below": 2.5, "bootstrap": 1000},
    "accurate": {"max_megapixels": None, "fit_len": 4.0, "upsample_below": 3.0, "bootstrap": 2000},
}
#: Images with a side shorter than this (pixels) hold no measurable mosaic.
MIN_SIDE = 16
#: Regions with fewer than 3 corners and an area below (SMALL_CELL · crack width)² are dropped
#: (stain or texture loops, not mosaic cells); they are flagged ``dropped`` (and ``frame``: excluded).
#: At 5 widths real cells of a synthetic breakup at 18 px per edge are dropped too (4 of 107, of
#: 110–200 px² with 3 px cracks, whose corners lie inside the direction-fit radius); at 3 widths
#: they are kept, but the craquelure photo then keeps 10 loops of 9–21 w² with 0–2 corners
#: (v̄ 1.8 instead of 3.1), so the rule stays at 5.
SMALL_CELL = 5.0
#: How corners are read: at the crack graph's junctions, from straight cracks noded exactly, or
#: either, by the share of interior junctions with four or more branches (crossings).
READERS = ("auto", "graph", "lines")
#: ``reader="auto"`` reads straight cracks when at least this share of the (at least 10) interior
#: junctions of the graph reading are crossings: 0.28–0.95 on Poisson-line renders at 20–94 px per
#: edge, ≤ 0.05 on Voronoi and breakup renders and on the mud-crack and craquelure photos.
AUTO_X_SHARE = 0.2


@dataclass
class ImageAnalysis:
    """Everything the image pipeline found: the mosaic and the rasters behind it."""

    mosaic: PlanarMosaic
    mask: np.ndarray
    graph: object
    labels: np.ndarray
    scale: float
    gray: np.ndarray | None = None
    info: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    traces: list | None = None   # reader "lines": the straight cracks, (k, 2) arrays in geometry (x, y)

    def report(self, *, bootstrap: int | None = None, rng=None, label: str = "", params=None):
        """The DESIGN.md planar report (interior only) with segmentation and graph figures in ``extra``."""
        from globalchart import __version__

        t0 = time.perf_counter()
        nb = self.params.get("bootstrap", 0) if bootstrap is None else int(bootstrap)
        p = {**self.params, "bootstrap": nb, "seed": rng if isinstance(rng, (int, type(None))) else "generator",
             "version": __version__, **(params or {})}
        m = self.mosaic
        inn, inc = m.interior_nodes, m.interior_cells
        iv = bootstrap_counts(m.nodes["n"][inn], m.nodes["regular"][inn], m.cells["v"][inc], n_boot=nb,
                              rng=rng) if nb else {}
        r = m.report(bootstrap=0, label=label, params=p, timings=dict(self.timings), intervals=iv,
                     extra={"image": self.info}, warnings=list(self.warnings))
        extra = dict(r.extra)
        extra["v_difference"] = abs(r.v_mean - r.v_formula)
        timings = dict(r.timings)
        timings["report"] = round(time.perf_counter() - t0, 4)
        return r.replace(extra=extra, timings=timings)

    def polygons(self, ids=None):
        """Shapely polygons of the cells, in the input image's pixels as the mosaic's tables are."""
        polys = cell_polygons(self.labels, ids)
        if self.scale == 1.0:
            return polys
        import shapely

        hw, hi = self.labels.shape[0], self.input_height
        return [shapely.transform(p, lambda c: np.column_stack(to_input(c[:, 0], c[:, 1], self.scale, hw, hi)))
                for p in polys]

    @property
    def input_height(self) -> int:
        """Height of the input image in pixels (the working raster's when not known)."""
        shape = self.info.get("shape")
        return int(shape[0]) if shape else int(self.labels.shape[0])

    def working_xy(self, x, y):
        """Input-image geometry (x, y), as in the mosaic's tables, on the working raster (``labels``)."""
        if self.scale == 1.0:
            return np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        return to_working(x, y, self.scale, self.labels.shape[0], self.input_height)


def bootstrap_counts(node_degrees, node_regular, cell_degrees, *, n_boot: int = 1000, rng=None,
                     level: float = 0.95) -> dict:
    """Percentile bootstrap intervals of n̄, v̄ and p, drawn as multinomial counts of the distinct values.

    Resampling N values with replacement is the same, in distribution, as drawing
    how many times each distinct value comes up from a multinomial; degrees take a
    handful of values, so this costs O(n_boot · K) instead of O(n_boot · N)
    (a 12-megapixel photo has ten thousand cells).

    >>> iv = bootstrap_counts([3, 3, 3, 2], [1, 1, 1, 0], [6, 5, 7], n_boot=200, rng=0)
    >>> iv["n_mean"][0] <= 2.75 <= iv["n_mean"][1] and iv["p"][0] <= 0.75 <= iv["p"][1]
    True
    """
    n_boot = check_bootstrap(n_boot, "n_boot")
    gen = np.random.default_rng(rng)
    lo, hi = 100 * (1 - level) / 2, 100 * (1 + level) / 2
    out = {}
    nd = np.asarray(node_degrees, dtype=np.int64)
    reg = np.asarray(node_regular, dtype=np.int64)
    cd = np.asarray(cell_degrees, dtype=np.int64)
    if nd.size:
        keys, cnt = np.unique(np.column_stack([nd, reg]), axis=0, return_counts=True)
        draws = gen.multinomial(nd.size, cnt / nd.size, size=n_boot)
        out["n_mean"] = np.percentile(draws @ keys[:, 0] / nd.size, [lo, hi]).tolist()
        out["p"] = np.percentile(draws @ keys[:, 1] / nd.size, [lo, hi]).tolist()
    if cd.size:
        vals, cnt = np.unique(cd, return_counts=True)
        draws = gen.multinomial(cd.size, cnt / cd.size, size=n_boot)
        out["v_mean"] = np.percentile(draws @ vals / cd.size, [lo, hi]).tolist()
    return out


def _preset(preset: str) -> dict:
    check_choice(preset, tuple(PRESETS), "preset")
    return dict(PRESETS[preset])


def _as_image(image, max_pixels):
    if isinstance(image, (str, Path)):
        return read_image(image, max_pixels=max_pixels), str(image)
    arr = np.asarray(image)
    if arr.ndim not in (2, 3):
        raise MosaicTypeError(f"an image must be a (H, W) or (H, W, C) array; got shape {arr.shape}")
    if arr.size == 0:
        raise MosaicInputError(f"the image has zero size {arr.shape}")
    if arr.shape[0] * arr.shape[1] > max_pixels:
        raise MosaicInputError(f"the image has {arr.shape[0] * arr.shape[1] / 1e6:.1f} megapixels, above the "
                               f"limit of {max_pixels / 1e6:g}; downscale it or raise the limit (--max-megapixels; "
                               "max_pixels in the API)")
    return arr, ""


def _check_size(shape):
    if min(shape[:2]) < MIN_SIDE:
        raise MosaicInputError(f"the image is {shape[1]}x{shape[0]} pixels: too small to hold a mosaic "
                               f"(each side needs at least {MIN_SIDE} pixels)")


def _resample(arr: np.ndarray, factor: float, *, binary: bool):
    import cv2

    h, w = arr.shape[:2]
    size = (max(1, int(round(w * factor))), max(1, int(round(h * factor))))
    if binary:
        out = cv2.resize(arr.astype(np.float32), size, interpolation=cv2.INTER_AREA if factor < 1
                         else cv2.INTER_LINEAR)
        return out > 0.5
    return cv2.resize(arr, size, interpolation=cv2.INTER_AREA if factor < 1 else cv2.INTER_LINEAR)


def analyze_image(image, *, mask: bool = False, cracks: str = "auto", threshold: str = "auto",
                  straight_tol: float = DEFAULT_STRAIGHT_TOL, mode: str = "geometric",
                  preset: str = "balanced", max_pixels: int = MAX_PIXELS,
                  crack_width_px: float | None = None, convex: bool = True,
                  reader: str = "auto") -> ImageAnalysis:
    """Analyze a crack photo (or, with ``mask=True``, a binary crack mask).

    Parameters
    ----------
    image : path or (H, W[, C]) ndarray
    mask : bool
        The image is already a crack mask (the minority value, or 1 in a 0/1 image, is crack).
    cracks : {"auto", "dark", "light"}
    threshold : {"auto", "global", "local"}
    straight_tol : float
        θ_straight in degrees.
    mode : {"geometric", "topological"}
    preset : {"fast", "balanced", "accurate"}
    max_pixels : int
        Refuse larger images (checked from the file header, before decoding).
    crack_width_px : float, optional
        Crack width in pixels, if known (else measured).
    convex : bool
        The convexity prior for edges too short to measure (shorter than ``convex_len`` crack
        widths, :data:`mosaic2d.skeleton.GRAPH_TOL`) between two junctions: such an edge takes the
        direction that keeps the four cells around it farthest from 180° at both ends, so two
        close Y's stay Y's (docs/images.md). ``False`` for mosaics whose cells need not be convex.
    reader : {"auto", "graph", "lines"}
        ``"graph"``: corners from the branch directions at each junction of the crack graph.
        ``"lines"``: for mosaics of straight cracks that run through their crossings (joint sets,
        line mosaics): the graph's straight cracks are fitted over their whole length, joined
        across the junction clusters that cut them, and noded exactly, so crossings a few pixels
        apart and the cells the cracks cover are recovered (:mod:`mosaic2d._lines`). ``"auto"``
        (default): ``"lines"`` when at least :data:`AUTO_X_SHARE` of the graph's interior
        junctions are crossings, else ``"graph"``; the choice is in ``info["reader"]``.

    Returns
    -------
    ImageAnalysis
        ``.mosaic`` (the :class:`PlanarMosaic`), ``.report(bootstrap=..., rng=...)``.

    Examples
    --------
    >>> from mosaic2d.synthetic import square_lattice, render
    >>> g = square_lattice(6, 6, spacing=1.0)
    >>> img = render(g, px_per_unit=24, line_width=3)
    >>> r = analyze_image(img).report(bootstrap=0)
    >>> r.n_mean, r.v_mean, r.p
    (4.0, 4.0, 1.0)
    """
    check_choice(mode, MODES, "mode")
    check_choice(reader, READERS, "reader")
    cfg = _preset(preset)
    t0 = time.perf_counter()
    arr, name = _as_image(image, max_pixels)
    _check_size(arr.shape)
    timings = {"read": time.perf_counter() - t0}
    t1 = time.perf_counter()
    scale = 1.0
    h, w = arr.shape[:2]
    if cfg["max_megapixels"] and h * w > cfg["max_megapixels"] * 1e6:
        scale = float(np.sqrt(cfg["max_megapixels"] * 1e6 / (h * w)))
    outside = None
    mask_warning = None
    if mask:
        m = read_mask(arr)
        mask_warning = photo_mask_line(arr)
        if scale != 1.0:
            m = _resample(m, scale, binary=True)
        if m.all():
            raise MosaicInputError("the mask is crack everywhere: nothing between the cracks")
        if not m.any():
            raise MosaicInputError("the mask has no crack pixels")
        frac = float(m.mean())
        if frac > 0.6:
            raise MosaicInputError(f"{100 * frac:.0f}% of the mask is crack: not a crack mask")
        wid = crack_width(m) if crack_width_px is None else float(crack_width_px) * scale
        m, specks, holes, hole_px = clean_mask(m, wid)
        seg = {"polarity": "mask", "threshold": "none", "crack_width": round(wid, 3), "specks_removed": specks,
               "holes_filled": holes, "hole_area_px": hole_px, "crack_fraction": round(float(m.mean()), 5)}
        gray = None
    else:
        # no-data pixels and a uniform margin are not the photographed surface: outside the map
        clear = transparent(np.asarray(arr))
        arr, bad = nodata(arr)
        edge = margin(arr)
        outside = bad if edge is None else edge if bad is None else bad | edge
        gray = to_gray(arr)
        if outside is not None:
            gray[outside] = np.median(gray[~outside])      # no step at the margin for the top-hat
            nod = "transparent" if clear is not None and bad is not None and not (bad & ~clear).any() else \
                "transparent or no-data" if clear is not None else "no-data"
            what = " and ".join(w for w, x in ((nod, bad), ("a uniform margin", edge)) if x is not None)
            warn_outside = (f"{100 * outside.mean():.1f}% of the image is {what}: read as outside the mapped "
                            "area (cells reaching it are frame cells)")
        if scale != 1.0:
            gray = _resample(gray, scale, binary=False)
            outside = None if outside is None else _resample(outside, scale, binary=True)
        hint = None if crack_width_px is None else float(crack_width_px) * scale
        try:
            m, seg = segment(gray, cracks=cracks, threshold=threshold, width_hint=hint)
        except MosaicInputError as exc:
            raise _with_polarity_hint(exc, cracks, mask) from None
        if outside is not None:
            # the outside's edge closes the cells against it, as the image's frame line does
            import cv2

            inside = cv2.dilate((~outside).astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
            m = (m & ~outside) | (outside & inside)
    up = cfg["upsample_below"]
    thin = bool(up) and seg["crack_width"] < up
    # the doubled image stays within the preset's working resolution and the pixel limit
    room = min(max_pixels, cfg["max_megapixels"] * 1e6 if cfg["max_megapixels"] else max_pixels)
    upsampled = thin and 4 * m.size <= room
    if upsampled:
        scale *= 2.0
        m = _resample(m, 2.0, binary=True)
        gray = None if gray is None else _resample(gray, 2.0, binary=False)
        outside = None if outside is None else _resample(outside, 2.0, binary=True)
        # the width the user gave stays given (doubled with the image); else it is measured again
        seg["crack_width"] = round(float(crack_width_px) * scale if crack_width_px is not None else crack_width(m), 3)
    timings["segment"] = time.perf_counter() - t1
    if outside is not None and reader == "lines":
        raise MosaicInputError("reader='lines' reads a whole rectangular image; this one has no-data or a "
                               "uniform margin: crop it, or use the graph reader")
    try:
        res = analyze_mask(m, straight_tol=straight_tol, mode=mode, width=seg["crack_width"],
                           fit_len=cfg["fit_len"], convex=convex, reader=reader, _timings=timings,
                           outside=outside)
    except MosaicInputError as exc:
        raise _with_polarity_hint(exc, cracks, mask) from None
    if outside is not None:
        seg["outside_fraction"] = round(float(outside.mean()), 5)
        res.warnings.append(warn_outside)
    if mask_warning:
        res.warnings.append(mask_warning)
    edges, short = edge_scale(res, seg["crack_width"], scale)
    if edges:
        seg.update(edges)
    if short:
        res.warnings.append(short)
    if thin and not upsampled:
        res.warnings.append(f"cracks are {seg['crack_width']:.1f} px wide and the image is too large to read at "
                            f"twice the resolution within {room / 1e6:.0f} MP: corners are less accurate "
                            f"below {up} px ("
                            + ("raise --max-megapixels" if preset == "accurate" else "--preset accurate")
                            + " to read it at twice the resolution)")
    res.gray = gray
    res.scale = scale
    # the tables, areas and positions a user reads against the photo: in its own pixels
    res.mosaic = mosaic_in_input_pixels(res.mosaic, scale, m.shape[0], int(h))
    res.info = {"file": name, "shape": [int(h), int(w)], "scale": scale, "segmentation": seg, **res.info}
    res.params.update({"preset": preset, "cracks": cracks, "threshold": threshold, "mask_input": bool(mask),
                       "max_pixels": int(max_pixels), "bootstrap": cfg["bootstrap"],
                       "crack_width_px": crack_width_px, "upsampled": bool(upsampled)})
    return res


def analyze_mask(mask, *, straight_tol: float = DEFAULT_STRAIGHT_TOL, mode: str = "geometric",
                 width: float | None = None, fit_len: float = GRAPH_TOL["fit_len"], outside=None,
                 convex: bool = True, reader: str = "graph", _timings=None) -> ImageAnalysis:
    """Analyze a boolean crack mask (True on cracks) already at working resolution.

    ``outside`` (bool mask, optional) marks pixels outside the mapped area: cells
    reaching into it are frame cells, and nodes in or next to it frame nodes.
    ``convex``: the convexity prior for unmeasurably short edges; ``reader``: how corners are
    read (both as in :func:`analyze_image`).
    """
    import cv2

    check_choice(mode, MODES, "mode")
    check_choice(reader, READERS, "reader")
    if reader == "lines" and outside is not None:
        raise MosaicValueError("reader='lines' reads a rectangular image only; use reader='graph' with outside")
    m = np.asarray(mask, dtype=bool)
    _check_size(m.shape)
    if outside is not None:
        outside = np.asarray(outside, dtype=bool)
        if outside.shape != m.shape:
            raise MosaicTypeError(f"outside has shape {outside.shape}, the mask {m.shape}")
    timings = dict(_timings or {})
    wid = crack_width(m) if width is None else float(width)
    t = time.perf_counter()
    pad = int(np.ceil(2 * wid)) + 2
    skel = skeletonize_mask(m, pad=pad)
    timings["skeleton"] = time.perf_counter() - t
    t = time.perf_counter()
    dt = cv2.distanceTransform(np.pad(m.astype(np.uint8), 1, mode="edge"), cv2.DIST_L2, 5)[1:-1, 1:-1]
    tol = {"fit_len": float(fit_len), "convex_len": GRAPH_TOL["convex_len"] if convex else 0.0}
    g = crack_graph(skel, wid, dt=dt, tol=tol, straight_tol=straight_tol, outside=outside)
    timings["graph"] = time.perf_counter() - t
    if reader == "lines":
        from ._lines_mosaic import read_lines

        return read_lines(m, g, wid, mode, straight_tol, fit_len, convex, timings)
    t = time.perf_counter()
    labels, n_cells, c_area, c_cent = cell_labels_stats(g.skel)
    cells = cell_table(labels, n_cells, g.skel, area=c_area, centroid=c_cent)
    node_frame = g.node_frame.copy()
    if outside is not None:
        out = outside
        near = cv2.dilate(out.astype(np.uint8), np.ones((3, 3), np.uint8), iterations=int(np.ceil(wid)) + 1) > 0
        # cells reaching into the outside, or lying against it across a crack, are frame cells
        r, c = np.nonzero(labels)
        hit = np.unique(labels[r, c][near[r, c]]) - 1
        cells["frame"][hit] = True
        nr = np.clip(np.round(g.node_rc[:, 0]).astype(int), 0, m.shape[0] - 1)
        nc = np.clip(np.round(g.node_rc[:, 1]).astype(int), 0, m.shape[1] - 1)
        node_frame |= near[nr, nc]
    timings["cells"] = time.perf_counter() - t
    t = time.perf_counter()
    probe = (GRAPH_TOL["fit_inner"] + fit_len) * wid + 2 * wid + 3
    # vote on circles a little beyond the junction's own pixels
    vote_r = np.clip(g.node_rad + 0.75 * wid + 1, 2.0, 4 * wid + 2)
    bcell = wedge_cells(labels, g.node_px, g.branch_node, g.branch_angle, max_dist=probe, radius=vote_r,
                        crack_width=wid, node_reach=g.node_rad)
    bnode, bangle, bcell, n_dangling = _drop_dangling(g.branch_node, g.branch_angle, bcell, len(g.node_rc))
    g.stats["dangling_branches"] = n_dangling
    H = m.shape[0]
    xy = np.column_stack([g.node_rc[:, 1], (H - 1) - g.node_rc[:, 0]])
    params = {"crack_width_measured": round(wid, 3), "graph_tol": {**GRAPH_TOL, **tol},
              "merge_len_px": g.stats["merge_len_px"], "fit_radius_px": g.stats["fit_radius_px"]}
    mos = from_wedges(xy, bnode, bangle, bcell, n_cells=n_cells, node_frame=node_frame,
                      cell_frame=cells.pop("frame"), cell_columns=cells, mode=mode,
                      straight_tol=straight_tol, params=params)
    # regions with fewer than three corners and smaller than a few crack widths across are loops
    # of stains or texture, not cells of a convex mosaic: excluded from the means (and counted)
    small = (mos.cells["v"] < 3) & (mos.cells["area"] < (SMALL_CELL * wid) ** 2) & ~mos.cells["frame"]
    if mode == "geometric" and small.any():
        cells2 = dict(mos.cells)
        cells2["dropped"] = small
        cells2["frame"] = mos.cells["frame"] | small
        mos = PlanarMosaic(nodes=mos.nodes, cells=cells2, mode=mos.mode, straight_tol=mos.straight_tol,
                           params=mos.params)
    g.stats["small_cells_dropped"] = int(small.sum()) if mode == "geometric" else 0
    g.stats["small_cell_px"] = round(float((SMALL_CELL * wid) ** 2), 1)
    timings["corners"] = time.perf_counter() - t
    inner_nodes = mos.interior_nodes
    x_share = float(np.mean(mos.nodes["n_branches"][inner_nodes] >= 4)) if inner_nodes.any() else 0.0
    if reader == "auto" and outside is None and inner_nodes.sum() >= 10 and x_share >= AUTO_X_SHARE:
        from ._lines_mosaic import read_lines

        res = read_lines(m, g, wid, mode, straight_tol, fit_len, convex, timings)
        res.info["reader"] = {"asked": "auto", "chosen": "lines", "x_share": round(x_share, 3)}
        return res
    _check_network(mos)
    warnings = _few_corner_warnings(mos) + _tip_warnings(g)
    info = {"graph": g.stats, "reader": {"asked": reader, "chosen": "graph", "x_share": round(x_share, 3)}}
    return ImageAnalysis(mosaic=mos, mask=m, graph=g, labels=labels, scale=1.0, info=info,
                         params={"straight_tol": float(straight_tol), "mode": mode, "fit_len": float(fit_len),
                                 "convex": bool(convex), "reader": "graph"},
                         timings={k: round(v, 4) for k, v in timings.items()}, warnings=warnings)


def _check_network(mos) -> None:
    """One clear line when the mosaic has neither an interior node nor an interior cell."""
    if not mos.interior_nodes.any() and not mos.interior_cells.any():
        raise MosaicInputError("no crack network: the cracks never meet inside the image (a single crack "
                               "or unconnected ones), so there is no node or cell to measure")


def _with_polarity_hint(exc, cracks: str, mask: bool):
    """``exc``, told of a forced polarity when it found no cracks or no network: read on the photo's
    ground, the texture's specks never meet."""
    if mask or cracks == "auto" or not str(exc).startswith(("no crack", "no cracks")):
        return exc
    other = "dark" if cracks == "light" else "light"
    return MosaicInputError(f"{exc}; --cracks {cracks} was given: if the photo's cracks are {other}, "
                            f"--cracks auto (or {other}) reads them")


def _few_corner_warnings(mos) -> list:
    """The note on interior cells of fewer than 3 corners (either reader)."""
    v_in = mos.cells["v"][mos.interior_cells]
    k = int(np.sum(v_in < 3)) if v_in.size else 0
    return [f"{k} interior cell(s) have fewer than 3 corners (curved or incomplete cracks)"] if k else []


def _tip_warnings(g) -> list:
    n = g.stats["free_tips"]
    return [f"{n} free crack tip(s) (dangling ends) found; they are not mosaic nodes"] if n else []


def _drop_dangling(bnode, bangle, bcell, n_nodes):
    """Leave out, at junctions, branches with the same cell on both sides.

    Such a branch is a crack that ends inside a cell (or a stain's scribble): it
    separates nothing, so cells do not meet there and its wedges are no corners.
    A junction left with two branches becomes a kink, with none it disappears.
    Free tips keep their one branch (they are reported).
    """
    from .corners import wedges

    first, second, _, wnode = wedges(bnode, bangle, n_nodes)
    cw_cell = np.empty_like(bcell)
    cw_cell[second] = bcell[first]  # the wedge before a branch (clockwise side) is its predecessor's
    deg = np.bincount(bnode, minlength=n_nodes)
    drop = (bcell >= 0) & (cw_cell == bcell) & (deg[bnode] >= 3)
    keep = ~drop
    return bnode[keep], bangle[keep], bcell[keep], int(drop.sum())
