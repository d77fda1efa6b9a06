"""``mosaic cut``: the cut model (the unit cube cut by N random planes), one or many realizations."""

from __future__ import annotations

NAME = "cut"
HELP = "cut model: the unit cube cut by N random planes; f̄, v̄, mass distribution, exact cells"
EXAMPLE = "mosaic cut --planes 50 --realizations 20 --seed 1 --json cut.json --cells cut.npz"
DEMO_ORDER = 30


def add_arguments(parser) -> None:
    from .._common import add_json_option, add_seed_option, positive_int
    from ._solid import add_output_options

    parser.add_argument("--planes", type=positive_int, required=True, metavar="N", help="random planes")
    parser.add_argument("--keep", choices=("interior", "all"), default="interior",
                        help="average over interior cells (no face on the cube, the paper's rule) or all")
    add_output_options(parser)
    add_seed_option(parser)
    add_json_option(parser)


def realization(params: dict, seed) -> dict:
    """One cut-model realization as plain arrays (picklable; what the sweep runner calls)."""
    import time

    import numpy as np

    from mosaic3d.cut import cut_model

    t0 = time.perf_counter()
    cells = cut_model(params["n_planes"], rng=np.random.default_rng(seed), keep="all")
    kept = cells.take(cells.interior) if params["keep"] == "interior" else cells
    out = {"f": kept.f, "v": kept.v, "volume": kept.volume, "n_all": cells.n_cells,
           "n_interior": int(cells.interior.sum()), "seconds": time.perf_counter() - t0}
    if params.get("with_cells"):
        from ._solid import pack

        out["cells"] = pack(kept)
    return out


def _params(args) -> dict:
    from globalchart import __version__

    return {"model": "cut", "n_planes": args.planes, "realizations": args.realizations,
            "seed": args.seed, "keep": args.keep, "version": __version__,
            "with_cells": bool(args.cells or args.export)}


def build_report(results: list, params: dict, *, elapsed: float, label: str = ""):
    import numpy as np

    from mosaic3d.stats import ensemble_report

    n_all = int(sum(r["n_all"] for r in results))
    p = {k: v for k, v in params.items() if k != "with_cells"}
    return ensemble_report([r["f"] for r in results], [r["v"] for r in results],
                           [r["volume"] for r in results], n_cells_total=n_all,
                           label=label or f"cut model N={params['n_planes']}",
                           params=p, timings={"total": elapsed,
                                              "per_realization": float(np.mean([r["seconds"] for r in results]))},
                           extra={"n_cells_all": n_all,
                                  "n_interior": int(sum(r["n_interior"] for r in results))})


def run(args) -> int:
    import time

    from mosaic3d.cut import expected_cells

    from .._common import emit_report
    from .._ensemble import _run_ensemble, realization_seeds
    from ._solid import check_budget, check_outputs, write_cells_and_meshes

    check_budget(expected_cells(args.planes), args, f"--planes {args.planes}")
    check_outputs(args)
    params = _params(args)
    t0 = time.perf_counter()
    results = _run_ensemble(realization, params, realization_seeds(args.seed, args.realizations),
                            workers=args.workers, desc="cut model")
    written = write_cells_and_meshes(results, args)
    report = build_report(results, params, elapsed=time.perf_counter() - t0)
    if written:
        report = report.replace(extra={**report.extra, **written})
    emit_report(report, args.json)
    return 0


def demo(out_dir):
    """Demo step: 10 realizations of the cut model at N = 20, and a picture of its largest fragments."""
    import time

    from globalchart.report import write_report
    from mosaic3d.cut import cut_model

    from .._ensemble import realization_seeds
    from ._solid import fragments_picture

    params = {"model": "cut", "n_planes": 20, "realizations": 10, "seed": 0, "keep": "interior",
              "version": __import__("globalchart").__version__}
    t0 = time.perf_counter()
    results = [realization(params, s) for s in realization_seeds(0, 10)]
    report = build_report(results, params, elapsed=time.perf_counter() - t0)
    path = out_dir / "cut_model.json"
    write_report(report, path)
    pic = out_dir / "cut_fragments.png"
    fragments_picture(cut_model(50, rng=0), pic, title="Interior fragments of the cut model, N = 50")
    return [path], [pic]
