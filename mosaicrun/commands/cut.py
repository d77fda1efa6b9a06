"""``mosaic cut``: the cut model (the unit cube cut by N random planes), one or many realizations."""

from __future__ import annotations

NAME = "cut"
HELP = "cut model: the unit cube cut by N random planes; f̄, v̄, mass distribution, exact cells"
EXAMPLE = "mosaic cut --planes 50 --realizations 20 --seed 1 --json cut.json --cells cut.npz"
DEMO_ORDER = 30


def add_arguments(parser) -> None:
    from .._common import add_json_option, add_seed_option, positive_int
    from ._solid import add_output_options

    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--planes", type=positive_int, metavar="N", help="random planes")
    group.add_argument("--sweep-planes", metavar="A:B[:S]",
                       help="convergence sweep over N = A, A+S, ..., B (default S = 5): f̄(N), v̄(N) "
                            "with intervals; --json gets the largest N's report with the table in 'sweep'")
    parser.add_argument("--table", metavar="PATH.csv", help="with --sweep-planes: write the table as CSV")
    parser.add_argument("--plot", metavar="PATH.png", help="with --sweep-planes: draw f̄(N), v̄(N)")
    parser.add_argument("--keep", choices=("interior", "all"), default="interior",
                        help="average over interior cells (no face on the cube, the paper's rule; the default) or all")
    add_output_options(parser)
    add_seed_option(parser)
    add_json_option(parser)


def realization(params: dict, seed) -> dict:
    """One cut-model realization as plain arrays (picklable; what the sweep runner calls)."""
    import numpy as np

    from mosaic3d.cut import cut_model

    from ._solid import realization_result

    cells = cut_model(params["n_planes"], rng=np.random.default_rng(seed), keep="all")
    return realization_result(cells, params, seed)


def _params(args) -> dict:
    from globalchart import __version__

    return {"model": "cut", "n_planes": args.planes, "realizations": args.realizations,
            "seed": args.seed, "keep": args.keep, "descriptor_sample": args.descriptor_sample,
            "version": __version__, "with_cells": bool(args.cells or args.export)}


def build_report(results: list, params: dict, *, elapsed: float, label: str = "", computed: int | None = None):
    import numpy as np

    from mosaic3d.stats import ensemble_report

    from ._solid import descriptor_kwargs

    n_all = int(sum(r["n_all"] for r in results))
    p = {k: v for k, v in params.items() if k != "with_cells"}
    return ensemble_report([r["f"] for r in results], [r["v"] for r in results],
                           [r["volume"] for r in results], n_cells_total=n_all,
                           label=label or f"cut model N={params['n_planes']}",
                           params=p, timings={"total": elapsed,
                                              "per_realization": elapsed / max(1, computed or len(results))},
                           extra={"n_cells_all": n_all,
                                  "n_interior": int(sum(r["n_interior"] for r in results))},
                           **descriptor_kwargs(results, params))


def _sweep_values(text: str) -> list:
    from globalchart.errors import MosaicValueError

    parts = text.split(":")
    try:
        nums = [int(p) for p in parts]
    except ValueError:
        nums = []
    if len(nums) not in (2, 3) or nums[0] < 1 or nums[1] < nums[0] or (len(nums) == 3 and nums[2] < 1):
        raise MosaicValueError(f"--sweep-planes must be A:B or A:B:S with 1 ≤ A ≤ B and S ≥ 1; got {text!r}")
    return list(range(nums[0], nums[1] + 1, nums[2] if len(nums) == 3 else 5))


def _sweep(args) -> int:
    import time

    from globalchart._io import atomic_path, atomic_write_text, check_writable
    from globalchart.errors import MosaicValueError
    from mosaic3d.cut import expected_cells

    from .._common import emit_report, sweep_kwargs
    from .._ensemble import run_ensemble
    from ._solid import check_budget, check_outputs

    values = _sweep_values(args.sweep_planes)
    if args.cells or args.export:
        raise MosaicValueError("--cells and --export take one N: use --planes, not --sweep-planes")
    check_budget(sum(expected_cells(n) for n in values), args, f"--sweep-planes {args.sweep_planes}")
    check_outputs(args)
    for path, suffix in ((args.table, ".csv"), (args.plot, ".png")):
        if path:
            if not path.endswith(suffix):
                raise MosaicValueError(f"expected a {suffix} file; got {path!r}")
            check_writable(path)
    rows, report, done, notes = [], None, {}, {}
    t0 = time.perf_counter()
    sample = args.descriptor_sample
    for n in values:
        args.planes = n
        # only the largest N's report is written: the smaller ones need no descriptors
        args.descriptor_sample = sample if n == values[-1] else 0
        params = _params(args)  # (no sweep_planes: an N's tasks are the same in any sweep, and reused)
        res, tasks = run_ensemble(realization, params, args.realizations, seed=args.seed,
                                  desc=f"cut N={n}", **sweep_kwargs(args))
        report = build_report(res, {**params, "sweep_planes": args.sweep_planes}, elapsed=time.perf_counter() - t0)
        done = {k: done.get(k, 0) + v for k, v in tasks.items()}
        # no interval (one fragment) or no interior fragment at all: blank in the table, no bar or point
        nan2 = [float("nan")] * 2
        (flo, fhi), (vlo, vhi) = report.intervals.get("f_mean", nan2), report.intervals.get("v_mean", nan2)
        rows.append({"n_planes": n, "f_mean": report.f_mean if report.n_fragments else float("nan"),
                     "f_lo": flo, "f_hi": fhi, "v_mean": report.v_mean if report.n_fragments else float("nan"),
                     "v_lo": vlo, "v_hi": vhi, "n_fragments": report.n_fragments})
        notes[n] = report.extra.get("no_interval", "")
    blank = [{k: None if isinstance(v, float) and v != v else v for k, v in r.items()} for r in rows]
    report = report.replace(extra={**report.extra, "sweep": blank, "tasks": done})
    if args.table:
        keys = list(rows[0])
        atomic_write_text(args.table, ",".join(keys) + "\n"
                          + "".join(",".join(("" if r[k] != r[k] else f"{r[k]:.6g}") if isinstance(r[k], float)
                                             else str(r[k]) for k in keys) + "\n" for r in rows))
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5.5, 3.8))
        ns = [r["n_planes"] for r in rows]
        for key, col, ref in (("f", "C0", 6), ("v", "C3", 8)):
            m = [r[f"{key}_mean"] for r in rows]
            err = [[r[f"{key}_mean"] - r[f"{key}_lo"] for r in rows], [r[f"{key}_hi"] - r[f"{key}_mean"] for r in rows]]
            ax.errorbar(ns, m, yerr=err, fmt="o-", ms=3, capsize=2, color=col, label=f"{key}̄")
            ax.axhline(ref, ls="--", lw=0.8, color=col)
        ax.set_xlabel("number of planes N")
        ax.set_ylabel("interior-cell mean" if args.keep == "interior" else "mean over all cells")
        ax.set_title(f"Cut model, {args.realizations} realization(s) per N")
        ax.legend()
        fig.tight_layout()
        with atomic_path(args.plot) as tmp:
            fig.savefig(tmp, dpi=120)
        plt.close(fig)
    for r in rows:
        if not r["n_fragments"]:
            print(f"N = {r['n_planes']:3d}: no interior fragment, no mean")
            continue
        if notes[r["n_planes"]]:  # a mean without an interval: the row says why
            print(f"N = {r['n_planes']:3d}: f̄ = {r['f_mean']:.3f}, v̄ = {r['v_mean']:.3f}, "
                  f"fragments = {r['n_fragments']} ({notes[r['n_planes']]})")
            continue
        print(f"N = {r['n_planes']:3d}: f̄ = {r['f_mean']:.3f} [{r['f_lo']:.3f}, {r['f_hi']:.3f}], "
              f"v̄ = {r['v_mean']:.3f} [{r['v_lo']:.3f}, {r['v_hi']:.3f}], fragments = {r['n_fragments']}")
    if args.json:
        emit_report(report, args.json)
    return 0


def run(args) -> int:
    import time

    from mosaic3d.cut import expected_cells

    if args.sweep_planes:
        return _sweep(args)
    if args.table or args.plot:
        from globalchart.errors import MosaicValueError

        raise MosaicValueError("--table and --plot go with --sweep-planes")

    from .._common import emit_report, sweep_kwargs
    from .._ensemble import run_ensemble
    from ._solid import check_budget, check_outputs, write_cells_and_meshes

    check_budget(expected_cells(args.planes), args, f"--planes {args.planes}")
    check_outputs(args)
    params = _params(args)
    t0 = time.perf_counter()
    results, tasks = run_ensemble(realization, params, args.realizations, seed=args.seed,
                                  desc="cut model", **sweep_kwargs(args))
    written = write_cells_and_meshes(results, args)
    report = build_report(results, params, elapsed=time.perf_counter() - t0, computed=tasks["computed"])
    report = report.replace(extra={**report.extra, **(written or {}), "tasks": tasks})
    emit_report(report, args.json)
    return 0


def demo(out_dir):
    """Demo step: ``mosaic cut --planes 20 --realizations 10 --seed 0 --json cut_model.json`` (the same
    report, ``tasks`` and descriptors included), and a picture of the largest fragments of one
    realization at the same N."""
    from mosaic3d.cut import cut_model

    import sys

    from ._solid import fragments_picture, run_as_command

    path = out_dir / "cut_model.json"
    run_as_command(sys.modules[__name__],
                   ["--planes", "20", "--realizations", "10", "--seed", "0", "--json", str(path)])
    pic = out_dir / "cut_fragments.png"
    fragments_picture(cut_model(20, rng=0), pic,
                      title="The largest fragments of one realization of the cut model, N = 20")
    return [path], [pic]
