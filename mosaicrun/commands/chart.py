"""``mosaic chart``: place reports on the global chart(s)."""

from __future__ import annotations

NAME = "chart"
HELP = "place report JSON files on the global chart(s) of the paper (PNG or SVG)"
EXAMPLE = "mosaic chart mudcrack.json plates.json --out chart.png"
PANELS = ("symbolic2d", "symbolic3d", "euler")
DEMO_ORDER = 0


def add_arguments(parser) -> None:
    parser.add_argument("reports", nargs="*", metavar="REPORT.json",
                        help="reports to place; none draws the reference charts alone")
    parser.add_argument("--out", required=True, metavar="FILE", help="output picture, .png or .svg")
    parser.add_argument("--labels", metavar="A,B,...", help="labels for the reports, comma-separated "
                        "(default: each report's label, else its file name)")
    parser.add_argument("--panels", metavar="P,Q", help=f"charts to draw, from {', '.join(PANELS)} "
                        "(default: what the reports need)")
    parser.add_argument("--title", help="figure title")


def run(args) -> int:
    from pathlib import Path

    from globalchart.charts import chart_figure, save_chart
    from globalchart.errors import MosaicValueError
    from globalchart.report import empty_reason, read_report

    out = Path(args.out)
    if out.suffix.lower() not in (".png", ".svg"):
        raise MosaicValueError(f"--out must end in .png or .svg; got {out.name!r}")
    from globalchart._io import check_distinct, check_writable

    check_writable(out)   # a file where a folder should be: refused before the reports are read
    check_distinct(files=[("--out", out)], inputs=[(None, p) for p in args.reports])
    import json
    import sys

    reports, paths, skipped = [], [], 0
    for p in args.reports:
        try:
            head = json.loads(Path(p).read_text(encoding="utf-8")) if Path(p).is_file() else None
        except (OSError, ValueError):
            head = None
        if isinstance(head, dict) and "kind" not in head and {"reports", "analyzed"} <= set(head):
            sys.stderr.write(f"note: skipped {p}: the summary of a folder, not a report\n")
            skipped += 1
            continue
        if isinstance(head, dict) and head.get("kind") == "generator":
            sys.stderr.write(f"note: skipped {p}: a pattern generator's map, not a mosaic report (its picture is "
                             "`mosaic generator --out`)\n")
            skipped += 1
            continue
        r = read_report(p)
        empty = empty_reason(r)
        if empty or r.attractor is None:  # means over no interior node, cell or fragment: placeholder zeros
            if empty:
                why = f"{empty}, its means are placeholder zeros"
            elif r.kind == "polyhedral" and getattr(r, "pattern", None):
                why = f"a 3D DEM report gives its pattern ({r.pattern}) and section statistics, not f̄ and v̄"
            else:
                why = "it has no means to place"
            sys.stderr.write(f"note: skipped {p}: {why}, nothing to place\n")
            skipped += 1
            continue
        reports.append(r)
        paths.append(p)
    if not reports and args.reports:
        raise MosaicValueError("none of the reports has anything to place on the chart")
    labels = [r.label or Path(p).stem for r, p in zip(reports, paths)]
    if args.labels:
        given = args.labels.split(",")
        if len(given) != len(reports):
            raise MosaicValueError(f"--labels has {len(given)} name(s) for the {len(reports)} report(s) drawn"
                                   + (f" ({skipped} of the {len(reports) + skipped} given were skipped)"
                                      if skipped else ""))
        labels = given
    panels = None
    if args.panels:
        panels = [p.strip() for p in args.panels.split(",") if p.strip()]
        bad = [p for p in panels if p not in PANELS]
        if bad:
            raise MosaicValueError(f"--panels: unknown chart {bad[0]!r}; choose from {', '.join(PANELS)}")
    fig = chart_figure(reports, panels=panels, labels=labels, title=args.title)
    placed = getattr(fig, "_mosaic_placed", set())
    off = [i for i in range(len(reports)) if i not in placed]
    for i, r in enumerate(reports):
        if i not in placed:
            sys.stderr.write(f"note: {labels[i] if labels else r.label or f'report {i + 1}'} ({r.kind}) has no "
                             "point on the chosen panels"
                             + (f" ({', '.join(panels)})" if panels else " (a mean is missing or not finite)")
                             + ": not drawn\n")
    n_placed = len(reports) - len(off)
    if args.reports and not n_placed:
        raise MosaicValueError(f"none of the {len(args.reports)} report(s) has a point on the chosen panels; "
                               "nothing written")
    save_chart(fig, out)
    print(f"wrote {out} ({n_placed} of {len(reports) + skipped} report(s) placed"
          + (f", {skipped} skipped" if skipped else "") + (f", {len(off)} not on these panels" if off else "") + ")")
    return 0


def demo(out_dir):
    """Demo step: the three reference charts of the paper, nothing placed on them."""
    from globalchart.charts import chart_figure, save_chart

    path = out_dir / "reference_charts.png"
    save_chart(chart_figure([], title="Reference mosaics of Domokos et al. (2020)"), path)
    return [], [path]
