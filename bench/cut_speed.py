"""Speed of the cut model: one realization at N = 50, an honest naive baseline, the 600k ensemble.

Run: ``python bench/cut_speed.py [--workers 2] [--target 600000]``. Writes its section of RESULTS.md.

Baseline (same run, same planes): the obvious exact method without our engine —
every cell kept as its halfspaces and re-solved with scipy's
``HalfspaceIntersection`` (Qhull) each time a plane splits it.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial import HalfspaceIntersection

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import table, update_section  # noqa: E402

from mosaic3d.cut import cut_cube, random_planes  # noqa: E402
from mosaicrun._ensemble import run_ensemble  # noqa: E402
from mosaicrun.commands.cut import realization  # noqa: E402

EPS = 1e-10


def naive_cells(normals, offsets):
    """Per-cell halfspace re-solve with Qhull (see module docstring); returns (f, v, interior) rows."""
    a = np.vstack([-np.eye(3), np.eye(3)])
    b = np.concatenate([np.zeros(3), np.ones(3)])
    v = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    cells = [(a, b, v)]
    for n, d in zip(normals, offsets):
        out = []
        for a, b, v in cells:
            s = v @ n - d
            if s.max() <= EPS or s.min() >= -EPS:
                out.append((a, b, v))
                continue
            centre = v.mean(axis=0)
            for sign in (1, -1):
                q = v[sign * s > EPS].mean(axis=0)
                sq, sc = sign * (q @ n - d), sign * (centre @ n - d)
                lam = 0.5 if sc >= 0 else 0.5 * min(1.0, sq / (sq - sc))
                a2, b2 = np.vstack([a, -sign * n]), np.append(b, -sign * d)
                hs = HalfspaceIntersection(np.column_stack([a2, -b2]), q + lam * (centre - q))
                pts = np.unique(np.round(hs.intersections, 11), axis=0)
                keep = (np.abs(pts @ a2.T - b2) < 1e-9).sum(axis=0) >= 3
                out.append((a2[keep], b2[keep], pts))
        cells = out
    return [(len(a), len(v), not ((np.abs(a) == 1).sum(1) == 1).any()) for a, b, v in cells]


def peak_mib(who) -> float:
    return resource.getrusage(who).ru_maxrss / 1024.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--target", type=int, default=600_000, help="interior fragments of the ensemble")
    ap.add_argument("--planes", type=int, default=50)
    args = ap.parse_args()
    n = args.planes
    load0 = os.getloadavg()[0]
    normals, offsets = random_planes(n, rng=2020)
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        cells = cut_cube(normals, offsets)
        times.append(time.perf_counter() - t0)
    ours = float(np.median(times))
    t0 = time.perf_counter()
    naive = naive_cells(normals, offsets)
    t_naive = time.perf_counter() - t0
    same = sorted(naive) == sorted(zip(cells.f.tolist(), cells.v.tolist(), cells.interior.tolist()))
    print(f"N={n}: {cells.n_cells} cells ({int(cells.interior.sum())} interior) in {ours:.3f} s; "
          f"naive per-cell Qhull {t_naive:.2f} s ({t_naive / ours:.0f}x slower); same cells: {same}")
    # the ensemble: realizations until the target number of interior fragments
    per_real = max(1, int(cells.interior.sum()))
    r = int(np.ceil(args.target / per_real * 1.05))
    params = {"n_planes": n, "keep": "interior"}
    t0 = time.perf_counter()
    res = run_ensemble(realization, params, r, seed=1, workers=args.workers)[0]
    t_ens = time.perf_counter() - t0
    got = sum(int(x["f"].size) for x in res)
    while got < args.target:        # top up (rarely needed)
        more = run_ensemble(realization, params, 4, seed=10_000 + len(res), workers=args.workers)[0]
        res += more
        got += sum(int(x["f"].size) for x in more)
        t_ens = time.perf_counter() - t0
    f = np.concatenate([x["f"] for x in res])
    v = np.concatenate([x["v"] for x in res])
    mem_self, mem_children = peak_mib(resource.RUSAGE_SELF), peak_mib(resource.RUSAGE_CHILDREN)
    print(f"ensemble: {len(res)} realizations, {got} interior fragments in {t_ens:.1f} s on "
          f"{args.workers} workers ({got / t_ens:.0f} fragments/s); f̄ = {f.mean():.4f}, v̄ = {v.mean():.4f}; "
          f"peak RSS parent {mem_self:.0f} MiB, largest worker {mem_children:.0f} MiB")
    rows = [["one realization N=%d, all %d cells" % (n, cells.n_cells), f"{ours:.3f} s",
             f"{cells.n_cells / ours:.0f}"],
            ["naive baseline (per-cell Qhull), same planes", f"{t_naive:.2f} s", f"{cells.n_cells / t_naive:.0f}"],
            [f"ensemble {len(res)} × N={n} → {got} interior fragments, {args.workers} workers",
             f"{t_ens:.1f} s", f"{got / t_ens:.0f}"]]
    body = "\n".join([
        "### Cut model speed (`bench/cut_speed.py`)", "",
        table(["run", "time", "cells (fragments) / s"], rows), "",
        f"- Engine vs naive baseline on the same {n} planes: **{t_naive / ours:.0f}× faster**, "
        f"identical (f, v, interior) multisets: {same}.",
        f"- Targets: N = 50 realization under 2 s ({ours:.2f} s); {args.target} fragment ensemble under "
        f"5 min on 2 cores ({t_ens:.0f} s); memory under 2 GB (peak RSS parent {mem_self:.0f} MiB, "
        f"largest worker {mem_children:.0f} MiB).",
        f"- Ensemble means: f̄ = {f.mean():.4f}, v̄ = {v.mean():.4f} (interior cells, N = {n}).",
        f"- Load average during the run (shared machine): {load0:.1f} at start, {os.getloadavg()[0]:.1f} at end.",
    ])
    update_section("cut_speed", body)


if __name__ == "__main__":
    main()
