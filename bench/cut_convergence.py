"""Convergence of the cut model's interior means f̄(N), v̄(N) toward the cuboid [6, 8] (paper Fig. 6c).

Run: ``python bench/cut_convergence.py [--workers 2] [--fragments 20000]``: a table in RESULTS.md
and ``bench/cut_convergence.png``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import tempfile

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import table, update_section  # noqa: E402

from mosaic3d.stats import cluster_interval  # noqa: E402
from mosaicrun._ensemble import run_ensemble  # noqa: E402
from mosaicrun.commands.cut import realization  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--fragments", type=int, default=20_000, help="interior fragments per N (about)")
    ap.add_argument("--planes", default="5:60:5", help="start:stop:step of N (inclusive)")
    args = ap.parse_args()
    a, b, c = (int(x) for x in args.planes.split(":"))
    rows, data = [], []
    t_all = time.perf_counter()
    for n in range(a, b + 1, c):
        # a pilot of 20 realizations sets how many give about --fragments interior cells
        t0 = time.perf_counter()
        # the store makes the pilot's 20 realizations the first 20 of the full run
        params = {"n_planes": n, "keep": "interior"}
        with tempfile.TemporaryDirectory() as store:
            res, _ = run_ensemble(realization, params, 20, seed=n, workers=args.workers, store=store,
                                  desc=f"N={n}")
            per = max(0.05, np.mean([x["f"].size for x in res]))
            r = int(np.clip(np.ceil(args.fragments / per), 20, 4000))
            if r > 20:
                res, _ = run_ensemble(realization, params, r, seed=n, workers=args.workers, store=store,
                                      desc=f"N={n}")
        fm, fi = cluster_interval([x["f"] for x in res])
        vm, vi = cluster_interval([x["v"] for x in res])
        k = sum(x["f"].size for x in res)
        dt = time.perf_counter() - t0
        dist = float(np.hypot(fm - 6.0, vm - 8.0))   # distance of [f̄, v̄] from the primitive attractor
        rows.append([n, r, k, fm, f"[{fi[0]:.3f}, {fi[1]:.3f}]", vm, f"[{vi[0]:.3f}, {vi[1]:.3f}]",
                     f"{dist:.3f}", f"{dt:.1f}", f"{1e3 * dt / max(k, 1):.3f}"])
        data.append((n, fm, fi, vm, vi))
        print(*rows[-1])
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    ns = np.array([d[0] for d in data])
    for j, (name, col, ref) in enumerate((("f̄", "C0", 6), ("v̄", "C3", 8))):
        m = np.array([d[1 + 2 * j] for d in data])
        iv = np.array([d[2 + 2 * j] for d in data])
        ax.errorbar(ns, m, yerr=[m - iv[:, 0], iv[:, 1] - m], fmt="o-", color=col, ms=3, capsize=2, label=name)
        ax.axhline(ref, color=col, ls="--", lw=0.8)
    ax.set_xlabel("number of planes N")
    ax.set_ylabel("interior-cell mean")
    ax.set_title("Cut model: convergence to the cuboid [f̄, v̄] = [6, 8]")
    ax.legend()
    fig.tight_layout()
    out = Path(__file__).with_name("cut_convergence.png")
    fig.savefig(out, dpi=120)
    body = "\n".join(["### Cut model convergence (`bench/cut_convergence.py`)", "",
                      table(["N", "realizations", "interior fragments", "f̄", "95% f̄", "v̄", "95% v̄",
                            "distance from [6, 8]", "s", "ms per fragment"], rows),
                      "", f"Intervals are cluster-robust (realizations as clusters; Student's t at realizations − 1 degrees of freedom). Plot: `bench/{out.name}`. "
                      f"Total {time.perf_counter() - t_all:.0f} s on {args.workers} workers."])
    update_section("cut_convergence", body)


if __name__ == "__main__":
    main()
