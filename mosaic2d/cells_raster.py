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

__all__ = ["cell_labels", "cell_labels_stats", "cell_table", "wedge_cells", "cell_polygons"]


def cell_labels(skel: np.ndarray):
    """Label the cells: (H, W) int32 array, 0 on the skeleton, cells 1..M; returns (labels, M).

    >>> sk = np.zeros((7, 7), bool); sk[0] = sk[-1] = sk[:, 0] = sk[:, -1] = sk[:, 3] = True
    >>> lab, m = cell_labels(sk)
    >>> m, int((lab == 1).sum())
    (2, 10)
    """
    import cv2

    n, lab = cv2.connectedComponents((~np.asarray(skel, dtype=bool)).view(np.uint8), connectivity=4,
                                     ltype=cv2.CV_32S)
    return lab, int(n - 1)


def cell_labels_stats(skel: np.ndarray):
    """:func:`cell_labels` plus each cell's pixel area and centroid (row, col), computed in one pass."""
    import cv2

    n, lab, stats, cent = cv2.connectedComponentsWithStats((~np.asarray(skel, dtype=bool)).view(np.uint8),
                                                           connectivity=4, ltype=cv2.CV_32S)
    return lab, int(n - 1), stats[1:, cv2.CC_STAT_AREA].astype(float), cent[1:, ::-1]


def cell_table(labels: np.ndarray, n_cells: int, skel: np.ndarray | None = None, *, area=None,
               centroid=None) -> dict:
    """Per-cell ``area`` (px), ``perimeter`` (px), ``cx``, ``cy`` (y up) and ``frame``.

    A frame cell touches the frame line (the image border): it lies next to the
    outermost ring of pixels. Only skeleton pixels and their neighbours are visited
    for the perimeter (two cells are never 4-neighbours: the skeleton separates them).
    """
    H, W = labels.shape
    if area is None or centroid is None:
        r, c = np.nonzero(labels)
        lab = labels[r, c]
        area = np.bincount(lab, minlength=n_cells + 1)[1:].astype(float)
        a = np.maximum(area, 1)
        centroid = np.column_stack([np.bincount(lab, r, minlength=n_cells + 1)[1:] / a,
                                    np.bincount(lab, c, minlength=n_cells + 1)[1:] / a])
    cx = centroid[:, 1].astype(float)
    cy = (H - 1) - centroid[:, 0]
    sk = (labels == 0) if skel is None else np.asarray(skel, dtype=bool)
    r, c = np.nonzero(sk)
    per = np.zeros(n_cells)
    for dr, dc in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        rr, cc = r + dr, c + dc
        ok = (rr >= 0) & (rr < H) & (cc >= 0) & (cc < W)
        lab = labels[rr[ok], cc[ok]]
        per += np.bincount(lab, minlength=n_cells + 1)[1:]
    frame = np.zeros(n_cells, bool)
    inner = np.concatenate([labels[1, :], labels[-2, :], labels[:, 1], labels[:, -2]]) if min(H, W) > 2 \
        else labels.ravel()
    touched = np.unique(inner[inner > 0]) - 1
    frame[touched] = True
    return {"area": area, "perimeter": per * np.pi / 4, "cx": cx, "cy": cy, "frame": frame}


def wedge_cells(labels: np.ndarray, node_rc, branch_node, branch_angle, *, max_dist: float,
                radius=None, crack_width: float | None = None, node_reach=None) -> np.ndarray:
    """The cell counter-clockwise of every branch end: the cell in the wedge it opens.

    Pixels on circles of ``radius`` and 1.5·``radius`` around the node (per node,
    a few crack widths) vote: each wedge takes the cell most of its samples fall
    in (away from its two bounding branches), off-image samples voting "outside".
    Where no sample decides, step along the wedge's bisector from the node: the
    first cell pixel met names the cell. Off the image (or nothing within
    ``max_dist``) gives -1. With ``crack_width`` w, the walk in a narrow wedge of opening β
    reaches on to w / sin(β/2) + w: two cracks meeting at β stay merged out to about
    w / (2 sin(β/2)), where the cell between them begins (a shallow crossing). ``node_reach``
    (per node, optional: how far the node's own skeleton pixels reach) starts the walk of a
    wedge narrower than 30° there, without a vote: in a node merged from the two junctions
    of a shallow crossing the merged stretch of crack runs along the narrow wedges' bisector,
    with the wide wedges' cells on either side of it.

    Returns
    -------
    (B,) ndarray of int, cell index (label − 1) or -1
    """
    bn = np.asarray(branch_node, dtype=np.int64)
    out = np.full(bn.size, -1, dtype=np.int64)
    if bn.size == 0:
        return out
    first, _, opening, wnode = wedges(bn, branch_angle, len(node_rc))
    start = np.mod(np.asarray(branch_angle, float)[first], 2 * np.pi)
    res = np.full(first.size, -1, dtype=np.int64)
    todo = np.ones(first.size, bool)
    narrow = np.zeros(first.size, bool) if node_reach is None else opening < np.radians(30)
    if radius is not None:
        voted, has = _vote(labels, node_rc, wnode, start, opening,
                           np.broadcast_to(np.asarray(radius, float), (len(node_rc),)))
        has &= ~narrow
        res[has] = voted[has]
        todo = ~has
    if todo.any():  # the bisector walk, where no vote decided
        reach = np.full(int(todo.sum()), float(max_dist))
        if crack_width is not None:
            far = crack_width / np.sin(np.clip(opening[todo], 0.05, np.pi) / 2) + crack_width
            reach = np.maximum(reach, np.minimum(far, 20 * crack_width))
        first_step = np.ones(int(todo.sum()))
        if node_reach is not None:
            own = np.asarray(node_reach, float)[wnode[todo]]
            first_step = np.where(narrow[todo], np.maximum(own, 1.0), 1.0)
            reach = np.where(narrow[todo], reach + first_step, reach)
        res[todo] = _bisector(labels, node_rc[wnode[todo]], start[todo] + opening[todo] / 2, reach,
                              first_step, 2 * (crack_width or 3.0))
    out[first] = res
    return out


def _bisector(labels, rc, theta, max_dist, first_step=1.0, window_len=6.0):
    H, W = labels.shape
    max_dist = np.broadcast_to(np.asarray(max_dist, float), theta.shape)
    first_step = np.broadcast_to(np.asarray(first_step, float), theta.shape)
    steps = np.arange(1.0, max(2.0, float(max_dist.max(initial=0.0))) + 1e-9, 0.5)
    rr = np.round(rc[:, 0][:, None] - steps[None, :] * np.sin(theta)[:, None]).astype(np.int64)
    cc = np.round(rc[:, 1][:, None] + steps[None, :] * np.cos(theta)[:, None]).astype(np.int64)
    inside = (rr >= 0) & (rr < H) & (cc >= 0) & (cc < W)
    # beyond a wedge's own reach: as if off the image (nothing found: -1)
    inside &= steps[None, :] <= np.maximum(max_dist, 2.0)[:, None]
    lab_skip = steps[None, :] < first_step[:, None]  # inside the node's own stretch: not looked at
    lab = np.where(inside, labels[np.clip(rr, 0, H - 1), np.clip(cc, 0, W - 1)], -1)
    # the first step that is off the image or on a cell decides
    hit = (lab != 0) & ~lab_skip
    k = np.argmax(hit, axis=1)
    got = hit[np.arange(k.size), k]
    val = lab[np.arange(k.size), k]
    out = np.where(got & (val > 0), val - 1, -1)
    # a walk started beyond a merged node's own stretch may first cross a pixel pocket of a
    # neighbouring cell left by the junction there: the majority over the next window decides
    window = np.flatnonzero(first_step > 1.0)
    for i in window:
        sel = ~lab_skip[i] & (steps <= first_step[i] + window_len) & (lab[i] > 0)
        if sel.any():
            vals, cnt = np.unique(lab[i][sel], return_counts=True)
            out[i] = vals[np.argmax(cnt)] - 1
    return out


def _vote(labels, node_rc, wnode, start, opening, radius, n_samples: int = 36):
    """Majority cell of circle samples inside each wedge; (cell or -1, decided) per wedge."""
    H, W = labels.shape
    phi = np.arange(n_samples) * (2 * np.pi / n_samples)
    rel = np.mod(phi[None, :] - start[:, None], 2 * np.pi)             # angle inside the wedge
    margin = np.minimum(0.2 * opening, np.radians(10))[:, None]
    inwedge = (rel > margin) & (rel < opening[:, None] - margin)
    wid, lab_all = [], []
    for f in (1.0, 1.6):
        r = radius[wnode][:, None] * f
        rr = np.round(node_rc[wnode, 0][:, None] - r * np.sin(phi)[None, :]).astype(np.int64)
        cc = np.round(node_rc[wnode, 1][:, None] + r * np.cos(phi)[None, :]).astype(np.int64)
        inside = (rr >= 0) & (rr < H) & (cc >= 0) & (cc < W)
        lab = np.where(inside, labels[np.clip(rr, 0, H - 1), np.clip(cc, 0, W - 1)], -1)
        ok = inwedge & (lab != 0)
        w_i, s_i = np.nonzero(ok)
        wid.append(w_i)
        lab_all.append(lab[w_i, s_i])
    w_i, lab = np.concatenate(wid), np.concatenate(lab_all).astype(np.int64)
    n = wnode.size
    voted = np.full(n, -1, dtype=np.int64)
    has = np.zeros(n, bool)
    if w_i.size:
        base = np.int64(labels.max()) + 2
        code, cnt = np.unique(w_i.astype(np.int64) * base + (lab + 1), return_counts=True)
        kw, kl = code // base, code % base - 1
        o = np.lexsort((cnt, kw))  # per wedge, the most voted label last
        kw, kl = kw[o], kl[o]
        last = np.r_[kw[1:] != kw[:-1], True]
        voted[kw[last]] = np.where(kl[last] > 0, kl[last] - 1, -1)
        has[kw[last]] = True
    return voted, has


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
