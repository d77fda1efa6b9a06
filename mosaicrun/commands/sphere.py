"""``mosaic sphere``: cells on the sphere (tectonic plates), or a planar map on part of a sphere."""

from __future__ import annotations

NAME = "sphere"
HELP = "spherical mosaic (plates from .dig or lon/lat GeoJSON) or a planar map corrected for a sphere"
EXAMPLE = "mosaic sphere samples/pb2002/PB2002_plates.dig.txt --json plates.json --overlay plates.png"
DEMO_ORDER = 20


def add_arguments(parser) -> None:
    from .._common import add_json_option, positive_float

    parser.add_argument("file", metavar="FILE",
                        help="PB2002-style .dig file or GeoJSON of lon/lat polygons; with --sphere-radius, a "
                             "planar vector map (.geojson/.wkt/.csv) in map units")
    parser.add_argument("--cell-key", metavar="PROPERTY",
                        help="GeoJSON property naming the cell of each feature; features sharing it are merged "
                             "(plates split at the antimeridian)")
    parser.add_argument("--snap-km", type=float, default=None, metavar="KM",
                        help="merge vertices of different cells closer than this and node vertices lying on "
                             "another cell's edge (default 1 km, reported)")
    parser.add_argument("--radius-km", type=positive_float, default=None, metavar="KM",
                        help="radius of the sphere for --snap-km and km² figures (default: Earth, 6371.0088)")
    parser.add_argument("--partial", action="store_true",
                        help="accept cells that do not cover the whole sphere (the mismatch is still reported)")
    parser.add_argument("--sphere-radius", type=positive_float, metavar="R",
                        help="planar map on part of a sphere of this radius: report the planar and the "
                             "angle-excess corrected formula values")
    parser.add_argument("--scale", type=positive_float, default=1.0, metavar="S",
                        help="with --sphere-radius: length of one map unit (or pixel) in the unit of R (default 1)")
    parser.add_argument("--area", metavar="FILE", help="with --sphere-radius: mapped area polygon file")
    parser.add_argument("--mode", choices=("geometric", "topological"), default=None,
                        help="corner counting: on the sphere topological by default (every junction of 3+ "
                             "cells is a corner of each); a planar map with --sphere-radius geometric by default")
    parser.add_argument("--straight-tol", type=float, default=15.0, metavar="DEG",
                        help="geometric mode: an angle within this of 180° is straight, not a corner (default 15)")
    parser.add_argument("--tables", metavar="DIR", help="write nodes.csv and cells.csv into DIR")
    parser.add_argument("--overlay", metavar="PNG", help="draw the cells and nodes (global map for the sphere)")
    parser.add_argument("--label", help="label of the report (default: the file name)")
    add_json_option(parser)


def run(args) -> int:
    from globalchart._io import check_picture, check_writable
    from globalchart.errors import MosaicValueError

    from .._common import emit_report

    from globalchart._io import check_distinct, check_folder

    if args.overlay:
        check_picture(args.overlay)
    if args.json and args.json != "-":
        check_writable(args.json)
    if args.tables:
        check_folder(args.tables, "--tables")  # an existing file there: refused before the run, not after
    check_distinct(files=[("--json", args.json), ("--overlay", args.overlay)], folders=[("--tables", args.tables)],
                   inputs=[(None, args.file), ("--area", args.area)])
    if args.sphere_radius is None and args.scale != 1.0:
        raise MosaicValueError("--scale applies with --sphere-radius (a planar map on a sphere); a lon/lat map "
                               "needs no scale")
    if args.sphere_radius is None:
        from mosaic2d.sphere import DEFAULT_SNAP_KM, EARTH_RADIUS_KM, analyze_sphere_file

        if args.area:
            raise MosaicValueError("--area applies to a planar map with --sphere-radius")
        snap = DEFAULT_SNAP_KM if args.snap_km is None else args.snap_km
        if not snap >= 0:
            raise MosaicValueError(f"--snap-km must be >= 0, got {snap}")
        report = analyze_sphere_file(args.file, cell_key=args.cell_key, snap_km=snap,
                                     radius_km=args.radius_km or EARTH_RADIUS_KM,
                                     mode=args.mode or "topological", straight_tol=args.straight_tol,
                                     tables=args.tables,
                                     overlay=args.overlay, label=args.label, allow_partial=args.partial)
    else:
        from mosaic2d.sphere import cap_report_if_needed
        from mosaic2d.vector import vector_file_mosaic, write_vector_outputs

        if args.cell_key or args.snap_km is not None or args.partial:
            raise MosaicValueError("--cell-key, --snap-km and --partial apply to cells on the sphere, "
                                   "not to a planar map with --sphere-radius")
        base, m, geom = vector_file_mosaic(args.file, area=args.area, mode=args.mode or "geometric",
                                           straight_tol=args.straight_tol, label=args.label)
        # as 'mosaic analyze --sphere-radius': the corrected v_formula in place when it exceeds the error
        report = cap_report_if_needed(base, sphere_radius=args.sphere_radius, scale=args.scale)
        # the correction may refuse the map: nothing is written before it stands
        write_vector_outputs(base, m, geom, tables=args.tables, overlay=args.overlay)
    emit_report(report, args.json)
    if args.json != "-":
        _say_more(report)
    return 0


def _say_more(report) -> None:
    cap = report.extra.get("sphere_cap")
    if cap:
        print(f"sphere cap: {cap['fraction_of_sphere']:.4%} of the sphere, μ = {cap['mu']:.4g}; v_formula "
              f"planar {cap['v_formula_planar']:.3f}, corrected {cap['v_formula_spherical']:.3f}")


def demo(out_dir):
    """Demo step: Earth's plates (PB2002) on the sphere."""
    from pathlib import Path

    from mosaic2d.sphere import analyze_sphere_file
    from globalchart.report import write_report

    samples = Path(__file__).resolve().parents[2] / "samples"
    out_dir = Path(out_dir)
    reports, pictures = [], []
    plates = samples / "pb2002" / "PB2002_plates.dig.txt"
    r = analyze_sphere_file(plates, overlay=out_dir / "pb2002_plates.png", label="tectonic plates (PB2002)")
    write_report(r, out_dir / "pb2002_plates.json")
    reports.append(out_dir / "pb2002_plates.json")
    pictures.append(out_dir / "pb2002_plates.png")
    return reports, pictures
