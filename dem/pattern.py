"""Crack patterns as planar mosaics, junction statistics of sections, and the pattern decision.

2D: the fragment-label image of the sample is measured with
:func:`mosaic2d.analyze_labels` (n̄, v̄, p of the crack pattern). 3D: planar
sections normal to each principal axis (several parallel ones each) are
measured the same way, and their interior junctions counted by kind. As the
paper's SI decides by eye, we decide by the share of Y junctions among the
interior junctions of each orientation (Y: three corners; T/X: a crack running
straight through, or four cells):

- Y on all three orientations → ``"voronoi"``;
- Y on one orientation only (or two: the closest, flagged) → ``"columnar"``;
- Y on none → ``"primitive"``.

An orientation "has Y junctions" when their share reaches ``y_share`` over at
least ``MIN_JUNCTIONS`` interior junctions of its sections: sections along
columnar walls show strips whose cracks rarely meet, and one Y among two
junctions there is no evidence (a 600-particle two-direction tension run read
x 1 Y of 2, z 13 of 29, and was called columnar about x). Exactly,
a planar section of a Poisson–Voronoi mosaic has only Y junctions and one of a
primitive mosaic none; through our rasters (particles of unit diameter, pixels
of 0.25, borders smoothed over 1.5 diameters, two Y's closer than 1.5 diameters
counted as one X) exact Poisson–Voronoi cells of ~67 particles read 0.345–0.579
(mean 0.487) and exact primitive (plane-cut) cells 0.077–0.329 (mean 0.211), three
sections per orientation, 24 mosaics of each (bench/dem_threshold.py, which
records the figures in bench/RESULTS.md; tests/dem/test_analysis.py builds the
same mosaics), so the default threshold is 0.34, between the two ranges. It
follows the junction reader and is recalibrated with that script whenever
mosaic2d's reading changes (it was 0.44, then 0.36, as the reader learned to
read junction clusters as crossings and short edges under the convexity
prior). The margin is narrow at these fragment sizes: the decision firms up
with larger samples (more particles per fragment).
"""

from __future__ import annotations

import numpy as np

from globalchart.errors import MosaicInputError, MosaicValueError

from .fragments import DEFAULT_PIXEL, fragment_labels, label_image, section_image

__all__ = ["PATTERNS", "Y_SHARE", "crack_mosaic", "crack_survey", "junction_stats", "section_survey",
           "decide_pattern"]

PATTERNS = ("primitive", "columnar", "voronoi")
#: Share of Y among interior junctions from which a section counts as "Y" (calibrated, see module doc).
Y_SHARE = 0.34
#: Fewest interior junctions (pooled over an orientation's sections) whose Y share counts, in 3D.
MIN_JUNCTIONS = 5


#: Periodic margin of the pictures (fraction of the box) and the branch-direction fit length
#: (crack widths = pixels): directions are fitted over ~3 particle diameters, so the zig-zag of a
#: crack around single particles does not turn Y junctions into T ones.
MARGIN = 0.25
FIT_LEN = 12.0
#: Radius (diameters) of the majority filter smoothing fragment borders before the junctions are read.
SMOOTH = 1.5
#: Two Y junctions closer than this (diameters) count as one X junction (see junction_stats).
Y_MERGE = 1.5
#: Half thickness (diameters) of the slab whose in-slab bonds make a section's crack map (crack_survey).
SLAB = 1.0
#: Fragments of fewer particles are debris: drawn as part of their nearest real fragment.
MIN_FRAGMENT = 8


def crack_mosaic(image, *, straight_tol: float = 15.0, mode: str = "geometric", margin_px=(0, 0),
                 fit_len: float = FIT_LEN):
    """The planar mosaic of a fragment-label image (via :func:`mosaic2d.analyze_labels`).

    With a periodic margin of ``margin_px`` = (columns, rows) pixels around the box,
    only nodes inside the box and cells whose centroid lies inside it are interior:
    every fragment is counted once, and none is cut by a frame.
    """
    from mosaic2d import PlanarMosaic, analyze_labels

    mos = analyze_labels(image, straight_tol=straight_tol, mode=mode, fit_len=fit_len)
    mc, mr = margin_px
    if not (mc or mr):
        return mos
    H, W = image.shape
    lo_x, hi_x = mc - 0.5, W - mc - 0.5
    lo_y, hi_y = mr - 0.5, H - mr - 0.5

    def outside(px, py):
        return (px < lo_x) | (px >= hi_x) | (py < lo_y) | (py >= hi_y)

    nodes = dict(mos.nodes)
    nodes["frame"] = nodes["frame"] | outside(nodes["x"], nodes["y"])
    cells = dict(mos.cells)
    cells["frame"] = cells["frame"] | outside(cells["cx"], cells["cy"])
    return PlanarMosaic(nodes=nodes, cells=cells, mode=mos.mode, straight_tol=mos.straight_tol,
                        params={**mos.params, "periodic_margin_px": [int(mc), int(mr)]})


def _close_y_pairs(xy, radius) -> np.ndarray:
    """Disjoint pairs (k, 2) of junctions closer than ``radius`` (greedy, nearest first)."""
    none = np.zeros((0, 2), np.int64)
    if len(xy) < 2 or radius <= 0:
        return none
    from scipy.spatial import cKDTree

    pairs = cKDTree(xy).query_pairs(radius, output_type="ndarray")
    if len(pairs) == 0:
        return none
    d = np.linalg.norm(xy[pairs[:, 0]] - xy[pairs[:, 1]], axis=1)
    used = np.zeros(len(xy), bool)
    out = []
    for a, b in pairs[np.argsort(d)]:  # few pairs: a short loop over candidate pairs only
        if not (used[a] or used[b]):
            used[a] = used[b] = True
            out.append((a, b))
    return np.array(out, np.int64).reshape(-1, 2)


def junction_marks(mosaic, *, merge_px: float = 0.0) -> dict:
    """The interior junctions as :func:`junction_stats` counts them: ``x``, ``y``, ``kind``.

    A pair of Y's closer than ``merge_px`` is one X at their midpoint, so a picture of the
    junctions shows what the counts say.
    """
    nodes = mosaic.nodes
    inner = nodes["is_node"] & ~nodes["frame"]
    x, y, kind = (np.asarray(nodes[k])[inner] for k in ("x", "y", "kind"))
    ys = np.flatnonzero(kind == "Y")
    pairs = ys[_close_y_pairs(np.column_stack([x[ys], y[ys]]), merge_px)]
    keep = np.ones(x.size, bool)
    keep[pairs.ravel()] = False
    return {"x": np.concatenate([x[keep], x[pairs].mean(axis=1)]),
            "y": np.concatenate([y[keep], y[pairs].mean(axis=1)]),
            "kind": np.concatenate([kind[keep], np.full(len(pairs), "X", dtype=kind.dtype)])}


def junction_stats(mosaic, *, merge_px: float = 0.0) -> dict:
    """Interior junction counts by kind, the Y share, and n̄, v̄, p of one planar mosaic.

    ``merge_px``: two Y junctions closer than this (pixels) are one X junction seen
    through a particle-scale raster (a crossing of two cracks splits into two Y's a
    few pixels apart); they are counted as one X.

    >>> from mosaic2d import from_wedges
    >>> m = from_wedges([(0, 0)], [0, 0, 0], np.radians([0, 120, 240]), [0, 1, 2], n_cells=3)
    >>> junction_stats(m)["y_share"]
    1.0
    """
    nodes = mosaic.nodes
    inner = nodes["is_node"] & ~nodes["frame"]
    kinds = junction_marks(mosaic, merge_px=merge_px)["kind"]
    counts = {k: int(np.sum(kinds == k)) for k in ("Y", "T", "X", "R")}
    merged = int(np.sum(inner)) - kinds.size
    total = sum(counts.values())
    cells = ~mosaic.cells["frame"]
    v = mosaic.cells["v"][cells]
    n = nodes["n"][inner]
    return {"junctions": counts, "n_junctions": total, "y_pairs_as_x": merged,
            "y_share": counts["Y"] / total if total else 0.0,
            "n_mean": float(n.mean()) if n.size else 0.0,
            "v_mean": float(v.mean()) if v.size else 0.0,
            "p": float(nodes["regular"][inner].mean()) if n.size else 0.0,
            "n_cells": int(cells.sum())}


def section_survey(x, box, labels, *, sections: int = 3, pixel: float = DEFAULT_PIXEL,
                   min_fragment: int = MIN_FRAGMENT, straight_tol: float = 15.0, margin: float = MARGIN,
                   fit_len: float = FIT_LEN, smooth: float = SMOOTH, y_merge: float = Y_MERGE) -> dict:
    """Junction statistics of ``sections`` parallel planes normal to each axis of a 3D sample.

    Returns ``{"x": [stats, ...], "y": [...], "z": [...]}`` (the axis the planes are normal to).
    """
    opts = dict(pixel=pixel, min_fragment=min_fragment, straight_tol=straight_tol, margin=margin,
                fit_len=fit_len, smooth=smooth, y_merge=y_merge)
    return _survey(x, box, lambda axis, offset: labels, sections, opts)


def crack_survey(x, box, i, j, *, slab: float = SLAB, sections: int = 3, pixel: float = DEFAULT_PIXEL,
                 min_fragment: int = MIN_FRAGMENT, straight_tol: float = 15.0, margin: float = MARGIN,
                 fit_len: float = FIT_LEN, smooth: float = SMOOTH, y_merge: float = Y_MERGE) -> dict:
    """Junction statistics of the crack maps of the sections of a 3D sample with intact bonds ``i``–``j``.

    A section's crack map is read in its own slab: the particles within ``slab`` (diameters) of
    the plane, joined only by the intact bonds with both ends in the slab. A crack that cuts
    through the slab separates the section there even where the pieces stay joined elsewhere in
    3D, as the cracks of a cut sample show (the SI opens them by expanding the sample), whereas
    :func:`section_survey` draws the 3D fragments (components of the whole intact-bond graph).
    Same output as :func:`section_survey`.

    Examples
    --------
    A periodic cube of particles cut into two slabs by cracks at x = 2 and x = 6: the sections
    normal to y and z (through the cracks) are cut into strips, whose cracks never meet; the one
    normal to x (inside a slab) is whole.

    >>> import numpy as np
    >>> from scipy.spatial import cKDTree
    >>> g = np.stack(np.meshgrid(*[np.arange(8) + 0.5] * 3, indexing="ij"), -1).reshape(-1, 3)
    >>> pairs = cKDTree(g, boxsize=8.0).query_pairs(1.01, output_type="ndarray")
    >>> side = (g[:, 0] >= 2) & (g[:, 0] < 6)
    >>> i, j = pairs[side[pairs[:, 0]] == side[pairs[:, 1]]].T
    >>> s = crack_survey(g, np.full(3, 8.0), i, j, sections=1, min_fragment=2)
    >>> [s[a][0]["note"][:16] for a in "xyz"]
    ['one fragment fil', 'no crack network', 'no crack network']
    """
    x = np.asarray(x, dtype=float)
    box = np.asarray(box, dtype=float)
    i, j = np.asarray(i, dtype=np.int64), np.asarray(j, dtype=np.int64)
    if not (np.isfinite(slab) and slab > 0):
        raise MosaicValueError(f"slab must be a positive half thickness (diameters); got {slab}")

    opts = dict(pixel=pixel, min_fragment=min_fragment, straight_tol=straight_tol, margin=margin,
                fit_len=fit_len, smooth=smooth, y_merge=y_merge)
    return _survey(x, box, lambda axis, offset: slab_labels(x, box, i, j, axis=axis, offset=offset, slab=slab),
                   sections, opts)


def slab_labels(x, box, i, j, *, axis: int, offset: float, slab: float = SLAB) -> np.ndarray:
    """Labels of the pieces of the slab ``|x[axis] − offset| < slab`` joined by its own bonds ``i``–``j``
    (both ends in the slab; periodic). Particles outside the slab are single pieces."""
    dz = np.abs(np.mod(x[:, axis] - offset + box[axis] / 2, box[axis]) - box[axis] / 2)
    inside = dz < slab
    both = inside[i] & inside[j]
    return fragment_labels(x.shape[0], i[both], j[both])


def _survey(x, box, labels_of, sections, o) -> dict:
    if int(sections) != sections or sections < 1:
        raise MosaicValueError(f"sections must be a positive integer; got {sections}")
    out = {}
    for axis, name in enumerate("xyz"):
        rows = []
        for k in range(int(sections)):
            offset = (k + 0.5) / sections * box[axis]
            stats = {"offset": float(offset)}
            empty = {"junctions": {"Y": 0, "T": 0, "X": 0, "R": 0}, "n_junctions": 0, "y_share": 0.0,
                     "n_mean": 0.0, "v_mean": 0.0, "p": 0.0, "n_cells": 0}
            try:
                img = section_image(x, box, labels_of(axis, offset), axis=axis, offset=offset, pixel=o["pixel"],
                                    min_fragment=o["min_fragment"], margin=o["margin"], smooth=o["smooth"])
            except MosaicValueError:  # no piece of min_fragment particles in the section: debris
                stats.update(empty, note="crushed: no piece of min_fragment particles on the section")
                rows.append(stats)
                continue
            a, b = (axis + 1) % 3, (axis + 2) % 3
            mpx = (int(round(o["margin"] * round(box[a] / o["pixel"]))),
                   int(round(o["margin"] * round(box[b] / o["pixel"]))))
            if np.unique(img).size < 2:
                stats.update(empty, note="one fragment fills the section")
            else:
                try:
                    stats.update(junction_stats(crack_mosaic(img, straight_tol=o["straight_tol"], margin_px=mpx,
                                                             fit_len=o["fit_len"]), merge_px=o["y_merge"] / o["pixel"]))
                except MosaicInputError as exc:  # cracks that never meet: no junction on this section
                    stats.update(empty, note=str(exc))
            rows.append(stats)
        out[name] = rows
    return out


def _pooled_share(rows) -> float:
    y = sum(r["junctions"]["Y"] for r in rows)
    tot = sum(r["n_junctions"] for r in rows)
    return y / tot if tot else 0.0


def decide_pattern(survey: dict, *, y_share: float = Y_SHARE) -> tuple[str | None, dict]:
    """The pattern from a section survey (3D) or from one section's stats (2D), with the evidence.

    In 3D the pattern is None (and ``evidence["undecided"]`` says why) when no orientation has
    ``MIN_JUNCTIONS`` interior junctions, and when only one has them and shows no Y (primitive means
    no Y on any orientation: one is no evidence for the others). Columnar may rest on one
    orientation: the side sections of columns are strips whose cracks rarely meet.

    >>> s = {"junctions": {"Y": 8, "T": 2, "X": 0, "R": 0}, "n_junctions": 10}
    >>> decide_pattern({"x": [s], "y": [s], "z": [s]})[0]
    'voronoi'
    >>> t = {"junctions": {"Y": 1, "T": 7, "X": 2, "R": 0}, "n_junctions": 10}
    >>> decide_pattern({"x": [t], "y": [t], "z": [s]})[0], decide_pattern({"x": [t], "y": [t], "z": [t]})[0]
    ('columnar', 'primitive')
    >>> e = {"junctions": {"Y": 0, "T": 0, "X": 0, "R": 0}, "n_junctions": 0}
    >>> decide_pattern({"x": [t], "y": [e], "z": [e]})[0] is None
    True
    """
    shares = {axis: _pooled_share(rows) for axis, rows in survey.items()}
    counts = {axis: sum(r["n_junctions"] for r in rows) for axis, rows in survey.items()}
    few = sorted(a for a, n in counts.items() if n < MIN_JUNCTIONS) if len(survey) > 1 else []
    y_axes = sorted(a for a, s in shares.items() if s >= y_share and a not in few)
    evidence = {"y_share": shares, "y_share_threshold": y_share, "y_planes": y_axes}
    if len(survey) == 1:
        return ("voronoi" if y_axes else "primitive"), evidence
    if few:
        evidence["too_few_junctions"] = {a: counts[a] for a in few}
    if len(few) == len(survey):  # nothing to compare: no pattern is read off a handful of junctions
        evidence["undecided"] = (f"fewer than {MIN_JUNCTIONS} interior junctions on every orientation "
                                 f"({', '.join(f'{a} {counts[a]}' for a in sorted(counts))})")
        return None, evidence
    k = len(y_axes)
    if k == 3:
        return "voronoi", evidence
    if k == 0:
        if len(survey) - len(few) < 2:  # "no Y anywhere" is not read off one orientation
            evidence["undecided"] = (f"no Y junctions on the one orientation with {MIN_JUNCTIONS} or more "
                                     f"junctions, too few on the others ({', '.join(f'{a} {counts[a]}' for a in few)}) "
                                     "to say there are none")
            return None, evidence
        return "primitive", evidence
    if k == 2:
        evidence["ambiguous"] = "Y junctions dominate on two orientations; called columnar"
    evidence["columnar_axis"] = max(y_axes, key=shares.get)
    return "columnar", evidence


def survey_2d(x, box, labels, *, pixel: float = DEFAULT_PIXEL, min_fragment: int = MIN_FRAGMENT,
              straight_tol: float = 15.0, margin: float = MARGIN, fit_len: float = FIT_LEN,
              smooth: float = SMOOTH, y_merge: float = Y_MERGE):
    """The 2D crack mosaic, its (periodically extended) label image, junction statistics and geometry.

    Node and cell coordinates of the mosaic are in pixels of that image (y up);
    ``to_sample_xy(px, py, geom)`` converts them to sample coordinates.
    """
    box = np.asarray(box, dtype=float)
    img = label_image(x, box, labels, pixel=pixel, min_fragment=min_fragment, margin=margin, smooth=smooth)
    if np.unique(img).size < 2:
        raise MosaicValueError("the sample has not fractured (one fragment); strain it further "
                               "(--strain, --steps) or lower --tresca")
    n_px = [max(int(round(box[k] / pixel)), 1) for k in (0, 1)]
    mpx = tuple(int(round(margin * n)) for n in n_px)
    geom = {"pixel": [float(box[0] / n_px[0]), float(box[1] / n_px[1])], "margin_px": list(mpx)}
    mos = crack_mosaic(img, straight_tol=straight_tol, margin_px=mpx, fit_len=fit_len)
    return mos, img, junction_stats(mos, merge_px=y_merge / pixel), geom


def to_sample_xy(px, py, geom):
    """Sample coordinates of node/cell coordinates (image pixels, y up) of a :func:`survey_2d` image."""
    (hx, hy), (mx, my) = geom["pixel"], geom["margin_px"]
    return (np.asarray(px) - mx + 0.5) * hx, (np.asarray(py) - my + 0.5) * hy
