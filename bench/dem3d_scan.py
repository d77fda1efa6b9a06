"""3D loading-protocol scan: small runs of the three 3D strain states under variants of the drag.

    python bench/dem3d_scan.py --state c3 --n 2000 --drag 30 --drag-speed 0.01 [--steps 16000] [--at 0.5,1]
    python bench/dem3d_scan.py --report

One run per call (serial: the machine is shared), measured at several fractions of its strain path
(``--at``: fragments, broken bonds and their orientation, the sections' Y shares and the pattern), each
checkpoint appended to bench/dem3d_scan.jsonl; ``--report`` writes the ``dem3d_scan`` section of
bench/RESULTS.md from that record. Samples are cached in ``--store``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _dem3d_damage import NEIGHBOURS, damage_structure, draw  # noqa: E402
from _results import table, update_section  # noqa: E402
from dem_patterns import EXPECTED, STATES, default_steps  # noqa: E402

#: The main text's Fig. 5C state (μ1 = −0.5, μ2 = −0.25, i = 1: one tensile and two compressive principal
#: stresses), whose DEM run the paper shows as its 3D primitive mosaic; strains by isotropic elasticity
#: (dem.generator.strain_for_stress, ν = 0.3), the largest 1 %.
STATES = {**STATES, "f5c": ("Fig. 5C state (μ1 −0.5, μ2 −0.25, i 1)", (0.01, -0.00592, -0.00327)),
          "s3": ("pure shear (ε, −ε, 0)", (0.01, -0.01, 0.0))}
EXPECTED = {**EXPECTED, "f5c": "primitive", "s3": "primitive"}

#: A broken bond counts as an open crack from this gap (mean particle diameter 1).
OPEN = 0.02
#: A particle that has lost this share of its bonds counts as part of a crushed band (the damage-zone reading).
CRUSHED = 0.5
#: Where measure() saves the state it measured (--save; the last checkpoint wins).
SAVE = None
NOTES = ("Reading: under tension in two directions neither the drag (η 0.3–30) nor its saturation (v_c 0.01, "
         "0.002) changes the damage: 30 % of the bonds broken by 0.5 %, ~40 % at 1 %, a handful of fragments, no "
         "crack on any section, broken bonds of every orientation. With unbreakable glue the bending part of the "
         "bonds' stress is about twice the axial part under that deviatoric strain (under uniform tension the "
         "axial part is the larger), so bonds fail by bending everywhere at once before cracks can localize. "
         "Only the plain Tresca rule (factor 1) fragments the sample, into blocks whose sections read primitive "
         "(at 2,000 particles z the most Y-like, below the threshold; at 4,000 z the least). Compression fails "
         "in one avalanche to debris for both factors and for η = 0.3. At 2,000 particles the classifier is noisy: "
         "the default uniform tension reads voronoi at 0.5 % and columnar at 1 %.\n\n"
         "The ratio failure rule (`failure=ratio`: tensile, shear, bending and twist stress ratios summed, the "
         "normal term in tension only) does not change that: with its default limits (σ_t 3, τ_c 6, σ_b 6) the "
         "two-direction damage stays diffuse and isotropic (30 % broken at 1 %, 6 fragments at 2,000 particles); "
         "with shear and bending 10 times the tensile limit (30) failure is tensile, the broken bonds are the "
         "horizontal ones (mean squared components 0.41 / 0.41 / 0.18) and only 18–20 % break, but the sample stays "
         "one piece (2,000 and 4,000 particles). Under compression the ratio rule fails earlier than Tresca "
         "(19 % at −0.25 %, debris at −1 %), and with the squeezed bonds' normal stress subtracted "
         "(compression_relief 1, bpm/rotational's signed term) it holds to −0.25 % (4 %) and then fails in the "
         "same avalanche (56 % at −0.5 %, debris at −1 %).\n\n"
         "What changes the two-direction verdict is the reading of the sections, not the model: read as crack "
         "maps (each section's own slab of intact bonds: a crack counts where it cuts the section), the default "
         "model's two-direction run is columnar at 4,000 and at 20,000 particles (20,000 at 1 %: Y share 0.20 / "
         "0.31 / 0.51 on the sections normal to x / y / z with 86 / 102 / 285 junctions; the horizontal sections "
         "are polygons, the vertical ones tall strips), while uniform tension stays voronoi in both readings "
         "(20,000: cracks 0.44 / 0.52 / 0.45, fragments 0.45 / 0.44 / 0.42 at the recalibrated threshold 0.36). "
         "The crack-map reading does not rescue compression, which is debris or, just before, irregular pieces "
         "(−0.5 %: 50 % broken, 0.47 / 0.28 / 0.42, not primitive). The main text's Fig. 5C state (μ1 −0.5, μ2 "
         "−0.25, i 1: one tensile, two compressive principal stresses; the paper's pictured primitive run) breaks "
         "the bonds along the tensile axis first (0.56 / 0.21 / 0.23 at 0.5 %) but reads neither primitive nor "
         "clearly anything at 1 % (crack maps 0.36 / 0.42 / 0.37, 60 % broken, 4,000 particles). Seed 2 (4,000) "
         "confirms the uniform-tension verdict (cracks 0.53 / 0.49 / 0.56, fragments 0.52 / 0.46 / 0.50) and leans "
         "columnar under two-direction tension, less cleanly (1 %: 0.35 / 0.37 / 0.43 with 55 / 27 / 102 "
         "junctions, y just above the threshold: ambiguous; 0.5 %: 0.40 / 0.23 / 0.50). Compression under "
         "further variants at 4,000 particles: Tresca limits spread ±50 % (tresca_disorder 0.5) smear the "
         "avalanche (5 → 28 → 54 → 79 % at −0.25 / −0.375 / −0.5 / −0.75 %) but end in small irregular pieces; "
         "η = 3 changes nothing (1 → 23 → 52 %); failure in tension only (ratio rule, shear and bending limits 30) "
         "holds longest (0 % broken at −0.5 %, 0.7 / 4 / 14 % at −0.6 / −0.7 / −0.8 %, the damage clustered around "
         "intact blocks rather than on planes) and then fails in the same avalanche (35 % at −1 %, 83 % at −2 %). "
         "Without the glued pairs' parallel contacts (glued_contact 0: the bond alone carries compression, as in "
         "LAMMPS' BPM) the avalanche is sharper (0.8 % at −0.375 %, 69 % at −0.5 %, debris at −1 %); with "
         "tension-only failure as well nothing breaks to −1 %, then 37 % at −1.5 % and debris at −2 %. "
         "No variant gave a primitive mosaic under compression.\n\n"
         "Issue 7's compression scan (4,000 particles unless said; the damage-structure table above): softening "
         "bonds (softening 1) delay the avalanche (12 % broken at −0.375 %, 40 % at −0.5 % with a few T/X cracks on "
         "the x sections) and then crush the same (75 % at −0.75 %, debris at −1 %); the fragment-frame drag "
         "(drag_frame fragment) changes nothing (the avalanche happens while the sample is one piece). At the SI's "
         "kn = 1e5 a glued pair's Hertz contact is 14× stiffer than its glue, so a bond broken in compression "
         "does not soften the material and the damage stays diffuse (clustering 1.2–1.6, planarity close to a "
         "random draw). With kn = 3000 and glued_contact 0 (a broken pair 0.43× as stiff as its glue) the damage "
         "localizes on planes normal to x, the strongest compression (planarity 0.063 against 0.17, normals "
         "0.73 / 0.12 / 0.15 at 1.4 % broken), but spreads to 62–71 % and Voronoi-like pieces by −2 % (η 30 or "
         "0.3, softening 0 or 2); with compression strength 10 as well it stays in two parallel bands normal to x "
         "(22 % broken at −2 %, one piece, no cracks on the sections; 20,000 particles: 20.5 %, five fragments, "
         "no crack mosaic): localized, but neither crossing nor through-going, so not primitive. Compression "
         "strength 8 reads primitive at 4,000 (0.12 / 0.24 / 0.33 on 8 / 17 / 15 junctions) but columnar at "
         "20,000 (0.23 / 0.14 / 0.46 on 22 / 36 / 78): noise of few junctions.\n\n"
         "The harder glue (young 1e4 with tresca 15, the same failure strain; the main text's large runs are of "
         "\"hard materials\") does not localize the damage either. Compression, 4,000 particles: damage starts at "
         "−0.375 % on planes normal to x (4 % broken, broken bonds along x 0.58, planarity 0.115 against 0.171 "
         "random), then spreads through the volume (15 / 46 / 77 % at −0.5 / −1 / −2 %, 3–9 fragments, crack maps "
         "with 0–10 junctions: no mosaic). The Fig. 5C state at 1 %: 43–47 % broken, the broken bonds "
         "along the tensile axis (0.49–0.50 of x) but on no planes (planarity as random); seed 1 reads primitive at 4,000 (0.24 / 0.28 on 21 / 36 junctions, x 1) but "
         "columnar at 20,000 (0.26 / 0.31 / 0.36 on 23 / 62 / 83, 30 fragments) and seed 2 columnar at 4,000 "
         "(0.29 / 0.23 / 0.38 on 7 / 22 / 8): noise on the threshold, not blocks. Uniform tension reads voronoi at "
         "0.5 % and columnar from 0.75 % (z 0.26–0.31), tension in two directions columnar (z 0.47–0.58). "
         "The Fig. 5C state with the default glue at 20,000 particles: 40 % broken at 0.5 % with the sample one "
         "piece, damage as a random draw (clustering 1.0); at 0.75 % it reads primitive on the threshold (0.29 / "
         "0.340 on 107 / 153 junctions, none normal to x; 51 % broken, 12 fragments) and at 1 % voronoi (0.38 / "
         "0.38 / 0.41 on 61 / 180 / 194; 59 %, 51 fragments). With failure in tension only (ratio rule, shear and "
         "bending limits 30; 4,000 particles) the bonds along the tensile axis break first (0.55 of x, planarity "
         "0.122 against 0.170 at 0.7 % broken) but the damage then spreads (23 % at 1 %) and no crack reaches a "
         "section.\n\n"
         "Pure shear (1 %, −1 %, 0) crushes the sample diffusely too: 30 % of the bonds broken at 0.25 % as a random "
         "draw, 67 % at 1 %; the crack maps read columnar or primitive on the threshold at 0.5 % and voronoi at 1 % "
         "(20,000 particles, seeds 1 and 2). The fragments' sections read primitive at 1 % on both seeds "
         "(0.26 / 0.23 / 0.21 and 0.28 / 0.13 / 0.18), but the sections show one piece of half the particles, "
         "small blobs and thousands of singletons: those T and X junctions are merged debris, not blocks.")
RECORD = Path(__file__).resolve().parent / "dem3d_scan.jsonl"


def _value(text):
    """A ``--set`` value: a number, else the string (e.g. failure=ratio)."""
    try:
        return float(text)
    except ValueError:
        return text


def _survey(x, box, labels, min_fragment):
    from dem.pattern import decide_pattern, section_survey
    from globalchart.errors import MosaicValueError

    try:
        survey = section_survey(x, box, labels, sections=3, min_fragment=min_fragment)
    except MosaicValueError:  # no fragment of min_fragment particles: crushed to debris
        return "crushed", {}, {}
    pattern, ev = decide_pattern(survey)
    return pattern, ev, survey


def measure(sim, min_fragment=8) -> dict:
    import numpy as np

    from dem._vec import minimum_image
    from dem.fragments import fragment_labels, fragment_sizes
    b = sim.bonds
    labels = fragment_labels(sim.n, b.i, b.j)
    sizes = fragment_sizes(labels)
    pattern, ev, survey = _survey(sim.x, sim.box, labels, min_fragment)
    broken = np.setdiff1d(np.arange(b.n_bonds), b.id)
    d = minimum_image(sim.x[b.all_j[broken]] - sim.x[b.all_i[broken]], sim.box)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    big = sizes[sizes >= min_fragment]
    # open cracks: a broken bond whose gap opened by more than OPEN (in mean diameters) separates its
    # particles; one still closed (diffuse damage, a closed microcrack) keeps them in one piece
    opening = np.linalg.norm(minimum_image(sim.x[b.all_j] - sim.x[b.all_i], sim.box), axis=1) - b.all_L0
    keep = np.ones(b.n_bonds, bool)
    keep[broken] = opening[broken] < OPEN
    lab_open = fragment_labels(sim.n, b.all_i[keep], b.all_j[keep])
    s_open = fragment_sizes(lab_open)
    pat_open, ev_open, _ = _survey(sim.x, sim.box, lab_open, min_fragment)
    from dem.pattern import crack_survey, decide_pattern
    # damage zones as cracks: a particle that has lost at least CRUSHED of its bonds belongs to a crushed
    # band, and its remaining bonds are dropped (a band of diffuse damage reads as a crack)
    lost = (np.bincount(b.all_i[broken], minlength=sim.n) + np.bincount(b.all_j[broken], minlength=sim.n))
    total = np.bincount(b.all_i, minlength=sim.n) + np.bincount(b.all_j, minlength=sim.n)
    sound = lost < CRUSHED * np.maximum(total, 1)
    zone = b.intact & sound[b.all_i] & sound[b.all_j]
    slab = {}
    for key, mask in (("slab", b.intact), ("slab_open", keep), ("slab_damage", zone)):
        sv = crack_survey(sim.x, sim.box, b.all_i[mask], b.all_j[mask], min_fragment=min_fragment)
        pat, ev_slab = decide_pattern(sv)
        slab[key] = {"pattern": pat, "y_share": ev_slab.get("y_share"),
                     "junctions": {a: sum(r["n_junctions"] for r in rows) for a, rows in sv.items()}}
    if SAVE:
        np.savez_compressed(SAVE, x=sim.x, box=sim.box, all_i=b.all_i, all_j=b.all_j, all_L0=b.all_L0,
                            intact=b.intact, radius=sim.radius)
    hist = np.array([np.diag(st) for st in sim.history.stress]) if sim.history.stress else None
    stress = np.diag(sim.stress())
    return {**slab, "crushed": float(np.mean(~sound)), "damage": damage_structure(sim), "stress": stress.round(4).tolist(),
            "stress_peak": None if hist is None else hist[np.argmax(np.abs(hist).sum(axis=1))].round(4).tolist(),
            "open_fragments": int(np.sum(s_open >= min_fragment)), "open_pattern": pat_open,
            "open_y_share": ev_open.get("y_share"),
            "opening_p50_p99": np.percentile(opening[broken], [50, 99]).round(4).tolist() if broken.size else None,
            "strain": sim.strain.round(5).tolist(), "broken": sim.broken_fraction,
            "fragments": int(big.size), "largest": int(sizes.max()),
            "broken_dir": np.mean(d**2, axis=0).round(3).tolist() if broken.size else None,
            "y_share": ev.get("y_share"), "junctions": {a: sum(r["n_junctions"] for r in rows)
                                                       for a, rows in survey.items()},
            "pattern": pattern}


def elastic(args, sample, strain, steps) -> None:
    """Unbreakable glue (Tresca 1e9) strained to each ``--at``: the two parts of the bonds' normal stress
    at the rim, axial |F_n|/A and bending M_b r_b/I (their sum over 2 is what the Tresca rule sees when
    shear and twist are small), as percentiles 5 / 50 / 95."""
    import numpy as np

    from dem._vec import norm
    from dem.bonds import _deformation
    from dem.simulation import DEMConfig, Simulation

    extra = dict(kv.split("=") for kv in args.set)
    cfg = DEMConfig(drag=args.drag, tresca=1e9, **{k: _value(v) for k, v in extra.items()})
    sim = Simulation(sample, cfg, strain=strain, steps=steps)
    done = 0
    for frac in sorted(float(a) for a in args.at.split(",")):
        sim.run(int(round(frac * steps)) - done)
        done = int(round(frac * steps))
        b = sim.bonds
        i, j, d, L, n, psi_i, psi_j = _deformation(b, sim.x, sim.box)
        axial = np.abs(b.kn * (L - b.L0)) / b.area
        m_b = np.maximum(norm(b.kb[:, None] * (4 * psi_i + 2 * psi_j)), norm(b.kb[:, None] * (2 * psi_i + 4 * psi_j)))
        bending = m_b * b.rb / b.inertia
        rec = {"kind": "elastic", "state": args.state, "particles": args.n, "seed": args.seed, "drag": args.drag,
               "set": extra, "steps": steps, "at": frac, "strain": sim.strain.round(5).tolist(),
               "axial": np.percentile(axial, [5, 50, 95]).round(3).tolist(),
               "bending": np.percentile(bending, [5, 50, 95]).round(3).tolist(),
               "over_limit": float(np.mean(0.5 * (axial + bending) > 1.5))}
        print(json.dumps(rec), flush=True)
        with RECORD.open("a") as fh:
            fh.write(json.dumps(rec) + "\n")


def run(args) -> None:
    from dem.sample import Sample, prepare_sample
    from dem.simulation import DEMConfig, Simulation
    from globalchart.errors import MosaicError

    name, strain = STATES[args.state]
    steps = args.steps or default_steps(strain)
    store = Path(args.store)
    store.mkdir(parents=True, exist_ok=True)
    cached = store / f"sample3d_{args.n}_{args.seed}.npz"
    if cached.exists():
        sample = Sample.load(cached)
    else:
        sample = prepare_sample(args.n, dim=3, rng=args.seed)
        sample.save(cached)
    extra = dict(kv.split("=") for kv in args.set)
    if args.elastic:
        return elastic(args, sample, strain, steps)
    cfg = DEMConfig(drag=args.drag, drag_speed=args.drag_speed, compression_strength=args.compression_strength,
                    **{k: _value(v) for k, v in extra.items()})
    sim = Simulation(sample, cfg, strain=strain, steps=steps, rng=args.seed)
    t0 = time.perf_counter()
    done = 0
    for frac in sorted(float(a) for a in args.at.split(",")):
        k = int(round(frac * steps)) - done
        rec = {"state": args.state, "particles": args.n, "seed": args.seed, "drag": args.drag,
               "drag_speed": args.drag_speed, "compression_strength": args.compression_strength,
               "steps": steps, "at": frac, "set": extra}
        try:
            sim.run(k)
        except MosaicError as exc:  # a run that blows up while being crushed is a result here
            print(json.dumps({**rec, "error": str(exc)}), flush=True)
            with RECORD.open("a") as fh:
                fh.write(json.dumps({**rec, "error": str(exc)}) + "\n")
            return
        done += k
        rec = {"state": args.state, "particles": args.n, "seed": args.seed, "drag": args.drag,
               "drag_speed": args.drag_speed, "compression_strength": args.compression_strength,
               "steps": steps, "at": frac, "set": extra, **measure(sim), "seconds": round(time.perf_counter() - t0, 1)}
        print(json.dumps(rec), flush=True)
        with RECORD.open("a") as fh:
            fh.write(json.dumps(rec) + "\n")


def _num(v):
    return "-" if v is None else f"{v:.3f}"


def _decide(shares, counts=None):
    """The pattern of recorded per-orientation Y shares at the current threshold (as dem.pattern.decide_pattern)."""
    from dem.pattern import MIN_JUNCTIONS, Y_SHARE

    counts = counts or {}
    if counts and all(n < MIN_JUNCTIONS for n in counts.values()):
        return "undecided (too few junctions)"
    k = sum(v is not None and v >= Y_SHARE and counts.get(a, MIN_JUNCTIONS) >= MIN_JUNCTIONS
            for a, v in shares.items())
    evidenced = sum(counts.get(a, MIN_JUNCTIONS) >= MIN_JUNCTIONS for a in shares)
    if k == 0 and evidenced < 2:  # "no Y anywhere" is not read off one orientation
        return "undecided (one orientation)"
    return "voronoi" if k == 3 else "primitive" if k == 0 else "columnar"


def _crack_cells(slab):
    """Table cells of the crack-map reading (``-`` for the runs measured before it existed)."""
    if not slab:
        return "-", "-"
    ys, nj = slab["y_share"] or {}, slab["junctions"]
    share = " / ".join(f"{ys[a]:.2f}" if ys.get(a) is not None else "-" for a in ("x", "y", "z"))
    n = " / ".join(str(nj.get(a, 0)) for a in ("x", "y", "z"))
    return f"{share} ({n})", _decide(ys, nj) if sum(nj.values()) else "no cracks on the sections"


def report() -> str:
    from dem.pattern import Y_SHARE

    recs = [json.loads(line) for line in RECORD.read_text().splitlines() if line.strip()]
    # a rerun of the same run and checkpoint replaces the earlier record (the runs are deterministic)
    key = lambda r: json.dumps([r[k] for k in ("state", "particles", "seed", "drag", "drag_speed",  # noqa: E731
                                               "compression_strength", "steps", "at")] + [r.get("set", {})])
    recs = list({key(r): r for r in recs if r.get("kind") != "elastic"}.values())
    el = list({json.dumps([r["state"], r["particles"], r["at"], r["set"]]): r
               for r in [json.loads(x) for x in RECORD.read_text().splitlines() if x.strip()]
               if r.get("kind") == "elastic"}.values())
    rows = []
    for r in recs:
        if "error" in r:
            rows.append([STATES[r["state"]][0], r["particles"], r["seed"], f"{r['drag']:g}",
                         "-" if r["drag_speed"] is None else f"{r['drag_speed']:g}",
                         f"{r['compression_strength']:g}",
                         ", ".join(f"{k} {v}" for k, v in r.get("set", {}).items()) or "-", r["steps"],
                         f"(at {r['at']:g} of the path)", "-", "-", "-", "-", r["error"], "-", "-", "-", "-",
                         EXPECTED[r["state"]]])
            continue
        ys = r["y_share"] or {}
        share = " / ".join(f"{ys[a]:.2f}" if ys.get(a) is not None else "-" for a in ("x", "y", "z"))
        nj = " / ".join(str(r["junctions"].get(a, 0)) for a in ("x", "y", "z"))
        pattern = _decide(ys, r["junctions"]) if sum(r["junctions"].values()) else "no cracks on the sections"
        bd = " / ".join(f"{v:.2f}" for v in r["broken_dir"]) if r["broken_dir"] else "-"
        rows.append([STATES[r["state"]][0], r["particles"], r["seed"], f"{r['drag']:g}",
                     "-" if r["drag_speed"] is None else f"{r['drag_speed']:g}", f"{r['compression_strength']:g}",
                     ", ".join(f"{k} {v}" for k, v in r.get("set", {}).items()) or "-",
                     r["steps"], ", ".join(f"{100 * e:.2g}" for e in r["strain"]), r["fragments"], r["largest"],
                     f"{100 * r['broken']:.0f}", bd, f"{share} ({nj})", pattern, *_crack_cells(r.get("slab")),
                     EXPECTED[r["state"]]])
    body = ("Small 3D runs of the strain states of `dem_patterns` under variants of the loading: drag η, "
            "`drag_speed` v_c (drag saturating above the peculiar speed v_c; `-`: linear drag), compressive "
            "strength factor, steps to the full strain (the default rate: 0.5 % per 8000 steps of dt = 1e-3). "
            "Each run is measured at several points of its path (strain in %). Fragments: components of 8 or "
            "more particles; largest: particles in the largest component; broken-bond direction: mean squared "
            "x / y / z components of the broken bonds' unit vectors (1/3 each if isotropic); Y share of the "
            f"sections normal to x / y / z (junctions in brackets), an orientation has Y from {Y_SHARE:g} (every "
            "pattern decided again from the recorded shares at this threshold; the shares are as measured then, and the junction "
            "reader of mosaic2d changed during the scan, see docs/dem.md); crack maps: the same "
            "sections read as crack maps (`dem.pattern.crack_survey`: each section's own slab of ±1 diameter, its pieces "
            "joined by the intact bonds inside the slab only, so a crack that cuts the section counts even where its two "
            "sides are joined elsewhere in 3D; `-`: runs measured before this reading existed).\n\n")
    body += table(["state", "particles", "seed", "η", "v_c", "compr.", "other", "steps", "strain %", "fragments", "largest",
                   "broken %", "broken dir x / y / z", "Y share x / y / z (n)", "pattern",
                   "crack maps: Y share x / y / z (n)", "crack-map pattern", "paper"], rows)
    dm = [r for r in recs if r.get("damage") and "error" not in r]
    if dm:
        body += ("\n\nWhere the broken bonds lie (runs measured since this was recorded; "
                 "`damage_structure`): clustering = pairs of broken-bond midpoints closer than 2.5 over the number "
                 "if the broken bonds were a random subset of the bonds (1: none); planarity = median, over up to "
                 f"1500 broken bonds, of the smallest eigenvalue of the spread of their {NEIGHBOURS} nearest broken "
                 "neighbours over its trace (0: on a plane; in brackets the same for a random subset of the bonds "
                 "of the same size); plane normals = mean squared x / y / z components of those local planes' "
                 "normals (1/3 each: no preferred orientation); virial stress (tension positive) now and at the "
                 "recorded point of largest |stress|; crushed = particles that have lost at least half their bonds, whose remaining bonds the damage-zone reading drops (a band of diffuse damage then reads as a crack; `-`: runs measured before this reading existed).\n\n")
        body += table(["state", "particles", "η", "compr.", "other", "strain %", "broken %", "clustering",
                       "planarity (random)", "plane normals x / y / z", "stress x / y / z", "peak stress x / y / z",
                       "crushed %", "damage zones as cracks: Y share x / y / z (n)", "its pattern"],
                      [[STATES[r["state"]][0], r["particles"], f"{r['drag']:g}", f"{r['compression_strength']:g}",
                        ", ".join(f"{k} {v}" for k, v in r.get("set", {}).items()) or "-",
                        ", ".join(f"{100 * e:.2g}" for e in r["strain"]), f"{100 * r['broken']:.0f}",
                        f"{r['damage']['cluster']:.2f}",
                        f"{r['damage']['planarity']:.3f} ({_num(r['damage']['planarity_random'])})",
                        " / ".join(f"{v:.2f}" for v in r["damage"]["normals"]),
                        " / ".join(f"{v:.2f}" for v in r["stress"]),
                        " / ".join(f"{v:.2f}" for v in r["stress_peak"]),
                        "-" if r.get("crushed") is None else f"{100 * r['crushed']:.0f}",
                        *_crack_cells(r.get("slab_damage"))] for r in dm])
    if el:
        body += ("\n\nWhy the damage is diffuse: the same sample with unbreakable glue (default drag and rate), the "
                 "two parts of each bond's normal stress at the rim, axial |F_n|/A and bending M_b r_b/I "
                 "(percentiles 5 / 50 / 95; a stretched bond without shear breaks when their sum reaches "
                 "2 × Tresca = 3), and the share of bonds past that limit.\n\n")
        body += table(["state", "particles", "other", "strain %", "axial 5 / 50 / 95", "bending 5 / 50 / 95",
                       "past the limit %"],
                      [[STATES[r["state"]][0], r["particles"],
                        ", ".join(f"{k} {v}" for k, v in r["set"].items()) or "-",
                        ", ".join(f"{100 * e:.3g}" for e in r["strain"]), " / ".join(f"{v:.2f}" for v in r["axial"]),
                        " / ".join(f"{v:.2f}" for v in r["bending"]), f"{100 * r['over_limit']:.0f}"] for r in el])
    return body + "\n\n" + NOTES + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--state", default="c3", choices=["h3", "c3", "p3", "f5c", "s3"])
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--drag", type=float, default=30.0)
    ap.add_argument("--drag-speed", type=float, default=None)
    ap.add_argument("--compression-strength", type=float, default=3.5)
    ap.add_argument("--steps", type=int, default=None)
    ap.add_argument("--set", action="append", default=[], help="other DEMConfig fields, e.g. radius_ratio=0.5")
    ap.add_argument("--at", default="0.5,0.75,1")
    ap.add_argument("--store", default="/tmp/dem3d/store")
    ap.add_argument("--elastic", action="store_true", help="unbreakable glue: the axial and bending stresses")
    ap.add_argument("--report", action="store_true")
    ap.add_argument("--save", default=None, help="save the final state (positions, bonds) as .npz")
    ap.add_argument("--draw", nargs=2, action="append", metavar=("NPZ", "TITLE"), default=None,
                    help="draw the broken bonds of saved states (repeat for rows) into --picture")
    ap.add_argument("--picture", default=str(Path(__file__).resolve().parent / "dem3d_bands.png"))
    args = ap.parse_args(argv)
    if args.draw:
        draw(args.draw, args.picture)
        return 0
    global SAVE
    SAVE = args.save
    if not args.report:
        run(args)
    body = report()
    print(body)
    update_section("dem3d_scan", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
