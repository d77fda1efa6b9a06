"""``mosaic break``: the break model (sequential binary breakup of the cut model's cells)."""

from __future__ import annotations

NAME = "break"
HELP = "break model: binary breakup (probability ∝ 1 − y1·y2) of the cut model's cells or of a cube"
EXAMPLE = "mosaic break --planes 20 --generations 8 --p-scale 1 --min-volume 1e-6 --seed 1 --json break.json"
DEMO_ORDER = 31


def add_arguments(parser) -> None:
    from .._common import add_json_option, add_seed_option, nonneg_float, nonneg_int
    from ._solid import add_output_options

    parser.add_argument("--planes", type=nonneg_int, default=20, metavar="N",
                        help="start from the cut model with N planes (default 20; 0: the unit cube)")
    parser.add_argument("--generations", type=nonneg_int, default=8, metavar="G", help="breakup steps (default 8)")
    parser.add_argument("--p-scale", type=nonneg_float, default=1.0, metavar="P",
                        help="break probability = min(1, P·(1 − y1·y2)) (default 1)")
    parser.add_argument("--min-volume", type=nonneg_float, default=0.0, metavar="V",
                        help="fragments below this volume never break (default 0)")
    parser.add_argument("--spread", type=nonneg_float, default=0.25, metavar="S",
                        help="randomness of the cutting plane's direction and position (default 0.25)")
    parser.add_argument("--keep", choices=("interior", "all"), default="interior",
                        help="average over interior fragments (no face on the cube; the default) or all")
    add_output_options(parser)
    add_seed_option(parser)
    add_json_option(parser)


def realization(params: dict, seed) -> dict:
    """One break-model realization as plain arrays (picklable; what the sweep runner calls)."""
    import numpy as np

    from mosaic3d.breakup import break_model

    from ._solid import realization_result

    cells = break_model(params["n_planes"], generations=params["generations"], p_scale=params["p_scale"],
                        min_volume=params["min_volume"], spread=params["spread"],
                        rng=np.random.default_rng(seed), keep="all")
    return realization_result(cells, params, seed)


def _params(args) -> dict:
    from globalchart import __version__

    return {"model": "break", "n_planes": args.planes, "generations": args.generations,
            "p_scale": args.p_scale, "min_volume": args.min_volume, "spread": args.spread,
            "realizations": args.realizations, "seed": args.seed, "keep": args.keep,
            "descriptor_sample": args.descriptor_sample, "version": __version__,
            "with_cells": bool(args.cells or args.export)}


#: a high estimate of a fragment's break probability 1 − y1·y2 (cut cells: 0.5–0.7 on average),
#: times --p-scale; the fragments that do not break stop, so the count grows by 2p a generation
P_BREAK_HIGH = 0.7


def estimate_cells(args) -> float:
    """High estimate of the cells a run makes, capped by the volume budget.

    Every fragment breaks with probability p = min(1, P_BREAK_HIGH · p_scale) and stops otherwise
    (the model's rule): live fragments grow by 2p a generation, stopped ones stay. (Assuming that
    every fragment breaks overestimated a 20-generation run 10⁴-fold and refused it.)

    >>> from types import SimpleNamespace as A
    >>> round(estimate_cells(A(planes=0, generations=3, p_scale=10.0, min_volume=0.0)))
    8
    """
    from mosaic3d.cut import expected_cells

    start = expected_cells(args.planes) if args.planes else 1.0
    p = min(1.0, P_BREAK_HIGH * args.p_scale)
    live, stopped = start, 0.0
    for _ in range(min(args.generations, 10_000)):
        live, stopped = 2 * p * live, stopped + (1 - p) * live
        if live < 1 or live + stopped > 1e30:
            break
    grown = live + stopped
    if args.min_volume > 0:
        grown = min(grown, start + 2.0 / args.min_volume)
    return max(grown, start)


def run(args) -> int:
    import time

    from .._common import emit_report, sweep_kwargs
    from .._ensemble import run_ensemble
    from ._solid import check_budget, check_outputs, write_cells_and_meshes
    from .cut import build_report

    check_budget(estimate_cells(args), args,
                 f"--planes {args.planes} --generations {args.generations} --min-volume {args.min_volume:g}")
    check_outputs(args)
    params = _params(args)
    t0 = time.perf_counter()
    results, tasks = run_ensemble(realization, params, args.realizations, seed=args.seed,
                                  desc="break model", **sweep_kwargs(args))
    written = write_cells_and_meshes(results, args)
    report = build_report(results, params, elapsed=time.perf_counter() - t0, computed=tasks["computed"],
                          label=f"break model N={args.planes}, {args.generations} generations")
    report = report.replace(extra={**report.extra, **(written or {}), "tasks": tasks})
    if args.planes == 0 and args.keep == "interior" and report.n_fragments == 0:
        report = report.replace(warnings=(*report.warnings, "every piece of a broken lone cube touches the "
                                          "cube's surface, so none is interior: --keep all averages them"))
    emit_report(report, args.json)
    return 0


def demo(out_dir):
    """Demo step: ``mosaic break --planes 15 --generations 6 --realizations 5 --seed 0 --json
    break_model.json`` (the break model from the cut model at N = 15, the command's own report)."""
    import sys

    from ._solid import run_as_command

    path = out_dir / "break_model.json"
    run_as_command(sys.modules[__name__],
                   ["--planes", "15", "--generations", "6", "--realizations", "5", "--seed", "0",
                    "--json", str(path)])
    return [path], []
