"""The straight-crack reader's mosaic: the cracks of :mod:`mosaic2d._lines` noded as a traced map.

Private to :mod:`mosaic2d.image` (``reader="lines"``, and ``"auto"`` where crossings abound).
"""

from __future__ import annotations

import numpy as np

from ._lines import LINE_TOL, straight_cracks


def lines_mosaic(graph, mask, width: float, *, mode: str, straight_tol: float, tol: dict | None = None):
    """The planar mosaic of a crack graph's straight cracks (module docstring).

    Returns (mosaic, labels, traces, stats): the :class:`~mosaic2d.mosaic.PlanarMosaic` from
    the noded cracks, the cells rasterized as a label image (cell k is k + 1, 0 on no cell) for
    the overlay, the cracks as (k, 2) arrays and the reader's figures.
    """
    import cv2
    import shapely

    from .vector import _traces

    t = {**LINE_TOL, **(tol or {})}
    traces, stats = straight_cracks(graph, mask, width, straight_tol=straight_tol, tol=t)
    H, W = mask.shape
    if not traces:
        from globalchart.errors import MosaicInputError

        raise MosaicInputError("no crack network: no straight crack was found in the image")
    area = shapely.box(-0.5, -0.5, W - 0.5, H - 0.5)
    mos, geom, vstats, _ = _traces(shapely.linestrings(traces) if len(traces) > 1 else [shapely.LineString(traces[0])],
                                   area=area, snap=t["snap"], mode=mode, straight_tol=straight_tol, move_ends=False,
                                   check_scale=False,   # its snap is half a pixel, not the user's
                                   params={"reader": "lines", "line_tol": t,
                                           "crack_width_measured": round(float(width), 3)})
    labels = np.zeros((H, W), np.int32)
    ox, oy = geom["origin"]
    for k, cell in enumerate(geom["cells"]):
        ring = np.asarray(cell.exterior.coords) + (ox, oy)
        pts = np.column_stack([ring[:, 0], (H - 1) - ring[:, 1]])
        cv2.fillPoly(labels, [np.round(pts).astype(np.int32)], int(k + 1))
    stats.update({k: v for k, v in vstats.items() if k.startswith("n_")})
    return mos, labels, traces, stats


def read_lines(m, g, wid, mode, straight_tol, fit_len, convex, timings):
    """The ``reader="lines"`` :class:`~mosaic2d.image.ImageAnalysis` of a crack graph ``g`` of mask ``m``."""
    import time

    from .image import ImageAnalysis, _check_network, _few_corner_warnings, _tip_warnings

    t = time.perf_counter()
    mos, labels, traces, stats = lines_mosaic(g, m, wid, mode=mode, straight_tol=straight_tol)
    timings["lines"] = time.perf_counter() - t
    g.stats["lines"] = stats
    warnings = _few_corner_warnings(mos) + _tip_warnings(g)
    _check_network(mos)
    return ImageAnalysis(mosaic=mos, mask=m, graph=g, labels=labels, scale=1.0,
                         info={"graph": g.stats, "reader": {"asked": "lines", "chosen": "lines"}},
                         params={"straight_tol": float(straight_tol), "mode": mode, "fit_len": float(fit_len),
                                 "convex": bool(convex), "reader": "lines"},
                         timings={k: round(v, 4) for k, v in timings.items()}, warnings=warnings, traces=traces)
