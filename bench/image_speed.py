"""Speed and memory of the image pipeline on a 12-megapixel crack photo.

End to end (read, segment, skeleton, graph, corners, report) against scikit-image's
Lee skeletonization alone on the same crack mask, in the same run; peak memory of
the whole analysis in a fresh process; first call against the tenth.

Run: ``python bench/image_speed.py`` (writes its section of bench/RESULTS.md).
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import table, update_section  # noqa: E402

CHILD = r"""
import json, resource, sys, time
t0 = time.perf_counter()
from mosaic2d.image import analyze_image
res = analyze_image(sys.argv[1])
rep = res.report(bootstrap=1000, rng=0)
t = time.perf_counter() - t0
print(json.dumps({"seconds": t, "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "timings": rep.timings, "cells": rep.n_cells, "nodes": rep.n_nodes}))
"""

REPEAT = r"""
import json, sys, time
t0 = time.perf_counter()
import cv2, PIL.Image, scipy.sparse.csgraph, skimage.morphology  # the libraries the pipeline imports lazily
from mosaic2d.image import analyze_image
imports = time.perf_counter() - t0
times = []
for _ in range(10):
    t0 = time.perf_counter(); analyze_image(sys.argv[1]).report(bootstrap=200, rng=0)
    times.append(time.perf_counter() - t0)
print(json.dumps({"imports": imports, "times": times}))
"""


def make_photo(path: Path, width: int, height: int, cells: int, seed: int = 0) -> None:
    from PIL import Image

    from mosaic2d.synthetic import render, voronoi

    syn = voronoi(cells, width=width / height, height=1.0, rng=seed)
    img = render(syn, px_per_unit=height, line_width=4, blur=0.8, noise=0.03, texture=0.05, uneven=0.3,
                 supersample=2, rng=seed)
    Image.fromarray(img).save(path)


def main() -> None:
    from skimage.morphology import skeletonize

    from mosaic2d.image import analyze_image

    tmp = Path(tempfile.mkdtemp())
    big = tmp / "photo_12mp.png"
    make_photo(big, 4000, 3000, 12000)
    # end to end in this process (warm imports, same conditions as the baseline), alternating
    # with the baseline
    t_pipe, t_lee = [], []
    for _ in range(5):
        t0 = time.perf_counter()
        res = analyze_image(big)
        rep = res.report(bootstrap=1000, rng=0)
        t_pipe.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        skeletonize(res.mask, method="lee")
        t_lee.append(time.perf_counter() - t0)
    # the machine is shared: compare each run with the baseline measured right after it
    pair = sorted(p / q for p, q in zip(t_pipe, t_lee))
    ratio = pair[len(pair) // 2]
    t_pipe, t_lee = min(t_pipe), min(t_lee)
    child = json.loads(subprocess.run([sys.executable, "-c", CHILD, str(big)], capture_output=True, text=True,
                                      check=True).stdout)
    small = tmp / "photo_1mp.png"
    make_photo(small, 1200, 900, 1100, seed=1)
    rep10 = json.loads(subprocess.run([sys.executable, "-c", REPEAT, str(small)], capture_output=True,
                                      text=True, check=True).stdout)
    times = rep10["times"]
    rows = [["12 MP end to end (this process, best of 5), s", round(t_pipe, 2)],
            ["Lee skeletonization alone, same mask (best of 5), s", round(t_lee, 2)],
            ["ratio end to end / Lee, median of 5 adjacent pairs (target ≤ 3)", round(ratio, 2)],
            ["12 MP in a fresh process, imports included", round(child["seconds"], 2)],
            ["peak memory of that process, MB (target < 2048)", round(child["peak_mb"])],
            ["1 MP: library imports (once per process), s", round(rep10["imports"], 3)],
            ["1 MP: first call, s", round(times[0], 3)],
            ["1 MP: tenth call, s", round(times[-1], 3)],
            ["1 MP: first / median of calls 2-10", round(times[0] / sorted(times[1:])[4], 2)]]
    stages = ", ".join(f"{k} {v:.2f} s" for k, v in rep.timings.items())
    body = ("## Image pipeline speed (bench/image_speed.py)\n\n"
            f"A 4000×3000 synthetic crack photo ({rep.n_cells} interior cells, 4 px cracks, blur, noise, "
            "texture, uneven light), read from PNG, with 1000 bootstrap resamples.\n\n"
            + table(["figure", "value"], rows) + f"\n\nStages (12 MP): {stages}.")
    print(body)
    update_section("image_speed", body)


if __name__ == "__main__":
    main()
