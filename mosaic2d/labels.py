"""Fragment-label images (DEM sections, segmented photos) → :class:`~mosaic2d.mosaic.PlanarMosaic`.

The crack network is drawn from the labels (every 0 pixel and the boundary between two touching
labels) and measured by the crack-mask pipeline of :mod:`mosaic2d.image`.
"""

from __future__ import annotations

import numpy as np

from globalchart.errors import MosaicInputError, MosaicTypeError

from .corners import DEFAULT_STRAIGHT_TOL
from .image import _check_size, analyze_mask
from .mosaic import PlanarMosaic
from .skeleton import GRAPH_TOL

__all__ = ["analyze_labels"]


def _outside_of_labels(zero: np.ndarray) -> np.ndarray:
    """Background of a label image: zero regions touching the border that are wide, not cracks.

    A crack is a few pixels wide; a zero region reaching the border whose inscribed
    radius exceeds 5 px and 2% of the image's shorter side is empty space around the sample.
    """
    import cv2

    if not zero.any():
        return np.zeros_like(zero)
    n, lab = cv2.connectedComponents(zero.view(np.uint8), connectivity=8)
    dt = cv2.distanceTransform(zero.view(np.uint8), cv2.DIST_L2, 3)
    border = np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))
    border = border[border > 0]
    out = np.zeros(n, bool)
    if border.size:
        from scipy import ndimage

        wide = np.asarray(ndimage.maximum(dt, lab, border)) > max(5.0, 0.02 * min(zero.shape))
        out[border[wide]] = True
    return out[lab]


def analyze_labels(labels, *, straight_tol: float = DEFAULT_STRAIGHT_TOL, mode: str = "geometric",
                   outside=None, fit_len: float = GRAPH_TOL["fit_len"]) -> PlanarMosaic:
    """Planar mosaic of a fragment-label image (integer labels, 0 = crack or background).

    The crack network is every 0 pixel plus the boundary between two different
    labels that touch; from there the image pipeline runs as for a crack mask.
    Each cell gets the fragment ``label`` it overlaps most. ``outside`` (bool)
    marks pixels beyond the mapped area (e.g. empty space around a DEM sample):
    cells touching it are frame cells. By default, zero regions that reach the
    image border and are much wider than the cracks are taken as outside.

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
    if outside is None:
        outside = _outside_of_labels(crack)
    else:
        outside = np.asarray(outside, dtype=bool)
    dx = lab[:, 1:] != lab[:, :-1]
    dy = lab[1:, :] != lab[:-1, :]
    crack[:, 1:] |= dx
    crack[1:, :] |= dy
    # against the outside the boundary pixel must lie on the fragment's side
    crack[:, :-1] |= dx & outside[:, 1:]
    crack[:-1, :] |= dy & outside[1:, :]
    crack &= ~outside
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
