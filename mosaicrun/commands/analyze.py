"""``mosaic analyze``: a crack photo, a crack mask, a folder of them, or a vector map → planar report.

Images (PNG, JPEG, TIFF ... and folders of them) go through :mod:`mosaic2d.image`.
Vector maps (``.geojson``, ``.json``, ``.wkt``, ``.csv``) go to
``mosaic2d.vector.analyze_vector_file(path, area=..., mode=..., snap=..., straight_tol=...)``,
imported only then; its result may be a :class:`globalchart.report.Report` or an
object with ``.report(bootstrap=, rng=)`` (and optionally ``.write_tables(dir)``,
``.save_overlay(path)``).
"""

from __future__ import annotations

import argparse

from .._common import add_json_option, add_seed_option, add_sweep_options, bootstrap_count, positive_float

NAME = "analyze"
HELP = "measure n̄, v̄, p of a crack photo, crack mask, folder of images or vector map (planar report)"
EXAMPLE = "mosaic analyze mudcracks.png --json mud.json --overlay mud_overlay.png --tables mud_tables"
DEMO_ORDER = 10
VECTOR_SUFFIXES = (".geojson", ".json", ".wkt", ".csv")
PRESETS = ("fast", "balanced", "accurate")


def _tol(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected degrees, got {text!r}") from None
    if not 0 <= v < 90:
        raise argparse.ArgumentTypeError(f"expected degrees in [0, 90), got {v}")
    return v


def add_arguments(parser) -> None:
    parser.add_argument("input", metavar="PATH", help="image file, folder of images, or vector map "
                        "(.geojson/.json/.wkt/.csv); a folder's images that fail are skipped, named, and "
                        "make the exit status 2 once the others' reports and the summary are written")
    add_json_option(parser)
    parser.add_argument("--tables", metavar="DIR", help="write nodes.csv and cells.csv into DIR")
    parser.add_argument("--overlay", metavar="PNG", help="write the photo with the extracted network, "
                        "n (red) at nodes and v (blue) in cells; a folder when PATH is a folder")
    add_seed_option(parser)
    parser.add_argument("--bootstrap", type=bootstrap_count, metavar="N",
                        help="bootstrap resamples for the 95%% intervals (default from --preset; 0 = none)")
    parser.add_argument("--preset", choices=PRESETS, default="balanced",
                        help="resolution and fitting effort (default balanced)")
    parser.add_argument("--straight-tol", type=_tol, default=15.0, metavar="DEG",
                        help="θ_straight: a cell runs straight through a node when its angle is within "
                             "DEG of 180° (default 15)")
    parser.add_argument("--mode", choices=("geometric", "topological"), default="geometric",
                        help="corners by angle (geometric, default) or every junction a corner")
    parser.add_argument("--label", help="label of the report (default: the file name)")
    img = parser.add_argument_group("images")
    img.add_argument("--mask", action="store_true", help="the image is already a binary crack mask (two values; "
                     "a label image, cells numbered one by one, is refused)")
    img.add_argument("--cracks", choices=("auto", "dark", "light"), default="auto",
                     help="crack polarity (default auto)")
    img.add_argument("--threshold", choices=("auto", "global", "local"), default="auto",
                     help="threshold method (default auto: chosen and reported)")
    img.add_argument("--crack-width", type=positive_float, metavar="PX", help="crack width in pixels "
                     "(default: measured)")
    img.add_argument("--no-convex", dest="convex", action="store_false",
                     help="no convexity prior for edges too short to measure between two junctions "
                          "(by default they keep the cells around them convex: docs/images.md)")
    img.add_argument("--reader", choices=("auto", "graph", "lines"), default="auto",
                     help="how corners are read: at the crack graph's junctions (graph), from straight "
                          "cracks fitted whole and noded exactly (lines: joint sets and other mosaics of "
                          "straight cracks running through their crossings), or lines when a fifth or "
                          "more of the junctions are crossings (auto, default)")
    img.add_argument("--max-megapixels", type=positive_float, default=100.0, metavar="MP",
                     help="refuse larger images, checked before decoding (default 100)")
    cap = parser.add_argument_group("planetary surfaces")
    cap.add_argument("--sphere-radius", type=positive_float, metavar="R",
                     help="the mosaic lies on a sphere of radius R: report the angle-excess correction of "
                          "v_formula, applied only when it exceeds the measurement error")
    cap.add_argument("--scale", type=positive_float, default=1.0, metavar="S",
                     help="with --sphere-radius: length of one pixel (or map unit) in the unit of R (default 1)")
    add_sweep_options(parser)
    vec = parser.add_argument_group("vector maps")
    vec.add_argument("--area", metavar="PATH", help="polygon of the mapped area (frame)")
    vec.add_argument("--snap", type=positive_float, metavar="TOL",
                     help="snap trace ends closer than TOL, in map units (default 2e-5 of the map's bounding-box "
                          "diagonal: 1.4 mm on KB11); for polygon maps the width of the slivers merged between "
                          "neighbours (default 1e-9 of the diagonal)")
    vec.add_argument("--dangles", choices=("prune", "keep"), default="prune",
                     help="traces ending inside a cell: pruned before the closed cells are measured (default), "
                          "or kept, measuring the whole network")


def run(args) -> int:
    from pathlib import Path

    from globalchart.errors import MosaicInputError

    path = Path(args.input)
    if not path.exists():
        raise MosaicInputError(f"{path} does not exist")
    if args.scale != 1.0 and not args.sphere_radius:
        raise MosaicInputError("--scale applies with --sphere-radius (the length of a pixel or map unit in R's "
                               "unit); without it the mosaic's numbers have no unit to change")
    if path.suffix.lower() in (".shp", ".gpkg", ".kml", ".gml", ".dxf", ".tab", ".mif"):
        raise MosaicInputError(f"{path.name}: {path.suffix} files are not read; export the layer as GeoJSON "
                               "(.geojson) or WKT (.wkt), e.g. with QGIS or ogr2ogr")
    if path.is_dir():
        from ._analyze_folder import run_folder

        return run_folder(path, args)
    if getattr(args, "store", None) or getattr(args, "dask", None) or (getattr(args, "workers", 1) or 1) > 1:
        _note("note: --store, --workers and --dask apply to a folder of images; one file is analysed directly")
    if path.suffix.lower() in VECTOR_SUFFIXES:
        given = [opt for opt, on in _image_only(args) if on]
        if given:
            raise MosaicInputError(f"{', '.join(given)} appl{'ies' if len(given) == 1 else 'y'} to images, not to "
                                   f"vector maps ({path.suffix}): a traced map's corners are read from its "
                                   f"geometry; leave {'it' if len(given) == 1 else 'them'} out")
        return _run_vector(path, args)
    if args.area or args.snap is not None or args.dangles != "prune":
        raise MosaicInputError("--area, --snap and --dangles apply to vector maps (.geojson/.json/.wkt/.csv), "
                               "not to images")
    return _run_image(path, args)


def _image_only(args):
    """(option, given) for the options that only images use (a default left as it is: not given)."""
    return [("--mask", bool(args.mask)), ("--cracks", args.cracks != "auto"),
            ("--threshold", args.threshold != "auto"), ("--crack-width", args.crack_width is not None),
            ("--no-convex", getattr(args, "convex", True) is False), ("--reader", args.reader != "auto"),
            ("--max-megapixels", args.max_megapixels != 100.0), ("--preset", args.preset != "balanced")]


def _check_outputs(args, folder: bool = False):
    import os
    from pathlib import Path

    from globalchart._io import check_writable
    from globalchart.errors import MosaicInputError

    for opt, out in (("--json", args.json), ("--overlay", args.overlay)):
        if not out or out == "-":
            continue
        if folder and Path(out).suffix.lower() in (".json", ".png", ".jpg", ".jpeg", ".svg", ".pdf"):
            raise MosaicInputError(f"with a folder, {opt} names a folder for one file per image; {out} looks like a "
                                   "file name (give a folder, e.g. reports/)")
        if not folder and str(out).endswith(("/", os.sep)):
            raise MosaicInputError(f"{opt} {out} names a folder; give a file name (e.g. {out.rstrip('/')}/report"
                                   f"{'.json' if opt == '--json' else '.png'})")
    if not folder:  # (in a folder run the three are folders whose files never share a name)
        from globalchart._io import check_distinct

        check_distinct(files=[("--json", args.json), ("--overlay", args.overlay)], folders=[("--tables", args.tables)],
                       inputs=[(None, args.input), ("--area", getattr(args, "area", None))])
    if args.json and args.json != "-" and not folder:
        check_writable(args.json)
    if args.overlay and not folder:
        from globalchart._io import check_picture

        check_picture(args.overlay, suffixes=(".png", ".jpg", ".jpeg"))  # the photo's overlay is drawn by OpenCV
    from globalchart._io import check_folder

    for opt, d in ([("--tables", args.tables)] if args.tables else []) + \
            ([("--json", args.json), ("--overlay", args.overlay)] if folder else []):
        if d and not (opt == "--json" and d == "-"):
            if d == "-":
                raise MosaicInputError(f"{opt} names a folder; '-' (standard output) is for --json only")
            p = Path(d)
            if p.exists() and not p.is_dir():
                raise MosaicInputError(f"{p} exists and is not a folder")
            check_folder(p, opt)      # a folder of outputs is made, parents too, as --tables always was


def _analyze(path, args):
    from mosaic2d.image import analyze_image

    return analyze_image(path, mask=args.mask, cracks=args.cracks, threshold=args.threshold,
                         straight_tol=args.straight_tol, mode=args.mode, preset=args.preset,
                         max_pixels=max(int(args.max_megapixels * 1e6), 1), crack_width_px=args.crack_width,
                         convex=getattr(args, "convex", True) is not False,
                         reader=getattr(args, "reader", "auto") or "auto")


def _report(res, path, args):
    return res.report(bootstrap=args.bootstrap, rng=args.seed, label=args.label or path.stem,
                      params={"input": str(path)})


def _with_cap(report, args):
    """The spherical-cap correction, reported always, applied when larger than the error."""
    if not getattr(args, "sphere_radius", None):
        return report
    from mosaic2d.sphere import cap_report_if_needed

    return cap_report_if_needed(report, sphere_radius=args.sphere_radius, scale=args.scale)


def _run_image(path, args) -> int:
    from pathlib import Path

    from mosaic2d.overlay import save_overlay

    from .._common import emit_report

    _check_outputs(args)
    res = _analyze(path, args)
    report = _with_cap(_report(res, path, args), args)
    # everything is computed before the first file is written
    if args.overlay:
        save_overlay(res, args.overlay)
    if args.tables:
        res.mosaic.write_tables(Path(args.tables))
    emit_report(report, args.json)
    choice = res.info.get("reader", {})
    if choice.get("asked") == "auto" and choice.get("chosen") == "lines":
        _note(f"note: read as straight cracks ({100 * choice['x_share']:.0f}% of the junctions are crossings); "
              "--reader graph reads it junction by junction")
    return 0


def _note(line: str) -> None:
    import sys

    sys.stderr.write(line + "\n")


_IMAGE_OPTIONS = ("mask", "cracks", "threshold", "straight_tol", "mode", "preset", "max_megapixels",
                  "crack_width", "bootstrap", "seed", "sphere_radius", "scale", "convex", "reader")


def analyze_task(params: dict, seed) -> dict:
    """One image of a folder (what the sweep runner calls): its report, and its tables and overlay if asked.

    The bootstrap uses the command's ``--seed``, not the task seed, so an image
    analysed in a folder gives the same report as analysed alone.
    """
    from pathlib import Path
    from types import SimpleNamespace

    from mosaic2d.overlay import save_overlay

    args = SimpleNamespace(**params["options"], label=None)
    path = Path(params["file"])
    res = _analyze(path, args)
    report = _with_cap(_report(res, path, args), args)
    if params.get("tables"):
        res.mosaic.write_tables(Path(params["tables"]))
    if params.get("overlay"):
        save_overlay(res, params["overlay"])
    # no wall-clock times in what the store keeps: the same image and seed, the same bytes
    return report.replace(timings={}).to_dict()


def _run_vector(path, args) -> int:
    from mosaic2d.vector import vector_file_mosaic, write_vector_outputs

    from .._common import emit_report

    _check_outputs(args)
    nb = 1000 if args.bootstrap is None else args.bootstrap
    report, m, geom = vector_file_mosaic(path, area=args.area, mode=args.mode, snap=args.snap,
                                         straight_tol=args.straight_tol, bootstrap=nb, seed=args.seed,
                                         label=args.label or path.stem, dangles=args.dangles)
    report = _with_cap(report, args)
    # everything is computed (the cap correction may refuse the map) before the first file is written
    write_vector_outputs(report, m, geom, tables=args.tables, overlay=args.overlay)
    emit_report(report, args.json)
    return 0


def demo(out_dir):
    """Demo step: the bundled mud-crack photo → report, tables, overlay; the KB11 trace map if bundled."""
    from pathlib import Path

    from globalchart.errors import MosaicInputError
    from globalchart.report import write_report
    from mosaic2d.image import analyze_image
    from mosaic2d.overlay import save_overlay

    photo = Path(__file__).resolve().parents[2] / "samples" / "mudcrack_yellow_river.png"
    if not photo.exists():
        raise MosaicInputError(f"the bundled sample {photo} is missing (run from a clone of the project)")
    res = analyze_image(photo)
    rep = res.report(bootstrap=1000, rng=0, label="mud cracks (Yellow River Delta)",
                     params={"input": photo.name})
    out = Path(out_dir)
    js, ov = out / "mudcrack.json", out / "mudcrack_overlay.png"
    save_overlay(res, ov)
    res.mosaic.write_tables(out / "mudcrack_tables")
    write_report(rep, js)
    reports, pictures = [js], [ov]
    kb = photo.parent / "kb11"
    if (kb / "KB11_traces.geojson").exists():  # a traced map, with intervals as `mosaic analyze` gives them
        from mosaic2d.vector import analyze_vector_file

        r = analyze_vector_file(kb / "KB11_traces.geojson", area=kb / "KB11_area.geojson", bootstrap=1000,
                                overlay=out / "kb11_traces.png", label="KB11 fracture traces")
        write_report(r, out / "kb11_traces.json")
        reports.append(out / "kb11_traces.json")
        pictures.append(out / "kb11_traces.png")
    return reports, pictures
