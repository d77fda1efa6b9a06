"""Fragments (connected components of the intact-bond graph) and their label images.

A fragment-label image maps every pixel to the fragment of the nearest
particle centre (periodic), so fragments are unions of the particles'
Voronoi cells and cracks lie where neighbouring pixels differ. Debris
(fragments of fewer than ``min_fragment`` particles) is left out: its pixels
go to the nearest particle of a real fragment, as a crack of zero width would.

Image axes: row r, column c; the pixel (r, c) of a section lies at plane
coordinates (u, v) = ((c + ½) h, (H − r − ½) h), y up — :func:`pixel_centres`
is the one place this conversion happens.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from globalchart.errors import MosaicValueError

__all__ = ["fragment_labels", "fragment_sizes", "pixel_centres", "label_image", "section_image"]

#: Pixel size of the label images, in particle diameters (≈ 1).
DEFAULT_PIXEL = 0.25


def fragment_labels(n: int, i, j) -> np.ndarray:
    """Fragment label (0 … K−1) of each of ``n`` particles joined by the bonds ``(i, j)``.

    Labels are ordered by decreasing fragment size (ties by lowest particle index).

    >>> fragment_labels(5, [0, 1, 3], [1, 2, 4]).tolist()
    [0, 0, 0, 1, 1]
    """
    i = np.asarray(i, dtype=np.int64)
    j = np.asarray(j, dtype=np.int64)
    graph = coo_matrix((np.ones(i.size), (i, j)), shape=(n, n))
    _, lab = connected_components(graph, directed=False)
    sizes = np.bincount(lab)
    _, first = np.unique(lab, return_index=True)
    order = np.lexsort((first, -sizes))
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    return rank[lab]


def fragment_sizes(labels) -> np.ndarray:
    """Particles per fragment."""
    return np.bincount(np.asarray(labels, dtype=np.int64))


def pixel_centres(shape, pixel: float) -> tuple[np.ndarray, np.ndarray]:
    """Plane coordinates (u, v) of the pixel centres of an image (y up, row 0 at the top)."""
    h, w = shape
    u = (np.arange(w) + 0.5) * pixel
    v = (h - np.arange(h) - 0.5) * pixel
    return np.meshgrid(u, v)


def _keep(labels, min_fragment):
    sizes = fragment_sizes(labels)
    keep = sizes[labels] >= min_fragment
    if not np.any(keep):
        raise MosaicValueError(f"no fragment has {min_fragment} or more particles; nothing to draw")
    return keep


def _raster(x, box, labels, axes, fixed, *, pixel, min_fragment, margin, smooth=0):
    """Label image over the plane spanned by ``axes`` (a, b), the other coordinate ``fixed``.

    The image covers [−m, L + m] along each axis (m = ``margin`` × L) through the
    periodic images, so fragments cut by the box edge are seen whole; returns the
    image and the pixel size along each axis and the margin in pixels.
    """
    a, b = axes
    keep = _keep(labels, min_fragment)
    na, nb = max(int(round(box[a] / pixel)), 1), max(int(round(box[b] / pixel)), 1)
    ha, hb = box[a] / na, box[b] / nb
    ma, mb = int(round(margin * na)), int(round(margin * nb))
    shape = (nb + 2 * mb, na + 2 * ma)
    u, v = pixel_centres(shape, 1.0)
    pts = np.empty((u.size, x.shape[1]))
    pts[:, a] = np.mod((u.ravel() - ma) * ha, box[a])
    pts[:, b] = np.mod((v.ravel() - mb) * hb, box[b])
    for axis, value in fixed.items():
        pts[:, axis] = value % box[axis]
    pts = np.minimum(pts, np.nextafter(box, 0))
    wrapped = np.minimum(np.mod(x[keep], box), np.nextafter(box, 0))
    _, nearest = cKDTree(wrapped, boxsize=box).query(pts)
    img = (labels[keep][nearest] + 1).reshape(shape).astype(np.int64)
    if smooth > 0:
        img = _majority(img, smooth)
    return img, (ha, hb), (ma, mb)


def _majority(img, radius_px: int):
    """Majority (mode) filter over a disc: smooths the particle-scale zig-zag of the fragment borders."""
    from skimage.filters.rank import majority
    from skimage.morphology import disk

    uniq, inv = np.unique(img, return_inverse=True)
    if uniq.size < 2 or uniq.size > 65535:
        return img
    small = inv.reshape(img.shape).astype(np.uint16)
    out = majority(small, disk(int(radius_px)))
    return uniq[out.astype(np.int64)]


def label_image(x, box, labels, *, pixel: float = DEFAULT_PIXEL, min_fragment: int = 3,
                margin: float = 0.0, smooth: float = 0.0) -> np.ndarray:
    """Fragment-label image (labels + 1, so 0 is free for cracks) of a 2D periodic sample.

    ``margin`` (a fraction of the box) extends the picture periodically on every side;
    ``smooth`` (diameters) is the radius of a majority filter that evens out the
    zig-zag of fragment borders around single particles.

    Examples
    --------
    Two halves of a strip of particles:

    >>> import numpy as np
    >>> x = np.array([[0.5, 0.5], [1.5, 0.5], [2.5, 0.5], [3.5, 0.5]])
    >>> img = label_image(x, np.array([4.0, 1.0]), np.array([0, 0, 1, 1]), pixel=0.5, min_fragment=1)
    >>> img.tolist()
    [[1, 1, 1, 1, 2, 2, 2, 2], [1, 1, 1, 1, 2, 2, 2, 2]]
    """
    box = np.asarray(box, dtype=float)
    if x.shape[1] != 2:
        raise MosaicValueError("label_image draws 2D samples; use section_image for 3D")
    return _raster(x, box, labels, (0, 1), {}, pixel=pixel, min_fragment=min_fragment, margin=margin,
                   smooth=int(round(smooth / pixel)))[0]


def section_image(x, box, labels, *, axis: int, offset: float, pixel: float = DEFAULT_PIXEL,
                  min_fragment: int = 3, margin: float = 0.0, smooth: float = 0.0) -> np.ndarray:
    """Fragment-label image of the plane ``x[axis] = offset`` through a 3D periodic sample.

    The image axes are the two other coordinates in cyclic order (axis 2 → (x, y),
    axis 0 → (y, z), axis 1 → (z, x)).
    """
    box = np.asarray(box, dtype=float)
    if x.shape[1] != 3:
        raise MosaicValueError("section_image cuts 3D samples")
    axes = ((axis + 1) % 3, (axis + 2) % 3)
    return _raster(x, box, labels, axes, {axis: offset}, pixel=pixel, min_fragment=min_fragment,
                   margin=margin, smooth=int(round(smooth / pixel)))[0]
