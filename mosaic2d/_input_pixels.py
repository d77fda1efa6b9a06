"""Working resolution ↔ the input image's pixels (private to :mod:`mosaic2d.image`).

A photo is analysed at a working resolution (a preset's megapixel cap shrinks it, thin cracks
are read at twice the size), but a user reads the tables, the cell areas and the node
positions against the photo itself. So the mosaic an analysis returns is in the input image's
pixels: positions and lengths divided by the working scale s, areas by s². Pixel centres map as
``col_in = (col_w + 0.5) / s − 0.5`` (OpenCV's resize), rows alike, and geometry is
(x, y) = (col, H − 1 − row) in each image's own height.
"""

from __future__ import annotations

import numpy as np

from .mosaic import PlanarMosaic


def to_input(x, y, s: float, h_work: int, h_in: int):
    """Geometry (x, y) of the working image to that of the input image."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    row = (h_work - 1 - y + 0.5) / s - 0.5
    return (x + 0.5) / s - 0.5, h_in - 1 - row


def to_working(x, y, s: float, h_work: int, h_in: int):
    """Inverse of :func:`to_input`.

    >>> xi, yi = to_input([10.0], [3.0], 0.5, 50, 100)
    >>> [round(float(v[0]), 9) for v in to_working(xi, yi, 0.5, 50, 100)]
    [10.0, 3.0]
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    row = (h_in - 1 - y + 0.5) * s - 0.5
    return (x + 0.5) * s - 0.5, h_work - 1 - row


def mosaic_in_input_pixels(mos: PlanarMosaic, s: float, h_work: int, h_in: int) -> PlanarMosaic:
    """The mosaic with positions, lengths and areas in the input image's pixels."""
    if s == 1.0:
        return mos
    nodes, cells = dict(mos.nodes), dict(mos.cells)
    nodes["x"], nodes["y"] = to_input(nodes["x"], nodes["y"], s, h_work, h_in)
    if "cx" in cells and "cy" in cells:
        cells["cx"], cells["cy"] = to_input(cells["cx"], cells["cy"], s, h_work, h_in)
    if "area" in cells:
        cells["area"] = np.asarray(cells["area"], dtype=float) / s ** 2
    if "perimeter" in cells:
        cells["perimeter"] = np.asarray(cells["perimeter"], dtype=float) / s
    return PlanarMosaic(nodes=nodes, cells=cells, mode=mos.mode, straight_tol=mos.straight_tol,
                        params={**mos.params, "working_scale": s})
