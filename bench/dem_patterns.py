"""DEM patterns: 2D hydrostatic tension vs pure shear (v̄ of the crack mosaic), size stability.

    python bench/dem_patterns.py [--n 5000] [--sizes 500,1000,2000] [--seeds 2]

Targets (issue 7): hydrostatic tension v̄ ≥ 5.3 and pure shear v̄ ≤ 4.6 with ≥ 5,000 particles.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import table, update_section  # noqa: E402

STATES = {"hydrostatic tension": (0.005, 0.005), "pure shear": (0.005, -0.005)}


def one(n, strain, seed):
    from dem.run import run_dem

    t = time.perf_counter()
    r = run_dem(n, dim=2, strain=strain, steps=8000, rng=seed, bootstrap=500).report
    return r, time.perf_counter() - t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=5000)
    ap.add_argument("--sizes", default="500,1000,2000")
    ap.add_argument("--seeds", type=int, default=2)
    args = ap.parse_args(argv)
    rows = []
    for name, strain in STATES.items():
        r, sec = one(args.n, strain, 1)
        iv = r.intervals.get("v_mean", [float("nan")] * 2)
        rows.append([name, args.n, r.n_cells, f"{r.n_mean:.2f}", f"{r.v_mean:.2f} [{iv[0]:.2f}, {iv[1]:.2f}]",
                     f"{r.p:.2f}", f"{r.extra['pattern_evidence']['y_share']['plane']:.2f}", r.pattern,
                     f"{100 * r.extra['broken_fraction']:.0f}", f"{sec:.0f}"])
        print(rows[-1], flush=True)
    body = ("2D, default model (docs/dem.md), strains ±0.5 % over 8000 steps, seed 1; v̄ with its bootstrap "
            "95 % interval. Target: hydrostatic v̄ ≥ 5.3, pure shear v̄ ≤ 4.6.\n\n")
    body += table(["state", "particles", "cells", "n̄", "v̄ [95 %]", "p", "Y share", "pattern", "broken %", "s"],
                  rows)
    srows = []
    for n in [int(v) for v in args.sizes.split(",") if v]:
        for name, strain in STATES.items():
            pats, vs, secs = [], [], []
            for seed in range(args.seeds):
                try:
                    r, sec = one(n, strain, 10 + seed)
                    pats.append(r.pattern)
                    vs.append(r.v_mean)
                except Exception as exc:  # an unfractured small sample is a result here
                    pats.append(f"({type(exc).__name__})")
                    sec = float("nan")
                secs.append(sec)
            srows.append([n, name, ", ".join(pats), ", ".join(f"{v:.2f}" for v in vs),
                          f"{sum(secs) / len(secs):.0f}"])
            print(srows[-1], flush=True)
    body += "\n\nParticle count vs the classified pattern (seeds 10, 11, ...):\n\n"
    body += table(["particles", "state", "patterns", "v̄", "s per run"], srows)
    update_section("dem_patterns", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
