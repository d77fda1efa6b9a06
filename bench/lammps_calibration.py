"""LAMMPS bpm/rotational against the native model: broken-bond fraction vs strain, same sample and loading.

    python bench/lammps_calibration.py [--dim 3] [--n 2000] [--strain 0.01] [--failure ratio tresca]
                                       [--ablate] [--no-bending] [--quick]

One prepared sample (``prepare_sample(n, dim, rng=1)``) under uniform tension (every principal strain
``--strain``, reached at the CLI's rate, 8000 steps per 0.5 %) with the default DEMConfig, the ratio rule
with compression relief 1 (bpm/rotational's signed normal term) or the Tresca rule: the native
simulation and LAMMPS running the input :func:`dem.lammps.write_lammps` writes, both in this process,
the broken fraction read every 1/20 of the run (LAMMPS: ``run N start 0 stop total`` chunks, so that
fix deform keeps one engineering rate; its bonds counted by compute nbond/atom).

``--ablate`` also runs LAMMPS with one piece of the export undone at a time: bpm/rotational's default
``smooth yes``, the model's radii as contact radii (a breaking bond's pair is pushed apart by the Hertz
force of its glued overlap), one mean coefficient set for every bond, no friction, and all of these
together (the export before the calibration). ``--no-bending`` adds a pair of runs with the bending
limit out of play (bending_strength 1e9): the ratio rule's bending term counts the beam's end moments,
bpm/rotational's only the ends' relative rotation (docs/dem.md). Figures go to bench/RESULTS.md (a
section per dimension and rule); ``--quick`` (400 particles, 0.4 %, no ablation) does not touch it.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import contextlib  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import table, update_section  # noqa: E402

CHUNKS = 20

#: LAMMPS variants: (label, text replacements in in.bpm, patches of dem.lammps)
VARIANTS = {
    "export": ("LAMMPS as exported", {}, ()),
    "smooth": ("… with smooth yes", {"smooth no": "smooth yes"}, ()),
    "radii": ("… with the model's radii", {}, ("radii",)),
    "mean": ("… one mean coefficient set", {}, ("mean",)),
    "frictionless": ("… frictionless", {"linear_nohistory 1000000.0": "linear_nohistory 0.0"}, ()),
    "before": ("… all four (the export before)", {"smooth no": "smooth yes",
                                                  "linear_nohistory 1000000.0": "linear_nohistory 0.0"},
               ("radii", "mean")),
}


def config(failure, **kw):
    from dem.simulation import DEMConfig

    return DEMConfig(**({"failure": "ratio", "compression_relief": 1.0} if failure == "ratio" else {}), **kw)


def native(sample, cfg, strain, steps):
    from dem.simulation import Simulation

    sim = Simulation(sample, cfg, strain=[strain] * sample.dim, steps=steps, rng=1)
    t, out = time.perf_counter(), []
    for _ in range(CHUNKS):
        sim.run(steps // CHUNKS)
        out.append(sim.broken_fraction)
    return out, time.perf_counter() - t


@contextlib.contextmanager
def patched(which):
    import dem.lammps as dl

    saved = dl._contact_radii, dl._coefficients
    if "radii" in which:
        dl._contact_radii = lambda s: np.asarray(s.radius, float)
    if "mean" in which:
        dl._coefficients = lambda s, c: {k: np.full_like(v, v.mean()) for k, v in saved[1](s, c).items()}
    try:
        yield
    finally:
        dl._contact_radii, dl._coefficients = saved


def lammps(sample, cfg, strain, steps, variant="export"):
    from dem.lammps import load_lammps, write_lammps

    lmp = load_lammps()
    if lmp is None:
        return None, 0.0
    _, replace, patches = VARIANTS[variant]
    with tempfile.TemporaryDirectory() as d:
        with patched(patches):
            write_lammps(sample, d, config=cfg, strain=[strain] * sample.dim, steps=steps)
        lines = []
        for ln in (Path(d) / "in.bpm").read_text().splitlines():
            if ln.startswith(("dump", "run", "thermo ")):
                continue
            for a, b in replace.items():
                ln = ln.replace(a, b)
            lines.append(ln)
        lines += ["compute nbt all reduce sum c_nbond", "thermo_style custom step c_nbt", "thermo_modify norm no",
                  f"thermo {steps // CHUNKS}"]
        cwd = os.getcwd()
        os.chdir(d)
        try:
            L = lmp.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
            L.commands_string("\n".join(lines))
            t, out = time.perf_counter(), []
            for _ in range(CHUNKS):
                L.command(f"run {steps // CHUNKS} start 0 stop {steps}")
                out.append(1.0 - L.last_thermo()["c_nbt"] / 2 / len(sample.bonds))
            L.close()
        finally:
            os.chdir(cwd)
    return out, time.perf_counter() - t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, default=3, choices=(2, 3))
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--strain", type=float, default=0.01)
    ap.add_argument("--failure", nargs="+", default=["ratio", "tresca"], choices=("ratio", "tresca"))
    ap.add_argument("--ablate", action="store_true")
    ap.add_argument("--no-bending", action="store_true")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    if args.quick:
        args.n, args.strain, args.ablate, args.no_bending = 400, 0.004, False, False
    from dem.sample import prepare_sample

    s = prepare_sample(args.n, dim=args.dim, rng=1)
    steps = int(round(8000 * args.strain / 0.005))
    steps -= steps % CHUNKS
    strains = np.arange(1, CHUNKS + 1) * args.strain / CHUNKS
    cols = [k for k in range(CHUNKS) if round(strains[k] / args.strain * CHUNKS) in (2, 3, 4, 5, 10, 20)]
    header = ["run"] + [f"{100 * strains[k]:.2g} %" for k in cols] + ["s"]
    for failure in args.failure:
        rows = []

        def add(label, res):
            out, secs = res
            if out is not None:
                rows.append([label] + [f"{100 * out[k]:.1f}" for k in cols] + [f"{secs:.0f}"])
                print(failure, rows[-1], flush=True)

        add("native", native(s, config(failure), args.strain, steps))
        for v in (VARIANTS if args.ablate else ["export"]):
            add(VARIANTS[v][0], lammps(s, config(failure), args.strain, steps, v))
        if args.no_bending and failure == "ratio":
            cfg = config(failure, bending_strength=1e9)
            add("native, no bending limit", native(s, cfg, args.strain, steps))
            add("LAMMPS, no bending limit", lammps(s, cfg, args.strain, steps))
        rule = "ratio rule, compression relief 1" if failure == "ratio" else "Tresca rule"
        body = (f"{args.dim}D sample of {s.n} particles, {len(s.bonds)} bonds (prepare_sample rng 1), uniform "
                f"tension to {100 * args.strain:g} % in {steps} steps, default DEMConfig, {rule}. Broken bonds "
                "in % at each strain; 's' the run's wall seconds on a shared machine.\n\n")
        body += table(header, rows)
        if not args.quick:
            update_section(f"lammps_calibration_{args.dim}d_{failure}", body)
        print(body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
