"""Accuracy of the image pipeline against exact synthetic truth: error vs image scale and preset.

For Voronoi, Poisson-line and binary-breakup mosaics (about 110–150 interior
cells each), rendered with 3 px cracks at several scales, clean and with
texture + uneven light + blur + noise: the errors of n̄, v̄, p and the interior
cell count against the truth computed on the geometry, and the time of each
analysis (the accuracy–speed table); and what no raster with 3 px cracks can show
at each scale (cells covered by the cracks, nodes close to another vertex or to
the frame), from the exact geometry. Poisson lines also at ~94 px per mean edge
(where 90–95% of their cells are wider than the cracks), for three more draws
there, and node by node (Poisson lines at 47 and 94 px per edge, breakup at 27):
how each exact vertex was read, and what each kind of misreading costs in n̄.

Run: ``python bench/image_accuracy.py`` (writes its section of bench/RESULTS.md).
"""

from __future__ import annotations

import itertools
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import table, update_section  # noqa: E402

#: other draws of Voronoi and breakup (the main table's draw is seed 3)
DRAWS = (1, 5, 7, 11, 13)
#: draws no rule was tuned on
HELD_OUT = (17, 19, 23, 29, 31, 37)
#: draws first looked at after the priors for coarse images were set (2026-12-24)
FRESH = (41, 43, 47, 53, 59, 61, 67, 71)
#: Poisson-line draws for the straight-crack reader (reader="lines"): looked at while it was built,
#: and never looked at
LINES_TUNING = (3, 5, 7, 11, 13, 17, 19, 23, 29)
LINES_HELD_OUT = (31, 37, 41, 43, 47, 53)
NOISY = dict(blur=1.0, noise=0.05, texture=0.08, uneven=0.5)
#: (mosaic, px/unit) whose node-by-node diagnosis is tabulated
DIAG = {("Voronoi", 300), ("Poisson lines", 700), ("Poisson lines", 1400), ("breakup", 300), ("breakup", 450)}


def mean_edge(syn) -> float:
    """Mean length of a mosaic edge (node to node), in the mosaic's units."""
    m = syn.truth()
    n_edges = m.nodes["n_branches"].sum() / 2
    return (sum(p.length for p in syn.polygons) + 2 * (syn.width + syn.height)) / 2 / n_edges


def contracted_truth(syn, d: float):
    """The exact mosaic with every edge shorter than ``d`` (units) contracted to a point.

    A fairer yardstick for what a raster can resolve, never a replacement for the strict truth:
    the vertices joined by short polygon edges become one node at their centroid (two Y's an X),
    and the truth is rebuilt from the contracted polygons' vertex angles.
    """
    import numpy as np
    import shapely
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    from mosaic2d.synthetic import truth_from_polygons

    polys = [np.asarray(shapely.geometry.polygon.orient(p).exterior.coords)[:-1] for p in syn.polygons]
    counts = np.array([len(c) for c in polys])
    allv = np.concatenate(polys)
    uniq, inv = np.unique(np.round(allv, 7), axis=0, return_inverse=True)
    inv = inv.ravel()
    start = np.repeat(np.cumsum(counts) - counts, counts)
    nxt = np.where(np.arange(inv.size) + 1 < start + np.repeat(counts, counts), np.arange(inv.size) + 1, start)
    a, b = inv, inv[nxt]
    short = np.hypot(*(uniq[a] - uniq[b]).T) < d
    g = coo_matrix((np.ones(int(short.sum())), (a[short], b[short])), shape=(len(uniq),) * 2)
    _, root = connected_components(g, directed=False)
    cnt = np.bincount(root)
    cen = np.column_stack([np.bincount(root, uniq[:, j]) / cnt for j in (0, 1)])
    out, k = [], 0
    for n in counts:
        ids = root[inv[k:k + n]]
        k += n
        keep = ids[ids != np.roll(ids, 1)]
        if keep.size >= 3 and shapely.Polygon(cen[keep]).area > 0:
            out.append(cen[keep])
    return truth_from_polygons(out)


def resolvable(syn, px: float, w: float = 3.0) -> list:
    """What a raster with ``w`` px cracks at ``px`` px per unit cannot show of the exact mosaic.

    Interior cells whose inradius is under w/2 (the cracks cover them entirely), interior nodes
    within 3w of another vertex, and interior nodes within 3w of the frame (their cracks merge
    with the frame line).
    """
    import numpy as np
    from scipy.spatial import cKDTree

    m = syn.truth()
    inner = ~m.cells["frame"]
    covered = sum(1 for p, keep in zip(syn.polygons, inner) if keep and p.buffer(-w / 2 / px).is_empty)
    nd = m.nodes
    node = nd["is_node"]
    xy = np.column_stack([nd["x"], nd["y"]])[node] * px
    near = cKDTree(xy).query(xy, k=2)[0][:, 1] < 3 * w
    fr = nd["frame"][node]
    edge = np.minimum.reduce([xy[:, 0], xy[:, 1], syn.width * px - xy[:, 0], syn.height * px - xy[:, 1]])
    return [int(inner.sum()), covered, int((~fr).sum()), int((near & ~fr).sum()), int(((edge < 3 * w) & ~fr).sum())]


def node_by_node(syn, px: float, res, w: float = 3.0, radius: float = 8.0):
    """Truth nodes against image nodes: how each interior truth vertex was read.

    Interior image nodes and truth vertices are matched one to one within ``radius`` px (least
    total distance); image nodes left over go to their nearest vertex within ``radius`` (else
    "extra"); each interior truth vertex is then read as nothing, one node (with the right n or
    not) or several nodes, and classed by what a raster finds hard about it, first that applies:
    another vertex within a crack width (near-coincident), a corner under 20° (shallow), the frame
    within 3 crack widths, another vertex within 4 crack widths (close), else isolated. Returns
    rows (class, truth vertices, their corners, image nodes, their corners, effect on n̄ in units of
    1/N: corners gained minus n̄·nodes gained, with n̄ = 4 for lines) and the truth-n → image-n counts.
    """
    from collections import Counter, defaultdict

    import numpy as np
    from scipy.spatial import cKDTree

    t = syn.truth().nodes
    sel = t["is_node"]
    txy = np.column_stack([t["x"], t["y"]])[sel] * px - 0.5
    tn, tfr = t["n"][sel], t["frame"][sel]
    mi = res.mosaic.nodes
    s2 = mi["is_node"] & ~mi["frame"]
    ixy, i_n = np.column_stack([mi["x"], mi["y"]])[s2], mi["n"][s2]
    # one to one first (nearest pairs within the radius, by total distance), so that two close
    # vertices read as two close nodes are not both given to the nearer node; image nodes left over
    # then go to their nearest vertex within the radius (a vertex read as several nodes)
    from scipy.optimize import linear_sum_assignment

    inner = np.flatnonzero(~tfr)
    own = defaultdict(list)
    taken = np.zeros(len(ixy), bool)
    if inner.size and len(ixy):
        dist = np.hypot(*(txy[inner][:, None, :] - ixy[None, :, :]).transpose(2, 0, 1))
        r_, c_ = linear_sum_assignment(np.where(dist <= radius, dist, 1e6))
        for a, b in zip(r_, c_):
            if dist[a, b] <= radius:
                own[int(inner[a])].append(int(b))
                taken[b] = True
    d, j = cKDTree(txy).query(ixy)
    for k in np.flatnonzero(~taken):
        own[int(j[k]) if d[k] <= radius else -1].append(int(k))
    gap = cKDTree(txy).query(txy, k=2)[0][:, 1]
    # the smallest corner at each vertex, from the exact polygons (straight 180° wedges left out)
    import shapely

    tree = cKDTree(txy)
    small = np.full(len(txy), 180.0)
    for poly in syn.polygons:
        c = np.asarray(shapely.geometry.polygon.orient(poly).exterior.coords)[:-1] * px - 0.5
        u, v_ = np.roll(c, 1, axis=0) - c, np.roll(c, -1, axis=0) - c
        ang = np.degrees(np.arccos(np.clip((u * v_).sum(1) / np.hypot(*u.T) / np.hypot(*v_.T), -1, 1)))
        dd, ii = tree.query(c)
        ok = (dd < 1e-3) & (ang < 179.9)
        np.minimum.at(small, ii[ok], ang[ok])
    edge = np.minimum.reduce([txy[:, 0], txy[:, 1], syn.width * px - txy[:, 0], syn.height * px - txy[:, 1]])
    cause = np.where(gap < w, "near-coincident (< w)", np.where(
        small < 20, "shallow (corner < 20°)", np.where(edge < 3 * w, "frame < 3w", np.where(
            gap < 4 * w, "close (vertex < 4w)", "isolated"))))
    rows, pairs = defaultdict(lambda: [0, 0, 0, 0]), Counter()
    for v in np.flatnonzero(~tfr):
        got = own.get(int(v), [])
        if not got:
            cls = "none (read with a neighbour)"
        elif len(got) == 1:
            cls = "one node, right n" if i_n[got[0]] == tn[v] else "one node, wrong n"
        else:
            cls = f"{len(got)} nodes (split)"
        r = rows[(str(cause[v]), cls)]
        r[0] += 1
        r[1] += int(tn[v])
        r[2] += len(got)
        r[3] += int(sum(i_n[g] for g in got))
        pairs[(int(tn[v]), str(int(i_n[got[0]])) if len(got) == 1 else "none" if not got else f"{len(got)} nodes")] += 1
    ex = own.get(-1, [])
    rows[("-", "extra image node")] = [0, 0, len(ex), int(sum(i_n[g] for g in ex))]
    nbar = float(np.mean(tn[~tfr]))  # n̄ of the truth: the share of Δn̄ is (corners − n̄·nodes) / N
    out = [[a, b, r[0], r[1], r[2], r[3], round((r[3] - r[1]) - nbar * (r[2] - r[0]), 1)]
           for (a, b), r in sorted(rows.items())]
    return out, pairs


def wedge_errors(syn, px: float, w: float = 3.0):
    """Branch-end directions and wedges read from a clean render against the exact ones.

    Interior exact vertices at least a crack width from any other are matched one to one to image
    nodes within 6 px, by distance and by how well their branches agree; a pair with the same number of branches is aligned by rotation. Returns one row per wedge: exact wedge °, image
    wedge °, length (px) of the shorter exact edge bounding it, and for the branch end that opens
    it (counter-clockwise) its direction error ° and its exact edge's length (px).
    """
    from collections import defaultdict

    import numpy as np
    import shapely
    from scipy.optimize import linear_sum_assignment

    from mosaic2d.image import analyze_image
    from mosaic2d.synthetic import render

    res = analyze_image(render(syn, px_per_unit=px, line_width=w, rng=0))
    nb = defaultdict(set)
    for p in syn.polygons:
        c = np.round(np.asarray(shapely.geometry.polygon.orient(p).exterior.coords)[:-1], 9)
        for a, b in zip(c, np.roll(c, -1, 0)):
            nb[tuple(a)].add(tuple(b))
            nb[tuple(b)].add(tuple(a))
    verts = np.array(list(nb)) * px - 0.5
    dirs = [np.array(sorted((np.mod(np.arctan2(b[1] - v[1], b[0] - v[0]), 2 * np.pi),
                             np.hypot(b[0] - v[0], b[1] - v[1]) * px) for b in nb[v])) for v in nb]
    deg = np.array([len(d) for d in dirs])
    W, H = syn.width * px, syn.height * px
    from scipy.spatial import cKDTree

    # vertices within a crack width of another are left out: two T's on the two sides of a crack a
    # pixel apart read either crack as the one running through, with the same n and v either way
    gap = cKDTree(verts).query(verts, k=2)[0][:, 1]
    inner = np.flatnonzero((deg >= 3) & (verts[:, 0] > 3 * w) & (verts[:, 1] > 3 * w)
                           & (verts[:, 0] < W - 3 * w) & (verts[:, 1] < H - 3 * w) & (gap >= w))
    nd, g = res.mosaic.nodes, res.graph
    sel = np.flatnonzero(nd["is_node"])
    ixy = np.column_stack([nd["x"], nd["y"]])[sel]
    dist = np.hypot(*(verts[inner][:, None, :] - ixy[None]).transpose(2, 0, 1))
    bn, ba = np.asarray(g.branch_node), np.asarray(g.branch_angle)
    own = [np.sort(np.mod(ba[bn == node], 2 * np.pi)) for node in sel]

    def aligned(v, b):
        # the image node's branches rotated onto the vertex's, and their summed mismatch (radians)
        img, ta = own[b], dirs[v][:, 0]
        if img.size != ta.size:
            return None, np.inf
        errs = [np.abs(np.angle(np.exp(1j * (np.roll(img, k) - ta)))).sum() for k in range(img.size)]
        k = int(np.argmin(errs))
        return np.roll(img, k), errs[k]

    # matched by distance and, for vertices a pixel or two apart, by which one's branches the node has
    # (1 px per 10° of summed mismatch): two T's a fraction of a pixel apart are not swapped
    cost = np.full(dist.shape, 1e6)
    for a, b in zip(*np.nonzero(dist < 6)):
        cost[a, b] = dist[a, b] + min(np.degrees(aligned(inner[a], b)[1]), 1e3) / 10
    r, c = linear_sum_assignment(cost)
    out = []
    for a, b in zip(r, c):
        if dist[a, b] >= 6:
            continue
        v = inner[a]
        img, _ = aligned(v, b)
        if img is None:
            continue
        ta, tl = dirs[v][:, 0], dirs[v][:, 1]
        tw, iw = np.mod(np.roll(ta, -1) - ta, 2 * np.pi), np.mod(np.roll(img, -1) - img, 2 * np.pi)
        derr = np.degrees(np.angle(np.exp(1j * (img - ta))))
        for j in range(ta.size):
            out.append((np.degrees(tw[j]), np.degrees(iw[j]), min(tl[j], tl[(j + 1) % ta.size]), derr[j], tl[j]))
    return np.array(out).reshape(-1, 5)


def main() -> None:
    import numpy as np

    from mosaic2d.image import analyze_image
    from mosaic2d.synthetic import breakup, poisson_lines, render, voronoi

    models = [("Voronoi", voronoi(150, rng=3)), ("Poisson lines", poisson_lines(28, rng=3)),
              ("breakup", breakup(150, rng=3))]
    rows, res_rows, diag = [], [], {}
    for name, syn in models:
        truth = syn.truth().report()
        edge = mean_edge(syn)
        # lines: also at ~95 px per mean edge, where the raster resolves 90-95% of the cells (the
        # inradius of a typical Poisson cell is exponential with mean ≈ mean edge / π)
        for px in (300, 450, 700) + ((1400,) if name == "Poisson lines" else ()):
            res_rows.append([name, px] + resolvable(syn, px))
            soft = contracted_truth(syn, 3.0 / px).report()  # edges under the 3 px crack width contracted
            for cond, kw in (("clean", {}), ("noisy", NOISY)):
                img = render(syn, px_per_unit=px, line_width=3, rng=0, **kw)
                for preset in ("fast", "balanced", "accurate"):
                    if preset != "balanced" and (cond == "noisy" or px > 700):
                        continue
                    t0 = time.perf_counter()
                    res = analyze_image(img, preset=preset)
                    r = res.report(bootstrap=0)
                    dt = time.perf_counter() - t0
                    used = res.info["reader"]["chosen"]
                    if preset == "balanced" and cond == "clean" and (name, px) in DIAG:
                        diag[(name, px)] = node_by_node(syn, px, res)
                    rows.append([name, px, round(edge * px, 1), cond, preset, used, truth.n_cells,
                                 round(r.n_mean - truth.n_mean, 3), round(r.v_mean - truth.v_mean, 3),
                                 round(r.p - truth.p, 3),
                                 f"{100 * (r.n_cells - truth.n_cells) / truth.n_cells:+.1f}%",
                                 round(r.n_mean - soft.n_mean, 3), round(r.v_mean - soft.v_mean, 3),
                                 round(r.p - soft.p, 3), round(dt, 3)])
                    print(rows[-1])
    # other Poisson-line draws at ~95 px per edge (the bench's draw, seed 3, is rich in near-coincident
    # crossings: 14 of its 126 interior cells stay covered even there)
    seeds_rows = []
    for seed in (5, 7, 11):
        syn = poisson_lines(28, rng=seed)
        truth = syn.truth().report()
        fl = resolvable(syn, 1400)
        r = analyze_image(render(syn, px_per_unit=1400, line_width=3, rng=0)).report(bootstrap=0)
        seeds_rows.append([seed, round(mean_edge(syn) * 1400, 1), truth.n_cells, fl[1],
                           round(r.n_mean - truth.n_mean, 3), round(r.v_mean - truth.v_mean, 3),
                           round(r.p - truth.p, 3), f"{100 * (r.n_cells - truth.n_cells) / truth.n_cells:+.1f}%"])
        print(seeds_rows[-1])
    # other draws of Voronoi and breakup (the bench's draw is seed 3): is a met target a property of the
    # method or of one draw?
    draw_rows = []
    for (name, make), (group, draws) in itertools.product((("Voronoi", voronoi), ("breakup", breakup)),
                                                          (("tuning", DRAWS), ("held out", HELD_OUT),
                                                           ("fresh", FRESH))):
        for px in (250, 300, 450, 700):
            errs = []
            for seed in draws:
                syn = make(150, rng=seed)
                truth = syn.truth().report()
                r = analyze_image(render(syn, px_per_unit=px, line_width=3, rng=0)).report(bootstrap=0)
                errs.append((r.n_mean - truth.n_mean, r.v_mean - truth.v_mean, r.p - truth.p,
                             (r.n_cells - truth.n_cells) / truth.n_cells))
            e = np.array(errs)
            ok = ((np.abs(e[:, 0]) <= 0.1) & (np.abs(e[:, 1]) <= 0.1) & (np.abs(e[:, 2]) <= 0.05)
                  & (np.abs(e[:, 3]) <= 0.05))
            draw_rows.append([name, group, px, round(mean_edge(make(150, rng=draws[0])) * px, 1)]
                             + [f"{e[:, k].mean():+.3f} ({np.abs(e[:, k]).max():.3f})" for k in range(3)]
                             + [f"{100 * e[:, 3].mean():+.1f}% ({100 * np.abs(e[:, 3]).max():.1f}%)",
                                f"{int(ok.sum())} of {len(draws)}"])
            print(draw_rows[-1])
    # the noisy target (|Δv̄| ≤ 0.2) over the held-out draws too: one draw's noise is one sample
    noisy_rows = []
    for name, make, n_gen, pxs, draws in (("Voronoi", voronoi, 150, (250, 300, 450, 700), HELD_OUT),
                                          ("breakup", breakup, 150, (250, 300, 450, 700), HELD_OUT),
                                          ("Poisson lines", poisson_lines, 28, (450, 700, 1400), (5, 7, 11))):
        for px in pxs:
            dv = []
            for seed in draws:
                syn = make(n_gen, rng=seed)
                truth = syn.truth().report()
                img = render(syn, px_per_unit=px, line_width=3, rng=seed, **NOISY)
                dv.append(analyze_image(img).report(bootstrap=0).v_mean - truth.v_mean)
            dv = np.array(dv)
            noisy_rows.append([name, px, round(mean_edge(make(n_gen, rng=draws[0])) * px, 1),
                               ", ".join(map(str, draws)), f"{dv.mean():+.3f}", f"{np.abs(dv).max():.3f}",
                               f"{int((np.abs(dv) <= 0.2).sum())} of {len(draws)}"])
            print(noisy_rows[-1])
    lines_rows, lines_main = _lines_tables(NOISY)
    dir_rows = []
    for name, make in (("Voronoi", voronoi), ("breakup", breakup)):
        for px in (250, 300):
            e = np.vstack([wedge_errors(make(150, rng=seed), px) for seed in (3,) + DRAWS + HELD_OUT])
            for lo, hi in ((3, 6), (6, 9), (9, 12), (12, 18), (18, np.inf)):
                sel = (e[:, 4] >= lo) & (e[:, 4] < hi)
                near = (e[:, 2] >= lo) & (e[:, 2] < hi) & (e[:, 0] > 150)
                d = e[near, 1] - e[near, 0]
                flips = int(((e[near, 0] < 165) != (e[near, 1] < 165)).sum())
                dir_rows.append([name, px, f"{lo}–{hi:g}", int(sel.sum()), round(float(np.median(np.abs(e[sel, 3]))), 1),
                                 int(near.sum()), f"{d.mean():+.1f}" if d.size else "-",
                                 round(float(d.std()), 1) if d.size else "-",
                                 f"{flips} ({100 * flips / max(near.sum(), 1):.0f} %)"])
                print(dir_rows[-1])
    node_tabs = ""
    for (name, px), (tab, pairs) in sorted(diag.items()):
        node_tabs += (f"\n\n{name} node by node at {px} px/unit (clean, balanced; interior truth n → image n: "
                      + ", ".join(f"{a} → {b}: {c}" for (a, b), c in sorted(pairs.items()))
                      + "):\n\n" + table(["vertices", "read as", "truth vertices", "their corners", "image nodes",
                                           "their corners", "effect on N·n̄"], tab))
    body = ("## Image accuracy vs scale and preset (bench/image_accuracy.py)\n\n"
            "Errors (image − exact truth from the geometry) on interior n̄, v̄, p and the interior cell "
            "count, with the default reader (`auto`: the straight-crack reader where a fifth or more of the "
            "junctions are crossings, the graph reader elsewhere; the column says which it took); 3 px cracks; `noisy` adds texture, uneven light, blur σ = 1 px and noise σ = 0.05. "
            "Issue targets on clean renders: |Δv̄| ≤ 0.1, |Δn̄| ≤ 0.1, |Δp| ≤ 0.05, cells within 5%; "
            "noisy: |Δv̄| ≤ 0.2. The columns marked ′ compare with a softer truth, the exact mosaic with "
            "every edge shorter than the crack width (3 px) contracted to a point (two Y's become an X): "
            "what a raster cannot resolve. It is a yardstick for the cause of an error, not the figure "
            "the targets are stated on (the strict columns are).\n\n"
            + table(["mosaic", "px/unit", "px per mean edge", "render", "preset", "reader", "truth cells", "Δn̄", "Δv̄",
                     "Δp", "Δcells", "Δn̄′", "Δv̄′", "Δp′", "time s"], rows)
            + "\n\nWhat no raster with 3 px cracks can show at each scale (from the exact geometry): interior "
            "cells whose inradius is under half the crack width (covered by the cracks: a floor on the cell "
            "count), interior nodes closer than 3 crack widths to another vertex, and interior nodes within "
            "3 crack widths of the frame (their cracks merge with the frame line).\n\n"
            + table(["mosaic", "px/unit", "interior cells", "covered by cracks", "interior nodes",
                     "< 3w from a vertex", "< 3w from the frame"], res_rows)
            + "\n\nPoisson lines of other seeds at 1400 px/unit (clean, balanced, default reader: auto, which "
            "reads straight cracks on all of them):\n\n"
            + table(["seed", "px per mean edge", "truth cells", "covered by cracks", "Δn̄", "Δv̄", "Δp", "Δcells"],
                    seeds_rows)
            + f"\n\nVoronoi and breakup over other draws (clean, balanced): seeds {', '.join(map(str, DRAWS))} "
            f"(`tuning`: the rules' thresholds were checked on these while they were developed) and seeds "
            f"{', '.join(map(str, HELD_OUT))} (`held out`: no rule was tuned on them until the priors for coarse images, set on these and the "
            "tuning draws together), and seeds "
            f"{', '.join(map(str, FRESH))} (`fresh`: first looked at after the priors for coarse images were set). "
            "Mean error (largest "
            "|error| in brackets) and the draws meeting all four clean targets:\n\n"
            + table(["mosaic", "draws", "px/unit", "px per mean edge (first draw)", "Δn̄", "Δv̄", "Δp", "Δcells",
                     "targets met"], draw_rows)
            + "\n\nNoisy renders (texture, uneven light, blur, noise; the noise drawn with the mosaic's seed) "
            "over the held-out draws of Voronoi and breakup and the other Poisson-line draws (balanced, default "
            "reader: the graph reader for Voronoi and breakup, straight cracks for the lines): "
            "Δv̄ and the draws meeting the noisy target |Δv̄| ≤ 0.2:\n\n"
            + table(["mosaic", "px/unit", "px per mean edge (first draw)", "seeds", "mean Δv̄", "largest |Δv̄|",
                     "target met"], noisy_rows)
            + "\n\nThe straight-crack reader (`reader=\"lines\"`, `--reader lines`: straight cracks fitted whole, "
            "joined across the junction clusters that cut them, noded exactly; for mosaics of straight cracks "
            "running through their crossings). Poisson lines over the draws looked at while it was built "
            f"(seeds {', '.join(map(str, LINES_TUNING))}) and over draws never looked at "
            f"(seeds {', '.join(map(str, LINES_HELD_OUT))}); clean renders, balanced preset; mean error (largest "
            "|error|), draws meeting all four clean targets, draws meeting the noisy target (|Δv̄| ≤ 0.2 on "
            "noisy renders of the same draws), and the time against the graph reader on the same images:\n\n"
            + table(["draws", "px/unit", "px per mean edge (first draw)", "Δn̄", "Δv̄", "Δp", "Δcells",
                     "targets met", "noisy target met", "time / graph reader", "graph reader: Δn̄",
                     "graph: Δcells", "graph: targets met", "auto reads lines"], lines_rows)
            + "\n\nThe bench's main draws (seed 3) through the straight-crack reader, clean, balanced (for "
            "comparison: it is not meant for Voronoi or breakup mosaics, whose cracks end at every junction):\n\n"
            + table(["mosaic", "px/unit", "Δn̄", "Δv̄", "Δp", "Δcells"], lines_main)
            + node_tabs
            + "\n\nWhy the targets are missed at 15–18 px per edge: the direction of a branch end, and the wedges "
            "next to it, against the exact geometry, by the length of the exact edge (px) on which the branch "
            "end lies (interior vertices at least a crack width from any other, matched one to one within "
            "6 px by distance and by how well the branches agree, and read with as many branches as they "
            "have: two vertices closer than that are read either way round with the same n and v; seeds 3, {', '.join(map(str, DRAWS + HELD_OUT))}; clean, balanced). A wedge of more "
            "than 150° is counted in the row of the shorter of its two edges; *flipped*: read on the other "
            "side of θ_straight (165°) from the truth. Edges under two or three crack widths (6–9 px) lie "
            "inside their junctions' blobs: their direction is a prior (convexity, straight cracks through "
            "T's), not a measurement, and the wedges beside them flip often enough (a few hundred nodes in "
            "3,000) that a draw's Δp varies by a few hundredths from draw to draw.\n\n"
            + table(["mosaic", "px/unit", "edge px", "branch ends", "median |direction error| °",
                     "wedges > 150°", "their mean error °", "sd °", "flipped"], dir_rows)
            + "\n\nNode by node: interior image nodes and exact vertices are matched one to one within 8 px "
            "(least total distance); image nodes left over go to the nearest vertex within 8 px (a vertex read "
            "as several nodes), else 'extra'. Vertices are classed by the first that applies: another vertex within a crack "
            "width (near-coincident), a corner under 20° (shallow), the frame within 3 crack widths, another "
            "vertex within 4 crack widths (close), else isolated. 'effect on N·n̄' = corners gained − n̄ × "
            "nodes gained: the class's share of Δn̄ times the number of nodes.")
    update_section("image_accuracy", body)


def _lines_tables(noisy):
    """The straight-crack reader on Poisson lines (tuning and held-out draws) and on the main draws."""
    import numpy as np

    from mosaic2d.image import analyze_image
    from mosaic2d.synthetic import breakup, poisson_lines, render, voronoi

    rows = []
    for group, draws in (("tuning", LINES_TUNING), ("held out", LINES_HELD_OUT)):
        for px in (300, 450, 700, 1400):
            errs, gerrs, nv, t_lines, t_graph, auto = [], [], [], 0.0, 0.0, 0
            for seed in draws:
                syn = poisson_lines(28, rng=seed)
                truth = syn.truth().report()
                img = render(syn, px_per_unit=px, line_width=3, rng=0)
                t0 = time.perf_counter()
                r = analyze_image(img, reader="lines").report(bootstrap=0)
                t1 = time.perf_counter()
                g = analyze_image(img, reader="graph").report(bootstrap=0)
                t_lines, t_graph = t_lines + t1 - t0, t_graph + time.perf_counter() - t1
                gerrs.append((g.n_mean - truth.n_mean, g.v_mean - truth.v_mean, g.p - truth.p,
                              (g.n_cells - truth.n_cells) / truth.n_cells))
                auto += analyze_image(img).info["reader"]["chosen"] == "lines"
                errs.append((r.n_mean - truth.n_mean, r.v_mean - truth.v_mean, r.p - truth.p,
                             (r.n_cells - truth.n_cells) / truth.n_cells))
                rn = analyze_image(render(syn, px_per_unit=px, line_width=3, rng=seed, **noisy),
                                   reader="lines").report(bootstrap=0)
                nv.append(abs(rn.v_mean - truth.v_mean) <= 0.2)
            e, ge = np.array(errs), np.array(gerrs)
            met = lambda a: int(((np.abs(a[:, 0]) <= 0.1) & (np.abs(a[:, 1]) <= 0.1) & (np.abs(a[:, 2]) <= 0.05)
                                 & (np.abs(a[:, 3]) <= 0.05)).sum())
            rows.append([group, px, round(mean_edge(poisson_lines(28, rng=draws[0])) * px, 1)]
                        + [f"{e[:, k].mean():+.3f} ({np.abs(e[:, k]).max():.3f})" for k in range(3)]
                        + [f"{100 * e[:, 3].mean():+.1f}% ({100 * np.abs(e[:, 3]).max():.1f}%)",
                           f"{met(e)} of {len(draws)}", f"{int(sum(nv))} of {len(draws)}",
                           f"{t_lines / t_graph:.2f}", f"{ge[:, 0].mean():+.3f}", f"{100 * ge[:, 3].mean():+.1f}%",
                           f"{met(ge)} of {len(draws)}", f"{auto} of {len(draws)}"])
            print(rows[-1])
    main_rows = []
    for name, syn in (("Voronoi", voronoi(150, rng=3)), ("breakup", breakup(150, rng=3))):
        truth = syn.truth().report()
        for px in (300, 700):
            r = analyze_image(render(syn, px_per_unit=px, line_width=3, rng=0), reader="lines").report(bootstrap=0)
            main_rows.append([name, px, round(r.n_mean - truth.n_mean, 3), round(r.v_mean - truth.v_mean, 3),
                              round(r.p - truth.p, 3), f"{100 * (r.n_cells - truth.n_cells) / truth.n_cells:+.1f}%"])
            print(main_rows[-1])
    return rows, main_rows


if __name__ == "__main__":
    main()
