"""DEM patterns: 2D hydrostatic tension vs pure shear (v̄ of the crack mosaic), size stability.

    python bench/dem_patterns.py [--n 5000] [--steps 80000] [--drag 0.3] [--sizes 1000] [--seeds 2]

Targets (issue 7): hydrostatic tension v̄ ≥ 5.3 and pure shear v̄ ≤ 4.6 with ≥ 5,000 particles.
The two states run side by side in two processes (the machine has 2 cores).
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import table, update_section  # noqa: E402

STATE_DIR = None
STATES = {"hydrostatic tension": (0.005, 0.005), "pure shear": (0.005, -0.005)}


def one(n, strain, seed, steps, drag):
    from dem.run import run_dem
    from dem.simulation import DEMConfig

    t = time.perf_counter()
    try:
        res = run_dem(n, dim=2, strain=strain, steps=steps, rng=seed, bootstrap=500, config=DEMConfig(drag=drag))
        r = res.report
        if STATE_DIR:  # keep the final state: the analysis can be redone without the simulation
            import numpy as np

            np.savez(Path(STATE_DIR) / f"dem2d_{n}_{strain[0]}_{strain[1]}_{seed}.npz", x=res.sim.x,
                     box=res.sim.box, labels=res.labels, radius=res.sim.radius)
    except Exception as exc:  # an unfractured small sample is a result here
        return None, f"{type(exc).__name__}: {exc}", time.perf_counter() - t
    d = r.to_dict()
    return d, None, time.perf_counter() - t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=5000)
    ap.add_argument("--steps", type=int, default=80000)
    ap.add_argument("--drag", type=float, default=0.3)
    ap.add_argument("--sizes", default="1000", help="comma-separated; empty for none")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--states-dir", help="save each run's final state (.npz) here")
    ap.add_argument("--from-states", metavar="DIR", help="only re-analyse the states saved in DIR (no simulation)")
    args = ap.parse_args(argv)
    if args.from_states:
        return reanalyse(args.from_states, args)
    global STATE_DIR
    STATE_DIR = args.states_dir
    rows = []
    with ProcessPoolExecutor(max_workers=2) as pool:
        futs = {name: pool.submit(one, args.n, strain, 1, args.steps, args.drag) for name, strain in STATES.items()}
        for name, fut in futs.items():
            r, err, sec = fut.result()
            if r is None:
                rows.append([name, args.n, "-", "-", err, "-", "-", "-", "-", f"{sec:.0f}"])
                continue
            iv = r["intervals"].get("v_mean", [float("nan")] * 2)
            rows.append([name, args.n, r["n_cells"], f"{r['n_mean']:.2f}",
                         f"{r['v_mean']:.2f} [{iv[0]:.2f}, {iv[1]:.2f}]", f"{r['p']:.2f}",
                         f"{r['pattern_evidence']['y_share']['plane']:.2f}", r["pattern"],
                         f"{100 * r['broken_fraction']:.0f}", f"{sec:.0f}"])
            print(rows[-1], flush=True)
        body = (f"2D, default model (docs/dem.md), strains ±0.5 % over {args.steps} "
                f"steps, drag η = {args.drag}; seed 1; v̄ with its bootstrap 95 % interval. "
                "Target: hydrostatic v̄ ≥ 5.3, pure shear v̄ ≤ 4.6.\n\n")
        body += table(["state", "particles", "cells", "n̄", "v̄ [95 %]", "p", "Y share", "pattern", "broken %",
                       "s"], rows)
        update_section("dem_patterns", body)  # the main table survives an interrupted sweep
        srows = []
        for n in [int(v) for v in args.sizes.split(",") if v]:
            for name, strain in STATES.items():
                futs = [pool.submit(one, n, strain, 10 + s, args.steps, args.drag) for s in range(args.seeds)]
                out = [f.result() for f in futs]
                pats = [r["pattern"] if r else "(failed)" for r, _, _ in out]
                vs = [f"{r['v_mean']:.2f}" for r, _, _ in out if r]
                srows.append([n, name, ", ".join(pats), ", ".join(vs), f"{sum(s for _, _, s in out) / len(out):.0f}"])
                print(srows[-1], flush=True)
    if srows:
        body += "\n\nParticle count vs the classified pattern (seeds 10, 11, ...; same protocol):\n\n"
        body += table(["particles", "state", "patterns", "v̄", "s per run"], srows)
        update_section("dem_patterns", body)
    return 0


def reanalyse(folder: str, args) -> int:
    """Measure saved final states with the current analysis (same table, without the run times)."""
    import numpy as np

    from dem.pattern import survey_2d
    from dem.run import V_SPLIT_2D

    rows = []
    files = []
    for spec in str(folder).split(","):  # DIR[:label], e.g. states-slow:slow,states-fast:fast
        d, _, lab = spec.partition(":")
        files += [(lab or Path(d).name, f) for f in sorted(Path(d).glob("dem2d_*.npz"))]
    for protocol, f in files:
        _, n, e1, e2, seed = f.stem.split("_")
        name = "hydrostatic tension" if float(e2) > 0 else "pure shear"
        z = np.load(f)
        mos, _, st, _ = survey_2d(z["x"], z["box"], z["labels"])
        r = mos.report(bootstrap=500, rng=1)
        iv = r.intervals.get("v_mean", [float("nan")] * 2)
        rows.append([protocol, name, int(n), int(seed), r.n_cells, f"{r.n_mean:.2f}", f"{r.v_mean:.2f} [{iv[0]:.2f}, {iv[1]:.2f}]",
                     f"{r.p:.2f}", f"{st['y_share']:.2f}", "voronoi" if r.v_mean >= V_SPLIT_2D else "primitive"])
        print(rows[-1], flush=True)
    body = ("2D, default model (docs/dem.md), strains ±0.5 %: slow = 80,000 steps, drag η = 0.3; "
            "fast = 8,000 steps, η = 3. Final states re-analysed with the current crack-mosaic analysis "
            "(`--from-states`); pattern by v̄ (≥ 5: voronoi). v̄ with its bootstrap 95 % interval. "
            "Target: hydrostatic v̄ ≥ 5.3, pure shear v̄ ≤ 4.6 with ≥ 5,000 particles.\n\n")
    body += table(["loading", "state", "particles", "seed", "cells", "n̄", "v̄ [95 %]", "p", "Y share", "pattern"],
                  rows)
    body += ("\n\nSimulation time per run on the shared machine (load ≈ 4 on 2 cores): 5,000 particles × "
             "80,000 steps ≈ 930–980 s, × 8,000 steps ≈ 100–150 s; 1,000 particles × 80,000 steps ≈ 100–140 s.")
    update_section("dem_patterns", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
