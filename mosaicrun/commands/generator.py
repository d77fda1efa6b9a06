"""``mosaic generator``: the pattern generator, a DEM run per stress state (μ1, μ2, i)."""

from __future__ import annotations

NAME = "generator"
HELP = "the mechanical pattern generator: DEM runs over the stress states (μ1, μ2, i), map + diagrams"
EXAMPLE = "mosaic generator --dim 3 --step 0.25 --particles 3000 --store gen-store --out generator.png --json gen.json"


def add_arguments(parser) -> None:
    from .._common import add_json_option, add_seed_option, positive_int

    parser.add_argument("--dim", type=int, choices=(2, 3), default=3, help="2 or 3 (default 3)")
    parser.add_argument("--step", type=float, default=0.25, help="grid step Δμ (default 0.25)")
    parser.add_argument("--particles", type=positive_int, default=2000, help="particles per run (default 2000)")
    parser.add_argument("--steps", type=positive_int, default=8000, help="time steps per run (default 8000)")
    parser.add_argument("--magnitude", type=float, default=0.005, help="largest |strain| of a run (default 0.005)")
    parser.add_argument("--sections", type=positive_int, default=2, help="3D: sections per axis (default 2)")
    parser.add_argument("--leaf", type=int, choices=(1, -1), help="only this leaf (default both)")
    parser.add_argument("--limit", type=positive_int, help="run only the first K grid points (a quick look)")
    parser.add_argument("--workers", type=positive_int, default=1, help="local worker processes (default 1)")
    parser.add_argument("--store", metavar="DIR", help="keep each finished point here and resume from it")
    parser.add_argument("--out", metavar="PNG", help="picture: the map, the (σV, σD1) and the Flinn diagrams")
    add_seed_option(parser)
    add_json_option(parser)


def point_key(params: dict, seed) -> str:
    import hashlib
    import json

    from globalchart import __version__

    blob = json.dumps({"p": params, "seed": seed, "v": __version__}, sort_keys=True)
    return hashlib.sha1(blob.encode()).hexdigest()[:16]


def run_points(points, seed, *, workers: int = 1, store=None, progress=None) -> list[dict]:
    """Run ``dem.generator.run_point`` over ``points``: a plain local loop or process pool.

    This is the one function to swap for the project's sweep runner. With
    ``store`` each finished point is written as ``<key>.json`` (atomically) and
    found again on a rerun, so an interrupted generator resumes.
    """
    import json
    from concurrent.futures import ProcessPoolExecutor
    from pathlib import Path

    from dem.generator import run_point
    from globalchart._io import atomic_write_text

    results: dict[int, dict] = {}
    todo = []
    folder = Path(store) if store else None
    if folder:
        folder.mkdir(parents=True, exist_ok=True)
    for k, p in enumerate(points):
        f = folder / f"{point_key(p, seed)}.json" if folder else None
        if f is not None and f.exists():
            results[k] = json.loads(f.read_text())
        else:
            todo.append((k, p, f))

    def done(k, f, res):
        results[k] = res
        if f is not None:
            atomic_write_text(f, json.dumps(res) + "\n")
        if progress:
            progress(1)

    if workers <= 1:
        for k, p, f in todo:
            done(k, f, run_point(p, seed))
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futs = [(k, f, pool.submit(run_point, p, seed)) for k, p, f in todo]
            for k, f, fut in futs:
                done(k, f, fut.result())
    return [results[k] for k in sorted(results)]


def run(args) -> int:
    import json
    from pathlib import Path

    from globalchart._io import atomic_write_text, check_writable
    from globalchart.errors import MosaicValueError

    from .._common import progress

    for path in (args.json, args.out):
        if path and path != "-":
            check_writable(path)
    if not 0 < args.magnitude < 0.5:
        raise MosaicValueError(f"--magnitude must lie in (0, 0.5); got {args.magnitude}")
    from dem.generator import generator_figure, grid

    points = grid(args.dim, args.step)
    if args.leaf:
        points = [p for p in points if p["leaf"] == args.leaf]
    if args.limit:
        points = points[: args.limit]
    for p in points:
        p.update({"particles": args.particles, "steps": args.steps, "magnitude": args.magnitude,
                  "sections": args.sections})
    bar = progress(total=len(points), desc="generator", unit="run")
    try:
        results = run_points(points, args.seed, workers=args.workers, store=args.store, progress=bar.update)
    finally:
        bar.close()
    if args.out:
        from globalchart._io import atomic_path

        fig = generator_figure(results, title=f"pattern generator, {args.dim}D, {args.particles} particles")
        with atomic_path(args.out) as tmp:
            fig.savefig(tmp, dpi=110)
    summary = {}
    for r in results:
        summary[r["pattern"]] = summary.get(r["pattern"], 0) + 1
    text = json.dumps({"kind": "generator", "dim": args.dim, "step": args.step, "seed": args.seed,
                       "patterns": summary, "points": results}, indent=1) + "\n"
    if args.json == "-":
        print(text, end="")
    elif args.json:
        atomic_write_text(args.json, text)
    if args.json != "-":
        print(f"{len(results)} runs: " + ", ".join(f"{k} {v}" for k, v in sorted(summary.items()))
              + (f"; wrote {args.out}" if args.out else ""))
    return 0
