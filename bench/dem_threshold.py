"""Calibration of the sections' Y-share threshold (dem.pattern.Y_SHARE) on exact 3D mosaics.

    python bench/dem_threshold.py [--mosaics 12]

Exact Poisson–Voronoi, primitive (plane-cut) and columnar (Voronoi prisms cut along z) mosaics are
sampled by a random cloud of unit density, as a DEM sample would be, and read through the same
sections and junction reader as a DEM run (three sections per orientation). The threshold must lie
between what exact Voronoi and exact primitive sections read; this script prints both ranges and
writes the ``dem_threshold`` section of bench/RESULTS.md. Rerun it whenever the junction reader
(mosaic2d) changes.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import table, update_section  # noqa: E402

L = 16.0


def shares(kind: str, seed: int) -> dict:
    from dem.pattern import _pooled_share, section_survey

    from dem._exact import cloud_mosaic

    pts, box, lab = cloud_mosaic(kind, seed, side=L)
    survey = section_survey(pts, box, lab, sections=3, min_fragment=1)
    return {a: _pooled_share(rows) for a, rows in survey.items()}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mosaics", type=int, default=24)
    args = ap.parse_args(argv)
    from dem.pattern import Y_SHARE

    t0 = time.perf_counter()
    got = {k: [shares(k, s) for s in range(args.mosaics)] for k in ("voronoi", "primitive", "columnar")}
    vor = np.array([list(d.values()) for d in got["voronoi"]]).ravel()
    pri = np.array([list(d.values()) for d in got["primitive"]]).ravel()
    col_z = np.array([d["z"] for d in got["columnar"]])
    col_xy = np.array([[d["x"], d["y"]] for d in got["columnar"]]).ravel()
    rows = [["exact Voronoi (every orientation)", f"{vor.min():.3f}", f"{vor.mean():.3f}", f"{vor.max():.3f}",
             int((vor < Y_SHARE).sum()), vor.size],
            ["exact primitive (every orientation)", f"{pri.min():.3f}", f"{pri.mean():.3f}", f"{pri.max():.3f}",
             int((pri >= Y_SHARE).sum()), pri.size],
            ["columnar, sections normal to z", f"{col_z.min():.2f}", f"{col_z.mean():.2f}", f"{col_z.max():.2f}",
             int((col_z < Y_SHARE).sum()), col_z.size],
            ["columnar, sections normal to x, y", f"{col_xy.min():.2f}", f"{col_xy.mean():.2f}", f"{col_xy.max():.2f}",
             int((col_xy >= Y_SHARE).sum()), col_xy.size]]
    gap = (pri.max(), vor.min())
    body = (f"Y share of the interior junctions read on three sections per orientation of exact 3D mosaics "
            f"({args.mosaics} of each kind, 4,000 sample points in a periodic cube of side {L:g}, ~67 points per "
            f"Voronoi cell), through the DEM's section reader (dem.pattern.section_survey). The threshold "
            f"dem.pattern.Y_SHARE = {Y_SHARE:g}; 'misread' counts orientations on the wrong side of it.\n\n"
            + table(["mosaic", "min", "mean", "max", "misread", "orientations"], rows)
            + f"\n\nHighest exact primitive {gap[0]:.3f}, lowest exact Voronoi {gap[1]:.3f}; midway between the "
              f"means {(vor.mean() + pri.mean()) / 2:.3f}. {time.perf_counter() - t0:.0f} s.")
    print(body)
    update_section("dem_threshold", body)


if __name__ == "__main__":
    main()
