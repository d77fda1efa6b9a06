"""Crack photos, crack masks and fragment-label images → :class:`~mosaic2d.mosaic.PlanarMosaic`.

The pipeline: read → gray → segment (polarity, illumination, threshold, cleaning
scaled to the crack width) → Lee skeleton after edge-replication padding →
crack graph (merged junctions, pruned spurs, free tips) → cells between the
cracks → branch directions fitted over a few crack widths → corners by angle
through :func:`mosaic2d.from_wedges` (the one place the DESIGN.md definitions live).

Pixel (row, col) maps to geometry (x, y) = (col, H − 1 − row), y up, in the
working resolution; ``scale`` says how it relates to the input image.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from globalchart._checks import check_choice
from globalchart.errors import MosaicInputError, MosaicTypeError

from .cells_raster import cell_labels, cell_polygons, cell_table, wedge_cells
from .corners import DEFAULT_STRAIGHT_TOL, MODES
from .image_io import MAX_PIXELS, read_image, read_mask, to_gray
from .mosaic import PlanarMosaic, from_wedges
from .segment import clean_mask, crack_width, segment
from .skeleton import GRAPH_TOL, crack_graph, skeletonize_mask

__all__ = ["analyze_image", "analyze_mask", "analyze_labels", "ImageAnalysis", "PRESETS", "MIN_SIDE"]

#: Presets: working resolution (megapixels, None = as given), direction-fit length (crack widths),
#: upsampling of thin cracks, and bootstrap resamples.
PRESETS = {
    "fast": {"max_megapixels": 4.0, "fit_len": 2.5, "upsample_below": None, "bootstrap": 200},
    "balanced": {"max_megapixels": 16.0, "fit_len": 3.0, "upsample_below": None, "bootstrap": 1000},
    "accurate": {"max_megapixels": None, "fit_len": 4.0, "upsample_below": 3.0, "bootstrap": 2000},
}
#: Images with a side shorter than this (pixels) hold no measurable mosaic.
MIN_SIDE = 16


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

    def report(self, *, bootstrap: int | None = None, rng=None, label: str = "", params=None):
        """The DESIGN.md planar report (interior only) with segmentation and graph figures in ``extra``."""
        from globalchart import __version__

        t0 = time.perf_counter()
        nb = self.params.get("bootstrap", 0) if bootstrap is None else int(bootstrap)
        p = {**self.params, "bootstrap": nb, "seed": rng if isinstance(rng, (int, type(None))) else "generator",
             "version": __version__, **(params or {})}
        r = self.mosaic.report(bootstrap=nb, rng=rng, label=label, params=p, timings=dict(self.timings),
                               extra={"image": self.info}, warnings=list(self.warnings))
        extra = dict(r.extra)
        extra["v_difference"] = abs(r.v_mean - r.v_formula)
        timings = dict(r.timings)
        timings["report"] = round(time.perf_counter() - t0, 4)
        return r.replace(extra=extra, timings=timings)

    def polygons(self, ids=None):
        """Shapely polygons of the cells (geometry coordinates of the working resolution)."""
        return cell_polygons(self.labels, ids)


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
                               f"limit of {max_pixels / 1e6:.0f}; downscale it or raise max_pixels")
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
                  crack_width_px: float | None = None) -> ImageAnalysis:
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
    if mask:
        m = read_mask(arr)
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
        gray = to_gray(arr)
        if scale != 1.0:
            gray = _resample(gray, scale, binary=False)
        hint = None if crack_width_px is None else float(crack_width_px) * scale
        m, seg = segment(gray, cracks=cracks, threshold=threshold, width_hint=hint)
    up = cfg["upsample_below"]
    if up and seg["crack_width"] < up and h * w * 4 <= max_pixels:
        scale *= 2.0
        m = _resample(m, 2.0, binary=True)
        gray = None if gray is None else _resample(gray, 2.0, binary=False)
        seg["crack_width"] = round(crack_width(m), 3)
    timings["segment"] = time.perf_counter() - t1
    res = analyze_mask(m, straight_tol=straight_tol, mode=mode, width=seg["crack_width"],
                       fit_len=cfg["fit_len"], _timings=timings)
    res.gray = gray
    res.scale = scale
    res.info = {"file": name, "shape": [int(h), int(w)], "scale": scale, "segmentation": seg, **res.info}
    res.params.update({"preset": preset, "cracks": cracks, "threshold": threshold, "mask_input": bool(mask),
                       "max_pixels": int(max_pixels), "bootstrap": cfg["bootstrap"],
                       "crack_width_px": crack_width_px})
    return res


def analyze_mask(mask, *, straight_tol: float = DEFAULT_STRAIGHT_TOL, mode: str = "geometric",
                 width: float | None = None, fit_len: float = GRAPH_TOL["fit_len"], outside=None,
                 _timings=None) -> ImageAnalysis:
    """Analyze a boolean crack mask (True on cracks) already at working resolution.

    ``outside`` (bool mask, optional) marks pixels outside the mapped area: cells
    reaching into it are frame cells, and nodes in or next to it frame nodes.
    """
    import cv2

    check_choice(mode, MODES, "mode")
    m = np.asarray(mask, dtype=bool)
    _check_size(m.shape)
    timings = dict(_timings or {})
    wid = crack_width(m) if width is None else float(width)
    t = time.perf_counter()
    pad = int(np.ceil(2 * wid)) + 2
    skel = skeletonize_mask(m, pad=pad)
    timings["skeleton"] = time.perf_counter() - t
    t = time.perf_counter()
    dt = cv2.distanceTransform(np.pad(m.astype(np.uint8), 1, mode="edge"), cv2.DIST_L2, 5)[1:-1, 1:-1]
    tol = {"fit_len": float(fit_len)}
    g = crack_graph(skel, wid, dt=dt, tol=tol)
    timings["graph"] = time.perf_counter() - t
    t = time.perf_counter()
    labels, n_cells = cell_labels(g.skel)
    cells = cell_table(labels, n_cells)
    node_frame = g.node_frame.copy()
    if outside is not None:
        out = np.asarray(outside, dtype=bool)
        if out.shape != m.shape:
            raise MosaicTypeError(f"outside has shape {out.shape}, the mask {m.shape}")
        r, c = np.nonzero(labels)
        hit = np.unique(labels[r, c][out[r, c]]) - 1
        cells["frame"][hit] = True
        near = cv2.dilate(out.astype(np.uint8), np.ones((3, 3), np.uint8), iterations=int(np.ceil(wid)) + 1) > 0
        nr = np.clip(np.round(g.node_rc[:, 0]).astype(int), 0, m.shape[0] - 1)
        nc = np.clip(np.round(g.node_rc[:, 1]).astype(int), 0, m.shape[1] - 1)
        node_frame |= near[nr, nc]
    timings["cells"] = time.perf_counter() - t
    t = time.perf_counter()
    probe = (GRAPH_TOL["fit_inner"] + fit_len) * wid + 2 * wid + 3
    bcell = wedge_cells(labels, g.node_rc, g.branch_node, g.branch_angle, max_dist=probe)
    H = m.shape[0]
    xy = np.column_stack([g.node_rc[:, 1], (H - 1) - g.node_rc[:, 0]])
    params = {"crack_width_measured": round(wid, 3), "graph_tol": {**GRAPH_TOL, **tol},
              "merge_len_px": g.stats["merge_len_px"], "fit_radius_px": g.stats["fit_radius_px"]}
    mos = from_wedges(xy, g.branch_node, g.branch_angle, bcell, n_cells=n_cells, node_frame=node_frame,
                      cell_frame=cells.pop("frame"), cell_columns=cells, mode=mode,
                      straight_tol=straight_tol, params=params)
    timings["corners"] = time.perf_counter() - t
    inner_nodes = mos.interior_nodes
    if not inner_nodes.any() and not mos.interior_cells.any():
        raise MosaicInputError("no crack network: the cracks never meet inside the image (a single crack "
                               "or unconnected ones), so there is no node or cell to measure")
    warnings = []
    v_in = mos.cells["v"][mos.interior_cells]
    if v_in.size and np.any(v_in < 3):
        warnings.append(f"{int(np.sum(v_in < 3))} interior cell(s) have fewer than 3 corners (curved or "
                        "incomplete cracks)")
    if g.stats["free_tips"]:
        warnings.append(f"{g.stats['free_tips']} free crack tip(s) (dangling ends) found; they are not "
                        "mosaic nodes")
    info = {"graph": g.stats}
    return ImageAnalysis(mosaic=mos, mask=m, graph=g, labels=labels, scale=1.0, info=info,
                         params={"straight_tol": float(straight_tol), "mode": mode, "fit_len": float(fit_len)},
                         timings={k: round(v, 4) for k, v in timings.items()}, warnings=warnings)


def analyze_labels(labels, *, straight_tol: float = DEFAULT_STRAIGHT_TOL, mode: str = "geometric",
                   outside=None, fit_len: float = GRAPH_TOL["fit_len"]) -> PlanarMosaic:
    """Planar mosaic of a fragment-label image (integer labels, 0 = crack or background).

    The crack network is every 0 pixel plus the boundary between two different
    labels that touch; from there the image pipeline runs as for a crack mask.
    Each cell gets the fragment ``label`` it overlaps most. ``outside`` (bool)
    marks pixels beyond the mapped area (e.g. empty space around a DEM sample):
    cells touching it are frame cells.

    Parameters
    ----------
    labels : (H, W) array_like of int
    straight_tol : float
    mode : {"geometric", "topological"}
    outside : (H, W) array_like of bool, optional

    Returns
    -------
    PlanarMosaic
        Node and cell tables; ``.report()`` for n̄, v̄, p.

    Examples
    --------
    Four square fragments meeting at an X:

    >>> lab = np.ones((60, 60), int); lab[:30, 30:] = 2; lab[30:, :30] = 3; lab[30:, 30:] = 4
    >>> m = analyze_labels(lab)
    >>> m.nodes["kind"][m.interior_nodes].tolist(), m.cells["label"].tolist()
    (['X'], [1, 2, 3, 4])
    """
    lab = np.asarray(labels)
    if lab.ndim != 2 or not np.issubdtype(lab.dtype, np.integer):
        raise MosaicTypeError(f"labels must be a 2D integer array; got {lab.dtype} of shape {lab.shape}")
    _check_size(lab.shape)
    crack = lab == 0
    crack[:, 1:] |= lab[:, 1:] != lab[:, :-1]
    crack[1:, :] |= lab[1:, :] != lab[:-1, :]
    if not crack.any():
        raise MosaicInputError("the label image has a single fragment and no cracks")
    res = analyze_mask(crack, straight_tol=straight_tol, mode=mode, outside=outside, fit_len=fit_len)
    mos = res.mosaic
    cl = res.labels
    r, c = np.nonzero((cl > 0) & (lab > 0))
    cid = cl[r, c].astype(np.int64) - 1
    fl = lab[r, c].astype(np.int64)
    n = mos.cells["v"].size
    best = np.zeros(n, dtype=np.int64)
    if cid.size:
        key, cnt = np.unique(np.column_stack([cid, fl]), axis=0, return_counts=True)
        o = np.lexsort((cnt, key[:, 0]))  # per cell, the largest count last
        key = key[o]
        last = np.r_[key[1:, 0] != key[:-1, 0], True]
        best[key[last, 0]] = key[last, 1]
    cells = dict(mos.cells)
    cells["label"] = best
    return PlanarMosaic(nodes=mos.nodes, cells=cells, mode=mos.mode, straight_tol=mos.straight_tol,
                        params={**mos.params, "source": "labels"})
