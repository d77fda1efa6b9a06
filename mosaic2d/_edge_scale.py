"""How long the mosaic's edges are against its crack width (private to :mod:`mosaic2d.image`).

The image pipeline reads a junction from a few crack widths of each branch; an edge shorter
than that lies inside the junction's blob of crack, and its two junctions are read from each
other's pixels. So the accuracy of n̄, v̄ and p depends on the mean edge in crack widths, and
a user should be told when an image sits below the range where the benchmarks meet the
targets (bench/RESULTS.md, ``image_accuracy``, 3 px cracks, eleven draws each: Voronoi and
breakup mosaics meet all four on every draw at 8.8–9.2 crack widths per mean edge, on 9 and 11
at 8, on 8 and 8 at 6; Poisson lines need more, 10 of 15 at 10 widths, 13 of 15 at 16).

The mean edge is the crack network's length over its number of edges (the frame line
included in both, as the benchmarks' exact figure is): from the skeleton for the graph reader
(a digital line of random direction has 1.12 pixels of length per pixel, 4/π·asinh(1)), from
the fitted cracks for the straight-crack reader. On the benchmark renders it is within 2 %
of the exact figure for Voronoi and breakup mosaics; for Poisson lines read as straight cracks it
is 10–20 % long (crossings closer than a crack width are read as one node: fewer edges).
"""

from __future__ import annotations

import numpy as np

#: Length of a digital 8-connected line per pixel, averaged over directions: 4/π·asinh(1).
PIXEL_LENGTH = 4 / np.pi * np.arcsinh(1.0)
#: Below this many crack widths per mean edge the analysis warns (see the module docstring).
EDGE_WIDTHS_OK = 8.5
#: Below this many crack widths per edge no crack network is left: dithering, noise or texture
#: (the bundled mud photo is at 7.9, a web-palette dithered GIF of it at about 1).
EDGE_WIDTHS_NOISE = 2.5
#: ... or this many pixels per mean edge (the dithered GIF's "cracks" are under a pixel wide).
EDGE_PX_NOISE = 5.0
#: Cracks this thin (px) are likely as thin as the raster draws them: more pixels give more widths per edge.
THIN_PX = 4.0


def mean_edge(res) -> float | None:
    """Mean edge length of an :class:`~mosaic2d.image.ImageAnalysis`, in working-resolution pixels."""
    nb = np.asarray(res.mosaic.nodes["n_branches"])
    edges = nb[nb != 2].sum() / 2       # kinks split an edge in two without making a node
    if edges <= 0:
        return None
    H, W = res.mask.shape
    if res.traces is not None:          # straight cracks: their fitted length
        length = sum(float(np.hypot(*np.diff(t, axis=0).T).sum()) for t in res.traces)
    else:
        length = PIXEL_LENGTH * float(res.graph.skel[1:-1, 1:-1].sum())
    return (length + 2 * (H + W)) / edges


def edge_scale(res, width: float, scale: float = 1.0):
    """(info dict, warning or None) for the mean edge of ``res`` with cracks ``width`` px wide.

    ``res`` and ``width`` are at the working resolution, ``scale`` times the input image's;
    ``mean_edge_px`` is reported in the input image's pixels.
    """
    m = mean_edge(res)
    if m is None or width <= 0:
        return None, None
    k = m / width
    m = m / scale
    info = {"mean_edge_px": round(m, 2), "mean_edge_widths": round(k, 2)}
    if k >= EDGE_WIDTHS_OK:
        return info, None
    advice = (": a sharper image of higher resolution reads them better, as the cracks are only "
              f"{width:.1f} px wide" if width <= THIN_PX else "")
    if k < EDGE_WIDTHS_NOISE or m < EDGE_PX_NOISE:
        return info, (f"the mosaic's edges are {k:.1f} crack widths ({m:.0f} px) on average, shorter than any crack "
                      "network shows: the image is more likely dithered (a palette GIF), noise or texture than "
                      "cracks, and the numbers are not a mosaic's; give the photo itself, or a crack mask")
    return info, (f"the mosaic's edges are short against its cracks: {k:.1f} crack widths ({m:.0f} px) on "
                  f"average; below {EDGE_WIDTHS_OK:g} the junctions of short edges are misread more often "
                  "(synthetic mosaics at 6 widths: n̄ off by up to 0.15, p by up to 0.08, v̄ by up to 0.14; "
                  f"docs/images.md){advice}")
