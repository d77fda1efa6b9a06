"""The paper's 3D strain states run in LAMMPS' BPM package and natively: is the 3D primitive pattern there?

    python bench/lammps_patterns.py [--n 4000] [--states tension two compression fig5c] [--rules ratio]
                                    [--quick] [--variants 0 0.1 0.3] [--codes native LAMMPS]

The SI ran its DEM in a modified LAMMPS; ours reproduces its 3D Voronoi and columnar patterns but
crushes the sample diffusely under compression (docs/dem.md). This bench runs one prepared sample
(``prepare_sample(n, 3, rng=1)``) through the input :func:`dem.lammps.write_lammps` writes (the
calibrated export: contact radii, per-bond coefficients, ``smooth no``) under the SI's strain states
and reads every dump back into the same analysis as a native run (fragments, the sections' crack
maps and fragment sections, the pattern decision), beside the native model on the same sample with
the same failure rule. The ratio rule with compression relief 1 is bpm/rotational's own rule, except
that its bending term counts only the ends' relative rotation, where ours counts the beam's end
moments (docs/dem.md): so LAMMPS also shows what a failure rule without the bending that sideways
displacement causes does to the patterns. ``--variants W ...`` runs instead the native model alone
with that rule's bending limit out of play (bending_strength 1e9, as bpm/rotational nearly has it)
and compression relief W, to see whether a bending-free rule softer in compression than
bpm/rotational's localizes the damage (section ``lammps_patterns_variants``). Figures go to
bench/RESULTS.md (``--quick``: 600 particles, two states, not written).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import table, update_section  # noqa: E402

#: the SI's strain states (uniform tension, tension in two directions, compression) and the main
#: text's Fig. 5C state (one tensile, two compressive principal stresses; strains by isotropic elasticity)
STATES = {"tension": (0.01, 0.01, 0.01), "two": (0.01, 0.01, -0.003),
          "compression": (-0.02, -0.01, -0.005), "fig5c": (0.01, -0.0059, -0.0033)}
#: fractions of the run at which the state is read
READS = (0.25, 0.5, 1.0)


def config(rule):
    from dem.simulation import DEMConfig

    return DEMConfig(failure="ratio", compression_relief=1.0) if rule == "ratio" else DEMConfig()


def _steps(strain):
    """The CLI's rate: 8000 steps per 0.5 % of the largest principal strain."""
    s = int(round(8000 * max(abs(e) for e in strain) / 0.005))
    return s - s % 20


def read_state(x, box, i, j, n):
    """Broken share, fragments, and both section readings' patterns of one state."""
    from dem.fragments import fragment_labels, fragment_sizes
    from dem.pattern import MIN_FRAGMENT, crack_survey, decide_pattern, section_survey

    labels = fragment_labels(len(x), i, j)
    sizes = fragment_sizes(labels)
    out = {"fragments": int(np.sum(sizes >= MIN_FRAGMENT)), "largest": float(sizes.max() / sizes.sum())}
    for name, survey in (("cracks", lambda: crack_survey(x, box, i, j)),
                         ("fragment sections", lambda: section_survey(x, box, labels))):
        try:
            sv = survey()
            pattern, ev = decide_pattern(sv)
        except Exception as exc:  # a crushed or intact state has no mosaic on its sections
            sv, pattern, ev = {}, None, {"undecided": type(exc).__name__}
        shares = ev.get("y_share", {})
        counts = {a: sum(r["n_junctions"] for r in rows) for a, rows in sv.items()}
        out[name] = (pattern or "undecided") + (" (" + " / ".join(
            f"{shares[a]:.2f}:{counts.get(a, 0)}" for a in "xyz" if a in shares) + ")" if shares else "")
    return out


def native(sample, cfg, strain):
    from dem.simulation import Simulation

    steps = _steps(strain)
    sim = Simulation(sample, cfg, strain=strain, steps=steps, rng=1)
    t, rows, done = time.perf_counter(), [], 0
    for f in READS:
        sim.run(int(round(f * steps)) - done)
        done = int(round(f * steps))
        b = sim.bonds
        rows.append({"at": f, "broken": sim.broken_fraction, **read_state(sim.x, sim.box, b.i, b.j, sim.n)})
    return rows, time.perf_counter() - t


def lammps(sample, cfg, strain):
    from dem.lammps import load_lammps, read_lammps_dump, run_input, write_lammps

    if load_lammps() is None:
        return None, 0.0
    steps = _steps(strain)
    every = int(round(READS[0] * steps))
    with tempfile.TemporaryDirectory() as d:
        write_lammps(sample, d, config=cfg, strain=strain, steps=steps, dump_every=every)
        t = time.perf_counter()
        run_input(d)
        secs = time.perf_counter() - t
        rows = []
        for f in READS:
            fr = read_lammps_dump(Path(d) / "atoms.dump", Path(d) / "bonds.dump", frame=int(round(f / READS[0])))
            i, j = fr["bonds"].T
            rows.append({"at": f, "broken": 1.0 - len(i) / len(sample.bonds),
                         **read_state(fr["x"], fr["box"], i, j, len(fr["x"]))})
    return rows, secs


def _row(label, state, e, r, secs):
    return [label, state, f"{100 * r['at'] * max(abs(x) for x in e):.2g} %", f"{100 * r['broken']:.1f}",
            r["fragments"], f"{r['largest']:.2f}", r["cracks"], r["fragment sections"], f"{secs:.0f}"]


def _variants(s, args) -> int:
    from dem.simulation import DEMConfig

    rows = []
    for w in args.variants:
        cfg = DEMConfig(failure="ratio", compression_relief=w, bending_strength=1e9)
        for state in args.states:
            res, secs = native(s, cfg, STATES[state])
            for r in res:
                rows.append(_row(f"ratio, no bending limit, relief {w:g}", state, STATES[state], r, secs))
                print(rows[-1], flush=True)
    body = (f"The native model alone on the sample of `lammps_patterns` ({s.n} particles), the ratio rule with "
            "its bending limit out of play (bending_strength 1e9) and the compression relief shown, same "
            "loading and reading.\n\n")
    body += table(["rule", "state", "strain", "broken %", "fragments", "largest", "crack maps", "fragment sections",
                   "run s"], rows)
    if not args.quick:
        update_section("lammps_patterns_variants", body)
    print(body)
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=4000)
    ap.add_argument("--states", nargs="+", default=list(STATES), choices=list(STATES))
    ap.add_argument("--rules", nargs="+", default=["ratio"], choices=("ratio", "tresca"))
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--variants", nargs="+", type=float, metavar="W")
    ap.add_argument("--codes", nargs="+", default=["native", "LAMMPS"], choices=("native", "LAMMPS"))
    args = ap.parse_args(argv)
    if args.quick:
        args.n, args.states = 600, ["tension", "compression"]
    from dem.sample import prepare_sample

    s = prepare_sample(args.n, dim=3, rng=1)
    rows = []
    if args.variants is not None:
        return _variants(s, args)
    for rule in args.rules:
        cfg = config(rule)
        for state in args.states:
            e = STATES[state]
            for code, run in [(c, r) for c, r in (("native", native), ("LAMMPS", lammps)) if c in args.codes]:
                res, secs = run(s, cfg, e)
                if res is None:
                    continue
                for r in res:
                    rows.append([rule, state, code, f"{100 * r['at'] * max(abs(x) for x in e):.2g} %",
                                 f"{100 * r['broken']:.1f}", r["fragments"], f"{r['largest']:.2f}", r["cracks"],
                                 r["fragment sections"], f"{secs:.0f}"])
                    print(rows[-1], flush=True)
    body = (f"One 3D sample of {s.n} particles, {len(s.bonds)} bonds (prepare_sample rng 1), each strain state "
            "at the CLI's rate (8000 steps per 0.5 % of the largest principal strain), read at a quarter, half "
            "and all of its strain (the largest principal strain shown); default DEMConfig with the failure rule "
            "named ('ratio': the ratio rule with compression relief 1, bpm/rotational's rule; LAMMPS' bending "
            "term counts only the ends' relative rotation); LAMMPS runs the input dem.lammps writes. Fragments: "
            "pieces of 8 or more particles; largest: the largest piece's share of the particles. Patterns as "
            "`mosaic dem` decides them, with the Y share : junction count on the sections normal to x / y / z. "
            "States (strains): " + "; ".join(f"{k} {STATES[k]}" for k in args.states) + ".\n\n")
    body += table(["rule", "state", "code", "strain", "broken %", "fragments", "largest", "crack maps",
                   "fragment sections", "run s"], rows)
    if not args.quick:  # the default sample's section, or one per other size and choice of codes
        default = args.n == 4000 and set(args.codes) == {"native", "LAMMPS"}
        update_section("lammps_patterns" if default else f"lammps_patterns_{args.n}_{'_'.join(args.codes)}", body)
    print(body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
