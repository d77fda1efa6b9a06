"""``mosaic fit``: fit the cut and break models to field histograms through the biases m0, σ0, A0."""

from __future__ import annotations

NAME = "fit"
HELP = "fit the cut/break models to field data (m, f, v, y1, y2, S, U) via the biases m0, sigma0, A0"
EXAMPLE = "mosaic fit field.csv --model both --planes 50 --plot fit.png --chart euler.png --json fit.json"
DEMO_ORDER = 61


def add_arguments(parser) -> None:
    from .._common import add_json_option, add_seed_option, positive_int

    parser.add_argument("field", metavar="FIELD.csv",
                        help="one row per fragment, columns any of m, f, v, y1, y2, S, U")
    parser.add_argument("--model", choices=("cut", "break", "both"), default="both",
                        help="model(s) to fit (default both)")
    parser.add_argument("--planes", type=positive_int, default=50, metavar="N",
                        help="planes of the cut model, also the start of the break model (default 50)")
    parser.add_argument("--realizations", type=positive_int, default=1, metavar="R",
                        help="model realizations pooled (default 1)")
    parser.add_argument("--generations", type=positive_int, default=6, help="break model generations (default 6)")
    parser.add_argument("--trials", type=positive_int, default=100, metavar="K",
                        help="jittered centres of mass per fragment for σ0 (default 100)")
    parser.add_argument("--m0", default="1e-6:1e-2:17", metavar="GRID",
                        help="m0 values: a comma list or LO:HI:N (log-spaced); default 1e-6:1e-2:17")
    parser.add_argument("--sigma0", default="0,0.02,0.05,0.1", metavar="LIST",
                        help="σ0 values (default 0,0.02,0.05,0.1)")
    parser.add_argument("--A0", default="0,0.05,0.1,0.2", metavar="LIST",
                        help="A0 values, each in [0, 1): faces smaller than A0 times the fragment's smallest "
                             "shadow are overlooked (default 0,0.05,0.1,0.2)")
    from ._solid import DEFAULT_MAX_CELLS, big_int

    parser.add_argument("--max-cells", type=big_int, default=DEFAULT_MAX_CELLS, metavar="B",
                        help=f"refuse model runs estimated above B cells in all (default {DEFAULT_MAX_CELLS:.0e})")
    parser.add_argument("--plot", metavar="PNG",
                        help="field against fitted model histograms (.png, .jpg, .jpeg, .svg or .pdf)")
    parser.add_argument("--chart", metavar="PNG",
                        help="the Euler plane with the field and the fitted models (.png or .svg)")
    add_seed_option(parser)
    add_json_option(parser)


def _check_size(args, models) -> None:
    """Refuse, before any work, model runs far beyond what a machine holds (as mosaic cut does)."""
    from types import SimpleNamespace

    from mosaic3d.cut import expected_cells

    from ._solid import check_budget
    from .break_ import estimate_cells

    each = expected_cells(args.planes)
    if "break" in models:
        each += estimate_cells(SimpleNamespace(planes=args.planes, generations=args.generations, p_scale=1.0,
                                               min_volume=0.0))
    check_budget(each, SimpleNamespace(realizations=args.realizations, max_cells=args.max_cells, workers=1),
                 f"--planes {args.planes}" + (f" --generations {args.generations}" if "break" in models else ""))


def _grid(text: str, name: str, *, log_range: bool = False, below: float | None = None, why: str = ""):
    import numpy as np

    from globalchart.errors import MosaicValueError

    try:
        if log_range and ":" in text:
            lo, hi, n = text.split(":")
            lo, hi, n = float(lo), float(hi), int(n)
            if not (0 < lo < hi) or n < 1:
                raise ValueError
            vals = [float(x) for x in np.geomspace(lo, hi, n)]
        else:
            vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise MosaicValueError(f"--{name}: expected a comma list of numbers"
                               + (" or LO:HI:N with 0 < LO < HI" if log_range else "") + f"; got {text!r}") from None
    if not vals or any(not np.isfinite(v) or v < 0 for v in vals):
        raise MosaicValueError(f"--{name}: values must be finite and ≥ 0; got {text!r}")
    if below is not None and max(vals) >= below:
        raise MosaicValueError(f"--{name}: values must lie in [0, {below:g}){why}; got {text!r}")
    return sorted(set(vals))


def _check_outputs(args) -> None:
    """Refuse before any work an output that cannot be written, is another output, or is the field data."""
    from globalchart._io import check_distinct, check_picture, check_writable

    if args.json and args.json != "-":
        check_writable(args.json)
    if args.plot:
        check_picture(args.plot, "--plot")
    if args.chart:
        check_picture(args.chart, "--chart", suffixes=(".png", ".svg"))   # what save_chart writes
    check_distinct(files=[("--json", args.json), ("--plot", args.plot), ("--chart", args.chart)],
                   inputs=[(None, args.field)])


def run(args) -> int:
    import time

    import numpy as np

    from globalchart import __version__
    from globalchart.report import polyhedral_report
    from mosaic3d.biases import A0_BELOW
    from mosaic3d.fit import fit_model, model_polyhedra, prepare_model, read_field_csv

    from .._common import emit_report, progress

    m0_grid = _grid(args.m0, "m0", log_range=True, below=1.0,
                    why=", a fraction of the parent's mass (fragments lighter than m0 × parent are not "
                        "collected: 1 or more leaves none)")
    sigmas = _grid(args.sigma0, "sigma0")
    a0s = _grid(args.A0, "A0", below=A0_BELOW, why=", a fraction of the fragment's smallest shadow P "
                "(docs/descriptors.md)")
    _check_outputs(args)
    field = read_field_csv(args.field)
    models = ["cut", "break"] if args.model == "both" else [args.model]
    _check_size(args, models)
    rng = np.random.default_rng(args.seed)
    fits, timings, reports = [], {}, []
    for name in models:
        t0 = time.perf_counter()
        p = model_polyhedra(name, n_planes=args.planes, realizations=args.realizations,
                            generations=args.generations, rng=rng)
        t1 = time.perf_counter()
        sample = prepare_model(p, name=name, sigma0_grid=sigmas, A0_grid=a0s, trials=args.trials, rng=rng,
                               progress=lambda it: progress(it, desc=f"{name}: σ0 jitter", unit="σ0"))
        t2 = time.perf_counter()
        fit = fit_model(field, sample, m0_grid=m0_grid)
        timings.update({f"{name}_model": t1 - t0, f"{name}_biases": t2 - t1, f"{name}_fit": time.perf_counter() - t2})
        fits.append(fit)
        b = fit.params
        sel = sample.mass > b["m0"]
        reports.append(polyhedral_report(sample.f[b["A0"]][sel], sample.v[b["A0"]][sel],
                                         label=f"{name} model (fitted)", extra={"fit": fit.to_dict()}))
    best = max(fits, key=lambda f: f.r2_min)
    params = {"field": str(args.field), "models": models, "n_planes": args.planes,
              "realizations": args.realizations, "generations": args.generations, "trials": args.trials,
              "m0_grid": m0_grid, "sigma0_grid": sigmas, "A0_grid": a0s, "seed": args.seed,
              "version": __version__}
    extra = {"fits": {f.model: f.to_dict() for f in fits}, "best_model": best.model,
             "n_field": int(len(next(iter(field.values())))), "field_columns": list(field)}
    if "f" in field and "v" in field:
        report = polyhedral_report(field["f"], field["v"], label="field data", params=params, timings=timings,
                                   extra=extra)
        chart_reports = [report] + reports
    else:  # no f, v measured: the report places the best fitted model
        b = best.params
        sample_report = next(r for r, f in zip(reports, fits) if f is best)
        report = sample_report.replace(label=f"{best.model} model fitted to field data", params=params,
                                       timings=timings, extra=extra)
        chart_reports = reports
    if args.plot:
        from mosaic3d._plots import fit_figure, save_figure

        save_figure(fit_figure(fits, title=f"{args.field}: {extra['n_field']} fragments"), args.plot)
    if args.chart:
        from globalchart.charts import chart_figure, save_chart

        save_chart(chart_figure(chart_reports, panels=["euler"], labels=[r.label for r in chart_reports],
                                title="Field data and fitted models on the Euler plane"), args.chart)
    emit_report(report, args.json)
    if args.json != "-":
        for f in fits:
            print(f"{f.model}: m0 = {f.params['m0']:.3g}, σ0 = {f.params['sigma0']:g}, A0 = {f.params['A0']:g}; "
                  + ", ".join(f"R²({k}) = {v:.3f}" for k, v in f.r2.items()))
    return 0


def demo(out_dir):
    """Demo step: synthetic field data from the break model, fitted by both models."""
    import numpy as np

    from mosaic3d.fit import FIELD_COLUMNS, model_polyhedra, prepare_model, synthetic_field

    rng = np.random.default_rng(12)
    sample = prepare_model(model_polyhedra("break", n_planes=20, generations=4, rng=rng), name="break",
                           sigma0_grid=(0.05,), A0_grid=(0.1,), trials=50, rng=rng)
    truth = {"m0": 1e-4, "sigma0": 0.05, "A0": 0.1}
    data = synthetic_field(sample, n=400, rng=rng, **truth)
    path = out_dir / "fit_field_synthetic.csv"
    lines = [",".join(FIELD_COLUMNS)] + [",".join(f"{data[c][i]:.6g}" for c in FIELD_COLUMNS)
                                         for i in range(len(data["m"]))]
    path.write_text("\n".join(lines) + "\n")

    from ._solid import DEFAULT_MAX_CELLS

    class A:  # mosaic fit fit_field_synthetic.csv --planes 20 ...
        field, model, planes, realizations, generations, trials = str(path), "both", 20, 1, 4, 50
        m0, sigma0, A0, seed = "1e-5:1e-3:9", "0,0.05,0.1", "0,0.1,0.2", 0
        max_cells = DEFAULT_MAX_CELLS
        plot, chart, json = str(out_dir / "fit_histograms.png"), str(out_dir / "fit_euler.png"), \
            str(out_dir / "fit.json")

    run(A)
    # the field data are synthetic: say what they were drawn with, so the fit can be judged
    print(f"  (the synthetic field data: break model, N = 20, m0 = {truth['m0']:g}, σ0 = {truth['sigma0']:g}, "
          f"A0 = {truth['A0']:g}, {len(data['m'])} fragments; the fit's m0 grid is {A.m0})")
    return [out_dir / "fit.json"], [out_dir / "fit_histograms.png", out_dir / "fit_euler.png"]
