"""A real fracture network as a crack image: the image reading beside the traced map's own reading.

KB11 (../shared/data/kb11: 707 hand-digitised traces of an outcrop in Finland, from fractopo)
clipped to the largest rectangle in its mapped area, drawn as 3 px dark cracks on light ground at
several scales, and read by ``mosaic analyze``'s image pipeline (the default reader, ``auto``, and
the two readers it chooses between); the truth is the same traces read as a traced map
(:func:`mosaic2d.vector.analyze_traces`) with the snapping tolerance set to the crack width, so that
both close the same gaps between digitised traces. Unlike the synthetic mosaics, the traces curve,
end freely and meet at every angle.

Run: ``python bench/image_real_traces.py`` (writes its section of bench/RESULTS.md).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import table, update_section  # noqa: E402

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "kb11"
SCALES = (40, 80, 120, 160, 240)     # px per metre


def kb11_rectangle(data: Path = DATA):
    """The traces (shapely LineStrings) and the largest centred rectangle of the bbox's shape inside the area."""
    import json

    import shapely
    from shapely.geometry import box, shape

    traces = [g for f in json.loads((data / "KB11_traces.geojson").read_text())["features"]
              for g in shapely.get_parts(shape(f["geometry"]))]
    area = shape(json.loads((data / "KB11_area.geojson").read_text())["features"][0]["geometry"])
    x0, y0, x1, y1 = area.bounds
    cx, cy = area.centroid.x, area.centroid.y
    lo, hi = 0.0, 1.0
    for _ in range(40):
        f = (lo + hi) / 2
        rect = box(cx - f * (x1 - x0) / 2, cy - f * (y1 - y0) / 2, cx + f * (x1 - x0) / 2, cy + f * (y1 - y0) / 2)
        lo, hi = (f, hi) if area.contains(rect) else (lo, f)
    return traces, box(cx - lo * (x1 - x0) / 2, cy - lo * (y1 - y0) / 2, cx + lo * (x1 - x0) / 2, cy + lo * (y1 - y0) / 2)


def render_traces(traces, rect, px_per_m: float, line_width: float = 3.0):
    """The traces inside ``rect`` drawn as dark cracks (mosaic2d.synthetic.render)."""
    import numpy as np

    from mosaic2d.synthetic import Synthetic, render

    bx0, by0, bx1, by1 = rect.bounds
    lines = [np.asarray(t.coords)[:, :2] - (bx0, by0) for t in traces]
    syn = Synthetic(lines=lines, polygons=[], width=bx1 - bx0, height=by1 - by0)
    return render(syn, px_per_unit=px_per_m, line_width=line_width, rng=0)


def main() -> None:
    from mosaic2d.image import analyze_image
    from mosaic2d.vector import analyze_traces

    traces, rect = kb11_rectangle()
    rows = []
    for ppm in SCALES:
        truth_m = analyze_traces(traces, area=rect, snap=3.0 / ppm)
        truth = truth_m.report(bootstrap=0)
        edges = truth_m.nodes["n_branches"].sum() / 2
        clipped = sum(t.intersection(rect).length for t in traces) + rect.length
        img = render_traces(traces, rect, ppm)
        for reader in ("auto", "graph", "lines"):
            t0 = time.perf_counter()
            res = analyze_image(img, reader=reader)
            r = res.report(bootstrap=0)
            dt = time.perf_counter() - t0
            e = (r.n_mean - truth.n_mean, r.v_mean - truth.v_mean, r.p - truth.p,
                 (r.n_cells - truth.n_cells) / truth.n_cells)
            ok = abs(e[0]) <= 0.1 and abs(e[1]) <= 0.1 and abs(e[2]) <= 0.05 and abs(e[3]) <= 0.05
            rows.append([ppm, f"{img.shape[1]}×{img.shape[0]}", round(float(clipped / edges * ppm), 1), reader,
                         res.info["reader"]["chosen"], f"{truth.n_mean:.3f} / {truth.v_mean:.3f} / {truth.p:.3f} / "
                         f"{truth.n_cells}", round(e[0], 3), round(e[1], 3), round(e[2], 3), f"{100 * e[3]:+.1f}%",
                         "yes" if ok else "no", round(dt, 2)])
            print(rows[-1])
    body = ("## A real fracture network as an image (bench/image_real_traces.py)\n\n"
            "KB11 (707 hand-digitised traces of a Finnish outcrop, ../shared/data/kb11, from fractopo) clipped "
            f"to the largest centred rectangle in its mapped area ({rect.bounds[2] - rect.bounds[0]:.1f} × "
            f"{rect.bounds[3] - rect.bounds[1]:.1f} m), drawn as 3 px dark cracks and read as a photo; the truth "
            "is the same traces read as a traced map, snapping tolerance = the crack width (both close the "
            "same gaps). That is a second reading rather than exact truth: the map's corner angles come from "
            "the digitised vertices next to each node (hand-traced polylines, so a few degrees of jitter), the "
            "image's from fits over a few crack widths, and a T or Y within a few degrees of θ_straight can go "
            "either way in either reading; the differences are what a user comparing a photo with a tracing of "
            "it would see. px per mean edge: the network's length (traces in the rectangle + its boundary) over "
            "its edges, in pixels. 'within the targets': the differences within the issue's clean targets (|Δn̄|, |Δv̄| ≤ 0.1, |Δp| ≤ 0.05, "
            "cells within 5 %).\n\n"
            + table(["px/m", "image", "px per mean edge", "reader asked", "reader used",
                     "truth n̄ / v̄ / p / cells", "Δn̄", "Δv̄", "Δp", "Δcells", "within the targets", "time s"], rows))
    update_section("image_real_traces", body)


if __name__ == "__main__":
    main()
