"""What of a photo is not the photographed surface (private to :mod:`mosaic2d.image`).

Two kinds, both read as outside the mapped area (cells reaching them are frame cells, as at the
image's edge), so that they neither bias the interior statistics nor hide cracks:

- no-data pixels of GIS and drone exports: NaN or infinite, or a sentinel at or below
  :data:`NODATA_BELOW` (−9999, −32768, −3.4e38); they are filled with the median of the valid
  pixels before the gray levels are stretched, else one −9999 pixel flattens every crack;
- a uniform margin: a scanner's or a padded image's border, a microscope's round field of view,
  the fill a rotated (deskewed) photo gets at its corners. Pixels at the image's extreme value (0 or
  the maximum of its type; :data:`MARGIN_TOL`), surviving an opening of
  :data:`MARGIN_OPEN` px (thin saturated cracks do not), covering :data:`MARGIN_AREA` of the image,
  and lying along :data:`MARGIN_SIDE` of a whole side, around all four corners (a round field), or
  in four corner regions that together run along :data:`MARGIN_SIDE` of every side (a rotation's
  four triangles). An overexposed patch of the surface that reaches the frame, at one corner or
  along part of a side, is not a margin;
- transparent pixels (alpha under half) of an RGBA or grey+alpha image: the cut-out around a
  photographed sample. They are read as no-data.
"""

from __future__ import annotations

import numpy as np

NODATA_BELOW = -9999.0
MARGIN_SIDE = 0.9
MARGIN_OPEN = 5
MARGIN_AREA = 0.005
#: Tolerance of a margin's value, as a share of the image's range. Exact: 2 % (for a JPEG-saved
#: border's ringing) took the mud-crack photo's darkest cracks, joined to a rotation's black fill, for
#: margin, and left no crack network.
MARGIN_TOL = 0.0


def transparent(a: np.ndarray):
    """(H, W) bool of pixels under half opacity, for images with an alpha channel (2 or 4 channels)."""
    if a.ndim != 3 or a.shape[2] not in (2, 4) or a.dtype == bool:
        return None
    alpha = a[..., -1].astype(np.float64)
    top = float(np.iinfo(a.dtype).max) if np.issubdtype(a.dtype, np.integer) else 1.0
    clear = alpha < 0.5 * top
    return clear if clear.any() else None


def nodata(arr: np.ndarray):
    """(array with no-data pixels filled, (H, W) bool no-data mask or None)."""
    a = np.asarray(arr)
    clear = transparent(a)
    if clear is not None:
        if clear.all():
            from globalchart.errors import MosaicInputError

            raise MosaicInputError("every pixel of the image is transparent (alpha 0): nothing is photographed")
        out = a[..., :-1].copy()
        for c in range(out.shape[2]):
            ch = out[..., c]
            ch[clear] = np.median(ch[~clear])
        out, bad = nodata(out)
        return out, clear if bad is None else bad | clear
    if not np.issubdtype(a.dtype, np.floating) and not (np.issubdtype(a.dtype, np.signedinteger)):
        return a, None
    bad = ~np.isfinite(a) if np.issubdtype(a.dtype, np.floating) else np.zeros(a.shape, bool)
    bad |= np.less_equal(a, NODATA_BELOW, where=~bad, out=np.zeros(a.shape, bool))
    if a.ndim == 3:
        bad = bad.any(axis=2)
    if not bad.any():
        return a, None
    if bad.all():
        from globalchart.errors import MosaicInputError

        raise MosaicInputError("every pixel of the image is no-data (NaN, infinite or ≤ −9999)")
    out = a.astype(np.float64 if a.dtype.itemsize > 4 else np.float32, copy=True)
    if out.ndim == 3:
        for c in range(out.shape[2]):
            ch = out[..., c]
            ch[bad] = np.median(ch[~bad])
    else:
        out[bad] = np.median(out[~bad])
    return out, bad


def margin(arr: np.ndarray):
    """(H, W) bool mask of a uniform margin at the image's extreme value, or None."""
    import cv2

    a = np.asarray(arr)
    g = a if a.ndim == 2 else a[..., :3].mean(axis=2) if a.shape[2] >= 3 else a[..., 0]
    if np.issubdtype(a.dtype, np.integer):
        extremes = (0, int(np.iinfo(a.dtype).max))
        if a.dtype.itemsize > 2:
            extremes = (int(a.min()), int(a.max()))
    elif a.dtype == bool:
        return None
    else:
        extremes = (0.0, 1.0)
    found = None
    tol = MARGIN_TOL * (float(extremes[1]) - float(extremes[0]))
    gf = g.astype(np.float64)
    for e in extremes:
        cand = np.abs(gf - e) <= tol
        if cand.sum() < MARGIN_AREA * g.size:
            continue
        k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (MARGIN_OPEN, MARGIN_OPEN))
        opened = cv2.morphologyEx(cand.astype(np.uint8), cv2.MORPH_OPEN, k)
        n, lab = cv2.connectedComponents(opened, connectivity=8)
        if n <= 1:
            continue
        # a margin runs along a whole side (a scanner's or a padded border) or around every corner
        # (a round field of view); a saturated highlight touches the frame somewhere, not like that
        sides = (lab[0], lab[-1], lab[:, 0], lab[:, -1])
        along = np.zeros(n, bool)
        for edge in sides:
            along |= np.bincount(edge, minlength=n) >= MARGIN_SIDE * edge.size
        corners = np.zeros(n, np.int64)
        for c in (lab[0, 0], lab[0, -1], lab[-1, 0], lab[-1, -1]):
            corners[c] += 1
        area = np.bincount(lab.ravel(), minlength=n)
        keep = (along | (corners == 4)) & (area >= MARGIN_AREA * g.size)
        # a rotated photo's fill: a triangle at each corner, together along every side but for the
        # points where the photo's corners touch it (corner cells of a crack map leave most of each
        # side to the cells between them)
        at_corners = corners > 0
        at_corners[0] = False
        if int(corners[at_corners].sum()) == 4 and not keep[at_corners].any():
            union = at_corners[lab]
            if all(u.mean() >= MARGIN_SIDE for u in (union[0], union[-1], union[:, 0], union[:, -1])):
                keep |= at_corners
        keep[0] = False
        if keep.any():
            m = keep[lab]
            found = m if found is None else found | m
    return found
