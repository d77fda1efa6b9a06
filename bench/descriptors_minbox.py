"""Accuracy of the smallest box (Y1, Y2): against a brute force over rotations and a costlier search.

Run: ``python bench/descriptors_minbox.py [--hulls 100] [--cells 100] [--reference 5000]``.
Brute force: best of 2,000 random rotations, then Nelder–Mead over rotation vectors from the 12
best (with a restart). Reference: the same search as ``min_volume_box`` with 97 samples on every
interval, no pruning and 60 refinement steps. Also counts how often the optimum is not face-flush.
"""

from __future__ import annotations

import argparse
import functools
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import table, update_section  # noqa: E402

import mosaic3d._minbox as mb  # noqa: E402
from mosaic3d import _solids, concat_cells, cut_model  # noqa: E402
from mosaic3d.axes import min_volume_box  # noqa: E402
from mosaic3d.polyhedra import from_cells, from_points  # noqa: E402


def brute_force(q, rng, samples=2000, starts=12):
    rots = Rotation.random(samples, random_state=int(rng.integers(1 << 31))).as_matrix()
    pr = np.einsum("rij,nj->rni", rots, q)
    vols = np.prod(pr.max(1) - pr.min(1), axis=1)
    best = vols.min()

    def vol(r, r0):
        p = q @ (Rotation.from_rotvec(r).as_matrix() @ r0).T
        return float(np.prod(p.max(0) - p.min(0)))

    for s in np.argsort(vols)[:starts]:
        x = np.zeros(3)
        for step in (0.05, 0.005):
            res = minimize(vol, x, args=(rots[s],), method="Nelder-Mead",
                           options={"xatol": 1e-12, "fatol": 1e-16, "maxiter": 3000,
                                    "initial_simplex": np.vstack([x, x + step * np.eye(3)])})
            x, best = res.x, min(best, res.fun)
    return best


def with_search(p, **kw):
    orig = mb.edge_pair_candidates
    mb.edge_pair_candidates = functools.partial(orig, **kw)
    try:
        return min_volume_box(p)
    finally:
        mb.edge_pair_candidates = orig


def flush_only(p):
    """Families 1 and 2 only (face-flush, edge along a box edge): the edge–edge search switched off."""
    orig = mb.edge_pair_candidates
    mb.edge_pair_candidates = lambda x, *a, **k: (np.zeros(0, int), np.zeros(0), np.zeros((0, 3, 3)))
    try:
        return min_volume_box(p)["volume"]
    finally:
        mb.edge_pair_candidates = orig


def cut_cells(n, seed):
    rng = np.random.default_rng(seed)
    parts, total = [], 0
    while total < n:
        parts.append(cut_model(50, rng=rng))
        total += parts[-1].n_cells
    return from_cells(concat_cells(parts).take(np.arange(n)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--hulls", type=int, default=100)
    ap.add_argument("--cells", type=int, default=100)
    ap.add_argument("--reference", type=int, default=5000, help="cut-model cells for the reference run")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    hulls = [_solids.random_hull(int(k), rng) * rng.uniform(0.2, 1.0, 3) for k in rng.integers(4, 40, args.hulls)]
    cells = cut_cells(args.cells, 1)
    rows = []
    for name, pts in (("random hulls (4–40 points)", hulls),
                      ("cut-model cells (N = 50)", [cells.cell_vertices(i) for i in range(len(cells))])):
        p, _ = from_points(pts)
        box = min_volume_box(p)["volume"]
        flush = flush_only(p)
        t0 = time.perf_counter()
        brute = np.array([brute_force(q, rng) for q in pts])
        t_brute = time.perf_counter() - t0
        r = box / brute - 1
        rows.append([name, len(pts), f"{r.max():.1e}", int((r > 1e-9).sum()), f"{(brute < box).mean():.2f}",
                     int((flush > brute * (1 + 1e-6)).sum()), f"{(flush / brute - 1).max():.3f}",
                     round(t_brute / len(pts), 2)])
        print(rows[-1], flush=True)
    ref_cells = cut_cells(args.reference, 3)
    t0 = time.process_time()
    fast = min_volume_box(ref_cells)
    t_fast = time.process_time() - t0
    saved, mb._PRUNE = mb._PRUNE, 10 ** 6
    t0 = time.process_time()
    ref = with_search(ref_cells, m0=3, slack0=1e9, m=97, slack=1e9, iters=60)
    t_ref = time.process_time() - t0
    mb._PRUNE = saved
    r = fast["volume"] / ref["volume"] - 1
    dy = np.maximum(abs(fast["Y1"] - ref["Y1"]), abs(fast["Y2"] - ref["Y2"]))
    line = (f"{len(ref_cells):,} cut-model cells against the costlier search: largest relative excess "
            f"{r.max():.1e}, {int((r > 1e-9).sum())} boxes above 10⁻⁹; Y1 or Y2 differ by more than 0.01 on "
            f"{int((dy > 0.01).sum())} cells (largest {dy.max():.2f}; ties of the volume are broken towards the "
            f"most isotropic box in both); CPU time "
            f"{1e6 * t_fast / len(ref_cells):.0f} µs / cell vs {1e6 * t_ref / len(ref_cells):.0f} µs / cell.")
    print(line)
    body = ("Smallest box (Y1, Y2) against a brute force over rotations (best of 2,000 random rotations, "
            "then Nelder–Mead from the 12 best, with a restart). *excess* = box / brute − 1 (negative: "
            "the box is smaller); *not face-flush* = cases where the best face-flush or edge-aligned box "
            "is larger than the brute force by more than 10⁻⁶:\n\n"
            + table(["bodies", "n", "largest excess", "> 1e-9", "share brute < box", "not face-flush",
                     "largest face-flush excess", "brute s / body"], rows)
            + "\n\n" + line)
    if not args.no_write:
        update_section("descriptors_minbox", body)
        print("wrote bench/RESULTS.md section descriptors_minbox")


if __name__ == "__main__":
    main()
