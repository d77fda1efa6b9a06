"""DEM speed: particle-steps per second per core, native numpy vs LAMMPS bpm/rotational, same sample.

    python bench/dem_speed.py [--n2d 10000] [--n3d 20000] [--steps 200] [--rounds 5] [--full] [--quick]

3D runs the kernel in both precisions (DEMConfig.precision "double" and "mixed"), a row each;
LAMMPS runs in double.

Both codes run in this one process, one thread each (BLAS/OpenMP pinned to one
thread), on the same prepared bonded sample under the same elastic loading,
alternately for ``--rounds`` rounds of ``--steps`` steps each; each side's best round counts. Per core
means CPU time: on a shared machine the wall time of either code stretches with
the others' load, its CPU time much less. For LAMMPS that is its own "Loop time"
times its reported "% CPU use" (setup excluded); for numpy the process time of
the timed steps. Wall-time ratios are printed too.

``--full`` also times a 2D run of --n2d particles to full fragmentation
(hydrostatic tension, the default 8000 steps). ``--quick`` is a smoke run
(2,000 / 4,000 particles, one round, 20 steps) that does not touch RESULTS.md.
Figures go to bench/RESULTS.md.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one thread each, before numpy or LAMMPS load

import argparse  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import table, update_section  # noqa: E402


def native(sample, steps, strain, precision="double"):
    """(CPU seconds, wall seconds) per particle-step of the native run, and the simulation."""
    from dem.simulation import DEMConfig, Simulation

    sim = Simulation(sample, DEMConfig(precision=precision), strain=strain, steps=8000)
    sim.run(5)
    c, w = time.process_time(), time.perf_counter()
    sim.run(steps)
    c, w = time.process_time() - c, time.perf_counter() - w
    return c / (sample.n * steps), w / (sample.n * steps), sim


def reference(sample, steps, strain):
    """CPU seconds per particle-step with the straightforward reference functions (the code before the
    kernel: dem.bonds.bond_forces with its dashpots, dem.contacts.contact_forces on every neighbour pair,
    Bonds.rotate)."""
    import numpy as np

    from dem.bonds import bond_forces
    from dem.contacts import contact_forces
    from dem.simulation import DEMConfig, Simulation

    sim = Simulation(sample, DEMConfig(), strain=strain, steps=8000)

    def forces():
        damp = (sim.v, sim.w, sim.radius, sim.mass, sim.config.bond_damping, sim.rate)
        fb, tb, vir_b, tres = bond_forces(sim.bonds, sim.x, sim.box, sim.n, damping=damp)
        pairs = sim._contact_candidates()
        fc, tc, vir_c, sim._n_contacts = contact_forces(pairs, sim.x, sim.v, sim.w, sim.radius, sim.box,
                                                        sim.contact, rate=sim.rate, overlap0=sim._overlap0)
        sim._virial = vir_b + vir_c
        breaking = tres > sim.bonds.model.tresca
        if np.any(breaking):
            sim.break_time[sim.bonds.break_bonds(breaking)] = sim.t
        return fb + fc, tb + tc

    sim.forces = forces
    sim._kernel.rotate = lambda w, dt, lazy=False: sim.bonds.rotate(w, dt)
    sim.run(2)
    c = time.process_time()
    sim.run(steps)
    return (time.process_time() - c) / (sample.n * steps)


def lammps_times(sample, steps, strain):
    """(CPU seconds, wall seconds) per particle-step of LAMMPS' loop on the same sample; None without LAMMPS."""
    from dem.lammps import load_lammps, run_input, write_lammps
    from dem.simulation import DEMConfig

    if load_lammps() is None:
        return None
    with tempfile.TemporaryDirectory() as d:
        write_lammps(sample, d, config=DEMConfig(), strain=strain, steps=steps, dump_every=10 * steps)
        run_input(d, log="log.lammps")
        log = (Path(d) / "log.lammps").read_text().splitlines()
    loop = float(next(line for line in log if line.startswith("Loop time")).split()[3])
    cpu = float(next(line for line in log if "% CPU use" in line).split("%")[0])
    return loop * cpu / 100.0 / (sample.n * steps), loop / (sample.n * steps)


def stage_profile(sim, steps=10):
    """CPU seconds per step of the kernel's stages (cProfile on process time), for the record."""
    import cProfile
    import pstats

    pr = cProfile.Profile(time.process_time)
    pr.enable()
    sim.run(steps)
    pr.disable()
    st = pstats.Stats(pr).stats
    out = {}
    for (file, _, name), (_, _, tottime, cumtime, _) in st.items():
        if file.endswith(("_fast.py", "_beam.py", "_beam3.py", "_frames.py", "_mixed.py", "integrate.py",
                          "neighbors.py")):
            key = "bincount" if name == "<listcomp>" else name  # the kernel's scatter: one bincount a row
            out[key] = out.get(key, 0.0) + tottime / steps
        elif name == "<method 'take' of 'numpy.ndarray' objects>":
            out["take"] = out.get("take", 0.0) + tottime / steps
        elif name.endswith(".c_einsum>") or (name == "bincount" and file.endswith("multiarray.py")):
            key = "einsum" if name.endswith(".c_einsum>") else "bincount"  # numpy's C loops, by name
            out[key] = out.get(key, 0.0) + tottime / steps
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n2d", type=int, default=10000)
    ap.add_argument("--n3d", type=int, default=20000)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--full", action="store_true")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    if args.quick:
        args.n2d, args.n3d, args.steps, args.rounds, args.full = 2000, 4000, 20, 1, False
    from dem.sample import prepare_sample

    rows, profiles = [], []
    for dim, n in ((2, args.n2d), (3, args.n3d)):
        t = time.perf_counter()
        s = prepare_sample(n, dim=dim, rng=0)
        prep = time.perf_counter() - t
        strain = [0.0005] * dim  # elastic: no bond breaks within the timed steps
        # 3D: both precisions of the bond pass (DEMConfig.precision; 2D runs in double either way)
        precisions = ("double", "mixed") if dim == 3 else ("double",)
        ours, theirs, sims = {p: [] for p in precisions}, [], {}
        for _ in range(args.rounds):
            for p in precisions:
                c, w, sims[p] = native(s, args.steps, strain, p)
                ours[p].append((c, w))
            lt = lammps_times(s, args.steps, strain)
            if lt is not None:
                theirs.append(lt)
        rc = reference(s, max(args.steps // 4, 5), strain)
        for p in precisions:
            oc, ow = min(c for c, _ in ours[p]), min(w for _, w in ours[p])
            profiles.append((f"{dim}D {p}", stage_profile(sims[p])))
            row = [f"{dim}D", p, n, len(s.bonds), f"{prep:.1f}", f"{1 / rc:.3g}", f"{1 / oc:.3g}"]
            if theirs:
                lc, lw = min(c for c, _ in theirs), min(w for _, w in theirs)
                row += [f"{1 / lc:.3g}", f"{lc / oc:.2f}", f"{lw / ow:.2f}"]
            else:
                row += ["n/a", "n/a", "n/a"]
            rows.append(row)
            print(row, flush=True)
    body = ("Bonded sample, elastic loading, one process, one thread each, LAMMPS (pip wheel: bond_style "
            "bpm/rotational + pair granular hertz, same sample, bonds, skin, dt, drag, deform) and numpy "
            f"alternately in {args.rounds} rounds of {args.steps} steps, best round each (LAMMPS: its loop "
            "only, setup excluded). Particle-steps per CPU-second of one core (LAMMPS: loop time × "
            "its % CPU use): the machine is shared, so wall times stretch with the load; the wall-time "
            "ratio is in the last column. 'reference' is the same model through the straightforward "
            "functions (dem.bonds.bond_forces, dem.contacts.contact_forces, Bonds.rotate: the code before "
            "dem._fast), one round of a quarter of the steps, in double; 'numpy' the simulation's kernel, "
            "in 3D in both precisions of its bond pass (DEMConfig.precision: 'double' float64 throughout, "
            "'mixed' float32 per bond on the float64 state, dem._mixed), each timed in every round; LAMMPS "
            "runs in double.\n\n")
    body += table(["dim", "precision", "particles", "bonds", "prep s", "reference p-steps/cpu-s", "numpy p-steps/cpu-s",
                   "LAMMPS p-steps/cpu-s",
                   "numpy/LAMMPS (CPU)", "numpy/LAMMPS (wall)"], rows)
    body += "\n\nWhere the numpy step spends its CPU time (ms per step, cProfile self time):\n\n"
    keys = ["bond_pass", "bond_pass3", "beam3", "cross3", "cross", "dot", "einsum", "_friction", "take",
            "bincount", "turn_frames2", "turn_into", "turn_in_place", "rotation_rows", "rotation_delta_rows",
            "compute", "_bonds3", "bonds3_mixed", "_shift_bonds", "_refresh", "pair_pass", "kick", "needs_rebuild"]
    body += table(["run"] + keys + ["total"],
                  [[label] + [f"{1e3 * p.get(k, 0.0):.2f}" for k in keys] + [f"{1e3 * sum(p.values()):.1f}"]
                   for label, p in profiles])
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
    print(body)
    if not args.quick:
        update_section("dem_speed", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
