"""``mosaic tessellate``: 3D Poisson–Voronoi and columnar mosaics, and planar sections of 3D mosaics."""

from __future__ import annotations

NAME = "tessellate"
HELP = "3D Poisson–Voronoi or columnar mosaics (f̄, v̄), or their planar sections (n̄, v̄, p) for the chart"
EXAMPLE = "mosaic tessellate --kind voronoi --n 2000 --realizations 4 --json voronoi3d.json"
DEMO_ORDER = 32
KINDS = ("voronoi", "columnar", "cut")
# cells per second per worker, measured on this machine (for the cost estimate only)
RATE = {"voronoi": 800.0, "columnar": 50_000.0, "cut": 40_000.0}


def add_arguments(parser) -> None:
    from .._common import add_json_option, add_seed_option, add_sweep_options, positive_int
    from ._solid import DEFAULT_MAX_CELLS, add_descriptor_option, big_int

    parser.add_argument("--kind", choices=KINDS, required=True,
                        help="voronoi: periodic Poisson–Voronoi; columnar: prisms over a 2D Voronoi base; "
                             "cut: the cut model (for --section)")
    parser.add_argument("--n", type=positive_int, default=1000, metavar="N",
                        help="seeds (voronoi), columns (columnar) or planes (cut); default 1000")
    parser.add_argument("--layers", type=positive_int, default=1, metavar="L",
                        help="columnar: horizontal layers per column (default 1)")
    parser.add_argument("--section", type=float, metavar="Z",
                        help="report the planar section z = Z (0 < Z < 1) instead of the 3D cells")
    parser.add_argument("--straight-tol", type=float, default=0.01, metavar="DEG",
                        help="with --section: a polygon corner turns by more than DEG degrees (default 0.01: "
                             "the cells are exact; photos use 15)")
    parser.add_argument("--realizations", type=positive_int, default=1, metavar="R",
                        help="independent realizations (default 1), each with its own seed derived from --seed")
    add_descriptor_option(parser)
    add_sweep_options(parser)
    parser.add_argument("--cells", metavar="PATH.npz", help="write the cells (3D mode) as exact polytopes")
    parser.add_argument("--max-cells", type=big_int, default=DEFAULT_MAX_CELLS, metavar="B",
                        help=f"refuse runs estimated above B cells in all (default {DEFAULT_MAX_CELLS:.0e})")
    add_seed_option(parser)
    add_json_option(parser)


def _cells(params: dict, rng):
    from mosaic3d.columnar import columnar_cells
    from mosaic3d.cut import cut_model
    from mosaic3d.voronoi import voronoi_cells

    kind, n = params["kind"], params["n"]
    if kind == "voronoi":
        return voronoi_cells(n, rng=rng)
    if kind == "columnar":
        return columnar_cells(n, layers=params["layers"], rng=rng)
    return cut_model(n, rng=rng, keep="all")


def realization(params: dict, seed) -> dict:
    """One realization as plain arrays: 3D counts, or the section's interior degrees (no wall-clock
    time: a stored result is the same bytes for the same seed)."""
    import numpy as np

    cells = _cells(params, np.random.default_rng(seed))
    if params.get("section") is None:
        from ._solid import describe_sample, pack

        kept = cells.take(cells.interior)
        out = {"f": kept.f, "v": kept.v, "volume": kept.volume, "n_all": cells.n_cells,
               **describe_sample(kept, params, seed)}
        if params.get("with_cells"):
            out["cells"] = pack(kept)
    else:
        from mosaic2d import analyze_polygons
        from mosaic3d.sections import periodic_section, section

        z = params["section"]
        sec = section(cells, [0, 0, 1], z) if params["kind"] == "cut" else periodic_section(cells, z)
        window = sec.window
        if window is None:
            import shapely

            window = shapely.box(0, 0, 1, 1)
        m = analyze_polygons(list(sec.polygons()), frame=window, straight_tol=params["straight_tol"])
        inn, inc = m.interior_nodes, m.interior_cells
        out = {"node_n": m.nodes["n"][inn], "node_regular": m.nodes["regular"][inn],
               "cell_v": m.cells["v"][inc], "n_nodes_total": int(m.nodes["is_node"].sum()),
               "n_cells_total": int(m.cells["v"].size), "corners": sec.v[~sec.frame]}
    return out


def _check_size(args) -> None:
    """The fewest seeds each kind's generator takes, refused here rather than in every realization."""
    from globalchart.errors import MosaicValueError
    from mosaic3d.columnar import MIN_COLUMNS

    if args.kind == "voronoi" and args.n < 8:
        raise MosaicValueError(f"a periodic Voronoi mosaic needs at least 8 seeds; got --n {args.n}")
    if args.kind == "columnar" and args.n < MIN_COLUMNS:
        raise MosaicValueError(f"a columnar mosaic's periodic Voronoi base needs at least {MIN_COLUMNS} columns; "
                               f"got --n {args.n}")


def run(args) -> int:
    import time

    import numpy as np

    from globalchart import __version__
    from globalchart.errors import MosaicValueError

    from .._common import emit_report, sweep_kwargs
    from .._ensemble import run_ensemble
    from ._solid import check_outputs, write_cells_and_meshes

    if args.section is not None and not 0 < args.section < 1:
        raise MosaicValueError(f"--section must be strictly between 0 and 1; got {args.section}")
    if not 0 <= args.straight_tol < 90:
        raise MosaicValueError(f"--straight-tol must be in [0, 90) degrees; got {args.straight_tol}")
    if args.section is not None and args.cells:
        raise MosaicValueError("--cells writes 3D cells; leave it out with --section")
    if args.kind == "cut" and args.section is None:
        raise MosaicValueError("for the cut model's 3D cells use 'mosaic cut'; here give --section Z")
    from mosaic3d.cut import expected_cells

    each = {"voronoi": args.n, "columnar": args.n * args.layers, "cut": expected_cells(args.n)}[args.kind]
    total = each * args.realizations
    if total > args.max_cells:
        hours = total / RATE[args.kind] / args.workers / 3600
        layers = f" --layers {args.layers}" if args.kind == "columnar" else ""
        raise MosaicValueError(f"--kind {args.kind} --n {args.n}{layers} with {args.realizations} realization(s) "
                               f"would make about {total:.2g} cells (~{hours:.2g} h), above --max-cells "
                               f"{args.max_cells:.2g}; lower --n{', --layers' if layers else ''} or "
                               "--realizations, or raise --max-cells")
    _check_size(args)
    args.export, args.format = None, "stl"
    check_outputs(args)
    params = {"model": args.kind, "kind": args.kind, "n": args.n, "layers": args.layers,
              "section": args.section,
              "straight_tol": args.straight_tol if args.section is not None else None,
              "descriptor_sample": args.descriptor_sample if args.section is None else None,
              "realizations": args.realizations, "seed": args.seed, "version": __version__,
              "with_cells": bool(args.cells)}
    t0 = time.perf_counter()
    res, tasks = run_ensemble(realization, params, args.realizations, seed=args.seed,
                                  desc=args.kind, **sweep_kwargs(args))
    elapsed = time.perf_counter() - t0
    shown = {k: v for k, v in params.items() if k != "with_cells" and v is not None}
    timings = {"total": elapsed, "per_realization": elapsed / max(1, tasks["computed"] or len(res))}
    if args.section is None:
        from mosaic3d.stats import ensemble_report

        from ._solid import descriptor_kwargs

        written = write_cells_and_meshes(res, args)
        report = ensemble_report([r["f"] for r in res], [r["v"] for r in res], [r["volume"] for r in res],
                                 n_cells_total=int(sum(r["n_all"] for r in res)),
                                 label=f"{args.kind} 3D (n={args.n})", params=shown, timings=timings,
                                 extra=written or None, **descriptor_kwargs(res, params))
    else:
        from globalchart.report import planar_report

        cat = np.concatenate
        corners = cat([r["corners"] for r in res])
        report = planar_report(cat([r["node_n"] for r in res]), cat([r["node_regular"] for r in res]),
                               cat([r["cell_v"] for r in res]), mode="geometric",
                               n_nodes_total=int(sum(r["n_nodes_total"] for r in res)),
                               n_cells_total=int(sum(r["n_cells_total"] for r in res)),
                               label=f"section z={args.section:g} of {args.kind} (n={args.n})",
                               params=shown, timings=timings,
                               extra={"v_mean_corners": float(corners.mean()) if corners.size else 0.0})
    report = report.replace(extra={**report.extra, "tasks": tasks})
    emit_report(report, args.json)
    return 0


def demo(out_dir):
    """Demo step: a 3D Voronoi mosaic, a columnar one, and a section of the cut model, as reports (each
    what ``mosaic tessellate ... --seed 0 --json PATH`` writes)."""
    import sys

    from ._solid import run_as_command

    paths = []
    for name, argv in (("voronoi3d", ["--kind", "voronoi", "--n", "600"]),
                       ("columnar3d", ["--kind", "columnar", "--n", "300", "--layers", "2"]),
                       ("cut_section", ["--kind", "cut", "--n", "40", "--section", "0.5"])):
        path = out_dir / f"{name}.json"
        run_as_command(sys.modules[__name__], argv + ["--seed", "0", "--json", str(path)])
        paths.append(path)
    return paths, []
