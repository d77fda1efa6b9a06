"""DEM patterns: 2D hydrostatic tension vs pure shear, 3D uniform / two-direction tension and compression.

    python bench/dem_patterns.py --store DIR [--n 5000] [--states h,s] [--seed 1]
    python bench/dem_patterns.py --store DIR --n 20000 --states h3              # one 3D state
    python bench/dem_patterns.py --store DIR --report                          # tables only

Targets (issue 7): 2D hydrostatic tension v̄ ≥ 5.3 and pure shear v̄ ≤ 4.6 with ≥ 5,000 particles;
3D uniform tension → voronoi, tension in two directions → columnar, compression → primitive with
≥ 20,000 particles. Every run uses the default model and loading (docs/dem.md). The runs are serial (the
machine is shared) and each one is kept in ``--store``: its report summary as ``<name>.json`` and its
final state as ``<name>.npz`` (positions, box, fragment labels, radii), so a long 3D run can go in the
background one state at a time and the section is rebuilt from everything stored (``--report``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import table, update_section  # noqa: E402

#: The paper's strain states (2D at ±0.5 %; 3D as the SI's large simulations).
STATES = {"h": ("hydrostatic tension", (0.005, 0.005)), "s": ("pure shear", (0.005, -0.005)),
          "h3": ("uniform tension", (0.01, 0.01, 0.01)), "c3": ("tension in two directions", (0.01, 0.01, -0.003)),
          "p3": ("compression", (-0.02, -0.01, -0.005))}
#: What the 3D table alone does not say (runs of the session that chose the defaults).
NOTES_3D = ("Every row ran again on 2026-12-24 under the current defaults (mixed precision, the five-junction "
            "floor per orientation, the time-step check that counts the glued pairs' contacts), serially on the "
            "shared 2-core machine while other work ran (the seconds are wall time), and was re-read with the "
            "current section reader (`--reread`). Uniform tension reads voronoi on both seeds (273 and 278 "
            "fragments, Y on all three orientations at 0.45–0.56). Tension in two directions reads columnar on "
            "both: seed 1 with Y normal to z only (0.48; x 0.29, y 0.32), z holding 2.9–3.1 times the junctions "
            "of x or y; seed 2 on a thin margin (x 0.36 and z 0.38 over the threshold 0.34, y 0.29 under), "
            "flagged ambiguous and called columnar about z, whose sections hold 2.9–3.5 times the junctions. "
            "Compression (−2 %, −1 %, −0.5 %) crushes the sample on both seeds: 93 % of the bonds broken, no "
            "fragment of 8 or more particles, no junction on any section's crack map, so no pattern where the "
            "paper has primitive blocks (docs/dem.md, *Status*; LAMMPS' BPM package does the same, "
            "bench/lammps_patterns.py). The rows of earlier runs (4,000 particles, double precision, the "
            "readers of their day) are in this file's git history.")
EXPECTED = {"h": "voronoi", "s": "primitive", "h3": "voronoi", "c3": "columnar", "p3": "primitive"}


def default_steps(strain) -> int:
    """Steps that reach ``strain`` at the default loading rate (0.5 % over 8000 steps of dt = 1e-3)."""
    return int(round(max(abs(e) for e in strain) / 0.005 * 8000))


def run_one(store: Path, key: str, n: int, seed: int, steps: int) -> dict:
    import numpy as np

    from dem.run import run_dem
    from dem.sample import Sample, prepare_sample

    name, strain = STATES[key]
    dim = len(strain)
    t0 = time.perf_counter()
    cached = store / f"sample{dim}d_{n}_{seed}.npz"  # the same sample for every state of a size and seed
    if cached.exists():
        sample = Sample.load(cached)
    else:
        sample = prepare_sample(n, dim=dim, rng=seed)
        sample.save(cached)
    t_sample = time.perf_counter() - t0
    rec = {"key": key, "state": name, "dim": dim, "particles": n, "seed": seed, "strain": list(strain),
           "steps": steps}
    try:
        res = run_dem(sample, strain=strain, steps=steps, rng=seed, bootstrap=500)
    except Exception as exc:  # an unfractured sample is a result here
        rec.update(error=f"{type(exc).__name__}: {exc}")
    else:
        r = res.report
        x = r.extra
        rec["precision"] = r.params.get("precision", "double")
        rec.update(pattern=r.pattern, broken=x["broken_fraction"], fragments=x["fragments"],
                   fragment_size=x["fragment_size_mean"], evidence=x["pattern_evidence"],
                   timings={k: round(v, 1) for k, v in r.timings.items()})
        if dim == 2:
            rec.update(cells=r.n_cells, n_mean=r.n_mean, v_mean=r.v_mean, p=r.p,
                       v_interval=list(r.intervals.get("v_mean", [float("nan")] * 2)))
        else:
            rec["sections"] = {ax: [{k: row[k] for k in ("y_share", "n_junctions", "n_mean", "v_mean")
                                     if k in row} for row in rows] for ax, rows in x["sections"].items()}
            rec.update(reading=x.get("reading"), crack_pattern=x.get("crack_pattern"),
                       fragment_pattern=x.get("fragment_pattern"))
        stem = store / f"{key}_{n}_{seed}_{steps}"
        np.savez(stem.with_suffix(".npz"), x=res.sim.x, box=res.sim.box, labels=res.labels,
                 radius=res.sim.radius, bond_i=res.sim.bonds.i, bond_j=res.sim.bonds.j)  # intact bonds
    rec["seconds"] = round(time.perf_counter() - t0, 1)
    rec["sample_seconds"] = round(t_sample, 1)
    (store / f"{key}_{n}_{seed}_{steps}.json").write_text(json.dumps(rec, indent=1, default=float))
    return rec


def reread(store: Path) -> None:
    """Measure every stored final state again with the current readers (mosaic2d, dem.pattern): the
    simulations stay as run, the figures follow the reader. Each record notes when it was re-read."""
    import numpy as np

    from dem.pattern import crack_survey, decide_pattern, section_survey, survey_2d
    from dem.run import V_SPLIT_2D

    for f in sorted(store.glob("*.json")):
        rec = json.loads(f.read_text())
        z_path = f.with_suffix(".npz")
        if "key" not in rec or "error" in rec or not z_path.exists():
            continue
        z = np.load(z_path)
        x, box, labels = z["x"], z["box"], z["labels"]
        if rec["dim"] == 2:
            mos, _, stats, _ = survey_2d(x, box, labels)
            _, ev = decide_pattern({"plane": [stats]})
            r = mos.report(bootstrap=500, rng=rec["seed"])
            ev["v_mean"] = stats["v_mean"]
            rec.update(cells=r.n_cells, n_mean=r.n_mean, v_mean=r.v_mean, p=r.p, evidence={**rec["evidence"], **ev},
                       v_interval=list(r.intervals.get("v_mean", [float("nan")] * 2)),
                       pattern="voronoi" if stats["v_mean"] >= V_SPLIT_2D else "primitive")
        else:
            read = {"fragments": section_survey(x, box, labels)}
            if "bond_i" in z:
                read["cracks"] = crack_survey(x, box, z["bond_i"], z["bond_j"])
            decided = {}
            for how, survey in read.items():
                decided[how] = decide_pattern(survey)
            how = rec.get("reading") or "fragments"
            survey, (pattern, ev) = read[how], decided[how]
            rec.update(pattern=pattern, evidence=ev, fragment_pattern=decided["fragments"][0])
            if "cracks" in decided:
                rec["crack_pattern"] = decided["cracks"][0]
            rec["sections"] = {ax: [{k: row[k] for k in ("y_share", "n_junctions", "n_mean", "v_mean")
                                     if k in row} for row in rows] for ax, rows in survey.items()}
        rec["reread"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
        f.write_text(json.dumps(rec, indent=1, default=float))
        print(f.stem, rec.get("pattern"), rec.get("v_mean", ""), flush=True)


def report(store: Path) -> str:
    from dem.simulation import DEMConfig

    recs = [json.loads(f.read_text()) for f in sorted(store.glob("*.json"))]
    recs = [r for r in recs if "key" in r]
    cfg = DEMConfig()
    body = (f"Default model and loading (docs/dem.md): strain reached at constant rate over the steps shown, "
            f"dt = {cfg.dt:g}, drag η = {cfg.drag:g}, Tresca {cfg.tresca:g} (×{cfg.compression_strength:g} for "
            f"shortened bonds), E = {cfg.young:g}. One run per row, serial, on the shared 2-core machine.\n\n")
    r2 = [r for r in recs if r["dim"] == 2]
    if r2:
        rows = []
        for r in sorted(r2, key=lambda r: (r["particles"], r["seed"], r["key"])):
            if "error" in r:
                rows.append([r["state"], r["particles"], r["seed"], "-", "-", r["error"], "-", "-", "-", "-",
                             "-", f"{r['seconds']:.0f}"])
                continue
            lo, hi = r["v_interval"]
            ok = (r["v_mean"] >= 5.3) if r["key"] == "h" else (r["v_mean"] <= 4.6)
            rows.append([r["state"], r["particles"], r["seed"], r["cells"], f"{r['n_mean']:.2f}",
                         f"{r['v_mean']:.2f} [{lo:.2f}, {hi:.2f}]", f"{r['p']:.2f}",
                         f"{r['evidence']['y_share']['plane']:.2f}", r["pattern"], f"{100 * r['broken']:.0f}",
                         "yes" if ok else "no", f"{r['seconds']:.0f}"])
        body += ("2D, strains (0.5 %, ±0.5 %); v̄ with its bootstrap 95 % interval. Target: hydrostatic "
                 "v̄ ≥ 5.3, pure shear v̄ ≤ 4.6 with ≥ 5,000 particles.\n\n")
        body += table(["state", "particles", "seed", "cells", "n̄", "v̄ [95 %]", "p", "Y share", "pattern",
                       "broken %", "target met", "s"], rows)
    r3 = [r for r in recs if r["dim"] == 3]
    if r3:
        rows = []
        for r in sorted(r3, key=lambda r: (r["particles"], r["seed"], r["key"])):
            strain = ", ".join(f"{100 * e:g} %" for e in r["strain"])
            if "error" in r:
                rows.append([r["state"], strain, r["steps"], r["particles"], r["seed"], "-", "-", "-", "-", r["error"],
                             "-", EXPECTED[r["key"]], f"{r['seconds']:.0f}"])
                continue
            ys = r["evidence"].get("y_share", {})
            share = " / ".join(f"{ys[a]:.2f}" if ys.get(a) is not None else "-" for a in ("x", "y", "z"))
            junctions = " / ".join(str(sum(s["n_junctions"] for s in r["sections"].get(a, [])))
                                   for a in ("x", "y", "z"))
            reading = r.get("reading") or "fragments"
            other = r.get("fragment_pattern") if reading == "cracks" else r.get("crack_pattern")
            rows.append([r["state"], strain, r["steps"], r["particles"], r["seed"], r["fragments"],
                         f"{100 * r['broken']:.0f}", reading, f"{share} ({junctions})", r["pattern"] or "-",
                         "-" if other is None and reading == "fragments" else (other or "none"),
                         EXPECTED[r["key"]], f"{r['seconds']:.0f}"])
        from dem.pattern import Y_SHARE

        body += ("\n\n3D, the SI's strain states; reading: the sections read as crack maps (`cracks`, the default: "
                 "each section's own slab of intact bonds) or as the 3D fragments (`fragments`, the runs before the "
                 "crack maps existed); Y share of the interior junctions on the sections normal to x / y / z "
                 f"(junctions counted, in brackets); an orientation has Y from a share of {Y_SHARE:g}; the other "
                 "reading's pattern alongside (`none`: no junction on its sections).\n\n")
        body += table(["state", "strain", "steps", "particles", "seed", "fragments", "broken %", "reading",
                       "Y share x / y / z (n)", "pattern", "other reading", "paper", "s"], rows)
        body += "\n\n" + NOTES_3D + "\n"
    return body


def figure(store: Path, out: Path) -> bool:
    """The 2D mosaics (5,000 particles, seed 1) and a mid-section of the 3D uniform-tension run, from the store."""
    import numpy as np
    from matplotlib.figure import Figure

    from dem.fragments import label_image, section_image

    from dem.pattern import slab_labels

    # (stored run, title, section axis, crack map?)
    panels = [("h_5000_1_8000", "2D hydrostatic tension, 5,000", None, False),
              ("s_5000_1_8000", "2D pure shear, 5,000", None, False),
              ("h3_20000_1_16000", "3D uniform tension, 20,000: section normal to z", 2, False),
              ("c3_20000_1_16000", "3D tension in x, y, 20,000: crack map normal to z", 2, True),
              ("c3_20000_1_16000", "the same: crack map normal to x (z up)", 0, True)]
    panels = [p for p in panels if (store / f"{p[0]}.npz").exists()
              and (not p[3] or "bond_i" in np.load(store / f"{p[0]}.npz"))]
    if not panels:
        return False
    fig = Figure(figsize=(5 * len(panels), 5))
    for k, (f, title, axis, cracks) in enumerate(panels):
        z = np.load(store / f"{f}.npz")
        x, box, labels = z["x"], z["box"], z["labels"]
        if cracks:
            labels = slab_labels(x, box, z["bond_i"], z["bond_j"], axis=axis, offset=0.5 * box[axis])
        img = label_image(x, box, labels, pixel=0.25, min_fragment=8, smooth=1.5) if x.shape[1] == 2 else \
            section_image(x, box, labels, axis=axis, offset=0.5 * box[axis], min_fragment=8, smooth=1.5)
        u, inv = np.unique(img, return_inverse=True)
        ax = fig.add_subplot(1, len(panels), k + 1)
        ax.imshow(np.random.default_rng(3).random((u.size, 3))[inv.reshape(img.shape)], origin="lower")
        ax.set_xticks([]), ax.set_yticks([]), ax.set_title(title, fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(out, dpi=70)
    return True


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", required=True, help="folder keeping every run's summary and final state")
    ap.add_argument("--n", type=int, default=5000)
    ap.add_argument("--states", default="h,s", help=f"comma-separated keys of {sorted(STATES)}")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--steps", type=int, default=None,
                    help="default: the largest |strain| reached at the default rate (0.5 %% over 8000 steps)")
    ap.add_argument("--report", action="store_true", help="only rebuild the section from the store")
    ap.add_argument("--reread", action="store_true",
                    help="measure the stored final states again with the current readers, then rebuild")
    args = ap.parse_args(argv)
    store = Path(args.store)
    store.mkdir(parents=True, exist_ok=True)
    if args.reread:
        reread(store)
    elif not args.report:
        for key in args.states.split(","):
            steps = args.steps or default_steps(STATES[key][1])
            rec = run_one(store, key, args.n, args.seed, steps)
            print({k: v for k, v in rec.items() if k not in ("evidence", "sections")}, flush=True)
    body = report(store)
    if figure(store, Path(__file__).resolve().parent / "dem_patterns.png"):
        body += "\n\nPictures (fragments coloured at random): bench/dem_patterns.png.\n"
    print(body)
    update_section("dem_patterns", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
