"""Cells of a raster crack network: the regions between skeleton lines, their sizes and shapes.

Cells are the 4-connected components of the complement of the (8-connected)
skeleton including the frame line, so every cell is closed. Cell areas count
pixels (half of the crack width on each side goes to the cells); perimeters
count pixel edges along the boundary times π/4 (the Crofton correction for
boundaries of random orientation); centroids are in geometry (x, y), y up.
"""

from __future__ import annotations

import numpy as np

from .corners import wedges

__all__ = ["cell_labels", "cell_table", "wedge_cells", "cell_polygons"]


def cell_labels(skel: np.ndarray):
    """Label the cells: (H, W) int32 array, 0 on the skeleton, cells 1..M; returns (labels, M).

    >>> sk = np.zeros((7, 7), bool); sk[0] = sk[-1] = sk[:, 0] = sk[:, -1] = sk[:, 3] = True
    >>> lab, m = cell_labels(sk)
    >>> m, int((lab == 1).sum())
    (2, 10)
    """
    import cv2

    n, lab = cv2.connectedComponents((~np.asarray(skel, dtype=bool)).astype(np.uint8), connectivity=4)
    lab = lab.astype(np.int32)
    lab[np.asarray(skel, dtype=bool)] = 0
    return lab, int(n - 1)


def cell_table(labels: np.ndarray, n_cells: int) -> dict:
    """Per-cell ``area`` (px), ``perimeter`` (px), ``cx``, ``cy`` (y up) and ``frame``.

    A frame cell touches the frame line (the image border): it lies next to the
    outermost ring of pixels.
    """
    H, W = labels.shape
    r, c = np.nonzero(labels)
    lab = labels[r, c] - 1
    area = np.bincount(lab, minlength=n_cells).astype(float)
    a = np.maximum(area, 1)
    cx = np.bincount(lab, c, minlength=n_cells) / a
    cy = (H - 1) - np.bincount(lab, r, minlength=n_cells) / a
    # boundary pixel edges: label changes between 4-neighbours (either side that is a cell counts)
    per = np.zeros(n_cells)
    for x, y in ((labels[:, 1:], labels[:, :-1]), (labels[1:, :], labels[:-1, :])):
        d = x != y
        for side in (x[d], y[d]):
            side = side[side > 0] - 1
            per += np.bincount(side, minlength=n_cells)
    frame = np.zeros(n_cells, bool)
    inner = np.concatenate([labels[1, :], labels[-2, :], labels[:, 1], labels[:, -2]]) if min(H, W) > 2 \
        else labels.ravel()
    touched = np.unique(inner[inner > 0]) - 1
    frame[touched] = True
    return {"area": area, "perimeter": per * np.pi / 4, "cx": cx, "cy": cy, "frame": frame}


def wedge_cells(labels: np.ndarray, node_rc, branch_node, branch_angle, *, max_dist: float) -> np.ndarray:
    """The cell counter-clockwise of every branch end, found along the bisector of its wedge.

    From the node centre, step along the bisector of the wedge between the branch
    and the next one counter-clockwise; the first cell pixel met names the cell.
    Off the image (or nothing within ``max_dist``) gives -1.

    Returns
    -------
    (B,) ndarray of int, cell index (label − 1) or -1
    """
    bn = np.asarray(branch_node, dtype=np.int64)
    out = np.full(bn.size, -1, dtype=np.int64)
    if bn.size == 0:
        return out
    first, _, opening, wnode = wedges(bn, branch_angle, len(node_rc))
    theta = np.mod(np.asarray(branch_angle, float)[first], 2 * np.pi) + opening / 2
    H, W = labels.shape
    steps = np.arange(1.0, max(2.0, max_dist) + 1e-9, 0.5)
    r0 = node_rc[wnode, 0][:, None]
    c0 = node_rc[wnode, 1][:, None]
    rr = np.round(r0 - steps[None, :] * np.sin(theta)[:, None]).astype(np.int64)
    cc = np.round(c0 + steps[None, :] * np.cos(theta)[:, None]).astype(np.int64)
    inside = (rr >= 0) & (rr < H) & (cc >= 0) & (cc < W)
    lab = np.where(inside, labels[np.clip(rr, 0, H - 1), np.clip(cc, 0, W - 1)], -1)
    # the first step that is off the image or on a cell decides
    hit = (lab != 0)
    k = np.argmax(hit, axis=1)
    got = hit[np.arange(k.size), k]
    val = lab[np.arange(k.size), k]
    res = np.where(got & (val > 0), val - 1, -1)
    out[first] = res
    return out


def cell_polygons(labels: np.ndarray, ids=None):
    """Shapely polygons (geometry coordinates, y up) of cells ``ids`` (all by default).

    Each polygon is the outer contour of the cell's pixels (pixel centres), so its
    area is a little below the pixel count.
    """
    import cv2
    import shapely
    from scipy import ndimage

    H = labels.shape[0]
    objs = ndimage.find_objects(labels)
    ids = range(len(objs)) if ids is None else ids
    polys = []
    for i in ids:
        sl = objs[i] if i < len(objs) else None
        if sl is None:
            polys.append(shapely.Polygon())
            continue
        sub = (labels[sl] == i + 1).astype(np.uint8)
        cs, _ = cv2.findContours(sub, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        if not cs:
            polys.append(shapely.Polygon())
            continue
        cnt = max(cs, key=cv2.contourArea)[:, 0, :].astype(float)
        x = cnt[:, 0] + sl[1].start
        y = (H - 1) - (cnt[:, 1] + sl[0].start)
        polys.append(shapely.Polygon(np.column_stack([x, y])) if len(cnt) >= 3 else shapely.Polygon())
    return polys
