"""Pieces the 3D model commands (cut, break) share: options, output checks, cells, export."""

from __future__ import annotations

import argparse

# fitted on this machine: ~40,000 cells per second per worker at N = 50
CELLS_PER_SECOND = 40_000.0
DEFAULT_MAX_CELLS = 50_000_000
# fragments per realization whose shape descriptors a model's report averages: the smallest box costs
# ~0.5 ms a cut-model cell and ~6 ms a Voronoi cell (bench/RESULTS.md), so 50 add ~25 ms to a
# realization at N = 50 (~0.14 s) and ~0.3 s to a Voronoi one of 1000 cells (~1.1 s)
DESCRIPTOR_SAMPLE = 50
FORMATS = ("stl", "ply", "obj")
PICKS = ("largest", "first", "random")
CELL_KEYS = ("vertices", "offsets", "faces", "face_offsets", "cell_face_offsets", "face_plane",
             "planes", "plane_boundary", "volume")


def big_int(text: str) -> int:
    """A positive integer, also written 5e7 or 50_000_000."""
    try:
        value = float(text.replace("_", ""))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if not value >= 1 or value != int(value):
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text}")
    return int(value)


def add_output_options(parser) -> None:
    from .._common import add_sweep_options, positive_int

    parser.add_argument("--realizations", type=positive_int, default=1, metavar="R",
                        help="independent realizations (default 1), each with its own seed derived from --seed "
                             "(docs/sweeps.md)")
    parser.add_argument("--cells", metavar="PATH.npz", help="write the kept cells as exact polytopes (.npz)")
    parser.add_argument("--export", metavar="DIR", help="write some fragments as meshes into DIR")
    parser.add_argument("--limit", type=positive_int, default=10, metavar="K",
                        help="how many fragments --export writes (default 10)")
    parser.add_argument("--format", choices=FORMATS, default="stl", help="mesh format for --export (default stl)")
    parser.add_argument("--pick", choices=PICKS, default="largest",
                        help="which fragments --export writes (default the largest)")
    add_descriptor_option(parser)
    add_sweep_options(parser)
    parser.add_argument("--max-cells", type=big_int, default=DEFAULT_MAX_CELLS, metavar="B",
                        help=f"refuse runs estimated above B cells in all (default {DEFAULT_MAX_CELLS:.0e})")


def add_descriptor_option(parser) -> None:
    from .._common import nonneg_int

    parser.add_argument("--descriptor-sample", type=nonneg_int, default=DESCRIPTOR_SAMPLE, metavar="K",
                        help="average the shape descriptors of 'mosaic descriptors' (Y1, Y2, y1, y2, S, U, "
                             f"α, β, ...) over a seeded sample of K kept fragments per realization (default "
                             f"{DESCRIPTOR_SAMPLE}; all when fewer; 0: no descriptors, the fastest run)")


def realization_result(cells, params: dict, seed) -> dict:
    """What one cut/break realization hands back: the kept cells' f, v, volumes (and cells if asked),
    and the descriptor table of a sample of them (:func:`describe_sample`).

    No wall-clock time: a stored result is the same bytes for the same seed (docs/sweeps.md).
    """
    kept = cells.take(cells.interior) if params["keep"] == "interior" else cells
    out = {"f": kept.f, "v": kept.v, "volume": kept.volume, "n_all": cells.n_cells,
           "n_interior": int(cells.interior.sum())}
    out.update(describe_sample(kept, params, seed))
    if params.get("with_cells"):
        out["cells"] = pack(kept)
    return out


def describe_sample(kept, params: dict, seed) -> dict:
    """``{"descriptors": table}`` of ``params["descriptor_sample"]`` of the kept cells, or ``{}``.

    The sample is drawn with the first child of the realization's seed, so it is the same for the
    same seed and independent of the stream that drew the mosaic.
    """
    count = int(params.get("descriptor_sample") or 0)
    if not count:
        return {}
    import numpy as np

    from mosaic3d.descriptors import sample_descriptors

    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
    return {"descriptors": sample_descriptors(kept, count, rng=rng)}


def descriptor_kwargs(results: list, params: dict) -> dict:
    """The ``descriptor_tables`` and ``descriptor_sample`` of ``ensemble_report`` from the results."""
    count = int(params.get("descriptor_sample") or 0)
    if not count or not all("descriptors" in r for r in results):
        return {}
    return {"descriptor_tables": [r["descriptors"] for r in results], "descriptor_sample": count}


def check_outputs(args) -> None:
    """Fail before any work when an output cannot be written."""
    from pathlib import Path

    from globalchart._io import check_writable
    from globalchart.errors import MosaicInputError, MosaicValueError

    if args.json and args.json != "-":
        check_writable(args.json)
    if args.cells:
        if not args.cells.endswith(".npz"):
            raise MosaicValueError(f"--cells must end in .npz; got {args.cells!r}")
        check_writable(args.cells)
    if args.export:
        from globalchart._io import check_folder

        check_folder(Path(args.export), "--export")  # made when the meshes are written
    from globalchart._io import check_distinct

    from ..store import STORE_PARTS

    check_distinct(files=[("--json", args.json), ("--cells", args.cells), ("--plot", getattr(args, "plot", None)),
                          ("--table", getattr(args, "table", None))],
                   folders=[("--export", args.export, (f"fragment_*.{args.format}",)),
                            ("--store", getattr(args, "store", None), STORE_PARTS)])


def check_budget(cells_each: float, args, what: str) -> None:
    from globalchart.errors import MosaicValueError

    total = cells_each * args.realizations
    if total > args.max_cells:
        hours = total / CELLS_PER_SECOND / max(1, args.workers) / 3600
        raise MosaicValueError(
            f"{what} with {args.realizations} realization(s) would make about {total:.2g} cells "
            f"(~{hours:.2g} h, ~{total * 600 / 2**30:.2g} GiB), above --max-cells {args.max_cells:.2g}; "
            "lower the size or the realizations, or raise --max-cells")


def pack(cells) -> dict:
    return {k: getattr(cells, k) for k in CELL_KEYS}


def unpack(parts: list, realizations) -> "object":
    import numpy as np

    from mosaic3d.cells import Cells, concat_cells

    cells = [Cells(**p, realization=np.full(p["volume"].size, r, dtype=np.int64))
             for p, r in zip(parts, realizations)]
    return concat_cells(cells)


def write_cells_and_meshes(results: list, args) -> dict:
    """--cells and --export from the realizations' packed cells; returns what was written."""
    from pathlib import Path

    import numpy as np

    from mosaic3d.cells import export_cells, save_cells

    written = {}
    if not (args.cells or args.export):
        return written
    cells = unpack([r["cells"] for r in results], range(len(results)))
    if args.cells:
        save_cells(cells, args.cells)
        written["cells_file"] = str(args.cells)
    if args.export and cells.n_cells:
        k = min(args.limit, cells.n_cells)
        if args.pick == "largest":
            idx = np.argsort(-cells.volume, kind="stable")[:k]
        elif args.pick == "random":
            idx = np.sort(np.random.default_rng(args.seed).choice(cells.n_cells, k, replace=False))
        else:
            idx = np.arange(k)
        Path(args.export).mkdir(parents=True, exist_ok=True)
        paths = export_cells(cells, args.export, indices=idx, fmt=args.format, prefix="fragment")
        written["exported"] = [str(p) for p in paths]
    return written


def fragments_picture(cells, path, *, count: int = 9, title: str = "") -> None:
    """A grid of 3D views of the ``count`` largest cells (matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from globalchart._io import atomic_path

    idx = np.argsort(-cells.volume, kind="stable")[:count]
    cols = int(np.ceil(np.sqrt(len(idx)))) or 1
    rows = int(np.ceil(len(idx) / cols)) or 1
    fig = plt.figure(figsize=(2.6 * cols, 2.6 * rows))
    for k, i in enumerate(idx):
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        verts, loops = cells.polytope(int(i))
        polys = [verts[l] for l in loops]
        light = np.array([0.4, -0.5, 0.77])
        shade = []
        for p in polys:         # Lambert shading by the outward (Newell) normal
            nrm = np.cross(p - p.mean(0), np.roll(p, -1, axis=0) - p.mean(0)).sum(0)
            shade.append(0.35 + 0.65 * max(0.0, float(nrm @ light / (np.linalg.norm(nrm) or 1))))
        base = np.array([0.84, 0.74, 0.55])
        ax.add_collection3d(Poly3DCollection(polys, facecolors=[np.clip(base * t, 0, 1) for t in shade],
                                             edgecolor="#333333", linewidth=0.6))
        lo, hi = verts.min(0), verts.max(0)
        mid, half = (lo + hi) / 2, (hi - lo).max() / 2
        for setter, m in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), mid):
            setter(m - half, m + half)
        ax.set_axis_off()
        ax.set_title(f"f={cells.f[i]}, v={cells.v[i]}", fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)




def run_as_command(module, argv: list) -> None:
    """Run a subcommand module as ``mosaic NAME ARGV...`` would (its parser and defaults), its summary
    line kept off stdout: what the demo steps call, so their reports are the command's own."""
    import contextlib
    import io

    from ..cli import _Parser

    parser = _Parser(prog=f"mosaic {module.NAME}")
    module.add_arguments(parser)
    with contextlib.redirect_stdout(io.StringIO()):
        module.run(parser.parse_args(argv))
