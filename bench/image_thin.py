"""Thin cracks: 2 px cracks read at their own resolution and at twice it (the balanced preset).

Voronoi and breakup mosaics (the image_accuracy bench's draws: its tuning and held-out seeds)
rendered with 2 px cracks at 12 and 18 px per mean edge, clean, read with the balanced preset as
it is (cracks measured under 2.5 px are upsampled 2×) and with that upsampling switched off: mean
error against the exact truth, the draws meeting all four clean targets, and the time ratio.

Run: ``python bench/image_thin.py`` (writes its section of bench/RESULTS.md).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import table, update_section  # noqa: E402

SEEDS = (1, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37)


def _read(syn, px, up):
    import mosaic2d.image as im
    from mosaic2d.synthetic import render

    img = render(syn, px_per_unit=px, line_width=2, rng=0)
    saved = im.PRESETS["balanced"]["upsample_below"]
    im.PRESETS["balanced"]["upsample_below"] = saved if up else None
    try:
        t0 = time.perf_counter()
        res = im.analyze_image(img)
        dt = time.perf_counter() - t0
    finally:
        im.PRESETS["balanced"]["upsample_below"] = saved
    return res, dt


def main() -> None:
    import numpy as np

    from mosaic2d.synthetic import breakup, voronoi

    rows = []
    t_all = time.perf_counter()
    for name, make in (("Voronoi", voronoi), ("breakup", breakup)):
        for px in (200, 300):
            out = {}
            for up in (False, True):
                d, met, secs, widths = [], 0, 0.0, []
                for seed in SEEDS:
                    syn = make(150, rng=seed)
                    t = syn.truth().report()
                    res, dt = _read(syn, px, up)
                    r = res.report(bootstrap=0)
                    e = [r.n_mean - t.n_mean, r.v_mean - t.v_mean, r.p - t.p, (r.n_cells - t.n_cells) / t.n_cells]
                    met += abs(e[0]) <= 0.1 and abs(e[1]) <= 0.1 and abs(e[2]) <= 0.05 and abs(e[3]) <= 0.05
                    d.append(e)
                    secs += dt
                    widths.append(res.info["segmentation"]["crack_width"])
                out[up] = (np.array(d), met, secs, float(np.median(widths)))
            edge = px * 0.0605  # mean edge of these draws ≈ 0.06 units
            for up in (False, True):
                d, met, secs, wid = out[up]
                rows.append([name, px, round(edge, 1), "2× (balanced)" if up else "as given", wid,
                             f"{d[:, 0].mean():+.3f} ({np.abs(d[:, 0]).max():.3f})",
                             f"{d[:, 1].mean():+.3f} ({np.abs(d[:, 1]).max():.3f})",
                             f"{d[:, 2].mean():+.3f} ({np.abs(d[:, 2]).max():.3f})",
                             f"{100 * d[:, 3].mean():+.1f}%", f"{met} of {len(SEEDS)}",
                             round(secs / out[False][2], 2)])
                print(rows[-1])
    body = ("## Thin cracks (bench/image_thin.py)\n\n"
            f"Voronoi and breakup draws (seeds {', '.join(map(str, SEEDS))}) rendered clean with 2 px cracks, "
            "read with the balanced preset at their own resolution ('as given': its upsampling switched off) "
            "and as the preset reads them (cracks measured under 2.5 px: the mask doubled before the "
            "skeleton). Mean error (largest |error|), draws meeting all four clean targets (|Δn̄|, |Δv̄| ≤ "
            "0.1, |Δp| ≤ 0.05, cells within 5 %), and the time against 'as given'. px per mean edge is for "
            "the typical draw.\n\n"
            + table(["mosaic", "px/unit", "px per mean edge", "read", "crack width measured (px)", "Δn̄", "Δv̄",
                     "Δp", "Δcells", "targets met", "time / as given"], rows)
            + f"\n\n{time.perf_counter() - t_all:.0f} s.")
    update_section("image_thin", body)


if __name__ == "__main__":
    main()
