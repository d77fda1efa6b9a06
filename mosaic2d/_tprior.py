"""How common T's are among a crack graph's resolved junctions: the prior for close pairs.

Private to :mod:`mosaic2d.skeleton`. Two junctions a few pixels apart with one outer branch
each on one line can be two T's on one crack or two Y's whose edge the raster cannot measure;
the pixels cannot tell, so the evidence asked for (how close to one line the two branches must
lie) should follow how common T's are in the image. That is read from the junctions the raster
does resolve: three-branch junctions with no other junction within 4w + 2 px (3w + 2 px in a coarse
image where fewer than :data:`MIN_RESOLVED` have that room), a T when one of
their wedges is within θ_straight of 180°. Where T's are common (at least ``t_common`` of them:
breakup, craquelure, 80–100 %) two close junctions are two T's on one crack within
``offset_common``·w + 1 px of one line, and an unmeasurably short edge between them takes the
crack's direction within :data:`mosaic2d._convex.THROUGH_COMMON`; where they are rare (Voronoi, mud
cracks: 0–25 %) only within ``offset_rare``·w + 1 px; with too few resolved junctions to tell
(fewer than :data:`MIN_RESOLVED`) within ``offset``·w + 1 px.
"""

from __future__ import annotations

import numpy as np

#: Fewer resolved junctions than this: no evidence, the T-dominated tolerance stays.
MIN_RESOLVED = 10
#: ... first counted with no other junction within 4w + 2 px; where fewer than MIN_RESOLVED have that
#: room (about 15 px per edge), within FALLBACK_ROOM·w + 2 px (branches of 11 px and more still
#: measure to a few degrees: bench/RESULTS.md, image_accuracy), never under FALLBACK_MIN_PX: the 1 px
#: boundaries of a label image (DEM sections) leave 4w + 2 = 6 px already, and 5 px read the T's of
#: exact primitive mosaics' sections as Y's (highest Y share 0.33 → 0.35, over the pattern
#: threshold; bench/dem_threshold.py).
FALLBACK_ROOM = 3.0
FALLBACK_MIN_PX = 11.0


def resolved_t_share(res, w: float, straight_tol: float, outside=None):
    """(share of T's among the resolved three-branch junctions, their number) of an assembled graph.

    ``outside`` (bool mask, optional): pixels outside the mapped area; junctions within a crack width
    or two of it are cracks ending on its edge (T's whatever the mosaic), not evidence.
    """
    from scipy.spatial import cKDTree

    ng = int(res["ng"])
    bnode, bangle = res["bnode"], res["bangle"]
    if ng < 2:
        return 0.0, 0
    xy = np.asarray(res["node_rc"][:ng], float)
    d = cKDTree(xy).query(xy, k=2)[0][:, 1]
    deg = np.bincount(bnode, minlength=ng)[:ng]
    ok = (deg == 3) & ~np.asarray(res["node_frame"][:ng]) & ~np.asarray(res["node_tip"][:ng])
    if outside is not None:
        import cv2

        near = cv2.dilate(np.asarray(outside, np.uint8), np.ones((3, 3), np.uint8),
                          iterations=int(np.ceil(2 * w)) + 1) > 0
        r = np.clip(np.round(xy[:, 0]).astype(int), 0, near.shape[0] - 1)
        c = np.clip(np.round(xy[:, 1]).astype(int), 0, near.shape[1] - 1)
        ok &= ~near[r, c]
    sel = np.flatnonzero(ok & (d > 4 * w + 2))
    room = max(FALLBACK_ROOM * w + 2, FALLBACK_MIN_PX)
    if sel.size < MIN_RESOLVED and room < 4 * w + 2:  # a coarse image (15 px per edge)
        sel = np.flatnonzero(ok & (d > room))
    if sel.size == 0:
        return 0.0, 0
    keep = np.isin(bnode, sel)
    order = np.lexsort((np.mod(bangle[keep], 2 * np.pi), bnode[keep]))
    a = np.mod(bangle[keep], 2 * np.pi)[order].reshape(-1, 3)
    gaps = np.diff(np.concatenate([a, a[:, :1] + 2 * np.pi], axis=1), axis=1)
    is_t = np.any(np.abs(gaps - np.pi) <= np.radians(straight_tol), axis=1)
    return float(is_t.mean()), int(sel.size)
