"""Accuracy of the image pipeline against exact synthetic truth: error vs image scale and preset.

For Voronoi, Poisson-line and binary-breakup mosaics (about 110–150 interior
cells each), rendered with 3 px cracks at several scales, clean and with
texture + uneven light + blur + noise: the errors of n̄, v̄, p and the interior
cell count against the truth computed on the geometry, and the time of each
analysis (the accuracy–speed table).

Run: ``python bench/image_accuracy.py`` (writes its section of bench/RESULTS.md).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import table, update_section  # noqa: E402

NOISY = dict(blur=1.0, noise=0.05, texture=0.08, uneven=0.5)


def mean_edge(syn) -> float:
    """Mean length of a mosaic edge (node to node), in the mosaic's units."""
    m = syn.truth()
    n_edges = m.nodes["n_branches"].sum() / 2
    return (sum(p.length for p in syn.polygons) + 2 * (syn.width + syn.height)) / 2 / n_edges


def main() -> None:
    from mosaic2d.image import analyze_image
    from mosaic2d.synthetic import breakup, poisson_lines, render, voronoi

    models = [("Voronoi", voronoi(150, rng=3)), ("Poisson lines", poisson_lines(28, rng=3)),
              ("breakup", breakup(150, rng=3))]
    rows = []
    for name, syn in models:
        truth = syn.truth().report()
        edge = mean_edge(syn)
        for px in (300, 450, 700):
            for cond, kw in (("clean", {}), ("noisy", NOISY)):
                img = render(syn, px_per_unit=px, line_width=3, rng=0, **kw)
                for preset in ("fast", "balanced", "accurate"):
                    if preset != "balanced" and cond == "noisy":
                        continue
                    t0 = time.perf_counter()
                    r = analyze_image(img, preset=preset).report(bootstrap=0)
                    dt = time.perf_counter() - t0
                    rows.append([name, px, round(edge * px, 1), cond, preset, truth.n_cells,
                                 round(r.n_mean - truth.n_mean, 3), round(r.v_mean - truth.v_mean, 3),
                                 round(r.p - truth.p, 3),
                                 f"{100 * (r.n_cells - truth.n_cells) / truth.n_cells:+.1f}%", round(dt, 3)])
                    print(rows[-1])
    body = ("## Image accuracy vs scale and preset (bench/image_accuracy.py)\n\n"
            "Errors (image − exact truth from the geometry) on interior n̄, v̄, p and the interior cell "
            "count; 3 px cracks; `noisy` adds texture, uneven light, blur σ = 1 px and noise σ = 0.05. "
            "Issue targets on clean renders: |Δv̄| ≤ 0.1, |Δn̄| ≤ 0.1, |Δp| ≤ 0.05, cells within 5%; "
            "noisy: |Δv̄| ≤ 0.2.\n\n"
            + table(["mosaic", "px/unit", "px per mean edge", "render", "preset", "truth cells", "Δn̄", "Δv̄",
                     "Δp", "Δcells", "time s"], rows))
    update_section("image_accuracy", body)


if __name__ == "__main__":
    main()
