"""``mosaic descriptors``: shape descriptors of fragments from meshes, cells files or vertex CSVs."""

from __future__ import annotations

NAME = "descriptors"
HELP = "shape descriptors (f, v, angles, Y1/Y2, y1/y2, S/U/H, mass, class) of meshes, cells files, CSVs"
EXAMPLE = "mosaic descriptors scans/*.stl --cells cut.npz --tables out/ --json desc.json"
DEMO_ORDER = 60


def add_arguments(parser) -> None:
    from .._common import add_json_option, positive_float

    parser.add_argument("files", nargs="*", metavar="FILE",
                        help="meshes (.stl .obj .ply .off: every closed body is a fragment; a non-convex "
                             "one is replaced by its hull), cells files (.npz), vertex CSVs (x,y,z[,fragment]), or "
                             "a folder of meshes (as `mosaic cut --export DIR` writes)")
    parser.add_argument("--cells", action="append", default=[], metavar="X.npz",
                        help="a cells file of the models (vertices + offsets suffice); repeatable")
    parser.add_argument("--descriptors", metavar="LIST",
                        help="comma-separated descriptors to compute (default all): f,v,edges,simple,alpha,beta,"
                             "Y1,Y2,y1,y2,S,U,H,volume,mass,center,extents,P,class")
    parser.add_argument("--density", type=positive_float, default=1.0, help="mass per unit volume (default 1)")
    parser.add_argument("--tol", type=positive_float, default=None,
                        help="coplanarity tolerance relative to size for merging triangles into faces "
                             "(default 1e-9, or what the file's float32 or decimal coordinates need; "
                             "~1e-3 for noisy scans)")
    parser.add_argument("--tables", metavar="DIR", help="write fragments.csv (one row per fragment) here")
    parser.add_argument("--plot", metavar="PNG", help="histograms of f, v, S, U, y1, y2 and of all angles α, β "
                        "(.png, .jpg, .jpeg, .svg or .pdf)")
    parser.add_argument("--class-plot", metavar="PNG",
                        help="bar chart of the combinatorial classes with f ≤ 8 by catalogue code f.v.k "
                             "(.png, .jpg, .jpeg, .svg or .pdf)")
    add_json_option(parser)


def run(args) -> int:
    import time
    from pathlib import Path

    from globalchart import __version__
    from globalchart.errors import MosaicInputError
    from mosaic3d import _desc_tol
    from mosaic3d.descriptors import angles, check_descriptors, describe, descriptor_report
    from mosaic3d.fragments_io import FragmentSet, read_fragments

    from .._common import emit_report, progress

    files = _expand_folders(list(args.files)) + list(args.cells)
    if not files:
        raise MosaicInputError("give at least one FILE or --cells X.npz")
    names = check_descriptors(args.descriptors.split(",")) if args.descriptors else None
    tables = _check_tables(args.tables)
    class_plot = getattr(args, "class_plot", None)
    if class_plot and names is not None and "class" not in names:
        raise MosaicInputError("--class-plot needs the class descriptor: add class to --descriptors")
    _check_outputs(args, files)
    t0 = time.perf_counter()
    frags = FragmentSet()
    for f in files:
        frags.extend(read_fragments(f))
    t1 = time.perf_counter()
    tols = frags.tolerances(args.tol)
    tol = float(tols.max()) if len(tols) else _desc_tol.COPLANAR
    polys, kept_names, excess, skipped = frags.polyhedra(
        tol=args.tol, progress=lambda it, total: progress(it, total=total, desc="hulls", unit="fragment"))
    if not len(polys):
        raise MosaicInputError("no fragment has a 3D convex hull (all cells are degenerate slivers)")
    t2 = time.perf_counter()
    table = describe(polys, descriptors=names, density=args.density)
    import numpy as np

    table["hull_excess"] = np.asarray(excess, float)
    ang = angles(polys) if names is None or {"alpha", "beta"} & set(names) else None
    t3 = time.perf_counter()
    warnings = list(frags.notes)
    if skipped:
        warnings.append(f"{skipped} cell(s) of the cells file(s) were skipped: too thin for a 3D hull "
                        f"(slivers below the tolerance {tol:g} of their size)")
    # faces split by noise: hull edges within a degree of flat (exact polyhedra have next to none)
    alpha = (ang if ang is not None else angles(polys))["alpha"]
    flat = float(np.mean(alpha > np.radians(179.0))) if alpha.size else 0.0
    if flat > NEAR_FLAT_WARN:
        warnings.append(f"{100 * flat:.0f}% of the hulls' edges are within 1° of flat: such faces may be one face "
                        f"split by rounding or scanning noise, which raises f and v; --tol (now {tol:.2g} of the "
                        "size) sets what counts as one face, e.g. --tol 1e-5")
    # a hull larger than its mesh by what the file's rounding allows is the convex body rounded, not a dent
    tol_of = dict(zip(frags.names, tols))
    allowed = np.maximum(1e-6, 10 * np.array([tol_of.get(n, _desc_tol.COPLANAR) for n in kept_names]))
    nonconvex = int((table["hull_excess"] > allowed).sum())
    if nonconvex:
        warnings.append(f"{nonconvex} fragment(s) were not convex and were replaced by their convex hull "
                        f"(largest added volume {100 * table['hull_excess'].max():.2g}%)")
    label = Path(files[0]).stem if len(files) == 1 else f"{len(files)} files"
    params = {"files": [str(f) for f in files], "descriptors": list(names or check_descriptors(None)),
              "density": args.density, "tol": tol, "version": __version__}
    report = descriptor_report(table, angles_=ang, names=kept_names, label=label, params=params,
                               timings={"read": t1 - t0, "hulls": t2 - t1, "descriptors": t3 - t2},
                               warnings=warnings)
    if tables:
        _write_table(tables / "fragments.csv", table, kept_names)
    if getattr(args, "plot", None):
        from mosaic3d._plots import descriptor_figure, save_figure

        save_figure(descriptor_figure(table, ang, title=label), args.plot)
    if class_plot:
        from mosaic3d._plots import class_figure, save_figure

        save_figure(class_figure(table["class_code"], title=label), class_plot)
    emit_report(report, args.json)
    return 0


def _check_outputs(args, files) -> None:
    """Refuse before any work an output that cannot be written, is another output, or is one of ``files``."""
    from globalchart._io import check_distinct, check_picture, check_writable

    plots = (("--plot", getattr(args, "plot", None)), ("--class-plot", getattr(args, "class_plot", None)))
    if args.json and args.json != "-":
        check_writable(args.json)
    for opt, out in plots:
        if out:
            check_picture(out, opt)   # matplotlib picks the format by suffix: a wrong one fails only at the end
    cells = set(args.cells)
    check_distinct(files=[("--json", args.json), *plots], folders=[("--tables", args.tables, ("fragments.csv",))],
                   inputs=[("--cells" if f in cells else None, f) for f in files])


def _check_tables(path):
    if not path:
        return None
    from pathlib import Path

    from globalchart._io import check_folder

    return check_folder(Path(path), "--tables")  # made when the table is written


def _write_table(path, table: dict, names) -> None:
    import csv
    import io

    import numpy as np

    from globalchart._io import atomic_write_text

    cols = list(table)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["name"] + cols)
    arrays = [np.asarray(table[c]) for c in cols]
    for i, name in enumerate(names):
        row = [name]
        for a in arrays:
            v = a[i]
            row.append(f"{v:.10g}" if isinstance(v, (float, np.floating)) else str(v))
        w.writerow(row)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, buf.getvalue())


def demo(out_dir):
    """Demo step: descriptors of one cut-model realization's fragments (20 planes)."""
    import numpy as np

    from mosaic3d import cut_model, save_cells

    cells_path = out_dir / "descriptors_cut20.npz"
    save_cells(cut_model(20, rng=np.random.default_rng(6)), cells_path)
    json_path = out_dir / "descriptors_cut20.json"

    class A:  # the parsed arguments of: mosaic descriptors --cells ... --json ...
        files, cells, descriptors, density, tol, tables, json = [], [str(cells_path)], None, 1.0, None, None, \
            str(json_path)
        plot = str(out_dir / "descriptors_cut20.png")
        class_plot = str(out_dir / "descriptors_cut20_classes.png")

    run(A)
    return [json_path], [out_dir / "descriptors_cut20.png", out_dir / "descriptors_cut20_classes.png"]


#: Share of hull edges within 1° of flat above which the report warns of faces split by noise.
NEAR_FLAT_WARN = 0.02


def _expand_folders(files: list) -> list:
    """A folder given as FILE stands for the meshes in it (sorted), as `--export DIR` leaves them."""
    from pathlib import Path

    from globalchart.errors import MosaicInputError
    from mosaic3d.fragments_io import MESH_SUFFIXES

    out = []
    for f in files:
        p = Path(f)
        if not p.is_dir():
            out.append(f)
            continue
        meshes = sorted(q for q in p.iterdir() if q.is_file() and q.suffix.lower() in MESH_SUFFIXES)
        if not meshes:
            raise MosaicInputError(f"folder {p} holds no meshes ({', '.join(MESH_SUFFIXES)})")
        out += [str(q) for q in meshes]
    return out
