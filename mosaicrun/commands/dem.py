"""``mosaic dem``: one bonded-particle DEM run, its fragments measured as a mosaic."""

from __future__ import annotations

NAME = "dem"
HELP = "one bonded-particle DEM run under principal strains: fragments, crack mosaic, pattern"
EXAMPLE = "mosaic dem --dim 2 --particles 5000 --strain 0.005 0.005 --seed 1 --json dem.json --overlay dem.png"
DEMO_ORDER = 40
#: Loading presets: steps over which a strain of 0.5 % is applied (a rate: larger strains take
#: proportionally more steps), and the drag η (η·ė is what sets the fragment size).
LOADING = {"fast": {"steps": 8000, "drag": 30.0}, "slow": {"steps": 80000, "drag": 0.3}}


#: one core steps about 10⁶ particles a second (bench/RESULTS.md dem_speed): 10¹¹ is a day's run
MAX_PARTICLE_STEPS = 1e11
#: memory: a particle, its bonds and neighbour pairs take about 3 kB in 3D; 2·10⁶ of them ~6 GB
MAX_PARTICLES = 2_000_000
#: Particles of a new sample when --particles is not given.
DEFAULT_PARTICLES = 2000


def add_arguments(parser) -> None:
    from .._common import add_json_option, add_seed_option, positive_float, positive_int

    parser.add_argument("--dim", type=int, choices=(2, 3), default=2, help="2 (discs) or 3 (spheres); default 2")
    parser.add_argument("--particles", type=positive_int, default=None, metavar="N",
                        help="particles in the sample (default 2000)")
    parser.add_argument("--max-work", type=float, default=MAX_PARTICLE_STEPS, metavar="PS",
                        help=f"refuse runs above PS particle-steps, or samples above {MAX_PARTICLES:.0e} particles "
                             f"(default {MAX_PARTICLE_STEPS:.0e}, about a day on one core; --lammps for more)")
    parser.add_argument("--sample", metavar="NPZ", help="use a sample saved with --save-sample instead of a new one")
    parser.add_argument("--save-sample", metavar="NPZ", help="save the prepared sample (positions, radii, box, bonds)")
    parser.add_argument("--strain", type=float, nargs="+", metavar="E", default=None,
                        help="principal strains e1 e2 [e3] reached at the end (default hydrostatic 0.005)")
    parser.add_argument("--loading", choices=tuple(LOADING), default="fast",
                        help="fast (default: 0.5 %% per 8000 steps, drag 30: the protocol that gives the paper's 2D "
                             "patterns, see docs/dem.md) or slow (0.5 %% per 80000 steps, drag 0.3: 1000x less drag per "
                             "strain, cracks localize and tension barely fragments); --steps / --drag override")
    grp = parser.add_mutually_exclusive_group()
    grp.add_argument("--steps", type=positive_int, default=None, metavar="K",
                     help="time steps over which --strain is applied (default from --loading: 8000 per 0.5 %% "
                          "of the largest |strain| at the default dt 1e-3; a smaller --dt takes proportionally "
                          "more steps, so the loading rate in time stays the protocol's)")
    grp.add_argument("--until-strain", type=float, metavar="E",
                     help="run at the rate of --strain over the --loading steps until the largest |strain| is E")
    g = parser.add_argument_group("model (defaults: see docs/dem.md)")
    for flag, default, text in (("--young", None, "Young's modulus E of the glue"),
                                ("--poisson", None, "Poisson ratio of the glue"),
                                ("--tresca", None, "Tresca limit: largest shear stress a bond carries"),
                                ("--compression-strength", None,
                                 "a shortened (compressed) bond breaks at this multiple of the Tresca limit"),
                                ("--tensile-strength", None, "--failure ratio: tensile normal-stress limit σ_t"),
                                ("--shear-strength", None, "--failure ratio: shear-stress limit τ_c (shear, twist)"),
                                ("--bending-strength", None, "--failure ratio: bending-stress limit at the rim"),
                                ("--compression-relief", None, "--failure ratio: weight w of a squeezed bond's "
                                                               "normal stress, lowering the sum (0: tension only)"),
                                ("--tresca-disorder", None,
                                 "spread w of the bonds' Tresca limits, uniform on tresca*[1-w, 1+w] (0: none)"),
                                ("--radius-ratio", None, "bond radius / smaller particle radius"),
                                ("--kn", None, "Hertz contact stiffness"),
                                ("--friction", None, "Coulomb friction coefficient"),
                                ("--density", None, "particle density"),
                                ("--dt", None, "time step"),
                                ("--drag", None, "viscous drag η towards the affine flow"),
                                ("--drag-speed", None, "peculiar speed above which the drag stops growing "
                                                       "(default: linear drag at every speed)"),
                                ("--softening", None, "softening range s of a bond past its limit: its stiffness "
                                                      "falls so that its stress drops linearly to 0 at (1+s) times "
                                                      "the failure deformation (0: brittle, default)"),
                                ("--bond-damping", None, "bond dashpot, fraction of critical")):
        g.add_argument(flag, type=float, default=default, help=text)
    g.add_argument("--no-glued-contact", dest="glued_contact", action="store_const", const=False, default=None,
                   help="a glued pair touches only once its bond breaks (as in LAMMPS' BPM); default: the pair's "
                        "Hertz contact acts in parallel with the glue")
    g.add_argument("--drag-frame", choices=("affine", "fragment"), default=None,
                   help="what the drag pulls towards: affine (default: the affine flow) or fragment (each "
                        "fragment's mean velocity: fragments move freely as wholes, their inner motion is damped)")
    g.add_argument("--failure", choices=("tresca", "ratio"), default=None,
                   help="bond breaking rule: tresca (default: largest shear stress over the section) or ratio "
                        "(sum of tensile, shear, bending, twist stress ratios; tension only in the normal term)")
    g.add_argument("--precision", choices=("mixed", "double"), default=None,
                   help="3D bond arithmetic: mixed (default: float32 per bond on the float64 state, ≈ 1.4× "
                        "faster, bonds near their limit checked in float64; see docs/dem.md) or double")
    a = parser.add_argument_group("analysis")
    a.add_argument("--sections", type=positive_int, default=3, help="3D: parallel sections per axis (default 3)")
    a.add_argument("--reading", choices=("cracks", "fragments"), default="cracks",
                   help="3D: read the sections' crack maps (default: each section's own slab of intact bonds, a "
                        "crack counts where it cuts the section, see docs/dem.md) or the 3D fragments")
    a.add_argument("--slab", type=positive_float, default=1.0,
                   help="--reading cracks: half thickness of a section's slab, diameters (default 1)")
    a.add_argument("--pixel", type=float, default=0.25, help="pixel size of the label images, diameters (default 0.25)")
    a.add_argument("--min-fragment", type=positive_int, default=8,
                   help="fragments of fewer particles count as debris (default 8)")
    a.add_argument("--straight-tol", type=float, default=15.0, help="θ_straight in degrees (default 15)")
    add_seed_option(parser)
    add_json_option(parser)
    parser.add_argument("--overlay", metavar="PNG", help="snapshot: particles coloured by fragment (3D: sections)")
    parser.add_argument("--tables", metavar="DIR", help="2D: write nodes.csv and cells.csv of the crack mosaic")
    parser.add_argument("--lammps", metavar="DIR", help="also write the sample as a LAMMPS BPM data file + input")
    parser.add_argument("--label", default="", help="label of the report (default: 'dem 2D strain 0.005 0.005' and so on)")


_CONFIG_FLAGS = ("young", "poisson", "tresca", "compression_strength", "failure", "tensile_strength",
                 "shear_strength", "bending_strength", "compression_relief", "glued_contact", "tresca_disorder", "radius_ratio", "kn", "friction", "density", "dt", "drag",
                 "drag_speed", "drag_frame", "softening", "bond_damping", "precision")


def config_from_args(args):
    from dem.simulation import DEMConfig

    given = {k: getattr(args, k) for k in _CONFIG_FLAGS if getattr(args, k, None) is not None}
    given.setdefault("drag", LOADING[getattr(args, "loading", "fast")]["drag"])
    return DEMConfig(**given)


def run(args) -> int:
    import sys
    from pathlib import Path

    import numpy as np

    from globalchart.errors import MosaicValueError

    from .._common import emit_report, progress

    check_outputs(args)
    config = config_from_args(args)
    strain = args.strain if args.strain is not None else [0.005] * args.dim
    if len(strain) != args.dim:
        raise MosaicValueError(f"--strain needs {args.dim} values for --dim {args.dim}; got {len(strain)}")
    if not 0 < args.pixel <= 1:
        raise MosaicValueError(f"--pixel must lie in (0, 1] particle diameters; got {args.pixel}")
    # everything that can be checked is checked before the (possibly long) sample and run
    if not (np.isfinite(args.straight_tol) and 0 <= args.straight_tol < 90):
        raise MosaicValueError(f"--straight-tol must be in [0, 90) degrees; got {args.straight_tol}")
    if args.dim == 3 and args.reading == "cracks" and args.slab < 0.5:
        # a slab thinner than a particle holds almost no bond with both ends in it: every section
        # falls apart into single particles, and the crack maps read nothing
        raise MosaicValueError(f"--slab {args.slab:g} is thinner than a particle's radius (0.5 diameters): its "
                               "sections hold almost no intact bond; use --slab 0.5 or more (default 1)")
    lammps_notes = []
    if args.lammps:
        from dem.lammps import check_lammps_config

        lammps_notes = check_lammps_config(config)

    from dem.run import run_dem, steps_for
    from dem.sample import Sample, prepare_sample
    from dem.simulation import check_strain

    check_strain(strain, args.dim)  # before the (possibly long) sample preparation
    if args.steps is None:  # the preset is a rate in time: 0.5 % per its steps of the default dt
        from dem.simulation import DEMConfig

        big = max((abs(e) for e in strain), default=0.0)
        per_dt = DEMConfig().dt / args.dt if getattr(args, "dt", None) else 1.0  # a smaller dt takes more steps
        args.steps = max(int(round(LOADING[args.loading]["steps"] * (big / 0.005 if big > 0 else 1.0) * per_dt)), 1)

    if args.sample and args.particles is not None:
        raise MosaicValueError("--particles and --sample both set the sample; the sample's own particles are used, "
                               "so give one of them")
    if args.particles is None:
        args.particles = DEFAULT_PARTICLES
    n = args.particles if not args.sample else None
    if n is not None:  # too few would fail only once the sample is prepared, with a message about it
        from dem.sample import check_run_particles

        check_run_particles(n, args.dim, option="--particles")
    if n is not None and n > MAX_PARTICLES:
        raise MosaicValueError(f"--particles {n:.3g} is above {MAX_PARTICLES:.0e}, what one machine holds (~3 kB a "
                               "particle); write the run for LAMMPS (--lammps DIR) on a cluster instead")
    work = (n or 0) * steps_for(strain, args.steps, args.until_strain)
    if work > args.max_work:
        raise MosaicValueError(f"{n} particles × {steps_for(strain, args.steps, args.until_strain)} steps = "
                               f"{work:.2g} particle-steps, ~{work / 1e6 / 3600:.3g} h on one core, above --max-work "
                               f"{args.max_work:.0e}; lower --particles, --steps or the strain, raise --max-work, "
                               "or write it for LAMMPS (--lammps DIR)")

    import time

    t0 = time.perf_counter()
    if args.sample:
        sample = Sample.load(args.sample)
        if sample.dim != args.dim:
            raise MosaicValueError(f"--sample {args.sample} is {sample.dim}D but --dim is {args.dim}")
    else:  # seconds to a minute of compaction at 10⁴ particles: a bar, as for the time steps
        bar = progress(total=100, desc="sample", unit="%")
        try:
            sample = prepare_sample(args.particles, dim=args.dim, rng=args.seed, kn=config.kn,
                                    density=config.density, progress=fraction_hook(bar))
        finally:
            bar.close()
    prep = time.perf_counter() - t0
    if args.save_sample:
        sample.save(args.save_sample)
    total = steps_for(strain, args.steps, args.until_strain)
    if args.lammps:
        from dem.lammps import write_lammps

        write_lammps(sample, args.lammps, config=config, strain=strain, steps=args.steps, run_steps=total)
        for note in lammps_notes:
            sys.stderr.write(f"note: --lammps: {note}\n")
    bar = progress(total=total, desc="dem", unit="step")
    try:
        res = run_dem(sample, dim=args.dim, strain=strain, steps=args.steps, until_strain=args.until_strain,
                      config=config, rng=args.seed, sections=args.sections, pixel=args.pixel,
                      min_fragment=args.min_fragment, straight_tol=args.straight_tol,
                      label=args.label or f"dem {args.dim}D strain {' '.join(f'{e:g}' for e in strain)}",
                      progress=bar.update, timings={"sample": prep}, reading=args.reading, slab=args.slab)
    finally:
        bar.close()
    report = res.report
    if args.tables and res.mosaic is not None:
        res.mosaic.write_tables(args.tables)
    elif args.tables:
        old = [p.name for p in (Path(args.tables) / n for n in ("nodes.csv", "cells.csv")) if p.exists()]
        sys.stderr.write(f"note: no crack mosaic, so no tables written to {args.tables}"
                         + (f" ({', '.join(old)} there {'is' if len(old) == 1 else 'are'} from an earlier run)"
                            if old else "") + "\n")
    if args.overlay:
        write_overlay(res, args.overlay)
    if report.kind == "polyhedral":  # 3D: no f̄ of the fragments, the sections are the result
        from globalchart.report import write_report

        if args.json:
            write_report(report, args.json)
        for w in report.warnings:          # as emit_report does for 2D: on stderr, whatever --json
            sys.stderr.write(f"note: {w}\n")
        ev = report.extra["pattern_evidence"]
        shares, few = ev.get("y_share"), ev.get("too_few_junctions", {})
        if args.json != "-" and shares:
            print(f"{report.label}: Y share of section junctions: " + ", ".join(
                f"normal to {a}: {v:.2f}" + (f" (only {few[a]} junctions: not counted)" if a in few else "")
                for a, v in shares.items()))
    else:
        emit_report(report, args.json)
    if args.json != "-":
        pattern = report.pattern or f"none ({report.extra.get('no_mosaic', '')})"
        print(f"pattern: {pattern}; fragments: {report.extra['fragments']}; "
              f"broken bonds: {100 * report.extra['broken_fraction']:.1f} %")
    return 0


def check_outputs(args) -> None:
    """Every output of the run, checked before the (possibly long) sample and run: one line, nothing made.

    A path that cannot be written, two outputs on one file (a ``--lammps`` or ``--tables`` folder's own
    files included) and an output over the ``--sample`` it runs are refused.
    """
    from dem.lammps import DATA_NAME, INPUT_NAME
    from globalchart._io import check_distinct, check_folder, check_picture, check_writable
    from globalchart.errors import MosaicValueError

    for path in (args.json, args.save_sample):
        if path and path != "-":
            check_writable(path)
    if args.overlay:
        check_picture(args.overlay, suffixes=(".png", ".svg"))
    if args.tables:
        if args.dim == 3:
            raise MosaicValueError("--tables writes a 2D run's crack mosaic (nodes.csv, cells.csv); a 3D run's "
                                   "sections are in its report (--json)")
        check_folder(args.tables, "--tables")
    if args.lammps:  # (a file there was refused only once the sample was made and saved)
        check_folder(args.lammps, "--lammps")
    check_distinct(files=[("--json", args.json), ("--overlay", args.overlay), ("--save-sample", args.save_sample)],
                   folders=[("--tables", args.tables), ("--lammps", args.lammps, (DATA_NAME, INPUT_NAME))],
                   inputs=[("--sample", args.sample)])


def fraction_hook(bar):
    """``prepare_sample``'s progress hook for a bar of 100 %: it reports the fraction reached so far
    (contacts over their target), the bar counts increments; it never goes back."""
    done = [0]

    def hook(fraction: float) -> None:
        pct = int(100 * min(max(float(fraction), 0.0), 1.0))
        if pct > done[0]:
            bar.update(pct - done[0])
            done[0] = pct

    return hook


def write_overlay(res, path) -> None:
    import numpy as np

    from dem.fragments import section_image
    from dem.overlay import save_snapshot, snapshot_figure
    from dem.pattern import to_sample_xy

    sim = res.sim
    r = res.report
    if not r.extra["pattern_evidence"]:  # no mosaic (crushed or intact): every piece coloured
        from dem.pattern import slab_labels

        b = sim.bonds
        cracks = r.params.get("reading") == "cracks"  # the reading that found nothing is what is drawn
        images = None if sim.dim == 2 else [
            (f"{'crack map' if cracks else 'section'} normal to {n}",
             section_image(sim.x, sim.box, slab_labels(sim.x, sim.box, b.i, b.j, axis=k, offset=0.5 * sim.box[k],
                                                       slab=r.params["slab"]) if cracks else res.labels,
                           axis=k, offset=0.5 * sim.box[k], min_fragment=1)) for k, n in enumerate("xyz")]
        fig = snapshot_figure(sim.x, sim.box, sim.radius, res.labels, images=images, min_fragment=1,
                              title=r.extra["no_mosaic"].split(":")[0])
    elif sim.dim == 2:
        from dem.pattern import Y_MERGE, junction_marks

        marks = junction_marks(res.mosaic, merge_px=Y_MERGE / r.params["pixel"])  # as the report counts them
        nx, ny = to_sample_xy(marks["x"], marks["y"], res.geom)
        nodes = {"x": nx, "y": ny, "kind": marks["kind"]}
        title = f"{r.pattern}: n̄ = {r.n_mean:.2f}, v̄ = {r.v_mean:.2f}, p = {r.p:.2f}"
        fig = snapshot_figure(sim.x, sim.box, sim.radius, res.labels, nodes=nodes, title=title)
    else:
        from dem.pattern import SMOOTH, slab_labels

        mf = r.params["min_fragment"]
        b = sim.bonds
        cracks = r.params.get("reading") == "cracks"
        few = r.extra["pattern_evidence"].get("too_few_junctions", {})
        k_mid = r.params["sections"] // 2  # the measured section nearest the middle (at (k + ½) / sections)
        mid = (k_mid + 0.5) / r.params["sections"]
        images = [(f"{'crack map' if cracks else 'section'} normal to {n} at {mid:.3g} of the box\n(Y share of all "
                   f"{r.params['sections']}: {r.extra['pattern_evidence']['y_share'][n]:.2f}"
                   + (f", {few[n]} junctions: not counted)" if n in few else ")"),
                   section_image(sim.x, sim.box, slab_labels(sim.x, sim.box, b.i, b.j, axis=k, offset=mid * sim.box[k],
                                                             slab=r.params["slab"]) if cracks else res.labels,
                                 axis=k, offset=mid * sim.box[k], min_fragment=mf, smooth=SMOOTH))
                  for k, n in enumerate("xyz")]  # smoothed as the measurement reads it
        fig = snapshot_figure(sim.x, sim.box, sim.radius, res.labels, images=images, title=f"pattern: {r.pattern}")
    save_snapshot(fig, path)


def demo(out_dir):
    """Demo step: a small 2D sample under hydrostatic tension, its crack mosaic on the chart."""
    import argparse

    ns = argparse.Namespace(dim=2, particles=700, sample=None, save_sample=None, strain=[0.005, 0.005], steps=4000,
                            loading="fast",
                            until_strain=None, sections=3, reading="cracks", slab=1.0, pixel=0.25, min_fragment=8, straight_tol=15.0, seed=1,
                            max_work=MAX_PARTICLE_STEPS, json=str(out_dir / "dem_2d.json"), overlay=str(out_dir / "dem_2d.png"), tables=None,
                            lammps=None, label="DEM 2D hydrostatic tension",
                            **{k: None for k in _CONFIG_FLAGS})
    run(ns)
    return [out_dir / "dem_2d.json"], [out_dir / "dem_2d.png"]
