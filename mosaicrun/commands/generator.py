"""``mosaic generator``: the pattern generator, a DEM run per stress state (μ1, μ2, i)."""

from __future__ import annotations

NAME = "generator"
HELP = "the mechanical pattern generator: DEM runs over the stress states (μ1, μ2, i), map + diagrams"
EXAMPLE = "mosaic generator --dim 3 --step 0.25 --particles 3000 --store gen-store --out generator.png --json gen.json"


def add_arguments(parser) -> None:
    from .._common import add_json_option, add_seed_option, add_sweep_options, positive_int

    parser.add_argument("--dim", type=int, choices=(2, 3), default=3, help="2 or 3 (default 3)")
    parser.add_argument("--step", type=float, default=0.25, help="grid step Δμ (default 0.25)")
    parser.add_argument("--particles", type=positive_int, default=2000, help="particles per run (default 2000)")
    parser.add_argument("--steps", type=positive_int, default=None,
                        help="time steps per run (default: the default loading rate, 8000 per 0.5 %% of --magnitude)")
    parser.add_argument("--magnitude", type=float, default=0.005, help="largest |strain| of a run (default 0.005)")
    parser.add_argument("--sections", type=positive_int, default=3,
                        help="3D: sections per axis (default 3, as `mosaic dem`: the Y-share threshold is calibrated on 3)")
    parser.add_argument("--leaf", type=int, choices=(1, -1), help="only this leaf (default both)")
    parser.add_argument("--limit", type=positive_int, help="run only the first K grid points (a quick look)")
    add_sweep_options(parser)
    parser.add_argument("--out", metavar="PNG",
                        help="picture (.png, .jpg, .jpeg, .svg or .pdf): the map, the (σV, σD1) and the Flinn diagrams")
    add_seed_option(parser)
    add_json_option(parser)


def run_points(points, seed, *, workers: int = 1, store=None, dask=None) -> tuple[list[dict], dict]:
    """Run ``dem.generator.run_point`` over ``points`` through the sweep runner (resumable with ``store``).

    Returns the results in grid order and the task counts (reused, computed, failed).
    """
    from dem.generator import run_point
    from globalchart.errors import MosaicError

    from ..sweep import run_tasks

    res = run_tasks(run_point, list(points), seed=seed, store=store, workers=workers, dask=dask,
                    desc="generator")
    if not res.ok:
        first = next(e for e in res.errors if e is not None)
        raise MosaicError(f"{res.n_failed} of {len(points)} DEM runs failed, the first with: {first}"
                          + (f"; rerun with --store {store} to retry only those" if store else ""))
    return res.results, {"reused": res.n_reused, "computed": res.n_computed, "failed": res.n_failed}


def run(args) -> int:
    import json

    from globalchart._io import atomic_write_text, check_distinct, check_picture, check_writable
    from globalchart.errors import MosaicValueError

    from ..store import STORE_PARTS

    if args.json and args.json != "-":
        check_writable(args.json)
    if args.out:  # matplotlib picks the format by suffix: a wrong one failed only after every run
        check_picture(args.out, "--out")
    check_distinct(files=[("--json", args.json), ("--out", args.out)], folders=[("--store", args.store, STORE_PARTS)])
    if not 0 < args.magnitude < 0.5:
        raise MosaicValueError(f"--magnitude must lie in (0, 0.5); got {args.magnitude}")
    if args.steps is None:
        args.steps = max(int(round(8000 * args.magnitude / 0.005)), 1)
    from dem.generator import generator_figure, grid

    from globalchart.errors import MosaicValueError

    # what `mosaic dem` refuses for any strain is refused here before the first of the points runs
    from dem.sample import check_run_particles

    from .dem import MAX_PARTICLES

    check_run_particles(args.particles, args.dim, option="--particles")
    if args.particles > MAX_PARTICLES:
        raise MosaicValueError(f"--particles {args.particles:.3g} is above {MAX_PARTICLES:.0e}, what one machine "
                               "holds (~3 kB a particle); write the runs for LAMMPS (mosaic dem --lammps DIR) instead")
    points = grid(args.dim, args.step)
    if args.leaf:
        points = [p for p in points if p["leaf"] == args.leaf]
    if args.limit:
        points = points[: args.limit]
    for p in points:
        p.update({"particles": args.particles, "steps": args.steps, "magnitude": args.magnitude,
                  "sections": args.sections})
    results, tasks = run_points(points, args.seed, workers=args.workers, store=args.store, dask=args.dask)
    if args.out:
        from globalchart._io import atomic_path

        fig = generator_figure(results, title=f"pattern generator, {args.dim}D, {args.particles} particles")
        with atomic_path(args.out) as tmp:
            fig.savefig(tmp, dpi=110)
    summary = {}
    for r in results:
        summary[r["pattern"]] = summary.get(r["pattern"], 0) + 1
    text = json.dumps({"kind": "generator", "dim": args.dim, "step": args.step, "seed": args.seed,
                       "patterns": summary, "tasks": tasks, "points": results}, indent=1) + "\n"
    if args.json == "-":
        print(text, end="")
    elif args.json:
        atomic_write_text(args.json, text)
    if args.json != "-":
        print(f"{len(results)} runs: " + ", ".join(f"{k} {v}" for k, v in sorted(summary.items(), key=str))
              + (f"; wrote {args.out}" if args.out else ""))
    return 0
