"""DEM speed: particle-steps per second per core, native numpy vs LAMMPS bpm/rotational, same sample.

    python bench/dem_speed.py [--n2d 10000] [--n3d 20000] [--steps 100] [--full]

``--full`` also times a 2D run of --n2d particles to full fragmentation
(hydrostatic tension, the default 8000 steps). Figures go to bench/RESULTS.md.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import table, update_section  # noqa: E402


def native(sample, steps, strain):
    from dem.simulation import DEMConfig, Simulation

    sim = Simulation(sample, DEMConfig(), strain=strain, steps=8000)
    sim.run(5)
    t = time.perf_counter()
    sim.run(steps)
    dt = time.perf_counter() - t
    return sample.n * steps / dt, sim


def lammps_rate(sample, steps, strain):
    from dem.lammps import load_lammps, write_lammps
    from dem.simulation import DEMConfig

    lmp = load_lammps()
    if lmp is None:
        return None
    with tempfile.TemporaryDirectory() as d:
        write_lammps(sample, d, config=DEMConfig(), strain=strain, steps=steps, dump_every=10 * steps)
        cwd = os.getcwd()
        os.chdir(d)
        try:
            L = lmp.lammps(cmdargs=["-log", "log.lammps", "-screen", "none", "-nocite"])
            L.file("in.bpm")
            L.close()
            loop = next(line for line in open("log.lammps") if line.startswith("Loop time"))
        finally:
            os.chdir(cwd)
    seconds = float(loop.split()[3])
    return sample.n * steps / seconds


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n2d", type=int, default=10000)
    ap.add_argument("--n3d", type=int, default=20000)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--full", action="store_true")
    args = ap.parse_args(argv)
    from dem.sample import prepare_sample

    rows = []
    for dim, n in ((2, args.n2d), (3, args.n3d)):
        t = time.perf_counter()
        s = prepare_sample(n, dim=dim, rng=0)
        prep = time.perf_counter() - t
        strain = [0.0005] * dim  # elastic: no bond breaks within the timed steps
        ours, _ = native(s, args.steps, strain)
        theirs = lammps_rate(s, 10 * args.steps, strain)
        rows.append([f"{dim}D", n, len(s.bonds), f"{prep:.1f}", f"{ours:.3g}",
                     f"{theirs:.3g}" if theirs else "n/a", f"{ours / theirs:.2f}" if theirs else "n/a"])
        print(rows[-1], flush=True)
    body = ("Bonded sample, elastic loading, one process, one thread each. Particle-steps per second "
            "per core (the machine is shared: absolute rates vary with its load, the ratio is measured side by side); LAMMPS = pip wheel, bond_style bpm/rotational + pair granular on the same sample "
            "(its own loop time, 10× the steps).\n\n")
    body += table(["dim", "particles", "bonds", "prep s", "numpy p-steps/s", "LAMMPS p-steps/s", "numpy/LAMMPS"],
                  rows)
    if args.full:
        from dem.run import run_dem

        t = time.perf_counter()
        res = run_dem(args.n2d, dim=2, strain=(0.005, 0.005), steps=8000, rng=1, bootstrap=0)
        total = time.perf_counter() - t
        r = res.report
        hist = r.extra["history"]["broken_fraction"]
        k90 = next(k for k, b in enumerate(hist) if b >= 0.9 * hist[-1])
        body += (f"\n\n2D, {args.n2d} particles, hydrostatic tension 0.5 % over 8000 steps: "
                 f"{total:.0f} s in all (sample {r.timings['sample']:.0f} s, simulation "
                 f"{r.timings['simulate']:.0f} s, analysis {r.timings['analyze']:.1f} s); broken bonds "
                 f"{100 * hist[-1]:.1f} %, 90 % of them broken by step {k90 * 100}; "
                 f"{r.extra['fragments']} fragments.")
        print(body.splitlines()[-1])
    update_section("dem_speed", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
