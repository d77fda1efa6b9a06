"""``mosaic demo``: every arm's step on the bundled samples, then all of it on the charts."""

from __future__ import annotations

NAME = "demo"
HELP = "run the bundled samples end to end: reports, pictures and the global chart"
EXAMPLE = "mosaic demo --out demo-out"


def add_arguments(parser) -> None:
    parser.add_argument("--out", default="demo-out", metavar="DIR",
                        help="folder for reports and pictures (default: demo-out)")


def run(args) -> int:
    import time
    from pathlib import Path

    from globalchart.charts import chart_figure, save_chart
    from globalchart.errors import MosaicInputError
    from globalchart.report import read_report

    from ..cli import command_modules

    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise MosaicInputError(f"cannot create demo folder {out}: {exc.strerror or exc}") from None
    steps = sorted((m for m in command_modules() if hasattr(m, "demo")),
                   key=lambda m: (getattr(m, "DEMO_ORDER", 100), m.NAME))
    report_paths, pictures = [], []
    for mod in steps:
        t0 = time.perf_counter()
        reports, pics = mod.demo(out)
        report_paths += reports
        pictures += pics
        print(f"[{mod.NAME}] {time.perf_counter() - t0:.1f} s: "
              + ", ".join(str(p) for p in list(reports) + list(pics)))
    reports = [read_report(p) for p in report_paths]
    chart = out / "global_chart.png"
    save_chart(chart_figure(reports, panels=None if reports else ["symbolic2d", "symbolic3d", "euler"],
                            labels=[r.label or Path(p).stem for r, p in zip(reports, report_paths)],
                            title="The bundled samples on the global chart"), chart)
    print(f"wrote {chart} with {len(reports)} report(s)")
    return 0
